#include "mogras/dataset/output_path.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <string>
#include <system_error>

#include "mogras/core/error.hpp"
#include "mogras/core/file_read.hpp"
#include "mogras/core/log.hpp"

namespace mogras::dataset {

namespace fs = std::filesystem;

namespace {

std::string host_name() {
  char buf[256] = {};
  if (::gethostname(buf, sizeof buf - 1) != 0) return "?";
  return buf;
}

/// True if `pid` is certainly not a live process on this host.
bool process_gone(long pid) {
  if (pid <= 0) return false;
  if (::kill(static_cast<pid_t>(pid), 0) != 0) return errno == ESRCH;
  // A zombie (ended, not yet reaped: its parent, e.g. an mpirun that was killed, is gone and
  // the reaper is slow) writes nothing any more.
  std::FILE* f = std::fopen(("/proc/" + std::to_string(pid) + "/stat").c_str(), "r");
  if (!f) return false;
  char buf[512] = {};
  const std::size_t n = std::fread(buf, 1, sizeof buf - 1, f);
  std::fclose(f);
  const char* close = std::strrchr(buf, ')');  // "pid (comm) state ...": comm may hold spaces
  return n > 0 && close != nullptr && close[1] == ' ' && close[2] == 'Z';
}

[[noreturn]] void refuse(const fs::path& output, const std::string& why) {
  throw ConfigError("run.output = " + output.string() + ": " + why);
}

/// The lock file's content: "pid host\n".
bool read_lock(const fs::path& lock, long& pid, std::string& host) {
  try {
    const std::string text = read_text_file(lock, 4096, "a lock file");
    char h[256] = {};
    if (std::sscanf(text.c_str(), "%ld %255s", &pid, h) != 2) return false;
    host = h;
    return true;
  } catch (const Error&) {
    return false;
  }
}

}  // namespace

void check_output_path(const fs::path& output, const std::string& config_file, bool overwrite) {
  if (output.empty()) refuse(output, "empty path; expected the HDF5 file to write");
  if (output.filename().empty() || output.filename() == "." || output.filename() == "..")
    refuse(output, "names a folder; expected a file path such as output/run.h5");
  struct stat sb {};
  if (::stat(output.c_str(), &sb) == 0) {
    if (!S_ISREG(sb.st_mode))
      refuse(output, "is " + file_type_name(sb.st_mode) +
                         ", which the output would replace; expected a regular file path");
    if (!config_file.empty()) {
      struct stat cb {};
      if (::stat(config_file.c_str(), &cb) == 0 && cb.st_dev == sb.st_dev && cb.st_ino == sb.st_ino)
        refuse(output, "is the configuration file itself (" + config_file + ")");
    }
    if (!overwrite) refuse(output, "output file exists and run.overwrite = false");
  }
  // The nearest existing ancestor must be a folder (not a regular file: "out.h5/x.h5").
  fs::path parent = output.parent_path();
  if (parent.empty()) parent = ".";
  fs::path p = parent;
  for (;;) {
    struct stat pb {};
    if (::stat(p.c_str(), &pb) == 0) {
      if (!S_ISDIR(pb.st_mode))
        refuse(output, "lies under " + p.string() + ", which is " + file_type_name(pb.st_mode) +
                           ", not a folder");
      if (p == parent && ::access(p.c_str(), W_OK | X_OK) != 0)
        refuse(output,
               "the folder " + p.string() + " is not writable (" + std::strerror(errno) + ")");
      break;
    }
    if (errno != ENOENT) {
      if (errno == ENOTDIR)
        refuse(output, "lies under a path component that is not a folder (" + p.string() + ")");
      refuse(output, "cannot check " + p.string() + ": " + std::strerror(errno));
    }
    if (!p.has_parent_path() || p.parent_path() == p) break;
    p = p.parent_path();
  }
}

OutputClaim::OutputClaim(const fs::path& output, const std::string& config_file, bool overwrite,
                         const parallel::Comm& comm) {
  lock_ = output;
  lock_ += ".lock";
  std::string error;
  if (comm.is_root()) {
    try {
      check_output_path(output, config_file, overwrite);
      const fs::path parent = output.parent_path();
      if (!parent.empty()) {
        std::error_code ec;
        fs::create_directories(parent, ec);
        if (ec) refuse(output, "cannot create the folder " + parent.string() + ": " + ec.message());
      }
      for (int attempt = 0; attempt < 2 && !held_; ++attempt) {
        const int fd = ::open(lock_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
        if (fd >= 0) {
          const std::string text = std::to_string(::getpid()) + " " + host_name() + "\n";
          const bool ok =
              ::write(fd, text.data(), text.size()) == static_cast<ssize_t>(text.size());
          ::close(fd);
          if (!ok) {
            ::unlink(lock_.c_str());
            refuse(output, "cannot write the lock file " + lock_.string());
          }
          held_ = true;
          break;
        }
        if (errno != EEXIST)
          refuse(output, "cannot create the lock file " + lock_.string() + ": " +
                             std::strerror(errno) + " (is the folder writable?)");
        long pid = 0;
        std::string host;
        const bool parsed = read_lock(lock_, pid, host);
        if (attempt == 0 && parsed && host == host_name() && process_gone(pid)) {
          log::warn("removing the stale lock file ", lock_.string(), " of process ", pid,
                    ", which is no longer running");
          ::unlink(lock_.c_str());
          continue;
        }
        refuse(output, "another run is writing this output: the lock file " + lock_.string() +
                           " exists" +
                           (parsed ? " (process " + std::to_string(pid) + " on " + host + ")"
                                   : std::string()) +
                           "; remove it if no such run is alive");
      }
      // Temporary files of runs that died during the write (<name>.tmp-<pid>) and scene stores
      // of runs that died before it (<name>.store-<pid>/, scene_store.hpp).
      std::error_code ec;
      const fs::path dir = parent.empty() ? fs::path(".") : parent;
      for (const std::string what : {".tmp-", ".store-"}) {
        const std::string prefix = output.filename().string() + what;
        for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
          const std::string name = it->path().filename().string();
          if (name.size() <= prefix.size() || name.compare(0, prefix.size(), prefix) != 0) continue;
          const std::string digits = name.substr(prefix.size());
          if (digits.find_first_not_of("0123456789") != std::string::npos || digits.size() > 9)
            continue;
          const long pid = std::stol(digits);
          const char* kind = what == ".tmp-" ? "the partial output" : "the scene store";
          if (process_gone(pid)) {
            std::error_code rm;
            if (fs::remove_all(it->path(), rm) > 0) {
              stale_removed_.push_back(it->path().string());
              log::warn("removed ", it->path().string(), ", ", kind,
                        " of a run that ended before it finished (process ", pid, ")");
            }
          } else {
            log::warn(it->path().string(), " may be ", kind, " of another run (process ", pid,
                      " is alive); left in place");
          }
        }
      }
    } catch (const Error& e) {
      error = e.what();
    }
  }
  comm.broadcast(error);
  if (!error.empty()) throw ConfigError(error);
}

OutputClaim::~OutputClaim() {
  if (held_) ::unlink(lock_.c_str());
}

void publish_output(const fs::path& tmp, const fs::path& output, bool overwrite) {
  if (overwrite) {
    // Never replace something that is not a regular file (it may have appeared since the start).
    struct stat sb {};
    if (::lstat(output.c_str(), &sb) == 0 && !S_ISREG(sb.st_mode) && !S_ISLNK(sb.st_mode))
      throw Error(output.string() + " is now " + file_type_name(sb.st_mode) +
                  "; the complete output is left at " + tmp.string());
    std::error_code ec;
    fs::rename(tmp, output, ec);
    if (ec) throw Error("renaming " + tmp.string() + " failed: " + ec.message());
    return;
  }
  if (::renameat2(AT_FDCWD, tmp.c_str(), AT_FDCWD, output.c_str(), RENAME_NOREPLACE) == 0) return;
  if (errno == EEXIST)
    throw Error(output.string() +
                " appeared during the run and run.overwrite = false; the "
                "complete output is left at " +
                tmp.string());
  if (errno != EINVAL && errno != ENOSYS)
    throw Error("renaming " + tmp.string() + " failed: " + std::strerror(errno));
  // The file system has no RENAME_NOREPLACE: link (fails if the name exists), then unlink.
  if (::link(tmp.c_str(), output.c_str()) != 0) {
    if (errno == EEXIST)
      throw Error(output.string() +
                  " appeared during the run and run.overwrite = false; the "
                  "complete output is left at " +
                  tmp.string());
    throw Error("linking " + tmp.string() + " failed: " + std::strerror(errno));
  }
  ::unlink(tmp.c_str());
}

}  // namespace mogras::dataset

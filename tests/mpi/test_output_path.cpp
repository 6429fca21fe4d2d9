// The output path checked and claimed before any work (dataset/output_path.hpp). Each rank
// checks its own paths over MPI_COMM_SELF.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

#include "mogras/core/error.hpp"
#include "mogras/core/file_read.hpp"
#include "mogras/dataset/output_path.hpp"
#include "mogras/parallel/comm.hpp"

namespace fs = std::filesystem;
using namespace mogras;
using dataset::check_output_path;
using dataset::OutputClaim;
using dataset::publish_output;

namespace {

fs::path scratch() {
  const fs::path d =
      fs::temp_directory_path() / ("mogras_output_path_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

template <class E>
std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  }
  return "";
}

void write(const fs::path& p, const std::string& s) {
  std::ofstream(p, std::ios::binary) << s;
}

std::string read(const fs::path& p) {
  return read_text_file(p, 1 << 20);
}

}  // namespace

TEST(OutputPath, RefusesWhatTheOutputCannotReplace) {
  const fs::path d = scratch();
  write(d / "cfg.toml", "[run]\n");
  write(d / "file", "x");
  const auto refused = [&](const fs::path& out, const std::string& cfg, bool overwrite) {
    return error_of<ConfigError>([&] { check_output_path(out, cfg, overwrite); });
  };
  EXPECT_NE(refused(d, "", true).find("is a directory"), std::string::npos);
  EXPECT_NE(refused("/dev/null", "", true).find("is a character device"), std::string::npos);
  EXPECT_NE(refused(d / "file" / "x.h5", "", true).find("which is a regular file, not a folder"),
            std::string::npos);
  EXPECT_NE(refused(d / "file" / "a" / "x.h5", "", true).find("not a folder"), std::string::npos);
  EXPECT_NE(refused(d / "cfg.toml", (d / "cfg.toml").string(), true)
                .find("is the configuration file itself"),
            std::string::npos);
  EXPECT_NE(refused(d / "file", "", false).find("exists and run.overwrite = false"),
            std::string::npos);
  EXPECT_NE(refused("", "", true).find("empty path"), std::string::npos);
  // Accepted: a new file in an existing or a missing folder, an existing file to replace.
  EXPECT_EQ(refused(d / "new.h5", "", false), "");
  EXPECT_EQ(refused(d / "sub" / "dir" / "new.h5", "", false), "");
  EXPECT_EQ(refused(d / "file", (d / "cfg.toml").string(), true), "");
}

TEST(OutputPath, TheLockExcludesASecondRunAndIsReleased) {
  const parallel::Comm comm = parallel::Comm::self();
  const fs::path out = scratch() / "locked.h5";
  {
    const OutputClaim a(out, "", true, comm);
    EXPECT_TRUE(fs::exists(a.lock_path()));
    const std::string m = error_of<ConfigError>([&] { OutputClaim b(out, "", true, comm); });
    EXPECT_NE(m.find("another run is writing this output"), std::string::npos) << m;
    EXPECT_NE(m.find("process " + std::to_string(::getpid())), std::string::npos) << m;
  }
  EXPECT_FALSE(fs::exists(out.string() + ".lock"));
  // A stale lock (a dead process on this host) is taken over; a dead run's temporary file
  // is removed, a live one's is left.
  char host[256] = {};
  ::gethostname(host, sizeof host - 1);
  write(out.string() + ".lock", "999999999 " + std::string(host) + "\n");
  write(out.string() + ".tmp-999999998", "partial");
  write(out.string() + ".tmp-" + std::to_string(::getpid()), "mine");
  // And a dead run's scene store folder (scene_store.hpp), with a live one's left.
  fs::create_directory(out.string() + ".store-999999997");
  write(out.string() + ".store-999999997/rank-0.bin", "stored results");
  fs::create_directory(out.string() + ".store-" + std::to_string(::getpid()));
  {
    const OutputClaim c(out, "", true, comm);
    ASSERT_EQ(c.stale_removed().size(), 2u);
    EXPECT_EQ(c.stale_removed()[0], out.string() + ".tmp-999999998");
    EXPECT_EQ(c.stale_removed()[1], out.string() + ".store-999999997");
  }
  EXPECT_FALSE(fs::exists(out.string() + ".tmp-999999998"));
  EXPECT_TRUE(fs::exists(out.string() + ".tmp-" + std::to_string(::getpid())));
  EXPECT_FALSE(fs::exists(out.string() + ".store-999999997"));
  EXPECT_TRUE(fs::exists(out.string() + ".store-" + std::to_string(::getpid())));
}

TEST(OutputPath, PublishDoesNotReplaceWithoutOverwrite) {
  const fs::path d = scratch();
  write(d / "t1", "new");
  write(d / "out.h5", "old");
  const std::string m =
      error_of<Error>([&] { publish_output(d / "t1", d / "out.h5", /*overwrite=*/false); });
  EXPECT_NE(m.find("appeared during the run"), std::string::npos) << m;
  EXPECT_EQ(read(d / "out.h5"), "old");
  EXPECT_EQ(read(d / "t1"), "new");  // the complete output is kept
  publish_output(d / "t1", d / "fresh.h5", false);
  EXPECT_EQ(read(d / "fresh.h5"), "new");
  EXPECT_FALSE(fs::exists(d / "t1"));
  write(d / "t2", "newer");
  publish_output(d / "t2", d / "out.h5", /*overwrite=*/true);
  EXPECT_EQ(read(d / "out.h5"), "newer");
  // Never over something that is not a regular file.
  fs::create_directories(d / "adir");
  write(d / "t3", "x");
  EXPECT_THROW(publish_output(d / "t3", d / "adir", true), Error);
  EXPECT_TRUE(fs::is_directory(d / "adir"));
}

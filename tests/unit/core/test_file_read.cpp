// Bounded, validated reads of regular files (core/file_read.hpp): what is refused, without
// blocking, and that at most the file's real size (and the caller's bound) is read.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <new>
#include <stdexcept>
#include <string>

#include "mogras/core/error.hpp"
#include "mogras/core/file_read.hpp"

namespace fs = std::filesystem;
using namespace mogras;

namespace {

fs::path scratch() {
  const fs::path d = fs::temp_directory_path() / ("mogras_file_read_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(FileRead, ReadsARegularFileWhole) {
  const fs::path p = scratch() / "a.txt";
  std::ofstream(p, std::ios::binary) << "hello\nworld";
  EXPECT_EQ(read_text_file(p, 100), "hello\nworld");
  const FileBytes b = read_file_bytes(p);
  EXPECT_EQ(b.view(), "hello\nworld");
  const fs::path e = scratch() / "empty.txt";
  std::ofstream(e).flush();
  EXPECT_EQ(read_text_file(e, 100), "");
  EXPECT_EQ(read_file_bytes(e).size(), 0u);
}

TEST(FileRead, RefusesAFileAboveTheBound) {
  const fs::path p = scratch() / "big.txt";
  std::ofstream(p, std::ios::binary) << std::string(101, 'x');
  const std::string m = error_of([&] { (void)read_text_file(p, 100, "a test file"); });
  EXPECT_NE(m.find(p.string()), std::string::npos) << m;
  EXPECT_NE(m.find("101 bytes; expected a test file of at most 100 bytes"), std::string::npos) << m;
}

TEST(FileRead, RefusesFifoDeviceDirectoryWithoutBlocking) {
  const fs::path fifo = scratch() / "fifo";
  fs::remove(fifo);
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  // No writer: a blocking open would hang here.
  std::string m = error_of([&] { (void)read_text_file(fifo, 100); });
  EXPECT_NE(m.find("fifo: is a FIFO (named pipe), expected a regular file"), std::string::npos)
      << m;
  m = error_of([&] { (void)read_file_bytes(fifo); });
  EXPECT_NE(m.find("is a FIFO"), std::string::npos) << m;
  m = error_of([&] { require_regular_file(fifo); });
  EXPECT_NE(m.find("is a FIFO"), std::string::npos) << m;

  const fs::path zero = scratch() / "zero.json";
  fs::remove(zero);
  fs::create_symlink("/dev/zero", zero);
  m = error_of([&] { (void)read_text_file(zero, 1u << 30); });
  EXPECT_NE(m.find("zero.json: is a character device, expected a regular file"), std::string::npos)
      << m;
  m = error_of([&] { (void)read_file_bytes(scratch()); });
  EXPECT_NE(m.find("is a directory"), std::string::npos) << m;
  m = error_of([&] { (void)read_file_bytes(scratch() / "missing"); });
  EXPECT_NE(m.find("missing: file not found"), std::string::npos) << m;
}

TEST(FileRead, ReadAtChecksTheEnd) {
  const fs::path p = scratch() / "r.bin";
  std::ofstream(p, std::ios::binary) << "0123456789";
  const RegularFile f(p);
  EXPECT_EQ(f.size(), 10u);
  char buf[4] = {};
  f.read_at(6, buf, 4, "tail");
  EXPECT_EQ(std::string(buf, 4), "6789");
  const std::string m = error_of([&] { f.read_at(8, buf, 4, "past the end"); });
  EXPECT_NE(m.find("past the end: unexpected end of file"), std::string::npos) << m;
}

TEST(DescribeException, NamesWhatTheStandardOnesMean) {
  EXPECT_EQ(describe_exception(std::bad_alloc()), "out of memory (std::bad_alloc)");
  EXPECT_EQ(describe_exception(Error("plain")), "plain");
  EXPECT_NE(describe_exception(std::length_error("vector")).find("beyond what can be allocated"),
            std::string::npos);
}

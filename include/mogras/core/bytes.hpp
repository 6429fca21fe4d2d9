#pragma once
// Little serialisation helpers for moving records between ranks (and, later, checkpoints).
// The format is the host's native layout: only for exchange between processes of one run.
// See docs/architecture.md, "Modules".
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

#include "mogras/core/error.hpp"

namespace mogras {

class ByteWriter {
 public:
  template <class T>
  void put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    const auto* p = reinterpret_cast<const std::uint8_t*>(&v);
    buf_.insert(buf_.end(), p, p + sizeof(T));
  }
  void put(const std::string& s) {
    put<std::uint64_t>(s.size());
    buf_.insert(buf_.end(), s.begin(), s.end());
  }
  template <class T>
  void put(const std::vector<T>& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    put<std::uint64_t>(v.size());
    const auto* p = reinterpret_cast<const std::uint8_t*>(v.data());
    buf_.insert(buf_.end(), p, p + v.size() * sizeof(T));
  }
  std::vector<std::uint8_t>& bytes() { return buf_; }

 private:
  std::vector<std::uint8_t> buf_;
};

class ByteReader {
 public:
  explicit ByteReader(std::span<const std::uint8_t> b) : b_(b) {}
  template <class T>
  T get() {
    static_assert(std::is_trivially_copyable_v<T>);
    need(sizeof(T));
    T v;
    std::memcpy(&v, b_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  void get(std::string& s) {
    const auto n = get<std::uint64_t>();
    need(n);
    s.assign(reinterpret_cast<const char*>(b_.data() + pos_), n);
    pos_ += n;
  }
  template <class T>
  void get(std::vector<T>& v) {
    const auto n = get<std::uint64_t>();
    MOGRAS_CHECK(n <= (b_.size() - pos_) / sizeof(T), "byte buffer truncated");
    v.resize(n);
    if (n) std::memcpy(v.data(), b_.data() + pos_, n * sizeof(T));
    pos_ += n * sizeof(T);
  }
  bool done() const { return pos_ == b_.size(); }

 private:
  void need(std::size_t n) const { MOGRAS_CHECK(n <= b_.size() - pos_, "byte buffer truncated"); }
  std::span<const std::uint8_t> b_;
  std::size_t pos_ = 0;
};

}  // namespace mogras

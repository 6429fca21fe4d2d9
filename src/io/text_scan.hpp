#pragma once
// Private helpers of the text readers (PLY headers and ASCII data, OBJ): blank detection and
// a whitespace tokenizer over one line.
#include <algorithm>
#include <string>
#include <string_view>

namespace mogras::io::detail {

inline bool is_space(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
}

/// A token for an error message: quoted, at most 40 characters, non-printables as '?'.
inline std::string quote(std::string_view s) {
  std::string q = "'";
  const std::size_t n = std::min<std::size_t>(s.size(), 40);
  for (std::size_t i = 0; i < n; ++i) {
    const auto c = static_cast<unsigned char>(s[i]);
    q += (c >= 32 && c < 127) ? static_cast<char>(c) : '?';
  }
  if (s.size() > n) q += "...";
  return q + "'";
}

/// Splits a line on blanks.
class Tokens {
 public:
  explicit Tokens(std::string_view s) : s_(s) {}
  bool next(std::string_view& tok) {
    while (i_ < s_.size() && is_space(s_[i_])) ++i_;
    if (i_ >= s_.size()) return false;
    const std::size_t b = i_;
    while (i_ < s_.size() && !is_space(s_[i_])) ++i_;
    tok = s_.substr(b, i_ - b);
    return true;
  }
  /// What follows the last token returned.
  std::string_view rest() const { return s_.substr(std::min(i_, s_.size())); }

 private:
  std::string_view s_;
  std::size_t i_ = 0;
};

}  // namespace mogras::io::detail

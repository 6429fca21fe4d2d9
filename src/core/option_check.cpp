#include "mogras/core/option_check.hpp"

#include <charconv>

namespace mogras {

namespace {

/// The shortest text that reads back to the same double ("0.2", not "0.20000000000000001").
std::string shown(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::string with_unit(std::string s, std::string_view unit) {
  if (!unit.empty()) {
    s += ' ';
    s += unit;
  }
  return s;
}

std::string interval(char open, double lo, double hi, char close) {
  return std::string(1, open) + shown(lo) + ", " + shown(hi) + std::string(1, close);
}

}  // namespace

void OptionCheck::fail(std::string_view key, const std::string& shown_value,
                       std::string_view expected) const {
  throw ConfigError(stage_ + " option " + std::string(key) + " = " + shown_value + ": expected " +
                    std::string(expected));
}

void OptionCheck::require(bool ok, std::string_view key, double value,
                          std::string_view expected) const {
  if (!ok) fail(key, shown(value), expected);
}

void OptionCheck::require(bool ok, std::string_view key, std::string_view value,
                          std::string_view expected) const {
  if (!ok) fail(key, "\"" + std::string(value) + "\"", expected);
}

void OptionCheck::in_closed(std::string_view key, double value, double lo, double hi,
                            std::string_view unit) const {
  require(std::isfinite(value) && value >= lo && value <= hi, key, value,
          with_unit(interval('[', lo, hi, ']'), unit));
}

void OptionCheck::in_left_open(std::string_view key, double value, double lo, double hi,
                               std::string_view unit) const {
  require(std::isfinite(value) && value > lo && value <= hi, key, value,
          with_unit(interval('(', lo, hi, ']'), unit));
}

void OptionCheck::in_right_open(std::string_view key, double value, double lo, double hi,
                                std::string_view unit) const {
  require(std::isfinite(value) && value >= lo && value < hi, key, value,
          with_unit(interval('[', lo, hi, ')'), unit));
}

void OptionCheck::positive(std::string_view key, double value, std::string_view unit) const {
  require(std::isfinite(value) && value > 0, key, value, with_unit("a positive number", unit));
}

void OptionCheck::non_negative(std::string_view key, double value, std::string_view unit) const {
  require(std::isfinite(value) && value >= 0, key, value, with_unit("a non-negative number", unit));
}

void OptionCheck::at_least(std::string_view key, double value, double lo) const {
  require(value >= lo, key, value, ">= " + shown(lo));
}

void OptionCheck::finite(std::string_view key, double value) const {
  require(std::isfinite(value), key, value, "a finite number");
}

}  // namespace mogras

#pragma once
// The one helper for checking a stage's options. Every stage has a public
// `validate(const XOptions&)` built from these checks; the run calls all of them at start-up
// (dataset/stage_options), so a configuration the schema admits but a stage refuses stops the
// run with a ConfigError (exit status 2) before any work. Messages read
//   "<stage> option <key> = <value>: expected <what>".
// See docs/architecture.md, "Errors".
#include <cmath>
#include <string>
#include <string_view>

#include "mogras/core/error.hpp"

namespace mogras {

/// Checks the options of one stage; `stage` names it in the messages ("floor refinement").
class OptionCheck {
 public:
  explicit OptionCheck(std::string_view stage) : stage_(stage) {}

  /// Fails with "<stage> option <key> = <value>: expected <expected>" unless ok.
  void require(bool ok, std::string_view key, double value, std::string_view expected) const;
  /// The same for a string-valued option (the value is quoted).
  void require(bool ok, std::string_view key, std::string_view value,
               std::string_view expected) const;

  /// value finite and in [lo, hi].
  void in_closed(std::string_view key, double value, double lo, double hi,
                 std::string_view unit = {}) const;
  /// value finite and in (lo, hi].
  void in_left_open(std::string_view key, double value, double lo, double hi,
                    std::string_view unit = {}) const;
  /// value finite and in [lo, hi).
  void in_right_open(std::string_view key, double value, double lo, double hi,
                     std::string_view unit = {}) const;
  /// value finite and > 0.
  void positive(std::string_view key, double value, std::string_view unit = {}) const;
  /// value finite and >= 0.
  void non_negative(std::string_view key, double value, std::string_view unit = {}) const;
  /// value >= lo (integers and counts).
  void at_least(std::string_view key, double value, double lo) const;
  /// value finite.
  void finite(std::string_view key, double value) const;

  [[noreturn]] void fail(std::string_view key, const std::string& shown_value,
                         std::string_view expected) const;

 private:
  std::string stage_;
};

}  // namespace mogras

#pragma once
// Assertions on the errors of bad input: the message must name the file and the place.
#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <initializer_list>
#include <string>

#include "mogras/core/error.hpp"

namespace mogras::test {

/// Runs f and expects an InputError whose message contains every fragment.
template <class F>
void expect_input_error(F&& f, std::initializer_list<std::string> fragments) {
  try {
    f();
    ADD_FAILURE() << "no InputError thrown (expected one containing '" << *fragments.begin()
                  << "')";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    for (const auto& frag : fragments)
      EXPECT_NE(msg.find(frag), std::string::npos) << "'" << frag << "' not in: " << msg;
  }
}

/// Runs f and expects an InputError whose file is `file` and whose message contains
/// `fragment`.
template <class F>
void expect_input_error(F&& f, const std::filesystem::path& file, const std::string& fragment) {
  try {
    f();
    ADD_FAILURE() << "no InputError (expected one naming " << file << ")";
  } catch (const InputError& e) {
    EXPECT_EQ(std::filesystem::path(e.file()), file) << e.what();
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

/// The message of the ConfigError that f throws, or "" when it throws none (other exceptions
/// pass through).
inline std::string config_error_message(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

/// Default-constructs an options struct, applies `edit` to it, and expects the stage's
/// validate() to refuse it with a ConfigError whose message contains `fragment`.
template <class Options, class Edit>
void expect_option_refused(Edit&& edit, const std::string& fragment) {
  Options o;
  edit(o);
  try {
    validate(o);
    ADD_FAILURE() << "accepted (expected a ConfigError containing '" << fragment << "')";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

}  // namespace mogras::test

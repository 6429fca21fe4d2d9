#pragma once
// The configuration schema: every key, its type, documentation, allowed range and where it
// lives in RunConfig. One table drives validation, the canonical TOML text, the key
// suggestions for typos and docs/configuration.md.
// Adding a key: docs/development.md ("Adding things").
#include <functional>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "mogras/config/run_config.hpp"

namespace mogras::config {

enum class ValueType { boolean, integer, real, string, integer_list, string_list };

using Value = std::variant<bool, std::int64_t, double, std::string, std::vector<std::int64_t>,
                           std::vector<std::string>>;

struct KeySpec {
  std::string key;  ///< "section.name"
  ValueType type;
  std::string doc;
  std::string unit;                  ///< "m", "rad", "s", or empty
  std::optional<double> min, max;    ///< inclusive bounds for numbers (and list items)
  std::vector<std::string> choices;  ///< allowed strings; a choice ending in ':' is a prefix
  std::function<Value(const RunConfig&)> get;
  std::function<void(RunConfig&, const Value&)> set;
};

const std::vector<KeySpec>& schema();
const KeySpec* find_key(const std::string& key);
/// The valid key closest to `key` by edit distance (for "did you mean" messages).
std::string nearest_key(const std::string& key);
std::string type_name(ValueType t);
/// TOML spelling of a value ("true", "0.02", "\"skip\"", "[7, 12]", "[\"a.npz\"]").
std::string format_value(const Value& v);
/// Markdown reference of every key (the body of docs/configuration.md's key table).
std::string schema_markdown();

}  // namespace mogras::config

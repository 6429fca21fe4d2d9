#include "mogras/config/load.hpp"

#include <sys/stat.h>
#include <toml++/toml.h>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string_view>

#include "mogras/config/schema.hpp"
#include "mogras/core/error.hpp"
#include "mogras/core/file_read.hpp"

namespace mogras::config {

namespace {

std::string where(const std::string& origin, const toml::source_region& src) {
  std::ostringstream os;
  os << origin;
  if (src.begin.line > 0) os << ":" << src.begin.line;
  return os.str();
}

std::string describe(const toml::node& n) {
  std::ostringstream os;
  switch (n.type()) {
    case toml::node_type::string:
      os << "string \"" << n.as_string()->get() << "\"";
      break;
    case toml::node_type::integer:
      os << "integer " << n.as_integer()->get();
      break;
    case toml::node_type::floating_point:
      os << "number " << n.as_floating_point()->get();
      break;
    case toml::node_type::boolean:
      os << "boolean " << (n.as_boolean()->get() ? "true" : "false");
      break;
    case toml::node_type::array:
      os << "array";
      break;
    case toml::node_type::table:
      os << "table";
      break;
    default:
      os << "date/time value";
      break;
  }
  return os.str();
}

[[noreturn]] void unknown_key(const std::string& key, const std::string& at) {
  throw ConfigError(at + ": unknown configuration key '" + key + "'; did you mean '" +
                    nearest_key(key) + "'? (all keys: docs/configuration.md)");
}

std::string expected(const KeySpec& k) {
  std::string s = "expected " + type_name(k.type);
  if (!k.unit.empty()) s += " (" + k.unit + ")";
  return s;
}

std::string allowed_text(const KeySpec& k) {
  std::ostringstream os;
  if (!k.choices.empty()) {
    os << "one of";
    for (const auto& c : k.choices) os << " '" << c << (c.back() == ':' ? "<...>'" : "'");
  } else {
    os << "[" << (k.min ? std::to_string(*k.min) : "-inf") << ", "
       << (k.max ? std::to_string(*k.max) : "inf") << "]";
    if (!k.unit.empty()) os << " " << k.unit;
  }
  return os.str();
}

Value to_value(const KeySpec& k, const toml::node& n, const std::string& at) {
  const auto bad = [&]() -> Value {
    throw ConfigError(at + ": key '" + k.key + "': " + expected(k) + ", got " + describe(n));
  };
  switch (k.type) {
    case ValueType::boolean:
      if (auto b = n.as_boolean()) return Value(**b);
      return bad();
    case ValueType::integer:
      if (auto i = n.as_integer()) return Value(static_cast<std::int64_t>(**i));
      return bad();
    case ValueType::real:
      if (auto f = n.as_floating_point()) return Value(**f);
      if (auto i = n.as_integer()) return Value(static_cast<double>(**i));
      return bad();
    case ValueType::string:
      if (auto s = n.as_string()) return Value(**s);
      return bad();
    case ValueType::integer_list: {
      auto a = n.as_array();
      if (!a) return bad();
      std::vector<std::int64_t> out;
      for (const auto& item : *a) {
        auto i = item.as_integer();
        if (!i)
          throw ConfigError(at + ": key '" + k.key +
                            "': expected a list of integers, got an item " + describe(item));
        out.push_back(**i);
      }
      return Value(out);
    }
    case ValueType::string_list: {
      auto a = n.as_array();
      if (!a) return bad();
      std::vector<std::string> out;
      for (const auto& item : *a) {
        auto str = item.as_string();
        if (!str)
          throw ConfigError(at + ": key '" + k.key + "': expected a list of strings, got an item " +
                            describe(item));
        out.push_back(**str);
      }
      return Value(out);
    }
  }
  return bad();
}

void check_range(const KeySpec& k, const Value& v, const std::string& at) {
  const auto out_of_range = [&](const std::string& shown) {
    throw ConfigError(at + ": key '" + k.key + "' = " + shown + " is out of range; allowed " +
                      allowed_text(k));
  };
  const auto check_num = [&](double x, const std::string& shown) {
    if (!std::isfinite(x) || (k.min && x < *k.min) || (k.max && x > *k.max)) out_of_range(shown);
  };
  if (auto* d = std::get_if<double>(&v)) check_num(*d, format_value(v));
  if (auto* i = std::get_if<std::int64_t>(&v)) check_num(static_cast<double>(*i), format_value(v));
  if (auto* l = std::get_if<std::vector<std::int64_t>>(&v))
    for (auto x : *l)
      check_num(static_cast<double>(x), std::to_string(x) + " (in " + format_value(v) + ")");
  if (auto* s = std::get_if<std::string>(&v); s && !k.choices.empty()) {
    bool ok = false;
    for (const auto& c : k.choices)
      ok = ok || (c.back() == ':' ? (s->size() > c.size() && s->rfind(c, 0) == 0) : *s == c);
    if (!ok)
      throw ConfigError(at + ": key '" + k.key + "' = " + format_value(v) + " is not allowed; " +
                        allowed_text(k));
  }
}

/// Cross-key rules that no stage owns. Rules inside one stage's options (a range's lower
/// key above its upper key, window size and stride) are that stage's validator's, run at
/// start-up by dataset::validate_stage_options: one source of truth for each option.
void check_consistency(const RunConfig& c, const std::string& origin) {
  const auto fail = [&](const std::string& m) { throw ConfigError(origin + ": " + m); };
  if (c.scenes.source == "scannet" && c.scenes.root.empty())
    fail("scenes.source = \"scannet\" needs scenes.root (the folder holding scene*/ folders)");
  if (c.run.output.empty()) fail("run.output must name the output file");
  if (!c.run.shard.empty() && !parse_shard(c.run.shard))
    fail("run.shard = \"" + c.run.shard +
         "\": expected I/N with whole numbers 0 <= I < N <= 100000, e.g. \"0/4\"");
  if (!c.clips.babel.empty() && c.clips.amass_root.empty())
    fail("clips.babel needs clips.amass_root (the folder BABEL's feat_p paths are relative to)");
}

std::string canonical_toml(const RunConfig& c) {
  std::ostringstream os;
  os << "# mogras effective configuration (every key, after overrides)\n";
  std::string section;
  for (const auto& k : schema()) {
    const auto dot = k.key.find('.');
    const auto sec = k.key.substr(0, dot);
    if (sec != section) {
      os << (section.empty() ? "" : "\n") << "[" << sec << "]\n";
      section = sec;
    }
    os << k.key.substr(dot + 1) << " = " << format_value(k.get(c)) << "\n";
  }
  return os.str();
}

/// True if `s` is well-formed UTF-8 (no overlong forms, surrogates or code points above
/// U+10FFFF), as TOML requires of all its text.
bool valid_utf8(std::string_view s) {
  static constexpr std::uint32_t kMin[5] = {0, 0, 0x80, 0x800, 0x10000};
  for (std::size_t i = 0; i < s.size();) {
    const auto c = static_cast<unsigned char>(s[i]);
    std::size_t n = 1;
    std::uint32_t cp = c;
    if (c >= 0x80) {
      if ((c & 0xE0) == 0xC0) {
        n = 2, cp = c & 0x1F;
      } else if ((c & 0xF0) == 0xE0) {
        n = 3, cp = c & 0x0F;
      } else if ((c & 0xF8) == 0xF0) {
        n = 4, cp = c & 0x07;
      } else {
        return false;
      }
      if (s.size() - i < n) return false;
      for (std::size_t k = 1; k < n; ++k) {
        const auto d = static_cast<unsigned char>(s[i + k]);
        if ((d & 0xC0) != 0x80) return false;
        cp = (cp << 6) | (d & 0x3F);
      }
      if (cp < kMin[n] || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return false;
    }
    i += n;
  }
  return true;
}

/// Parses an override's right-hand side as a TOML value; a bare word becomes a string.
toml::table parse_override_value(const std::string& value) {
  try {
    return toml::parse("v = " + value);
  } catch (const toml::parse_error&) {
    toml::table t;
    t.insert("v", value);
    return t;
  }
}

}  // namespace

std::optional<std::pair<int, int>> parse_shard(const std::string& text) {
  const auto slash = text.find('/');
  if (slash == std::string::npos) return std::nullopt;
  const auto number = [](const std::string& t) -> long {
    if (t.empty() || t.size() > 6) return -1;
    for (const char ch : t)
      if (ch < '0' || ch > '9') return -1;
    return std::stol(t);
  };
  const long i = number(text.substr(0, slash)), n = number(text.substr(slash + 1));
  if (i < 0 || n < 1 || n > 100000 || i >= n) return std::nullopt;
  return std::pair<int, int>{static_cast<int>(i), static_cast<int>(n)};
}

bool key_affects_results(const std::string& key) {
  static const char* const neutral[] = {
      "run.output",          "run.overwrite",      "run.allow_empty",   "run.progress_interval",
      "run.checkpoint",      "run.restart",        "run.shard",         "run.report",
      "run.report_previews", "output.compression", "output.chunk_rows", "output.store_results",
      "output.batch_mb",     "scenes.export_dir"};
  for (const char* k : neutral)
    if (key == k) return false;
  return true;
}

std::string result_toml(const RunConfig& c) {
  std::string out;
  for (const auto& k : schema())
    if (key_affects_results(k.key)) {
      out += k.key;
      out += " = ";
      out += format_value(k.get(c));
      out += '\n';
    }
  return out;
}

RunConfig parse_config(const std::string& toml_text, const std::string& origin,
                       const std::vector<std::string>& overrides) {
  toml::table root;
  try {
    root = toml::parse(toml_text, origin);
  } catch (const toml::parse_error& e) {
    std::ostringstream os;
    os << origin << ":" << e.source().begin.line << ":" << e.source().begin.column
       << ": TOML syntax error: " << e.description();
    throw ConfigError(os.str());
  }

  RunConfig cfg;
  std::map<std::string, std::string> seen;  // key -> where it was set
  const auto assign = [&](const std::string& key, const toml::node& n, const std::string& at) {
    const KeySpec* k = find_key(key);
    if (!k) unknown_key(key, at);
    const Value v = to_value(*k, n, at);
    check_range(*k, v, at);
    k->set(cfg, v);
    seen[key] = at;
  };

  for (const auto& [sec_name, sec_node] : root) {
    const std::string sec(sec_name.str());
    const auto* table = sec_node.as_table();
    if (!table) unknown_key(sec, where(origin, sec_node.source()));
    for (const auto& [key_name, node] : *table) {
      const std::string key = sec + "." + std::string(key_name.str());
      if (node.is_table()) unknown_key(key, where(origin, node.source()));
      assign(key, node, where(origin, node.source()));
    }
  }

  for (const auto& o : overrides) {
    const auto eq = o.find('=');
    if (eq == std::string::npos || eq == 0)
      throw ConfigError("--set '" + o + "': expected section.key=value");
    const std::string key = o.substr(0, eq);
    const std::string at = "--set " + key;
    if (!find_key(key)) unknown_key(key, at);
    // A bare word is taken verbatim (below), past toml++'s check of the text: without this
    // one, `--set run.output=<invalid UTF-8>` was accepted and its effective TOML could not be
    // read back (found by tests/fuzz/fuzz_toml.cpp).
    if (!valid_utf8(o))
      throw ConfigError(at + ": the value is not valid UTF-8 text (TOML text must be UTF-8)");
    auto t = parse_override_value(o.substr(eq + 1));
    const toml::node& n = *t.get("v");
    // A string key takes the text verbatim even if it happens to look like a number.
    if (find_key(key)->type == ValueType::string && !n.is_string()) {
      toml::table s;
      s.insert("v", o.substr(eq + 1));
      assign(key, *s.get("v"), at);
    } else {
      assign(key, n, at);
    }
  }

  check_consistency(cfg, origin);
  cfg.effective_toml = canonical_toml(cfg);
  return cfg;
}

RunConfig load_config_file(const std::filesystem::path& path,
                           const std::vector<std::string>& overrides) {
  // A directory opens as an empty stream and a FIFO blocks: only regular files are read
  // (read_text_file refuses the others without blocking).
  struct stat sb {};
  if (::stat(path.c_str(), &sb) != 0)
    throw ConfigError(path.string() + ": cannot open configuration file (no such file)");
  if (!S_ISREG(sb.st_mode))
    throw ConfigError(path.string() + ": the configuration must be a regular TOML file, not " +
                      file_type_name(sb.st_mode));
  constexpr std::uint64_t kMaxBytes = 16u << 20;
  std::string text;
  try {
    text = read_text_file(path, kMaxBytes, "a TOML file");
  } catch (const InputError& e) {
    throw ConfigError(path.string() + ": " + e.reason());
  }
  RunConfig cfg = parse_config(text, path.string(), overrides);
  cfg.config_file = path.string();
  return cfg;
}

RunConfig load_config_collective(const parallel::Comm& comm, const std::filesystem::path& path,
                                 const std::vector<std::string>& overrides) {
  std::string payload;  // "ok\n<effective toml>" or "error\n<message>"
  if (comm.is_root()) {
    try {
      payload = "ok\n" + load_config_file(path, overrides).effective_toml;
    } catch (const ConfigError& e) {
      payload = std::string("error\n") + e.what();
    }
  }
  comm.broadcast(payload);
  const auto nl = payload.find('\n');
  const std::string status = payload.substr(0, nl), body = payload.substr(nl + 1);
  if (status != "ok") throw ConfigError(body);
  // Every rank rebuilds the typed configuration from the same validated text.
  RunConfig cfg = parse_config(body, path.string() + " (effective)");
  cfg.config_file = path.string();
  return cfg;
}

}  // namespace mogras::config

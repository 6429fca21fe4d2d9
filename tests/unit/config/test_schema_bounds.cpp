// Table-driven check of the whole configuration schema against the stages' own validators:
// every documented bound of every key is accepted by the schema and by the stage it feeds,
// just outside the bound is rejected as a configuration error (exit status 2), and every
// numeric key that reaches a stage is checked by that stage (a NaN slipped past the schema
// is refused by dataset::validate_stage_options).
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>
#include <sstream>
#include <variant>

#include "mogras/config/load.hpp"
#include "mogras/config/schema.hpp"
#include "mogras/core/error.hpp"
#include "mogras/dataset/stage_options.hpp"

using namespace mogras;
using config::KeySpec;
using config::ValueType;

namespace {

/// Overrides that a bound needs to satisfy the rules between the lower and the upper key
/// of one range: the partner moves only as far as the rule requires.
std::vector<std::string> companions(const std::string& key, double value) {
  static const std::map<std::string, std::string> upper_of = {
      {"procedural.min_room_size", "procedural.max_room_size"},
      {"floor.window_stride", "floor.window_size"},
      {"clips.min_duration", "clips.max_duration"},
      {"alignment.min_reach", "alignment.max_reach"},
      {"receptacles.min_height", "receptacles.max_height"},
      {"augmentation.min_floor_height", "augmentation.max_floor_height"},
      {"objects.min_size", "objects.max_size"},
  };
  const auto number = [](const std::string& k) {
    return std::get<double>(config::find_key(k)->get(config::RunConfig{}));
  };
  const auto spell = [](double v) {
    std::ostringstream os;
    os.precision(17);
    os << v;
    return os.str();
  };
  for (const auto& [lower, upper] : upper_of) {
    if (key == lower) return {upper + "=" + spell(std::max(value, number(upper)))};
    if (key == upper) return {lower + "=" + spell(std::min(value, number(lower)))};
  }
  return {};
}

std::string spelled(const KeySpec& k, double value) {
  std::ostringstream os;
  os.precision(17);
  if (k.type == ValueType::integer) {
    os << static_cast<long long>(value);
  } else if (k.type == ValueType::integer_list) {
    os << "[" << static_cast<long long>(value) << "]";
  } else {
    os << value;
    if (os.str().find_first_of(".e") == std::string::npos) os << ".0";
  }
  return os.str();
}

bool numeric(const KeySpec& k) {
  return k.type == ValueType::integer || k.type == ValueType::real ||
         k.type == ValueType::integer_list;
}

/// Parses the defaults with `overrides` and runs every stage validator; "" when accepted.
std::string outcome(const std::vector<std::string>& overrides) {
  try {
    const auto cfg = config::parse_config("", "bounds", overrides);
    dataset::validate_stage_options(cfg);
  } catch (const ConfigError& e) {
    return std::string("ConfigError: ") + e.what();
  } catch (const std::exception& e) {
    return std::string("other error (not exit status 2): ") + e.what();
  }
  return "";
}

/// The value just outside a bound: a visible step for reals, one for integers.
double outside(const KeySpec& k, double bound, double direction) {
  if (k.type != ValueType::real) return bound + direction;
  return bound + direction * 1e-6 * std::max(1.0, std::abs(bound));
}

}  // namespace

TEST(SchemaBounds, DefaultsAreAcceptedByEveryStage) {
  EXPECT_EQ(outcome({}), "");
}

TEST(SchemaBounds, EveryDocumentedBoundIsAcceptedByItsStage) {
  int checked = 0;
  for (const auto& k : config::schema()) {
    if (!numeric(k)) continue;
    for (const auto& bound : {k.min, k.max}) {
      if (!bound) continue;
      auto overrides = companions(k.key, *bound);
      overrides.push_back(k.key + "=" + spelled(k, *bound));
      EXPECT_EQ(outcome(overrides), "") << k.key << " = " << spelled(k, *bound);
      ++checked;
    }
  }
  EXPECT_GT(checked, 100);  // the schema has ~70 numeric keys, nearly all with two bounds
}

TEST(SchemaBounds, JustOutsideEveryBoundIsAConfigError) {
  for (const auto& k : config::schema()) {
    if (!numeric(k)) continue;
    if (k.min && *k.min > -9e18) {
      const double v = outside(k, *k.min, -1);
      auto overrides = companions(k.key, *k.min);
      overrides.push_back(k.key + "=" + spelled(k, v));
      const auto r = outcome(overrides);
      EXPECT_EQ(r.rfind("ConfigError: ", 0), 0u) << k.key << " = " << spelled(k, v) << ": " << r;
      EXPECT_NE(r.find(k.key), std::string::npos) << r;  // the message names the key
    }
    if (k.max && *k.max < 9e18) {
      const double v = outside(k, *k.max, +1);
      auto overrides = companions(k.key, *k.max);
      overrides.push_back(k.key + "=" + spelled(k, v));
      const auto r = outcome(overrides);
      EXPECT_EQ(r.rfind("ConfigError: ", 0), 0u) << k.key << " = " << spelled(k, v) << ": " << r;
      EXPECT_NE(r.find(k.key), std::string::npos) << r;
    }
  }
}

TEST(SchemaBounds, EveryChoiceIsAcceptedAndOthersRefused) {
  for (const auto& k : config::schema()) {
    if (k.choices.empty()) continue;
    for (const auto& c : k.choices) {
      std::vector<std::string> overrides;
      std::string value = c;
      if (c.back() == ':') value += "/some/labels.tsv";  // a prefix choice needs its argument
      if (k.key == "scenes.source" && c == "scannet") overrides.push_back("scenes.root=/data");
      overrides.push_back(k.key + "=\"" + value + "\"");
      EXPECT_EQ(outcome(overrides), "") << k.key << " = " << value;
    }
    const auto r = outcome({k.key + "=\"no-such-choice\""});
    EXPECT_EQ(r.rfind("ConfigError: ", 0), 0u) << k.key << ": " << r;
  }
}

// Keys that no stage's options carry: the schema's range is their only check (run control,
// output layout, scene selection, and values the pipeline uses directly).
const std::set<std::string>& schema_only_keys() {
  static const std::set<std::string> keys = {
      "run.seed",
      "run.progress_interval",
      "scenes.count",
      "scenes.max_scenes",
      "clips.per_receptacle",
      "alignment.max_receptacle_height",
      "alignment.max_receptacles",
      "output.compression",
      "output.chunk_rows",
      "receptacles.labels",
  };
  return keys;
}

TEST(SchemaBounds, EveryStageKeyIsCheckedByItsStage) {
  // A NaN set behind the schema's back must be refused by the stage the key feeds: proof
  // that the stage validators, not only the schema, guard every option.
  for (const auto& k : config::schema()) {
    if (k.type != ValueType::real || schema_only_keys().count(k.key)) continue;
    config::RunConfig cfg = config::parse_config("", "nan");
    k.set(cfg, config::Value(std::nan("")));
    bool refused = false;
    std::string message;
    try {
      dataset::validate_stage_options(cfg);
    } catch (const ConfigError& e) {
      refused = true;
      message = e.what();
    }
    EXPECT_TRUE(refused) << k.key << " = nan passes every stage validator";
    if (refused) {
      const auto section = "[" + k.key.substr(0, k.key.find('.')) + "]";
      EXPECT_NE(message.find(section), std::string::npos) << k.key << ": " << message;
    }
  }
}

TEST(SchemaBounds, SchemaOnlyKeysExist) {
  for (const auto& key : schema_only_keys()) EXPECT_NE(config::find_key(key), nullptr) << key;
}

TEST(SchemaBounds, CrossKeyRulesAreStageErrors) {
  // The lower key of a range above its upper key: refused by the stage that owns the range,
  // naming its section.
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"procedural.min_room_size=6", "procedural.max_room_size=5"}, "[procedural]"},
      {{"floor.window_size=0.5", "floor.window_stride=0.6"}, "[floor]"},
      {{"clips.min_duration=3", "clips.max_duration=2"}, "[clips]"},
      {{"alignment.min_reach=1.2", "alignment.max_reach=1.0"}, "[alignment]"},
      {{"receptacles.min_height=1.0", "receptacles.max_height=0.9"}, "[receptacles]"},
      {{"augmentation.min_floor_height=1.0", "augmentation.max_floor_height=0.9"},
       "[augmentation]"},
  };
  for (const auto& [overrides, section] : cases) {
    const auto r = outcome(overrides);
    EXPECT_EQ(r.rfind("ConfigError: ", 0), 0u) << overrides[0] << ": " << r;
    EXPECT_NE(r.find(section), std::string::npos) << overrides[0] << ": " << r;
  }
}

TEST(SchemaBounds, StageRefusalNamesTheSection) {
  // floor.max_tilt = 1.5 used to pass the schema and be refused by the floor stage inside
  // every scene (every scene skipped, exit status 0). Now the stage says so at start-up.
  auto cfg = config::parse_config("", "t");
  cfg.floor.max_tilt = 1.5;
  try {
    dataset::validate_stage_options(cfg);
    FAIL() << "max_tilt = 1.5 accepted";
  } catch (const ConfigError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("[floor]"), std::string::npos) << m;
    EXPECT_NE(m.find("max_tilt"), std::string::npos) << m;
  }
}

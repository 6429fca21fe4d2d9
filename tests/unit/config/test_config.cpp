#include <gtest/gtest.h>

#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "mogras/config/load.hpp"
#include "mogras/config/schema.hpp"
#include "mogras/core/error.hpp"
#include "test_paths.hpp"

using namespace mogras::config;

namespace {
std::string error_of(const std::string& text, const std::vector<std::string>& overrides = {}) {
  try {
    parse_config(text, "test.toml", overrides);
  } catch (const mogras::ConfigError& e) {
    return e.what();
  }
  return "";
}
bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}
}  // namespace

TEST(Config, EmptyTextGivesDefaults) {
  const auto c = parse_config("", "empty.toml");
  const RunConfig d;
  EXPECT_EQ(c.run.seed, d.run.seed);
  EXPECT_DOUBLE_EQ(c.collision.voxel_size, 0.02);
  EXPECT_EQ(c.receptacles.labels, (std::vector<std::int64_t>{7, 12, 14, 15, 17, 32, 3}));
}

TEST(Config, ValuesAreRead) {
  const auto c = parse_config(
      "[run]\nseed = 99\noutput = \"x.h5\"\n[collision]\nvoxel_size = 0.05\ncolumn_fill = false\n"
      "[receptacles]\nlabels = [7, 14]\n",
      "t.toml");
  EXPECT_EQ(c.run.seed, 99);
  EXPECT_EQ(c.run.output, "x.h5");
  EXPECT_DOUBLE_EQ(c.collision.voxel_size, 0.05);
  EXPECT_FALSE(c.collision.column_fill);
  EXPECT_EQ(c.receptacles.labels, (std::vector<std::int64_t>{7, 14}));
}

TEST(Config, IntegerAcceptedForReal) {
  EXPECT_DOUBLE_EQ(parse_config("[collision]\npadding = 1\n", "t").collision.padding, 1.0);
}

TEST(Config, EffectiveTomlRoundTrips) {
  const auto c = parse_config("[run]\nseed = 5\n[scenes]\ncount = 3\n", "t",
                              {"collision.voxel_size=0.03", "run.output=out/a b.h5"});
  const auto again = parse_config(c.effective_toml, "effective");
  EXPECT_EQ(again.effective_toml, c.effective_toml);
  EXPECT_EQ(again.run.output, "out/a b.h5");
  EXPECT_DOUBLE_EQ(again.collision.voxel_size, 0.03);
  // Every schema key appears in the effective text.
  for (const auto& k : schema())
    EXPECT_TRUE(contains(c.effective_toml, k.key.substr(k.key.find('.') + 1) + " = ")) << k.key;
}

TEST(Config, UnknownKeySuggestsNearest) {
  auto e = error_of("[collision]\nvoxel_sise = 0.02\n");
  EXPECT_TRUE(contains(e, "unknown configuration key 'collision.voxel_sise'")) << e;
  EXPECT_TRUE(contains(e, "did you mean 'collision.voxel_size'")) << e;
  EXPECT_TRUE(contains(e, "test.toml:2")) << e;
  e = error_of("[scenes]\nvoxel_size = 0.02\n");  // right key, wrong section
  EXPECT_TRUE(contains(e, "did you mean 'collision.voxel_size'")) << e;
  e = error_of("[colision]\nvoxel_size = 0.02\n");
  EXPECT_TRUE(contains(e, "collision.voxel_size")) << e;
  e = error_of("seed = 3\n");  // key outside any section
  EXPECT_TRUE(contains(e, "did you mean 'run.seed'")) << e;
}

TEST(Config, OutOfRangeNamesKeyValueAndRange) {
  const auto e = error_of("[collision]\nvoxel_size = -0.5\n");
  EXPECT_TRUE(contains(e, "collision.voxel_size")) << e;
  EXPECT_TRUE(contains(e, "-0.5")) << e;
  EXPECT_TRUE(contains(e, "out of range")) << e;
  EXPECT_TRUE(contains(e, "0.002")) << e;
  const auto l = error_of("[receptacles]\nlabels = [7, 99]\n");
  EXPECT_TRUE(contains(l, "99")) << l;
}

TEST(Config, WrongTypeNamesExpectedType) {
  const auto e = error_of("[collision]\nvoxel_size = \"big\"\n");
  EXPECT_TRUE(contains(e, "expected number")) << e;
  EXPECT_TRUE(contains(e, "string \"big\"")) << e;
  EXPECT_TRUE(contains(error_of("[run]\nseed = 1.5\n"), "expected integer"));
  EXPECT_TRUE(contains(error_of("[collision]\ncolumn_fill = 1\n"), "expected boolean"));
}

TEST(Config, ChoicesAreEnforced) {
  const auto e = error_of("[run]\non_error = \"ignore\"\n");
  EXPECT_TRUE(contains(e, "'skip'")) << e;
  EXPECT_TRUE(contains(e, "\"ignore\"")) << e;
  EXPECT_EQ(parse_config("[scenes]\nlabels = \"tsv:/a/b.tsv\"\n", "t").scenes.labels,
            "tsv:/a/b.tsv");
  EXPECT_FALSE(error_of("[scenes]\nlabels = \"tsv:\"\n").empty());
}

TEST(Config, SyntaxErrorHasLine) {
  const auto e = error_of("[run]\nseed = = 3\n");
  EXPECT_TRUE(contains(e, "test.toml:2:")) << e;
  EXPECT_TRUE(contains(e, "TOML syntax error")) << e;
}

TEST(Config, OverridesApplyAndValidate) {
  const auto c = parse_config("[run]\nseed = 1\n", "t",
                              {"run.seed=7", "scenes.root=123", "receptacles.labels=[3]"});
  EXPECT_EQ(c.run.seed, 7);
  EXPECT_EQ(c.scenes.root, "123");  // string key keeps the text
  EXPECT_EQ(c.receptacles.labels, (std::vector<std::int64_t>{3}));
  EXPECT_TRUE(contains(error_of("", {"run.sed=3"}), "did you mean 'run.seed'"));
  EXPECT_TRUE(contains(error_of("", {"run.seed"}), "expected section.key=value"));
  EXPECT_TRUE(contains(error_of("", {"collision.voxel_size=abc"}), "expected number"));
}

TEST(Config, OverridesMustBeUtf8) {
  // Found by tests/fuzz/fuzz_toml.cpp: a bare word is taken verbatim, so invalid UTF-8 got into
  // the configuration and its effective TOML could not be read back.
  for (const char* bad : {"run.output=a\xff.h5", "run.output=\xc0\xaf", "run.output=\xed\xa0\x80",
                          "run.output=\xf4\x90\x80\x80", "run.output=\xe2\x82"})
    EXPECT_TRUE(contains(error_of("", {bad}), "--set run.output: the value is not valid UTF-8"))
        << bad;
  const auto c = parse_config("", "t", {"run.output=caf\xc3\xa9 \xe2\x82\xac \xf0\x9f\x98\x80.h5"});
  EXPECT_EQ(c.run.output, "caf\xc3\xa9 \xe2\x82\xac \xf0\x9f\x98\x80.h5");
  EXPECT_EQ(parse_config(c.effective_toml, "effective").effective_toml, c.effective_toml);
}

TEST(Config, CrossKeyRules) {
  // Rules inside one stage's options are that stage's (test_schema_bounds); these are not.
  EXPECT_TRUE(contains(error_of("[scenes]\nsource = \"scannet\"\n"), "scenes.root"));
  EXPECT_TRUE(contains(error_of("", {"run.output="}), "run.output"));
}

TEST(Config, MissingFileIsConfigError) {
  EXPECT_THROW(load_config_file("/nonexistent/x.toml"), mogras::ConfigError);
}

namespace {
std::string load_error(const std::filesystem::path& p) {
  try {
    load_config_file(p);
  } catch (const mogras::ConfigError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Config, OnlyRegularFilesAreRead) {
  // A directory used to read as empty text and run the built-in defaults; a FIFO blocked.
  const auto dir = std::filesystem::temp_directory_path() / "mogras_cfg_dir_test";
  std::filesystem::create_directories(dir);
  const auto e = load_error(dir);
  EXPECT_TRUE(contains(e, dir.string())) << e;
  EXPECT_TRUE(contains(e, "not a directory")) << e;
  const auto fifo = dir / "cfg.fifo";
  std::filesystem::remove(fifo);
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  const auto f = load_error(fifo);  // returns at once instead of blocking in open()
  EXPECT_TRUE(contains(f, "not a FIFO")) << f;
  std::filesystem::remove_all(dir);
}

TEST(Config, ShippedConfigurationsAreValid) {
  for (const char* f : {"input/demo.toml", "input/scannet.toml"}) {
    const auto p = mogras::test::source_dir() / f;
    ASSERT_TRUE(std::filesystem::exists(p)) << p;
    EXPECT_NO_THROW(load_config_file(p)) << f;
  }
}

TEST(Config, DocumentationListsEveryKeyWithItsDefault) {
  // docs/configuration.md embeds the generated reference (`mogras config --docs`).
  std::ifstream in(mogras::test::source_dir() / "docs" / "configuration.md");
  ASSERT_TRUE(in) << "docs/configuration.md missing";
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_TRUE(contains(ss.str(), schema_markdown()))
      << "docs/configuration.md is out of date: regenerate the reference with "
         "`build/mogras config --docs`";
}

TEST(Config, StringListsReadOverrideAndRoundTrip) {
  const auto c = parse_config(
      "[clips]\namass = [\"a/b_poses.npz\", \"c \\\"q\\\".npz\"]\nbvh = []\n"
      "[objects]\nfiles = [\"mug.ply\"]\n",
      "t.toml", {"clips.bvh=[\"walk.bvh\"]"});
  EXPECT_EQ(c.clips.amass, (std::vector<std::string>{"a/b_poses.npz", "c \"q\".npz"}));
  EXPECT_EQ(c.clips.bvh, (std::vector<std::string>{"walk.bvh"}));
  EXPECT_EQ(c.objects.files, (std::vector<std::string>{"mug.ply"}));
  EXPECT_EQ(RunConfig{}.objects.builtin, (std::vector<std::string>{"all"}));
  // The canonical text reads back to the same lists.
  const auto back = parse_config(c.effective_toml, "effective.toml");
  EXPECT_EQ(back.clips.amass, c.clips.amass);
  EXPECT_EQ(back.clips.bvh, c.clips.bvh);
  EXPECT_EQ(back.effective_toml, c.effective_toml);
  const auto e = error_of("[clips]\namass = [\"a.npz\", 3]\n");
  EXPECT_TRUE(contains(e, "clips.amass")) << e;
  EXPECT_TRUE(contains(e, "list of strings")) << e;
  EXPECT_TRUE(contains(error_of("[clips]\nbvh = \"one.bvh\"\n"), "expected list of strings"));
}

TEST(Config, MotionCrossKeyRules) {
  EXPECT_TRUE(
      contains(error_of("[clips]\nbabel = [\"b.json\"]\n"), "clips.babel needs clips.amass_root"));
}

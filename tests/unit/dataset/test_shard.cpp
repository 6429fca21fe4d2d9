// Shards of a run (dataset/shard.hpp): the partition of the catalogue, the shard file's round
// trip and its damage detection, and the checks of a set of shards before a merge. The whole
// path (shard runs at different rank counts, merge, identical dataset) is e2e.shards.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <numeric>

#include "expect_error.hpp"
#include "mogras/config/load.hpp"
#include "mogras/core/error.hpp"
#include "mogras/dataset/scene_store.hpp"
#include "mogras/dataset/shard.hpp"

using namespace mogras;
using namespace mogras::dataset;
namespace fs = std::filesystem;

namespace {

SceneCatalog catalogue(std::size_t n) {
  SceneCatalog cat;
  cat.source = "procedural";
  for (std::size_t i = 0; i < n; ++i) {
    SceneRef r;
    r.index = i;
    r.id = "proc" + std::to_string(i);
    r.cost = static_cast<double>((i * 7919) % 97 + 1) * 1000.0;  // uneven costs
    cat.scenes.push_back(r);
  }
  return cat;
}

SceneResult fake(std::int64_t i) {
  SceneResult r;
  r.index = i;
  r.id = "proc" + std::to_string(i);
  r.summary.num_vertices = 100 + i;
  for (std::int64_t c = 0; c < 5 + i; ++c)
    r.sequence_contacts.push_back(static_cast<std::uint32_t>(1000 * i + c));
  return r;
}

struct TempDir {
  fs::path dir;
  TempDir() {
    dir = fs::temp_directory_path() / ("mogras-shard-" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  ~TempDir() { fs::remove_all(dir); }
};

CheckpointIdentity identity() {
  return {"1.2.3", "abc123", "run.seed = 1\n", 42};
}

/// Writes the shards of `count` over a catalogue of n scenes from one store of fake results.
std::vector<fs::path> write_shards(const fs::path& dir, std::size_t n, int count) {
  const SceneCatalog cat = catalogue(n);
  std::vector<CommittedUnit> units;
  {
    SceneStore store(dir / "store.bin", true);
    for (std::size_t i = 0; i < n; ++i) {
      SceneResult r = fake(static_cast<std::int64_t>(n - 1 - i));  // stored out of order
      store.put(r);
    }
    store.flush();
  }
  units = collect_units({dir / "store.bin"}, n, "test");
  std::vector<fs::path> out;
  for (int s = 0; s < count; ++s) {
    ShardHeader h;
    h.identity = identity();
    h.effective_config = "[run]\nseed = 1\n";
    h.shard = {s, count};
    h.catalogue_size = static_cast<std::int64_t>(n);
    std::vector<CommittedUnit> mine;
    for (const std::size_t i : shard_scenes(cat, h.shard)) {
      h.scenes.push_back(static_cast<std::int64_t>(i));
      mine.push_back(units[i]);
    }
    out.push_back(shard_path((dir / "run.h5").string(), h.shard));
    write_shard_file(out.back(), h, mine, true);
  }
  return out;
}

}  // namespace

TEST(Shard, SpecParsing) {
  EXPECT_FALSE(parse_shard_spec("").enabled());
  const ShardSpec s = parse_shard_spec("2/5");
  EXPECT_EQ(s.index, 2);
  EXPECT_EQ(s.count, 5);
  for (const char* bad : {"5/5", "-1/3", "1/0", "a/3", "1/3/4", "1", " 1/3", "1/1000000", "/3"})
    EXPECT_THROW(parse_shard_spec(bad), ConfigError) << bad;
  EXPECT_TRUE(config::parse_shard("0/1"));
  EXPECT_FALSE(config::parse_shard("0/100001"));
  EXPECT_EQ(shard_path("out/run.h5", {1, 4}).string(), "out/run.h5.shard-1-of-4");
}

TEST(Shard, ScenesPartitionTheCatalogueAndBalanceTheCost) {
  for (const std::size_t n : {0u, 1u, 5u, 64u, 301u}) {
    const SceneCatalog cat = catalogue(n);
    for (const int count : {1, 2, 3, 7, 400}) {
      std::vector<int> owner(n, -1);
      double lo = 1e300, hi = 0, max_cost = 0;
      for (const auto& r : cat.scenes) max_cost = std::max(max_cost, r.cost);
      for (int s = 0; s < count; ++s) {
        const auto mine = shard_scenes(cat, {s, count});
        EXPECT_TRUE(std::is_sorted(mine.begin(), mine.end()));
        double load = 0;
        for (const std::size_t i : mine) {
          ASSERT_LT(i, n);
          EXPECT_EQ(owner[i], -1) << "scene " << i << " in two shards";
          owner[i] = s;
          load += cat.scenes[i].cost;
        }
        lo = std::min(lo, load);
        hi = std::max(hi, load);
      }
      for (std::size_t i = 0; i < n; ++i) EXPECT_GE(owner[i], 0) << "scene " << i << " in none";
      // Longest first to the least loaded: no shard exceeds another by more than one scene.
      if (n > 0) {
        EXPECT_LE(hi - lo, max_cost + 1e-9) << n << " scenes, " << count << " shards";
      }
    }
  }
}

TEST(Shard, FileRoundTripAndMerge) {
  TempDir t;
  const std::size_t n = 11;
  const auto files = write_shards(t.dir, n, 3);
  std::vector<ShardFile> shards;
  for (auto it = files.rbegin(); it != files.rend(); ++it) shards.push_back(read_shard_file(*it));
  EXPECT_EQ(shards[0].header.shard.index, 2);
  EXPECT_EQ(shards[0].header.identity.config, identity().config);
  EXPECT_EQ(shards[0].header.effective_config, "[run]\nseed = 1\n");
  const auto units = merge_units(shards);
  ASSERT_EQ(units.size(), n);
  for (std::size_t i = 0; i < n; ++i) {
    EXPECT_EQ(units[i].record.index, static_cast<std::int64_t>(i));
    // Read back from the shard file: the stripped result and then the full one.
    const SceneResult s = load_stripped(units[i].file, units[i].record);
    EXPECT_EQ(s.stored.file, units[i].file);
    const SceneResult full = load_stored(s);
    const SceneResult want = fake(static_cast<std::int64_t>(i));
    EXPECT_EQ(full.id, want.id);
    EXPECT_EQ(full.sequence_contacts, want.sequence_contacts);
  }
  // No temporary files are left next to the shards.
  for (const auto& e : fs::directory_iterator(t.dir))
    EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << e.path();
}

TEST(Shard, EveryTruncationAndEveryHeaderByteIsDetected) {
  TempDir t;
  const auto files = write_shards(t.dir, 3, 1);
  std::string bytes(fs::file_size(files[0]), '\0');
  std::ifstream(files[0], std::ios::binary).read(bytes.data(), static_cast<long>(bytes.size()));
  const fs::path cut = t.dir / "cut";
  const auto write = [&](const std::string& b) {
    std::ofstream(cut, std::ios::binary | std::ios::trunc) << b;
  };
  // Every byte up to the first record's payload, then every 97th and the last few.
  const ShardFile whole = read_shard_file(files[0]);
  const auto first_payload = static_cast<std::size_t>(whole.units[0].record.offset);
  for (std::size_t k = 0; k < bytes.size();
       k += (k < first_payload + 8 || k + 8 > bytes.size()) ? 1 : 97) {
    write(bytes.substr(0, k));
    EXPECT_THROW(read_shard_file(cut), InputError) << "cut at " << k << " of " << bytes.size();
  }
  // A flipped bit in the prefix or the header (first 24 + header bytes), or in any record's
  // header or small payload, is refused.
  const auto header_end = static_cast<std::size_t>(whole.units[0].record.offset) -
                          static_cast<std::size_t>(kRecordHeaderBytes);
  for (std::size_t k = 0; k < header_end; ++k) {
    std::string b = bytes;
    b[k] = static_cast<char>(b[k] ^ 0x10);
    write(b);
    EXPECT_THROW(read_shard_file(cut), InputError) << "flip at " << k;
  }
  for (const auto& u : whole.units) {
    std::string b = bytes;
    const auto small = static_cast<std::size_t>(u.record.offset + u.record.bytes);
    b[small + 3] = static_cast<char>(b[small + 3] ^ 0x01);
    write(b);
    EXPECT_THROW(read_shard_file(cut), InputError) << "small payload of " << u.record.index;
    // A damaged large payload is found when the merge reads it (record_bytes, load_stored).
    b = bytes;
    const auto full = static_cast<std::size_t>(u.record.offset);
    b[full + 5] = static_cast<char>(b[full + 5] ^ 0x01);
    write(b);
    EXPECT_THROW(record_bytes(cut, u.record), Error);
    EXPECT_THROW(load_stored(load_stripped(cut, u.record)), Error);
  }
}

TEST(Shard, MergeRefusesSetsThatAreNotOneRun) {
  TempDir t;
  const auto files = write_shards(t.dir, 7, 3);
  const auto read = [&](std::initializer_list<int> which) {
    std::vector<ShardFile> s;
    for (const int k : which) s.push_back(read_shard_file(files[static_cast<std::size_t>(k)]));
    return s;
  };
  EXPECT_NE(test::config_error_message([&] {
              merge_units(read({0, 2}));
            }).find("shard 1"),
            std::string::npos);
  EXPECT_NE(test::config_error_message([&] {
              merge_units(read({0, 1, 1, 2}));
            }).find("given twice"),
            std::string::npos);
  EXPECT_NE(test::config_error_message([&] { merge_units({}); }).find("no shard"),
            std::string::npos);
  auto s = read({0, 1, 2});
  s[1].header.identity.config = "run.seed = 2\n";
  EXPECT_NE(test::config_error_message([&] { merge_units(s); }).find("configurations"),
            std::string::npos);
  s = read({0, 1, 2});
  s[2].header.identity.commit = "other";
  EXPECT_NE(test::config_error_message([&] { merge_units(s); }).find("builds"), std::string::npos);
  s = read({0, 1, 2});
  s[0].header.identity.inputs = 7;
  EXPECT_NE(test::config_error_message([&] { merge_units(s); }).find("inputs"), std::string::npos);
  s = read({0, 1, 2});
  s[0].header.shard.count = 4;
  EXPECT_NE(test::config_error_message([&] { merge_units(s); }).find("shard 0/4"),
            std::string::npos);
  s = read({0, 1, 2});
  s[1].units.push_back(s[0].units.front());  // overlapping shards
  EXPECT_NE(test::config_error_message([&] { merge_units(s); }).find("overlap"), std::string::npos);
  s = read({0, 1, 2});
  s[2].units.pop_back();  // a scene in no shard
  EXPECT_NE(test::config_error_message([&] { merge_units(s); }).find("missing"), std::string::npos);
  EXPECT_EQ(merge_units(read({2, 0, 1})).size(), 7u);
}

TEST(Shard, NotAShardFile) {
  TempDir t;
  const fs::path p = t.dir / "x.h5";
  std::ofstream(p) << "\x89HDF\r\n\x1a\n and more bytes to be long enough";
  EXPECT_THROW(read_shard_file(p), InputError);
  EXPECT_THROW(read_shard_file(t.dir), InputError);
  EXPECT_THROW(read_shard_file(t.dir / "missing"), InputError);
}

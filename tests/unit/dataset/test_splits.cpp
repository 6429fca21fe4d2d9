// Dataset splits: counts from the weights, an assignment that depends on the seed and the set
// of ids only, scene lists (good, a scene left out, bad lines), the messages for empty splits
// and splits without objects, and the placement restricted to the split's objects.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <numeric>
#include <set>

#include "expect_error.hpp"
#include "mogras/core/error.hpp"
#include "mogras/core/rng.hpp"
#include "mogras/dataset/placement_stage.hpp"
#include "mogras/dataset/splits.hpp"

namespace mogras::dataset {
namespace {

std::vector<std::string> scene_ids(int n) {
  std::vector<std::string> ids;
  for (int i = 0; i < n; ++i) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "scene%04d_00", i);
    ids.emplace_back(buf);
  }
  return ids;
}

std::filesystem::path write_file(const std::string& name, const std::string& text) {
  const auto dir = std::filesystem::temp_directory_path() / "mogras_test_splits";
  std::filesystem::create_directories(dir);
  const auto p = dir / name;
  std::ofstream(p) << text;
  return p;
}

bool has_warning(const SplitAssignment& a, const std::string& fragment) {
  return std::any_of(a.warnings.begin(), a.warnings.end(),
                     [&](const std::string& w) { return w.find(fragment) != std::string::npos; });
}

TEST(Splits, CountsFollowTheWeightsByLargestRemainders) {
  const SplitOptions o;
  // The paper's own numbers come back exactly.
  EXPECT_EQ(split_counts(507, o.scene_weights), (std::array<std::size_t, 3>{427, 27, 53}));
  EXPECT_EQ(split_counts(47, o.object_weights), (std::array<std::size_t, 3>{37, 4, 6}));
  // 8 scenes: 6.74 / 0.43 / 0.84 -> floors 6 / 0 / 0, the two left to test then train.
  EXPECT_EQ(split_counts(8, o.scene_weights), (std::array<std::size_t, 3>{7, 0, 1}));
  // 13 objects: 10.23 / 1.11 / 1.66 -> 10 / 1 / 2.
  EXPECT_EQ(split_counts(13, o.object_weights), (std::array<std::size_t, 3>{10, 1, 2}));
  EXPECT_EQ(split_counts(0, o.scene_weights), (std::array<std::size_t, 3>{0, 0, 0}));
  EXPECT_EQ(split_counts(5, {1, 0, 0}), (std::array<std::size_t, 3>{5, 0, 0}));
  for (std::size_t n = 0; n < 300; ++n) {
    const auto c = split_counts(n, {0.7, 0.2, 0.1});
    EXPECT_EQ(c[0] + c[1] + c[2], n);
    for (std::size_t s = 0; s < 3; ++s)
      EXPECT_LT(std::abs(double(c[s]) - double(n) * std::array{0.7, 0.2, 0.1}[s]), 1.0) << n;
  }
}

TEST(Splits, AssignmentDependsOnTheSetOfIdsNotOnTheirOrder) {
  const auto ids = scene_ids(120);
  const SplitOptions o;
  const auto a = assign_by_hash(ids, o.scene_weights, 7, 1);
  ASSERT_EQ(a.size(), ids.size());
  std::array<std::size_t, 3> count{};
  for (const auto s : a) {
    ASSERT_LT(s, 3);
    ++count[s];
  }
  EXPECT_EQ(count, split_counts(ids.size(), o.scene_weights));
  std::map<std::string, std::uint8_t> by_id;
  for (std::size_t i = 0; i < ids.size(); ++i) by_id[ids[i]] = a[i];
  // Reversed and shuffled input: every id keeps its split.
  for (std::uint64_t shuffle = 0; shuffle < 4; ++shuffle) {
    auto perm = ids;
    if (shuffle == 0) {
      std::reverse(perm.begin(), perm.end());
    } else {
      Rng rng({shuffle});
      for (std::size_t i = perm.size() - 1; i > 0; --i)
        std::swap(perm[i],
                  perm[static_cast<std::size_t>(rng.uniform_int(0, static_cast<std::int64_t>(i)))]);
    }
    const auto b = assign_by_hash(perm, o.scene_weights, 7, 1);
    for (std::size_t i = 0; i < perm.size(); ++i) EXPECT_EQ(b[i], by_id[perm[i]]) << perm[i];
  }
  // Another seed (or salt) gives another assignment with the same counts.
  const auto c = assign_by_hash(ids, o.scene_weights, 8, 1);
  const auto d = assign_by_hash(ids, o.scene_weights, 7, 2);
  EXPECT_NE(a, c);
  EXPECT_NE(a, d);
  // Not simply the first ids in train: the val and test ids are spread over the range.
  std::vector<std::size_t> not_train;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (a[i] != 0) not_train.push_back(i);
  ASSERT_FALSE(not_train.empty());
  EXPECT_LT(not_train.front(), ids.size() / 2);
  EXPECT_GE(not_train.back(), ids.size() / 2);
}

TEST(Splits, EveryScenesInOneSplitAndEveryObjectInOne) {
  const auto scenes = scene_ids(60);
  std::vector<std::string> objects;
  for (int i = 0; i < 13; ++i) objects.push_back("object" + std::to_string(i));
  SplitOptions o;
  o.seed = 2026;
  const auto a = assign_splits(scenes, objects, o);
  EXPECT_EQ(a.source, "proportions");
  ASSERT_EQ(a.scene_split.size(), scenes.size());
  ASSERT_EQ(a.object_split.size(), objects.size());
  EXPECT_EQ(a.scenes, split_counts(60, o.scene_weights));
  EXPECT_EQ(a.objects, (std::array<std::size_t, 3>{10, 1, 2}));
  EXPECT_EQ(a.object_split, assign_object_splits(objects, o));
  // The per-split object sets partition the library.
  std::set<int> seen;
  for (std::uint8_t s = 0; s < 3; ++s)
    for (const int oi : split_objects(a.object_split, s)) {
      EXPECT_TRUE(seen.insert(oi).second) << "object " << oi << " in two splits";
      EXPECT_EQ(a.object_split[static_cast<std::size_t>(oi)], s);
    }
  EXPECT_EQ(seen.size(), objects.size());
  EXPECT_NEAR(a.proportions[0], 427.0 / 507, 1e-15);
  EXPECT_NEAR(a.object_proportions[2], 6.0 / 47, 1e-15);
  EXPECT_TRUE(a.warnings.empty()) << a.warnings.front();

  o.enabled = false;
  const auto none = assign_splits(scenes, objects, o);
  EXPECT_EQ(none.source, "none");
  EXPECT_EQ(none.scene_split, std::vector<std::uint8_t>(60, 0));
  EXPECT_EQ(none.object_split, std::vector<std::uint8_t>(13, 0));
}

TEST(Splits, EmptySplitsAndSplitsWithoutObjectsAreReported) {
  const auto scenes = scene_ids(8);  // 7 / 0 / 1 with the paper's weights
  const std::vector<std::string> objects = {"can", "apple", "box"};  // 2 / 0 / 1
  const auto a = assign_splits(scenes, objects, SplitOptions{});
  EXPECT_EQ(a.scenes, (std::array<std::size_t, 3>{7, 0, 1}));
  EXPECT_EQ(a.objects, (std::array<std::size_t, 3>{2, 0, 1}));
  EXPECT_TRUE(has_warning(a, "split val is empty: 0 of 8 scenes"));
  EXPECT_EQ(a.warnings.size(), 1u);
  // Equal scene weights: val has scenes but no object.
  SplitOptions eq;
  eq.scene_weights = {1, 1, 1};
  const auto b = assign_splits(scenes, objects, eq);
  EXPECT_EQ(b.scenes, (std::array<std::size_t, 3>{3, 3, 2}));
  EXPECT_TRUE(has_warning(b, "split val has 3 scenes but 0 of 3 objects"));
  EXPECT_EQ(b.warnings.size(), 1u);
}

TEST(Splits, OptionsAreValidated) {
  test::expect_option_refused<SplitOptions>([](SplitOptions& o) { o.scene_weights[1] = -1; },
                                            "splits option val = -1");
  test::expect_option_refused<SplitOptions>(
      [](SplitOptions& o) { o.object_weights[2] = std::nan(""); }, "object_test");
  test::expect_option_refused<SplitOptions>(
      [](SplitOptions& o) {
        o.scene_weights = {0, 0, 0};
      },
      "positive sum");
  test::expect_option_refused<SplitOptions>(
      [](SplitOptions& o) {
        o.lists = {"a.txt", "", "a.txt"};
      },
      "test_list");
  EXPECT_NO_THROW(validate(SplitOptions{}));
}

TEST(Splits, SceneListsGiveTheSplits) {
  const auto scenes = scene_ids(5);
  const auto train = write_file("train.txt",
                                "# ScanNet-style list\nscene0000_00\n\n  scene0002_00  \n"
                                "scene0004_00 # trailing comment\nscene9999_00\n");
  const auto val = write_file("val.txt", "scene0001_00\n");
  const auto test = write_file("test.txt", "scene0003_00\n");
  EXPECT_EQ(read_scene_list(train), (std::vector<std::string>{"scene0000_00", "scene0002_00",
                                                              "scene0004_00", "scene9999_00"}));
  SplitOptions o;
  o.lists = {train.string(), val.string(), test.string()};
  const auto a = assign_splits(scenes, {"can", "apple", "box"}, o);
  EXPECT_EQ(a.source, "lists");
  EXPECT_EQ(a.scene_split, (std::vector<std::uint8_t>{0, 1, 0, 2, 0}));
  EXPECT_EQ(a.scenes, (std::array<std::size_t, 3>{3, 1, 1}));
  EXPECT_DOUBLE_EQ(a.proportions[0], 0.6);
  EXPECT_DOUBLE_EQ(a.proportions[1], 0.2);
  // scene9999_00 is not a scene of the run: said, not an error.
  EXPECT_TRUE(has_warning(a, "1 listed scene ids are not scenes of this run"));
  // The objects are still split by their weights.
  EXPECT_EQ(a.object_split, assign_object_splits({"can", "apple", "box"}, o));
}

TEST(Splits, SceneListErrorsNameTheFileAndLine) {
  const auto scenes = scene_ids(3);
  // A scene of the run in no list.
  const auto train = write_file("train2.txt", "scene0000_00\nscene0001_00\n");
  SplitOptions o;
  o.lists = {train.string(), "", ""};
  try {
    (void)assign_splits(scenes, {"can"}, o);
    ADD_FAILURE() << "a scene in no list was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("1 of 3 scenes"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("scene0002_00"), std::string::npos) << e.what();
  }
  // A scene in two lists.
  const auto val = write_file("val2.txt", "scene0002_00\nscene0001_00\n");
  o.lists = {train.string(), val.string(), ""};
  try {
    (void)assign_splits(scenes, {"can"}, o);
    ADD_FAILURE() << "a scene in two lists was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("scene0001_00 is in train_list"), std::string::npos)
        << e.what();
  }
  // Bad lines and a missing file.
  const auto two = write_file("two.txt", "scene0000_00\n# ok\nscene0001_00 scene0002_00\n");
  test::expect_input_error([&] { (void)read_scene_list(two); }, two, "line 3");
  const auto bad = write_file("bad.txt", "scene0000_00,scene0001_00\n");
  test::expect_input_error([&] { (void)read_scene_list(bad); }, bad, "line 1: expected a scene id");
  const auto dup = write_file("dup.txt", "scene0000_00\nscene0000_00\n");
  test::expect_input_error([&] { (void)read_scene_list(dup); }, dup, "first on line 1");
  const auto missing = std::filesystem::temp_directory_path() / "mogras_no_such_list.txt";
  test::expect_input_error([&] { (void)read_scene_list(missing); }, missing, "file not found");
  o.lists = {missing.string(), "", ""};
  test::expect_input_error([&] { (void)assign_splits(scenes, {"can"}, o); }, missing,
                           "file not found");
}

TEST(Splits, PlacementTriesOnlyTheSplitsObjects) {
  const std::uint64_t key = hash_string("scene0000_00");
  // The whole library as candidates: exactly the unrestricted draw.
  for (int n : {1, 3, 13})
    for (std::uint64_t k = 0; k < 6; ++k) {
      std::vector<int> all(static_cast<std::size_t>(n));
      std::iota(all.begin(), all.end(), 0);
      EXPECT_EQ(objects_to_try(3, key, 1, k, std::span<const int>(all)),
                objects_to_try(3, key, 1, k, n));
      const std::vector<int> placed{all.back()};
      EXPECT_EQ(objects_to_try(3, key, 1, k, std::span<const int>(all), 1, placed),
                objects_to_try(3, key, 1, k, n, 1, placed));
    }
  // A split's objects: only those, never another split's, excluded ones left out.
  const std::vector<int> mine = {2, 5, 7, 11, 12};
  for (std::uint64_t k = 0; k < 20; ++k) {
    const auto order = objects_to_try(3, key, 4, k, std::span<const int>(mine));
    EXPECT_EQ(order.size(), 4u);
    for (const int oi : order) EXPECT_NE(std::find(mine.begin(), mine.end(), oi), mine.end()) << oi;
    const std::vector<int> placed{order.front()};
    const auto later = objects_to_try(3, key, 4, k, std::span<const int>(mine), 1, placed);
    EXPECT_EQ(later.size(), 4u);
    for (const int oi : later) {
      EXPECT_NE(oi, order.front());
      EXPECT_NE(std::find(mine.begin(), mine.end(), oi), mine.end()) << oi;
    }
  }
  EXPECT_TRUE(objects_to_try(3, key, 4, 0, std::span<const int>()).empty());
}

}  // namespace
}  // namespace mogras::dataset

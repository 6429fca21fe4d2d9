// The alignment stage's bookkeeping: rejections counted by reason, the round-robin keep rule
// with its per-receptacle cap, and the approach rows and frames of a kept alignment.
#include <gtest/gtest.h>

#include "mogras/dataset/alignment_stage.hpp"

namespace mogras::dataset {
namespace {

using motion::Rejection;

TEST(AlignmentStage, RejectionsCountedByReason) {
  motion::AlignmentStats s;
  s.evaluated = 1000000;
  s.accepted = 55;  // not a count of the scene's (its rows are)
  for (int r = 0; r < motion::kNumRejections; ++r)
    s.rejected[static_cast<std::size_t>(r)] = std::int64_t{1} << (3 * r);
  AlignmentCounts c;
  c.candidates = 1;
  c.rejected_reach = 2;
  add_alignment_stats(s, c);
  const auto bit = [](Rejection r) { return std::int64_t{1} << (3 * static_cast<int>(r)); };
  EXPECT_EQ(c.candidates, 1 + 1000000);
  EXPECT_EQ(c.rejected_reach, 2 + bit(Rejection::reach));
  EXPECT_EQ(c.rejected_facing, bit(Rejection::facing));
  EXPECT_EQ(c.rejected_free_space, bit(Rejection::path));
  EXPECT_EQ(c.rejected_feet, bit(Rejection::floor));
  EXPECT_EQ(c.rejected_subsample, bit(Rejection::subset_depth) + bit(Rejection::subset_inside));
  EXPECT_EQ(c.rejected_full, bit(Rejection::depth) + bit(Rejection::inside));
  EXPECT_EQ(c.accepted, 0);
  EXPECT_EQ(c.pairs, 0);
  // Every reason lands in exactly one column (the bits do not overlap).
  std::int64_t sum = 0;
  for (int r = 0; r < motion::kNumRejections; ++r) sum += bit(static_cast<Rejection>(r));
  EXPECT_EQ(c.rejected_reach - 2 + c.rejected_facing + c.rejected_free_space + c.rejected_feet +
                c.rejected_subsample + c.rejected_full,
            sum);
}

/// Pairs with 3, 0, 1 and 2 alignments; alignment j of pair p has candidate 10 p + j.
std::vector<motion::PairAlignment> pairs() {
  std::vector<motion::PairAlignment> ps;
  for (int p : {0, 1, 2, 3}) {
    motion::PairAlignment pa;
    pa.clip = p;
    const int n = std::vector<int>{3, 0, 1, 2}[static_cast<std::size_t>(p)];
    for (int j = 0; j < n; ++j) {
      motion::Alignment a;
      a.clip = p;
      a.candidate = 10 * p + j;
      pa.alignments.push_back(a);
    }
    ps.push_back(pa);
  }
  return ps;
}

std::vector<std::int64_t> candidates(const std::vector<const motion::Alignment*>& kept) {
  std::vector<std::int64_t> c;
  for (const auto* a : kept) c.push_back(a->candidate);
  return c;
}

TEST(AlignmentStage, KeptRoundRobinOverTheClipsUpToTheCap) {
  const auto ps = pairs();
  // No cap: every alignment, first of each clip, then the second, ...
  EXPECT_EQ(candidates(keep_round_robin(ps, 0)), (std::vector<std::int64_t>{0, 20, 30, 1, 31, 2}));
  EXPECT_EQ(candidates(keep_round_robin(ps, -1)), candidates(keep_round_robin(ps, 0)));
  EXPECT_EQ(candidates(keep_round_robin(ps, 1)), (std::vector<std::int64_t>{0}));
  EXPECT_EQ(candidates(keep_round_robin(ps, 2)), (std::vector<std::int64_t>{0, 20}));
  EXPECT_EQ(candidates(keep_round_robin(ps, 4)), (std::vector<std::int64_t>{0, 20, 30, 1}));
  EXPECT_EQ(keep_round_robin(ps, 100).size(), 6u);
  // Pointers into the pairs themselves.
  EXPECT_EQ(keep_round_robin(ps, 1).front(), &ps[0].alignments[0]);
  EXPECT_TRUE(keep_round_robin({}, 0).empty());
  EXPECT_TRUE(keep_round_robin(std::vector<motion::PairAlignment>(3), 2).empty());
}

TEST(AlignmentStage, ApproachRowAndFramesOfAnAlignment) {
  motion::Alignment a;
  a.clip = 4;
  a.yaw = 0.25;
  a.translation = Vec3d(1, 2, 3);
  a.end_pelvis = Vec3d(4, 5, 0.9);
  a.target = Vec3d(4.5, 5.5, 0.75);
  a.facing_error = 0.05;
  a.reach = 0.3;
  a.diagnostics.max_penetration = 0.01;
  a.diagnostics.inside_fraction = 0.002;
  a.diagnostics.max_sole_deviation = 0.02;
  const ApproachRow row = approach_row(a, 7);
  EXPECT_EQ(row.receptacle, 7);
  EXPECT_EQ(row.clip, 4);
  EXPECT_EQ(row.object, -1);
  EXPECT_EQ(row.yaw, 0.25);
  EXPECT_EQ(row.translation, (std::array<double, 3>{1, 2, 3}));
  EXPECT_EQ(row.end_pelvis, (std::array<double, 3>{4, 5, 0.9}));
  EXPECT_EQ(row.target_point, (std::array<double, 3>{4.5, 5.5, 0.75}));
  EXPECT_EQ(row.facing_error, 0.05);
  EXPECT_EQ(row.edge_distance, 0.3);
  EXPECT_EQ(row.max_penetration, 0.01);
  EXPECT_EQ(row.inside_fraction, 0.002);
  EXPECT_EQ(row.max_sole_deviation, 0.02);

  // Frames append after the ones already there; joint j's axis-angle at body_pose[3 j..].
  motion::Clip moved;
  for (int f = 0; f < 3; ++f) {
    motion::ClipFrame fr;
    fr.transl = Vec3d(f, 0, 1);
    fr.global_orient = Vec3d(0, 0, 0.1 * f);
    fr.body[20] = Vec3d(f, 2, 3);
    fr.body[0] = Vec3d(-1, 0, f);
    moved.frames.push_back(fr);
  }
  std::vector<ApproachFrame> frames(5);
  ApproachRow r2 = row;
  append_approach_frames(moved, r2, frames);
  EXPECT_EQ(r2.first_frame, 5);
  EXPECT_EQ(r2.num_frames, 3);
  ASSERT_EQ(frames.size(), 8u);
  for (int f = 0; f < 3; ++f) {
    const auto& af = frames[static_cast<std::size_t>(5 + f)];
    EXPECT_EQ(af.transl, (std::array<double, 3>{double(f), 0, 1}));
    EXPECT_EQ(af.global_orient, (std::array<double, 3>{0, 0, 0.1 * f}));
    EXPECT_EQ(af.body_pose[0], -1);
    EXPECT_EQ(af.body_pose[2], f);
    EXPECT_EQ(af.body_pose[60], f);
    EXPECT_EQ(af.body_pose[61], 2);
    EXPECT_EQ(af.body_pose[62], 3);
    EXPECT_EQ(af.body_pose[30], 0);
  }
}

}  // namespace
}  // namespace mogras::dataset

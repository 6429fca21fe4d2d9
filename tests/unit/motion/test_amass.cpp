// AMASS clips from numpy-written fixtures (tests/data/amass/make_fixtures.py): both layouts,
// exact parameters after stride resampling, rates, betas, gender as str or bytes, and clear
// errors naming the file and the key for broken files. Also Clip helpers (last_seconds).
#include <gtest/gtest.h>

#include "expect_error.hpp"
#include "mogras/core/error.hpp"
#include "mogras/motion/amass.hpp"
#include "test_paths.hpp"

using namespace mogras;
using namespace mogras::motion;

namespace {
std::filesystem::path fixture(const std::string& name) {
  return test::source_dir() / "tests" / "data" / "amass" / name;
}
}  // namespace

TEST(Amass, SmplhLayoutResampledByStride) {
  const Clip c = load_amass_clip(fixture("tiny_smplh_poses.npz"));
  EXPECT_EQ(c.id, "amass/tiny_smplh_poses");
  EXPECT_EQ(c.source, "amass");
  EXPECT_EQ(c.gender, "male");
  EXPECT_DOUBLE_EQ(c.fps, 30.0);  // 120 / stride 4
  ASSERT_EQ(c.num_frames(), 4);   // file frames 0, 4, 8, 12
  ASSERT_EQ(c.betas.size(), 16u);
  for (int i = 0; i < 16; ++i) EXPECT_DOUBLE_EQ(c.betas[static_cast<std::size_t>(i)], 0.01 * i);
  for (int k = 0; k < 4; ++k) {
    const int f = 4 * k;
    const ClipFrame& fr = c.frames[static_cast<std::size_t>(k)];
    for (int a = 0; a < 3; ++a) {
      EXPECT_DOUBLE_EQ(fr.global_orient[a], 1e-3 * (f * 156 + a));
      EXPECT_DOUBLE_EQ(fr.transl[a], 0.1 * f + 0.01 * a);
    }
    for (int j = 0; j < 21; ++j)
      for (int a = 0; a < 3; ++a)
        EXPECT_DOUBLE_EQ(fr.body[static_cast<std::size_t>(j)][a], 1e-3 * (f * 156 + 3 + 3 * j + a));
  }
}

TEST(Amass, SmplxLayoutFloat32AndBytesGender) {
  const Clip c = load_amass_clip(fixture("tiny_smplx_stageii.npz"));
  EXPECT_EQ(c.gender, "female");
  EXPECT_DOUBLE_EQ(c.fps, 30.0);  // 60 / stride 2
  ASSERT_EQ(c.num_frames(), 5);   // file frames 0, 2, 4, 6, 8
  ASSERT_EQ(c.betas.size(), 16u);
  EXPECT_DOUBLE_EQ(c.betas[3], static_cast<double>(0.3f));
  for (int k = 0; k < 5; ++k) {
    const int f = 2 * k;
    const ClipFrame& fr = c.frames[static_cast<std::size_t>(k)];
    for (int a = 0; a < 3; ++a) {
      EXPECT_DOUBLE_EQ(fr.global_orient[a],
                       static_cast<double>(static_cast<float>(0.01 * f + 0.001 * a)));
      const double t0[3] = {1.0, 2.0, 0.9};
      EXPECT_DOUBLE_EQ(fr.transl[a], static_cast<double>(static_cast<float>(0.05 * f + t0[a])));
    }
    for (int j = 0; j < 21; ++j)
      for (int a = 0; a < 3; ++a)
        EXPECT_DOUBLE_EQ(fr.body[static_cast<std::size_t>(j)][a],
                         static_cast<double>(static_cast<float>(0.002 * f + 1e-4 * (3 * j + a))));
  }
}

TEST(Amass, RatesThatAreNotMultiplesAndOptions) {
  // 100 fps: stride int(100 / 30) = 3, rate 33.33 fps; bytes gender.
  const Clip c = load_amass_clip(fixture("tiny_smplh100_poses.npz"));
  EXPECT_EQ(c.gender, "female");
  EXPECT_DOUBLE_EQ(c.fps, 100.0 / 3.0);
  ASSERT_EQ(c.num_frames(), 3);  // 0, 3, 6
  EXPECT_DOUBLE_EQ(c.frames[2].global_orient[0], 1e-3 * (6 * 156));
  AmassOptions o;
  o.target_fps = 0;  // keep the file's rate
  o.num_betas = 10;
  const Clip full = load_amass_clip(fixture("tiny_smplh_poses.npz"), o);
  EXPECT_DOUBLE_EQ(full.fps, 120.0);
  EXPECT_EQ(full.num_frames(), 13);
  EXPECT_EQ(full.betas.size(), 10u);
  o.num_betas = 0;
  EXPECT_TRUE(load_amass_clip(fixture("tiny_smplh_poses.npz"), o).betas.empty());
}

TEST(Amass, BrokenFilesNameTheFileAndTheKey) {
  const std::vector<std::pair<std::string, std::vector<std::string>>> cases = {
      {"broken_missing_trans_poses.npz", {"'trans'", "missing"}},
      {"broken_shape_poses.npz", {"'poses'", "(5, 60)"}},
      {"broken_empty_poses.npz", {"'poses'", "N = 0"}},
      {"broken_nan_stageii.npz", {"'pose_body'", "non-finite", "frame 3"}},
      {"broken_dtype_poses.npz", {"'poses'", "unsupported dtype", "<i4"}},
      {"broken_no_rate_poses.npz", {"'mocap_framerate'", "missing"}},
      {"broken_trans_rows_stageii.npz", {"'trans'", "(4, 3)"}},
      {"broken_not_a_zip_poses.npz", {}},
  };
  for (const auto& [name, fragments] : cases) {
    SCOPED_TRACE(name);
    const auto p = fixture(name);
    try {
      load_amass_clip(p);
      ADD_FAILURE() << "no InputError";
    } catch (const InputError& e) {
      EXPECT_EQ(std::filesystem::path(e.file()), p) << e.what();
      for (const auto& frag : fragments)
        EXPECT_NE(std::string(e.what()).find(frag), std::string::npos) << e.what();
    }
  }
  test::expect_input_error([] { load_amass_clip(fixture("does_not_exist_poses.npz")); },
                           {"does_not_exist_poses.npz"});
}

TEST(Clip, LastSecondsKeepsTheEnd) {
  Clip c;
  c.fps = 30;
  c.frames.resize(200);
  for (int f = 0; f < 200; ++f) c.frames[static_cast<std::size_t>(f)].transl.x() = f;
  const Clip l = last_seconds(c, 4.0);
  ASSERT_EQ(l.num_frames(), 121);
  EXPECT_DOUBLE_EQ(l.duration(), 4.0);
  EXPECT_EQ(l.frames.front().transl.x(), 79);
  EXPECT_EQ(l.frames.back().transl.x(), 199);
  EXPECT_EQ(last_seconds(c, 10.0).num_frames(), 200);
  EXPECT_EQ(last_seconds(c, 0.0).num_frames(), 1);
}

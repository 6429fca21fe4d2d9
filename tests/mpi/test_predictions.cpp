// The predictions file of `mogras evaluate`: written collectively from per-rank blocks at any
// rank count and read back equal to one process's methods; the dataset fingerprint's known
// value (the Python converter's FNV-1a, tools/npz_to_predictions.py); methods with missing or
// misshapen columns come back with an error, the others intact; another dataset's file and a
// file that is not a predictions file are refused; the row count is bounded.
#include <gtest/gtest.h>

#include "mogras/dataset/predictions.hpp"
#include "mogras/io/h5/attribute.hpp"
#include "mogras/io/h5/dataset.hpp"
#include "mogras/io/h5/file.hpp"
#include "mogras/io/h5/write.hpp"
#include "mpi_test.hpp"

namespace mogras::dataset {
namespace {

TEST(Predictions, FingerprintKnownValue) {
  // /usr/bin/python3: FNV-1a 64 over np.array([1., 2., 3.], '<f8').tobytes() +
  // np.array([.5], '<f8').tobytes()
  const std::vector<double> pos{1.0, 2.0, 3.0}, yaw{0.5};
  EXPECT_EQ(dataset_fingerprint(pos, yaw), "90ef7d02cacf4c7d");
  EXPECT_NE(dataset_fingerprint(pos, std::vector<double>{0.25}), "90ef7d02cacf4c7d");
  EXPECT_EQ(dataset_fingerprint({}, {}), "cbf29ce484222325");  // the FNV offset basis
}

body::BodyPose pose_of(int k) {
  body::BodyPose p;
  p.transl = Vec3d(0.1 * k, -0.2, 0.9);
  p.global_orient = Vec3d(0.01 * k, 0.3, -0.1);
  for (std::size_t j = 0; j < p.body.size(); ++j) p.body[j] = Vec3d(0.001 * j, k, -0.002 * j);
  for (std::size_t j = 0; j < p.left_hand.size(); ++j) {
    p.left_hand[j] = Vec3d(0.1, 0.002 * j, k);
    p.right_hand[j] = Vec3d(-0.1, k, 0.003 * j);
  }
  return p;
}

TEST(Predictions, WrittenFromBlocksReadBackWhole) {
  auto comm = parallel::Comm::world();
  const auto dir = test::mpi_scratch_dir(comm);
  const int total = 7;
  // Rank r holds rows [7r/size, 7(r+1)/size) of two methods.
  std::vector<MethodPredictions> local(2);
  local[0].name = "alpha";
  local[0].description = "first";
  local[1].name = "beta";
  const int lo = total * comm.rank() / comm.size(), hi = total * (comm.rank() + 1) / comm.size();
  for (int k = lo; k < hi; ++k) {
    local[0].add(100 + k, pose_of(k));
    local[1].add(200 - k, pose_of(-k));
  }
  write_predictions(dir / "p.h5", local, "feedfacefeedface", comm);
  comm.barrier();
  const auto read = read_predictions(dir / "p.h5", "feedfacefeedface", 1000);
  ASSERT_EQ(read.size(), 2u);
  EXPECT_EQ(read[0].name, "alpha");
  EXPECT_EQ(read[0].description, "first");
  EXPECT_EQ(read[1].name, "beta");
  for (int m = 0; m < 2; ++m) {
    const auto& r = read[static_cast<std::size_t>(m)];
    EXPECT_TRUE(r.error.empty()) << r.error;
    ASSERT_EQ(r.size(), std::size_t(total));
    for (int k = 0; k < total; ++k) {
      EXPECT_EQ(r.sequence_row[std::size_t(k)], m == 0 ? 100 + k : 200 - k);
      const body::BodyPose want = pose_of(m == 0 ? k : -k);
      const body::BodyPose got = r.pose(std::size_t(k), {0.5, -0.5});
      EXPECT_EQ(got.transl, want.transl);
      EXPECT_EQ(got.global_orient, want.global_orient);
      for (std::size_t j = 0; j < want.body.size(); ++j) EXPECT_EQ(got.body[j], want.body[j]);
      for (std::size_t j = 0; j < want.right_hand.size(); ++j) {
        EXPECT_EQ(got.left_hand[j], want.left_hand[j]);
        EXPECT_EQ(got.right_hand[j], want.right_hand[j]);
      }
      EXPECT_EQ(got.betas, (std::vector<double>{0.5, -0.5}));  // no betas: the default
    }
  }
  // Another dataset's fingerprint is refused; no fingerprint to compare accepts the file.
  EXPECT_THROW(read_predictions(dir / "p.h5", "0000000000000000", 1000), PredictionsError);
  EXPECT_NO_THROW(read_predictions(dir / "p.h5", "", 1000));
  // More rows than the dataset has samples: the method is unusable, not allocated.
  const auto small = read_predictions(dir / "p.h5", "", 5);
  EXPECT_NE(small[0].error.find("more than the 5 samples"), std::string::npos) << small[0].error;
  EXPECT_EQ(small[0].size(), 0u);
}

TEST(Predictions, MisshapenMethodsAndForeignFiles) {
  auto comm = parallel::Comm::world();
  const auto dir = test::mpi_scratch_dir(comm);
  if (comm.is_root()) {
    namespace h5 = io::h5;
    const auto self = parallel::Comm::self();
    auto f = h5::File::create_parallel(dir / "bad.h5", self);
    h5::write_attribute(f.root(), "predictions_version", std::int64_t{1});
    const auto good = f.root().create_group("methods/good");
    const std::vector<std::int64_t> rows{3};
    h5::write_distributed(self, good, "sequence_row", rows, h5::one_dim);
    const std::vector<std::pair<const char*, int>> columns{{"transl", 3},
                                                           {"global_orient", 3},
                                                           {"body_pose", 63},
                                                           {"left_hand_pose", 45},
                                                           {"right_hand_pose", 45}};
    for (const auto& [name, width] : columns)
      h5::write_distributed(self, good, name, std::vector<float>(std::size_t(width), 0.25f), width);
    const auto bad = f.root().create_group("methods/short");
    h5::write_distributed(self, bad, "sequence_row", rows, h5::one_dim);
    h5::write_distributed(self, bad, "transl", std::vector<double>(3, 0.0), 3);
    h5::write_distributed(self, bad, "body_pose", std::vector<double>(21, 0.0), 21);
    auto g = h5::File::create_parallel(dir / "plain.h5", self);
    h5::write_attribute(g.root(), "something", std::int64_t{1});
  }
  comm.barrier();
  const auto read = read_predictions(dir / "bad.h5", "abc", 10);  // no fingerprint in the file
  ASSERT_EQ(read.size(), 2u);
  EXPECT_TRUE(read[0].error.empty()) << read[0].error;
  EXPECT_EQ(read[0].pose(0, {}).body[3], Vec3d::Constant(0.25));  // float32 read as double
  EXPECT_NE(read[1].error.find("method short: no global_orient"), std::string::npos)
      << read[1].error;
  EXPECT_THROW(read_predictions(dir / "plain.h5", "", 10), PredictionsError);
  EXPECT_THROW(read_predictions(dir / "missing.h5", "", 10), PredictionsError);
  EXPECT_THROW(read_predictions(dir, "", 10), PredictionsError);  // a directory
}

}  // namespace
}  // namespace mogras::dataset

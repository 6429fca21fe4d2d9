// SMPL-X .npz model files: a tiny model written by numpy (tests/data/smplx/make_fixture.py)
// posed by mogras must give numpy's own evaluation of the SMPL-X forward model.
#include <gtest/gtest.h>

#include <filesystem>

#include "mogras/body/model_io.hpp"
#include "mogras/core/error.hpp"
#include "mogras/io/npz.hpp"
#include "test_paths.hpp"

using namespace mogras;

namespace {

std::filesystem::path fixture(const char* name) {
  return test::source_dir() / "tests" / "data" / "smplx" / name;
}

body::BodyPose pose_from(const Eigen::MatrixXd& full, const Eigen::Vector3d& t,
                         std::vector<double> betas, std::vector<double> expr) {
  body::FullPose fp;
  fp.transl = t;
  for (int j = 0; j < 55; ++j) fp.rotations.emplace_back(full(j, 0), full(j, 1), full(j, 2));
  auto p = body::body_pose(fp);
  p.betas = std::move(betas);
  p.expression = std::move(expr);
  return p;
}

std::vector<double> row(const io::NpyArray& a, std::int64_t i) {
  const auto v = a.as_double();
  const std::int64_t n = a.shape[1];
  return {v.begin() + i * n, v.begin() + (i + 1) * n};
}

}  // namespace

TEST(ModelIo, NumpyForwardModelIsReproduced) {
  const auto m = body::load_body_model(fixture("tiny_smplx.npz"));
  EXPECT_EQ(m.num_vertices(), 32);
  EXPECT_EQ(m.num_joints(), 55);
  EXPECT_EQ(m.num_betas(), 10);  // v1.0 split: 10 shape + 10 expression
  EXPECT_EQ(m.num_expression(), 10);
  EXPECT_EQ(m.parents[0], -1);  // stored as uint32 4294967295
  EXPECT_EQ(m.parents[21], 19);

  const auto ex = io::read_npz(fixture("tiny_smplx_expected.npz"));
  const auto& full = ex.at("full_pose");  // (3, 55, 3)
  const auto fv = full.as_double();
  const auto tr = ex.at("transl").as_matrix();
  const auto verts = ex.at("vertices").as_double();  // (3, 32, 3)
  const auto joints = ex.at("joints").as_double();   // (3, 55, 3)
  for (int i = 0; i < 3; ++i) {
    Eigen::MatrixXd fp(55, 3);
    for (int j = 0; j < 55; ++j)
      for (int c = 0; c < 3; ++c) fp(j, c) = fv[static_cast<std::size_t>((i * 55 + j) * 3 + c)];
    const auto pose =
        pose_from(fp, tr.row(i).transpose(), row(ex.at("betas"), i), row(ex.at("expression"), i));
    const auto v = body::pose_vertices(m, pose);
    double err = 0;
    for (int k = 0; k < 32; ++k)
      for (int c = 0; c < 3; ++c)
        err = std::max(err,
                       std::abs(v(k, c) - verts[static_cast<std::size_t>((i * 32 + k) * 3 + c)]));
    EXPECT_LT(err, 1e-10) << "pose " << i;
    const auto jts = body::pose_joints(m, pose);
    double jerr = 0;
    for (int k = 0; k < 55; ++k)
      for (int c = 0; c < 3; ++c)
        jerr = std::max(jerr, std::abs(jts[static_cast<std::size_t>(k)][c] -
                                       joints[static_cast<std::size_t>((i * 55 + k) * 3 + c)]));
    EXPECT_LT(jerr, 1e-10) << "pose " << i;
  }
  // Pose 2's right hand came from 6 PCA coefficients with the mean added.
  const auto coeffs = ex.at("right_hand_pca").as_double();
  const auto hand = body::hand_pose_from_pca(m, body::Side::right, coeffs, true);
  for (int k = 0; k < 15; ++k)
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(hand[static_cast<std::size_t>(k)][c],
                  fv[static_cast<std::size_t>((2 * 55 + 40 + k) * 3 + c)], 1e-12);
}

TEST(ModelIo, SaveLoadRoundTrip) {
  const auto m = body::load_body_model(fixture("tiny_smplx.npz"));
  const auto path = test::scratch_dir() / "model.npz";
  for (bool compress : {false, true}) {
    body::save_body_model(path, m, compress);
    const auto r = body::load_body_model(path);
    EXPECT_EQ(r.v_template, m.v_template);
    EXPECT_EQ(r.faces, m.faces);
    EXPECT_EQ(r.parents, m.parents);
    EXPECT_EQ(r.weights, m.weights);
    EXPECT_EQ(r.shapedirs, m.shapedirs);
    EXPECT_EQ(r.posedirs, m.posedirs);
    EXPECT_EQ(r.hands_components_r, m.hands_components_r);
    EXPECT_EQ(r.hands_mean_l, m.hands_mean_l);
    EXPECT_EQ(Eigen::MatrixXd(r.J_regressor), Eigen::MatrixXd(m.J_regressor));
    EXPECT_EQ(r.num_betas(), m.num_betas());
  }
}

TEST(ModelIo, BadFilesNameTheArray) {
  const auto m = body::load_body_model(fixture("tiny_smplx.npz"));
  const auto dir = test::scratch_dir();
  // A model without weights.
  body::save_body_model(dir / "ok.npz", m, false);
  auto all = io::read_npz(dir / "ok.npz");
  all.erase("weights");
  io::write_npz(dir / "noweights.npz", all, false);
  try {
    body::load_body_model(dir / "noweights.npz");
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("weights"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("noweights.npz"), std::string::npos) << e.what();
  }
  // A J_regressor of the wrong shape.
  all = io::read_npz(dir / "ok.npz");
  std::vector<double> z(10 * 32, 0.0);
  all["J_regressor"] = io::make_npy(std::span<const double>(z), {10, 32});
  io::write_npz(dir / "badjr.npz", all, false);
  try {
    body::load_body_model(dir / "badjr.npz");
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("J_regressor"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("(55, 32)"), std::string::npos) << e.what();
  }
  // A face index out of range.
  all = io::read_npz(dir / "ok.npz");
  std::vector<std::int32_t> f{0, 1, 99};
  all["f"] = io::make_npy(std::span<const std::int32_t>(f), {1, 3});
  io::write_npz(dir / "badf.npz", all, false);
  EXPECT_THROW(body::load_body_model(dir / "badf.npz"), InputError);
  // A required array stored as a pickled object array is refused, never unpickled.
  EXPECT_THROW(io::read_npz_member(fixture("tiny_smplx.npz"), "extra"), InputError);
  EXPECT_THROW(body::load_body_model(dir / "missing.npz"), InputError);
}

#include "mogras/body/model_io.hpp"

#include <cstdio>
#include <map>
#include <string>

#include "mogras/core/error.hpp"
#include "mogras/io/npz.hpp"

namespace mogras::body {

namespace {

/// (V, 3, K) C-ordered values into the (3V, K) row layout of BodyModel (row 3 v + c).
RowMatXd blend_matrix(const io::NpyArray& a, std::int64_t V) {
  a.expect_shape({V, 3, -1});
  const std::int64_t K = a.shape[2];
  const auto values = a.as_double();
  RowMatXd m(3 * V, K);
  std::copy(values.begin(), values.end(), m.data());
  return m;
}

int shape_space_of(std::int64_t columns) {
  if (columns > 300) return 300;
  if (columns == 20) return 10;
  return -1;
}

}  // namespace

BodyModel load_body_model(const std::filesystem::path& npz) {
  const io::NpzReader in(npz);
  BodyModel m;
  m.source = npz.string();

  const auto vt = in.get("v_template");
  vt.expect_shape({-1, 3});
  const std::int64_t V = vt.shape[0];
  if (V <= 0) vt.fail("expected at least one vertex");
  const auto vv = vt.as_double();
  m.v_template.resize(V, 3);
  std::copy(vv.begin(), vv.end(), m.v_template.data());

  const auto kt = in.get("kintree_table");
  kt.expect_shape({2, -1});
  const std::int64_t J = kt.shape[1];
  // Parents as stored may be unsigned (the root is then 2^32 - 1): read as doubles.
  const auto kv = kt.as_double();
  m.parents.resize(static_cast<std::size_t>(J));
  for (std::int64_t j = 0; j < J; ++j) {
    const double p = kv[static_cast<std::size_t>(j)];
    m.parents[static_cast<std::size_t>(j)] =
        (p < 0 || p >= static_cast<double>(J)) ? -1 : static_cast<int>(p);
  }

  const auto f = in.get("f");
  f.expect_shape({-1, 3});
  const auto fv = f.as_int64();
  m.faces.resize(static_cast<std::size_t>(f.shape[0]));
  for (std::size_t i = 0; i < fv.size(); ++i) {
    if (fv[i] < 0 || fv[i] >= V)
      f.fail("face " + std::to_string(i / 3) + ": vertex index " + std::to_string(fv[i]) +
             " out of range [0, " + std::to_string(V) + ")");
    m.faces[i / 3][i % 3] = static_cast<std::uint32_t>(fv[i]);
  }

  const auto jr = in.get("J_regressor");
  jr.expect_shape({J, V});
  const auto jv = jr.as_double();
  std::vector<Eigen::Triplet<double>> trip;
  for (std::int64_t j = 0; j < J; ++j)
    for (std::int64_t v = 0; v < V; ++v) {
      const double x = jv[static_cast<std::size_t>(j * V + v)];
      if (x != 0.0) trip.emplace_back(static_cast<int>(j), static_cast<int>(v), x);
    }
  m.J_regressor.resize(J, V);
  m.J_regressor.setFromTriplets(trip.begin(), trip.end());

  const auto w = in.get("weights");
  w.expect_shape({V, J});
  const auto wv = w.as_double();
  m.weights.resize(V, J);
  std::copy(wv.begin(), wv.end(), m.weights.data());

  if (in.has("shapedirs")) {
    m.shapedirs = blend_matrix(in.get("shapedirs"), V);
    m.num_shape_space = shape_space_of(m.shapedirs.cols());
  }
  if (in.has("posedirs")) {
    const auto pd = in.get("posedirs");
    pd.expect_shape({V, 3, 9 * (J - 1)});
    m.posedirs = blend_matrix(pd, V);
  }
  const auto hand = [&](const char* comp, const char* mean, Eigen::MatrixXd& c,
                        Eigen::VectorXd& mu) {
    if (!in.has(comp)) return;
    const auto a = in.get(comp);
    a.expect_shape({-1, 45});
    c = a.as_matrix();
    if (in.has(mean)) {
      const auto b = in.get(mean);
      b.expect_shape({45});
      const auto bv = b.as_double();
      mu = Eigen::Map<const Eigen::VectorXd>(bv.data(), 45);
    } else {
      mu = Eigen::VectorXd::Zero(45);
    }
  };
  hand("hands_componentsl", "hands_meanl", m.hands_components_l, m.hands_mean_l);
  hand("hands_componentsr", "hands_meanr", m.hands_components_r, m.hands_mean_r);

  finalize(m);
  check_body_scale(m, npz.string());
  return m;
}

void check_body_scale(const BodyModel& m, const std::string& source) {
  if (m.v_template.rows() == 0) return;
  const Eigen::RowVector3d extent =
      m.v_template.colwise().maxCoeff() - m.v_template.colwise().minCoeff();
  const double height = extent.maxCoeff();
  constexpr double kMin = 0.5, kMax = 2.5;
  if (!(height >= kMin && height <= kMax)) {
    char buf[320];
    std::snprintf(buf, sizeof buf,
                  "the rest body (v_template) is %.4g units tall, expected a human of %.1f-%.1f "
                  "m%s",
                  height, kMin, kMax,
                  height > 100    ? ": the model looks like it is in millimetres"
                  : height > kMax ? ": the model looks like it is in centimetres"
                                  : "");
    throw InputError(source, "array v_template", buf);
  }
}

void save_body_model(const std::filesystem::path& npz, const BodyModel& m, bool compress) {
  const std::int64_t V = m.num_vertices(), J = m.num_joints();
  std::map<std::string, io::NpyArray> out;
  {
    std::vector<double> v(m.v_template.data(), m.v_template.data() + 3 * V);
    out["v_template"] = io::make_npy(std::span<const double>(v), {V, 3});
  }
  {
    std::vector<std::int32_t> f;
    for (const auto& t : m.faces)
      for (auto i : t) f.push_back(static_cast<std::int32_t>(i));
    out["f"] = io::make_npy(std::span<const std::int32_t>(f),
                            {static_cast<std::int64_t>(m.faces.size()), 3});
  }
  {
    const Eigen::MatrixXd dense = Eigen::MatrixXd(m.J_regressor);
    std::vector<double> jr(static_cast<std::size_t>(J * V));
    for (std::int64_t j = 0; j < J; ++j)
      for (std::int64_t v = 0; v < V; ++v) jr[static_cast<std::size_t>(j * V + v)] = dense(j, v);
    out["J_regressor"] = io::make_npy(std::span<const double>(jr), {J, V});
  }
  {
    std::vector<double> w(m.weights.data(), m.weights.data() + V * J);
    out["weights"] = io::make_npy(std::span<const double>(w), {V, J});
  }
  {
    std::vector<std::int64_t> kt(static_cast<std::size_t>(2 * J));
    for (std::int64_t j = 0; j < J; ++j) {
      kt[static_cast<std::size_t>(j)] = m.parents[static_cast<std::size_t>(j)];
      kt[static_cast<std::size_t>(J + j)] = j;
    }
    out["kintree_table"] = io::make_npy(std::span<const std::int64_t>(kt), {2, J});
  }
  const auto blend = [&](const RowMatXd& a, const char* key) {
    if (a.size() == 0) return;
    std::vector<double> v(a.data(), a.data() + a.size());
    out[key] = io::make_npy(std::span<const double>(v), {V, 3, a.cols()});
  };
  blend(m.shapedirs, "shapedirs");
  blend(m.posedirs, "posedirs");
  const auto hand = [&](const Eigen::MatrixXd& c, const Eigen::VectorXd& mu, const char* ck,
                        const char* mk) {
    if (c.size() == 0) return;
    std::vector<double> v;
    for (Eigen::Index i = 0; i < c.rows(); ++i)
      for (Eigen::Index k = 0; k < c.cols(); ++k) v.push_back(c(i, k));
    out[ck] = io::make_npy(std::span<const double>(v), {c.rows(), c.cols()});
    std::vector<double> mv(mu.data(), mu.data() + mu.size());
    out[mk] = io::make_npy(std::span<const double>(mv), {mu.size()});
  };
  hand(m.hands_components_l, m.hands_mean_l, "hands_componentsl", "hands_meanl");
  hand(m.hands_components_r, m.hands_mean_r, "hands_componentsr", "hands_meanr");
  io::write_npz(npz, out, compress);
}

}  // namespace mogras::body

#include "mogras/dataset/predictions.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <optional>

#include "mogras/io/h5/attribute.hpp"
#include "mogras/io/h5/dataset.hpp"
#include "mogras/io/h5/error.hpp"
#include "mogras/io/h5/file.hpp"
#include "mogras/io/h5/read.hpp"
#include "mogras/io/h5/write.hpp"

namespace mogras::dataset {

namespace h5 = io::h5;

namespace {

/// The pose columns: name, values per row, first value in the kGraspParams row.
struct Column {
  const char* name;
  int width;
  int first;
};
constexpr Column kColumns[] = {{"transl", 3, 0},
                               {"global_orient", 3, 3},
                               {"body_pose", 63, 6},
                               {"left_hand_pose", 45, 69},
                               {"right_hand_pose", 45, 114}};

Vec3d vec3(const double* p) {
  return Vec3d(p[0], p[1], p[2]);
}

std::string shape_text(const std::vector<std::int64_t>& dims) {
  std::string s = "(";
  for (std::size_t i = 0; i < dims.size(); ++i) s += (i ? ", " : "") + std::to_string(dims[i]);
  return s + (dims.size() == 1 ? ",)" : ")");
}

/// Reads method `m` of `group` into p; PredictionsError for missing or misshapen columns.
void read_method(const h5::Group& group, const std::string& m, const std::string& where,
                 std::int64_t max_rows, MethodPredictions& p) {
  if (!group.has_group(m)) throw PredictionsError(where + ": not a group");
  const auto g = group.open_group(m);
  if (h5::has_attribute(g, "description"))
    p.description = h5::read_string_attribute(g, "description");
  if (!g.has_dataset("sequence_row")) throw PredictionsError(where + ": no sequence_row dataset");
  const auto rows = g.open_dataset("sequence_row");
  if (rows.dims().size() != 1) throw PredictionsError(where + ": sequence_row must be 1-D (K)");
  const std::int64_t k = rows.dims()[0];
  if (k > max_rows)
    throw PredictionsError(where + ": " + std::to_string(k) + " rows, more than the " +
                           std::to_string(max_rows) + " samples of the dataset");
  for (const Column& c : kColumns) {
    if (!g.has_dataset(c.name))
      throw PredictionsError(where + ": no " + c.name + " dataset (K x " + std::to_string(c.width) +
                             ")");
    const auto dims = g.open_dataset(c.name).dims();
    if (dims.size() != 2 || dims[0] != k || dims[1] != c.width)
      throw PredictionsError(where + ": " + c.name + " has shape " + shape_text(dims) +
                             ", expected (" + std::to_string(k) + ", " + std::to_string(c.width) +
                             ")");
  }
  int num_betas = 0;
  if (g.has_dataset("betas")) {
    const auto dims = g.open_dataset("betas").dims();
    if (dims.size() != 2 || dims[0] != k || dims[1] < 1 || dims[1] > 400)
      throw PredictionsError(where + ": betas has shape " + shape_text(dims) + ", expected (" +
                             std::to_string(k) + ", B) with 1 <= B <= 400");
    num_betas = static_cast<int>(dims[1]);
  }
  p.sequence_row = h5::read_rows<std::int64_t>(rows, 0, k);
  p.params.assign(static_cast<std::size_t>(k) * kGraspParams, 0.0);
  for (const Column& c : kColumns) {
    const auto v = h5::read_rows<double>(g.open_dataset(c.name), 0, k);
    for (std::int64_t r = 0; r < k; ++r)
      for (int j = 0; j < c.width; ++j)
        p.params[static_cast<std::size_t>(r * kGraspParams + c.first + j)] =
            v[static_cast<std::size_t>(r * c.width + j)];
  }
  if (num_betas > 0) {
    p.num_betas = num_betas;
    p.betas = h5::read_rows<double>(g.open_dataset("betas"), 0, k);
  }
}

}  // namespace

body::BodyPose MethodPredictions::pose(std::size_t k,
                                       const std::vector<double>& default_betas) const {
  const double* p = params.data() + kGraspParams * k;
  body::BodyPose b;
  b.transl = vec3(p);
  b.global_orient = vec3(p + 3);
  for (std::size_t j = 0; j < b.body.size(); ++j) b.body[j] = vec3(p + 6 + 3 * j);
  for (std::size_t j = 0; j < b.left_hand.size(); ++j) {
    b.left_hand[j] = vec3(p + 69 + 3 * j);
    b.right_hand[j] = vec3(p + 114 + 3 * j);
  }
  if (num_betas > 0)
    b.betas.assign(betas.begin() + static_cast<std::ptrdiff_t>(num_betas * k),
                   betas.begin() + static_cast<std::ptrdiff_t>(num_betas * (k + 1)));
  else
    b.betas = default_betas;
  return b;
}

void MethodPredictions::add(std::int64_t row, const body::BodyPose& b) {
  sequence_row.push_back(row);
  const auto put = [this](const Vec3d& v) { params.insert(params.end(), {v.x(), v.y(), v.z()}); };
  put(b.transl);
  put(b.global_orient);
  for (const auto& v : b.body) put(v);
  for (const auto& v : b.left_hand) put(v);
  for (const auto& v : b.right_hand) put(v);
}

std::string dataset_fingerprint(std::span<const double> object_position,
                                std::span<const double> object_yaw) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  const auto eat = [&h](std::span<const double> values) {
    for (double v : values) {
      std::uint64_t bits = 0;
      std::memcpy(&bits, &v, sizeof bits);
      for (int b = 0; b < 8; ++b) {  // little-endian byte order whatever the host's
        h ^= (bits >> (8 * b)) & 0xffu;
        h *= 0x100000001b3ull;
      }
    }
  };
  eat(object_position);
  eat(object_yaw);
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(h));
  return text;
}

std::vector<MethodPredictions> read_predictions(const std::filesystem::path& path,
                                                const std::string& fingerprint,
                                                std::int64_t max_rows) {
  const std::string name = path.string();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw PredictionsError(name + ": not a regular file (expected a predictions HDF5 file)");
  std::optional<h5::File> file;
  try {
    file.emplace(h5::File::open_read(path));
  } catch (const h5::Error&) {
    throw PredictionsError(name + ": not an HDF5 file (or unreadable)");
  }
  const auto& root = file->root();
  std::vector<MethodPredictions> methods;
  try {
    if (!h5::has_attribute(root, "predictions_version") || !root.has_group("methods"))
      throw PredictionsError(name +
                             ": not a mogras predictions file (expected the root attribute "
                             "predictions_version and a /methods group; docs/evaluation.md)");
    const auto version = h5::read_attribute<std::int64_t>(root, "predictions_version");
    if (version != kPredictionsVersion)
      throw PredictionsError(name + ": predictions_version " + std::to_string(version) +
                             ", this mogras reads version " + std::to_string(kPredictionsVersion));
    if (!fingerprint.empty() && h5::has_attribute(root, "dataset_fingerprint")) {
      const std::string theirs = h5::read_string_attribute(root, "dataset_fingerprint");
      if (theirs != fingerprint)
        throw PredictionsError(name + ": predictions for another dataset (dataset_fingerprint " +
                               theirs + ", this dataset's is " + fingerprint + ")");
    }
    const auto group = root.open_group("methods");
    for (const std::string& m : group.children()) {
      MethodPredictions p;
      p.name = m;
      try {
        read_method(group, m, name + ": method " + m, max_rows, p);
      } catch (const PredictionsError& e) {
        p = MethodPredictions{};
        p.name = m;
        p.error = e.what();
      } catch (const h5::Error& e) {
        p = MethodPredictions{};
        p.name = m;
        p.error = name + ": method " + m + ": unreadable: " + e.what();
      }
      methods.push_back(std::move(p));
    }
  } catch (const h5::Error& e) {
    throw PredictionsError(name + ": unreadable predictions: " + e.what());
  }
  if (methods.empty()) throw PredictionsError(name + ": /methods holds no method");
  return methods;
}

void write_predictions(const std::filesystem::path& path,
                       const std::vector<MethodPredictions>& local, const std::string& fingerprint,
                       const parallel::Comm& comm) {
  auto file = h5::File::create_parallel(path, comm);
  const auto& root = file.root();
  h5::write_attribute(root, "predictions_version", kPredictionsVersion);
  h5::write_attribute(root, "dataset_fingerprint", fingerprint);
  h5::write_attribute(root, "description",
                      "mogras predictions: full-body grasps per method and sample; "
                      "docs/evaluation.md, Predictions file");
  const auto methods = root.create_group("methods");
  for (const MethodPredictions& p : local) {
    const auto g = methods.create_group(p.name);
    h5::write_attribute(g, "description", p.description);
    h5::DatasetOptions o;
    o.description = "row of the sample in the dataset's /sequences";
    h5::write_distributed(comm, g, "sequence_row", p.sequence_row, h5::one_dim, o);
    for (const Column& c : kColumns) {
      std::vector<double> v;
      v.reserve(p.size() * static_cast<std::size_t>(c.width));
      for (std::size_t r = 0; r < p.size(); ++r)
        for (int j = 0; j < c.width; ++j)
          v.push_back(p.params[r * kGraspParams + static_cast<std::size_t>(c.first + j)]);
      h5::DatasetOptions co;
      co.units = c.first == 0 ? "m" : "rad";
      co.description = std::string("SMPL-X ") + c.name;
      h5::write_distributed(comm, g, c.name, v, c.width, co);
    }
  }
}

}  // namespace mogras::dataset

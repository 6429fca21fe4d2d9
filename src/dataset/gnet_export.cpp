#include "mogras/dataset/gnet_export.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <optional>

#include "mogras/body/lbs.hpp"
#include "mogras/config/load.hpp"
#include "mogras/core/log.hpp"
#include "mogras/core/option_check.hpp"
#include "mogras/core/timer.hpp"
#include "mogras/core/version.hpp"
#include "mogras/dataset/body_stage.hpp"
#include "mogras/dataset/output_file.hpp"
#include "mogras/dataset/rank_errors.hpp"
#include "mogras/dataset/scene_catalog.hpp"
#include "mogras/dataset/scene_rebuild.hpp"
#include "mogras/dataset/sequence_table.hpp"
#include "mogras/dataset/stage_options.hpp"
#include "mogras/io/h5/attribute.hpp"
#include "mogras/io/h5/dataset.hpp"
#include "mogras/io/h5/error.hpp"
#include "mogras/io/h5/file.hpp"
#include "mogras/io/h5/read.hpp"
#include "mogras/io/h5/write.hpp"

namespace mogras::dataset {

namespace h5 = io::h5;

void validate(const ExportOptions& o) {
  OptionCheck check("export");
  check.at_least("min_hand_contacts", o.rule.min_hand_contacts, 0);
  check.at_least("min_fingertips", o.rule.min_fingertips, 0);
  check.require(o.rule.min_fingertips <= 5, "min_fingertips", o.rule.min_fingertips,
                "at most 5 (the fingers of a hand)");
  check.non_negative("max_hand_speed", o.rule.max_hand_speed, "m/s");
  check.in_closed("max_inside_fraction", o.rule.max_inside_fraction, 0.0, 1.0);
  check.positive("bev_size", o.crop.bev_size, "m");
  check.require(o.crop.bev_pixels >= 1 && o.crop.bev_pixels <= 4096, "bev_pixels",
                o.crop.bev_pixels, "1 .. 4096");
  check.positive("bev_top", o.crop.bev_top, "m");
  for (double e : o.crop.voxel_extent) check.positive("voxel_extent", e, "m");
  check.finite("voxel_z_min", o.crop.voxel_z_min);
  check.require(o.deflate >= 0 && o.deflate <= 9, "compression", o.deflate, "0 .. 9");
  check.require(o.split == "all" || o.split == "train" || o.split == "val" || o.split == "test",
                "split", o.split, "train, val, test or all");
}

HandContact right_hand_contact(std::span<const std::uint32_t> object_contacts,
                               const body::VertexGroups& groups) {
  constexpr int right = 1;  // body::Side::right
  auto touches = [&](const body::VertexList& group) {
    // Both sorted: a merge walk.
    std::size_t i = 0, j = 0, n = 0;
    while (i < object_contacts.size() && j < group.size()) {
      if (object_contacts[i] < group[j]) {
        ++i;
      } else if (group[j] < object_contacts[i]) {
        ++j;
      } else {
        ++n;
        ++i;
        ++j;
      }
    }
    return n;
  };
  HandContact c;
  c.hand_contacts = static_cast<int>(touches(groups.hand[right]));
  for (const auto& tip : groups.fingertips[right]) c.fingertips += touches(tip) > 0 ? 1 : 0;
  c.palm = touches(groups.palm[right]) > 0;
  return c;
}

bool stable_contact(const HandContact& c, const GraspFrameRule& rule) {
  return c.hand_contacts >= rule.min_hand_contacts &&
         (c.fingertips >= rule.min_fingertips || (rule.palm_counts && c.palm));
}

std::array<double, 2> bev_origin(double cx, double cy, const CropOptions& o) {
  return {cx - 0.5 * o.bev_size, cy - 0.5 * o.bev_size};
}

std::vector<float> bev_height_image(const geometry::RayCaster& obstacles, double cx, double cy,
                                    const CropOptions& o) {
  const int n = o.bev_pixels;
  const double s = o.bev_size / n;
  const auto [x0, y0] = bev_origin(cx, cy, o);
  std::vector<geometry::Ray> rays(static_cast<std::size_t>(n) * static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      geometry::Ray& r = rays[static_cast<std::size_t>(i) * static_cast<std::size_t>(n) +
                              static_cast<std::size_t>(j)];
      r.origin = Vec3d(x0 + (j + 0.5) * s, y0 + (i + 0.5) * s, o.bev_top);
      r.direction = -Vec3d::UnitZ();
      r.tnear = 0.0;
      r.tfar = o.bev_top;  // down to the floor plane z = 0
    }
  std::vector<float> image(rays.size(), 0.0f);
  if (obstacles.num_faces() == 0) return image;
  const auto hits = obstacles.intersect(rays);
  for (std::size_t k = 0; k < rays.size(); ++k)
    if (hits[k].hit) image[k] = static_cast<float>(std::max(0.0, o.bev_top - hits[k].t));
  return image;
}

std::array<int, 3> voxel_crop_dims(double h, const CropOptions& o) {
  std::array<int, 3> d{};
  for (int k = 0; k < 3; ++k)
    d[static_cast<std::size_t>(k)] =
        std::max(1, static_cast<int>(std::lround(o.voxel_extent[static_cast<std::size_t>(k)] / h)));
  return d;
}

VoxelCrop voxel_crop(const geometry::VoxelGrid& grid, const Vec3d& p, const CropOptions& o) {
  VoxelCrop c;
  const double h = grid.voxel_size();
  c.voxel_size = h;
  c.dims = voxel_crop_dims(h, o);
  const Vec3d g0 = grid.origin();
  c.first[0] = static_cast<int>(std::lround((p.x() - 0.5 * o.voxel_extent[0] - g0.x()) / h));
  c.first[1] = static_cast<int>(std::lround((p.y() - 0.5 * o.voxel_extent[1] - g0.y()) / h));
  c.first[2] = static_cast<int>(std::floor((o.voxel_z_min - g0.z()) / h + 1e-9));
  c.origin = g0 + h * Vec3d(c.first[0], c.first[1], c.first[2]);
  const int nx = c.dims[0], ny = c.dims[1], nz = c.dims[2];
  c.data.assign(
      static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny) * static_cast<std::size_t>(nz),
      0);
  const int gz = grid.nz();
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const int gi = c.first[0] + i, gj = c.first[1] + j;
      if (gi < 0 || gj < 0 || gi >= grid.nx() || gj >= grid.ny()) continue;
      // Column fill from the top of the grid: occupied at or above.
      bool filled = false;
      const int top_k = c.first[2] + nz - 1;
      for (int gk = gz - 1; gk > top_k && !filled; --gk) filled = grid.occupied(gi, gj, gk);
      for (int k = nz - 1; k >= 0; --k) {
        const int gk = c.first[2] + k;
        if (gk >= 0 && gk < gz) filled = filled || grid.occupied(gi, gj, gk);
        if (filled)
          c.data[static_cast<std::size_t>(i) +
                 static_cast<std::size_t>(nx) *
                     (static_cast<std::size_t>(j) +
                      static_cast<std::size_t>(ny) * static_cast<std::size_t>(k))] = 1;
      }
    }
  return c;
}

namespace {

constexpr std::int64_t kExportVersion = 1;

/// The columns of the input this export reads, whole (small) tables only.
struct Input {
  config::RunConfig cfg;
  std::string config_toml, mogras_version, mogras_commit, scene_source, body_model;
  std::int64_t schema_version = 0, sequences_version = 0, body_vertices = 0;
  SceneTable scenes;
  // /objects
  std::vector<std::string> object_id;
  SequenceTable seq;
  // /clips/betas of each sequence's clip (empty: the template shape, or a file without them)
  std::vector<std::vector<double>> seq_betas;
};

Input read_input(const std::filesystem::path& path) {
  const std::string name = path.string();
  const h5::File file = open_output_file(path);
  const auto& root = file.root();
  Input in;
  try {
    in.schema_version = h5::read_attribute<std::int64_t>(root, "schema_version");
    in.mogras_version = h5::read_string_attribute(root, "mogras_version");
    in.config_toml = h5::read_string_attribute(root, "config");
  } catch (const h5::Error& e) {
    throw NotOutputError(name + ": not a mogras output (bad root attributes: " + e.what() + ")");
  }
  for (const char* t : {"scenes", "objects", "sequences", "sequence_frames", "sequence_contacts"})
    if (!root.has_group(t))
      throw ExportError(name + ": no /" + std::string(t) +
                        " table: the export needs the sequences of a run with the approach and "
                        "sequence stages (docs/sequences.md)");
  try {
    in.mogras_commit = h5::read_string_attribute(root, "mogras_commit");
    in.scene_source = h5::read_string_attribute(root, "scene_source");
    in.body_model = h5::read_string_attribute(root, "body_model");
    in.body_vertices = h5::read_attribute<std::int64_t>(root, "body_vertices");
    const auto seq = root.open_group("sequences");
    in.sequences_version =
        h5::has_attribute(seq, "version") ? h5::read_attribute<std::int64_t>(seq, "version") : 0;
    in.scenes = read_scene_table(root);
    in.object_id = h5::read_strings(root.open_group("objects").open_dataset("id"));
    in.seq = read_sequence_table(root);
    const auto& clip = in.seq.clip;
    in.seq_betas.resize(in.seq.rows());
    if (root.has_dataset("clips/betas")) {
      const auto betas = h5::read_all<double>(root.open_dataset("clips/betas"));
      const auto b = static_cast<std::size_t>(betas.cols());
      for (std::size_t q = 0; q < clip.size() && q < in.seq_betas.size(); ++q)
        if (clip[q] >= 0 && clip[q] < betas.rows())
          in.seq_betas[q].assign(
              betas.values.begin() + static_cast<std::ptrdiff_t>(b * clip[q]),
              betas.values.begin() + static_cast<std::ptrdiff_t>(b * (clip[q] + 1)));
    }
  } catch (const h5::Error& e) {
    throw ExportError(name + ": unreadable mogras output: " + e.what());
  }
  const std::size_t n = in.scenes.rows();
  if (const std::string bad = in.scenes.short_column(); !bad.empty())
    throw ExportError(name + ": " + bad + " (a damaged file)");
  const std::size_t s = in.seq.rows();
  if (const std::string bad = in.seq.short_column(); !bad.empty())
    throw ExportError(name + ": " + bad + " (a damaged file)");
  for (std::size_t q = 0; q < s; ++q)
    if (in.seq.scene_row[q] < 0 || in.seq.scene_row[q] >= static_cast<std::int64_t>(n) ||
        (in.seq.kept[q] == 1 &&
         (in.seq.object[q] < 0 ||
          in.seq.object[q] >= static_cast<std::int64_t>(in.object_id.size()))))
      throw ExportError(name + ": /sequences row " + std::to_string(q) +
                        " refers to a scene or object that does not exist");
  in.cfg = config::parse_config(in.config_toml, name + ":/config");
  return in;
}

constexpr int kPoseValues = 3 + 3 + 63 + 45 + 45;

/// This rank's rows of /sequence_frames and /sequence_contacts.
struct FrameBlock {
  std::int64_t first = 0, first_contact = 0;
  std::vector<double> transl, orient, body, left, right;
  std::vector<std::int64_t> segment, contact_first, num_object;
  std::vector<std::int64_t> vertex;
  std::vector<std::uint32_t> contacts(std::int64_t row) const {
    const std::size_t k = static_cast<std::size_t>(row - first);
    const auto lo = static_cast<std::size_t>(contact_first[k] - first_contact);
    std::vector<std::uint32_t> v;
    for (std::int64_t i = 0; i < num_object[k]; ++i)
      v.push_back(static_cast<std::uint32_t>(vertex[lo + static_cast<std::size_t>(i)]));
    return v;
  }
  body::BodyPose pose(std::int64_t row) const {
    const std::size_t k = static_cast<std::size_t>(row - first);
    body::BodyPose p;
    p.transl = Vec3d(transl[3 * k], transl[3 * k + 1], transl[3 * k + 2]);
    p.global_orient = Vec3d(orient[3 * k], orient[3 * k + 1], orient[3 * k + 2]);
    for (std::size_t j = 0; j < 21; ++j)
      p.body[j] = Vec3d(body[63 * k + 3 * j], body[63 * k + 3 * j + 1], body[63 * k + 3 * j + 2]);
    for (std::size_t j = 0; j < 15; ++j) {
      p.left_hand[j] =
          Vec3d(left[45 * k + 3 * j], left[45 * k + 3 * j + 1], left[45 * k + 3 * j + 2]);
      p.right_hand[j] =
          Vec3d(right[45 * k + 3 * j], right[45 * k + 3 * j + 1], right[45 * k + 3 * j + 2]);
    }
    return p;
  }
  std::vector<double> params(std::int64_t row) const {
    const std::size_t k = static_cast<std::size_t>(row - first);
    std::vector<double> v;
    v.insert(v.end(), transl.begin() + 3 * k, transl.begin() + 3 * k + 3);
    v.insert(v.end(), orient.begin() + 3 * k, orient.begin() + 3 * k + 3);
    v.insert(v.end(), body.begin() + 63 * k, body.begin() + 63 * k + 63);
    v.insert(v.end(), left.begin() + 45 * k, left.begin() + 45 * k + 45);
    v.insert(v.end(), right.begin() + 45 * k, right.begin() + 45 * k + 45);
    return v;
  }
};

FrameBlock read_frames(const std::filesystem::path& path, std::int64_t lo, std::int64_t hi) {
  FrameBlock b;
  b.first = lo;
  if (hi <= lo) return b;
  auto file = h5::File::open_read(path);
  const auto fr = file.root().open_group("sequence_frames");
  const std::int64_t n = hi - lo;
  b.transl = h5::read_rows<double>(fr.open_dataset("transl"), lo, n);
  b.orient = h5::read_rows<double>(fr.open_dataset("global_orient"), lo, n);
  b.body = h5::read_rows<double>(fr.open_dataset("body_pose"), lo, n);
  b.left = h5::read_rows<double>(fr.open_dataset("left_hand_pose"), lo, n);
  b.right = h5::read_rows<double>(fr.open_dataset("right_hand_pose"), lo, n);
  b.segment = h5::read_rows<std::int64_t>(fr.open_dataset("segment"), lo, n);
  b.contact_first = h5::read_rows<std::int64_t>(fr.open_dataset("first_contact"), lo, n);
  b.num_object = h5::read_rows<std::int64_t>(fr.open_dataset("num_object_contacts"), lo, n);
  const auto num_floor = h5::read_rows<std::int64_t>(fr.open_dataset("num_floor_contacts"), lo, n);
  b.first_contact = b.contact_first.front();
  const std::int64_t end = b.contact_first.back() + b.num_object.back() + num_floor.back();
  b.vertex = h5::read_rows<std::int64_t>(
      file.root().open_group("sequence_contacts").open_dataset("vertex"), b.first_contact,
      end - b.first_contact);
  return b;
}

/// One exported frame.
struct FrameRow {
  std::int64_t sequence_row = 0, frame = 0, frame_row = 0, segment = 0, scene_row = 0;
  std::int64_t scene_index = 0, split = 0, object = 0, crop = 0;
  std::vector<double> params;  // kPoseValues
  std::vector<double> betas;   // the body model's count (zeros: the template shape)
  double object_yaw = 0, hand_speed = 0, inside_fraction = 0;
  std::array<double, 3> object_position{};
  std::int32_t hand_contacts = 0, fingertips = 0;
  std::int8_t palm = 0;
};

/// One crop (per sequence with an exported frame).
struct CropRow {
  std::int64_t sequence_row = 0, scene_row = 0;
  std::array<double, 2> bev_origin{};
  std::array<double, 3> voxel_origin{};
  std::array<std::int64_t, 3> voxel_first{};
  std::vector<float> bev;
  std::vector<std::uint8_t> voxels;
};

struct LocalResult {
  std::vector<FrameRow> frames;
  std::vector<CropRow> crops;
  std::int64_t frames_seen = 0;
  std::array<std::int64_t, 4> rejected{0, 0, 0, 0};
  std::int64_t scenes = 0;
  double scene_seconds = 0;
};

std::vector<Vec3f> as_points(const body::RowMatX3d& v) {
  std::vector<Vec3f> p(static_cast<std::size_t>(v.rows()));
  for (Eigen::Index i = 0; i < v.rows(); ++i)
    p[static_cast<std::size_t>(i)] = v.row(i).cast<float>();
  return p;
}

void process_sequence(const Input& in, std::size_t q, const FrameBlock& fb, const RebuiltScene& rs,
                      const geometry::RayCaster& obstacles, const body::BodyModel& model,
                      const body::VertexGroups& groups, const ExportOptions& opt,
                      LocalResult& out) {
  const auto& rule = opt.rule;
  const std::int64_t lo = in.seq.first_frame[q], n = in.seq.num_frames[q];
  const double fps = in.seq.fps[q];
  const auto& hand = groups.hand[1];
  const auto pose = [&](std::int64_t row) {  // with the shape of the sequence's clip
    body::BodyPose p = fb.pose(row);
    p.betas = in.seq_betas[q];
    return p;
  };
  std::map<std::int64_t, body::RowMatX3d> hand_at;  // posed right-hand vertices by frame
  auto hand_vertices = [&](std::int64_t f) -> const body::RowMatX3d& {
    auto it = hand_at.find(f);
    if (it == hand_at.end())
      it = hand_at.emplace(f, body::pose_vertices(model, pose(lo + f), hand)).first;
    return it->second;
  };
  auto speed = [&](std::int64_t a, std::int64_t b) {
    const auto& va = hand_vertices(a);
    const auto& vb = hand_vertices(b);
    return (vb - va).rowwise().norm().maxCoeff() * fps;
  };
  std::vector<double> last_exported, last_posed;
  double last_inside = 0;
  const std::size_t crop_index = out.crops.size();
  bool any = false;
  for (std::int64_t f = 0; f < n; ++f) {
    ++out.frames_seen;
    const std::int64_t row = lo + f;
    const HandContact hc = right_hand_contact(fb.contacts(row), groups);
    if (!stable_contact(hc, rule)) {
      ++out.rejected[0];
      continue;
    }
    const std::int64_t segment = fb.segment[static_cast<std::size_t>(row - fb.first)];
    double hand_speed = std::numeric_limits<double>::quiet_NaN();
    if (f > 0 && f + 1 < n) hand_speed = std::max(speed(f - 1, f), speed(f, f + 1));
    const bool held = segment == 2 || (f > 0 && f + 1 < n && hand_speed <= rule.max_hand_speed);
    if (!held) {
      ++out.rejected[1];
      continue;
    }
    std::vector<double> params = fb.params(row);
    double inside = last_inside;
    if (params != last_posed) {
      const auto v = body::pose_vertices(model, pose(row));
      const auto pts = as_points(v);
      inside = static_cast<double>(rs.fields.occupancy.count_occupied(pts)) /
               static_cast<double>(pts.size());
      last_posed = params;
      last_inside = inside;
    }
    if (inside > rule.max_inside_fraction) {
      ++out.rejected[2];
      continue;
    }
    if (rule.distinct_poses && params == last_exported) {
      ++out.rejected[3];
      continue;
    }
    FrameRow fr;
    fr.sequence_row = static_cast<std::int64_t>(q);
    fr.frame = f;
    fr.frame_row = row;
    fr.segment = segment;
    fr.scene_row = in.seq.scene_row[q];
    fr.scene_index = in.scenes.index[static_cast<std::size_t>(fr.scene_row)];
    fr.split = in.scenes.split[static_cast<std::size_t>(fr.scene_row)];
    fr.object = in.seq.object[q];
    fr.crop = static_cast<std::int64_t>(crop_index);
    fr.params = params;
    fr.betas.assign(static_cast<std::size_t>(model.num_betas()), 0.0);
    std::copy_n(in.seq_betas[q].begin(), std::min(in.seq_betas[q].size(), fr.betas.size()),
                fr.betas.begin());
    fr.object_yaw = in.seq.object_yaw[q];
    for (std::size_t k = 0; k < 3; ++k) fr.object_position[k] = in.seq.object_position[3 * q + k];
    fr.hand_speed = hand_speed;
    fr.inside_fraction = inside;
    fr.hand_contacts = hc.hand_contacts;
    fr.fingertips = hc.fingertips;
    fr.palm = hc.palm ? 1 : 0;
    out.frames.push_back(std::move(fr));
    last_exported = std::move(params);
    any = true;
  }
  if (!any) return;
  CropRow c;
  c.sequence_row = static_cast<std::int64_t>(q);
  c.scene_row = in.seq.scene_row[q];
  const Vec3d p(in.seq.object_position[3 * q], in.seq.object_position[3 * q + 1],
                in.seq.object_position[3 * q + 2]);
  c.bev = bev_height_image(obstacles, p.x(), p.y(), opt.crop);
  c.bev_origin = bev_origin(p.x(), p.y(), opt.crop);
  VoxelCrop vc = voxel_crop(rs.fields.occupancy, p, opt.crop);
  for (int k = 0; k < 3; ++k) {
    c.voxel_origin[static_cast<std::size_t>(k)] = vc.origin[k];
    c.voxel_first[static_cast<std::size_t>(k)] = vc.first[static_cast<std::size_t>(k)];
  }
  c.voxels = std::move(vc.data);
  out.crops.push_back(std::move(c));
}

std::string rule_text(const GraspFrameRule& r) {
  return "right-hand object-contact vertices >= " + std::to_string(r.min_hand_contacts) +
         " and (touching right fingertips >= " + std::to_string(r.min_fingertips) +
         (r.palm_counts ? " or the right palm touching" : "") +
         "); grasp segment or right hand at most max_hand_speed to both neighbours; body "
         "vertices in occupied voxels / all <= max_inside_fraction" +
         (r.distinct_poses ? "; the held grasp's identical copies once" : "");
}

}  // namespace

ExportSummary export_grasp_frames(const std::filesystem::path& input,
                                  const std::filesystem::path& output, const ExportOptions& opt,
                                  const parallel::Comm& comm) {
  Stopwatch wall;
  validate(opt);
  std::int64_t exists = 0;
  if (comm.is_root()) exists = std::filesystem::exists(output) ? 1 : 0;
  comm.broadcast(exists);
  if (exists && !opt.overwrite)
    throw ConfigError(output.string() + ": export file exists (--overwrite replaces it)");

  // Every rank reads the small tables itself (the same file, the same errors).
  const Input in = read_input(input);
  const std::string file = input.string();
  const int split_filter = opt.split == "train"  ? 0
                           : opt.split == "val"  ? 1
                           : opt.split == "test" ? 2
                                                 : -1;

  // Candidate sequences (kept, in the chosen split), grouped by scene in scene order.
  std::vector<std::size_t> scene_rows;  // scenes with candidates, ascending
  std::map<std::size_t, std::vector<std::size_t>> by_scene;
  ExportSummary sum;
  for (std::size_t q = 0; q < in.seq.kept.size(); ++q) {
    if (in.seq.kept[q] != 1 || in.seq.num_frames[q] <= 0) continue;
    const auto row = static_cast<std::size_t>(in.seq.scene_row[q]);
    if (split_filter >= 0 && in.scenes.split[row] != split_filter) continue;
    if (by_scene.find(row) == by_scene.end()) scene_rows.push_back(row);
    by_scene[row].push_back(q);
    ++sum.candidate_sequences;
  }
  std::sort(scene_rows.begin(), scene_rows.end());
  if (sum.candidate_sequences == 0)
    throw ExportError(file + ": no kept sequence" +
                      (split_filter >= 0 ? " in split " + opt.split : std::string()) +
                      ": nothing to export");

  std::vector<double> cost;
  for (std::size_t row : scene_rows) {
    double c = 1;
    for (std::size_t q : by_scene[row]) c += static_cast<double>(in.seq.num_frames[q]);
    cost.push_back(c);
  }
  const auto owner = contiguous_blocks(cost, comm.size());

  const SceneCatalog cat = build_catalog_collective(in.cfg, comm);
  const body::BodyModel model = load_run_body(in.cfg, comm);
  if (static_cast<std::int64_t>(model.num_vertices()) != in.body_vertices)
    throw ExportError(file + ": the run's body model (" + in.body_model + ") now has " +
                      std::to_string(model.num_vertices()) + " vertices, the file says " +
                      std::to_string(in.body_vertices));
  const body::VertexGroups groups = body::make_vertex_groups(model);

  sum.setup_seconds = wall.seconds();
  LocalResult local;
  double frame_seconds = 0;
  std::string error;
  try {
    std::int64_t frame_lo = 0, frame_hi = 0;
    bool first = true;
    for (std::size_t k = 0; k < scene_rows.size(); ++k) {
      if (owner[k] != comm.rank()) continue;
      for (std::size_t q : by_scene[scene_rows[k]]) {
        const std::int64_t a = in.seq.first_frame[q], b = a + in.seq.num_frames[q];
        frame_lo = first ? a : std::min(frame_lo, a);
        frame_hi = first ? b : std::max(frame_hi, b);
        first = false;
      }
    }
    const FrameBlock fb = read_frames(input, frame_lo, frame_hi);
    for (std::size_t k = 0; k < scene_rows.size(); ++k) {
      if (owner[k] != comm.rank()) continue;
      const std::size_t row = scene_rows[k];
      const auto index = static_cast<std::size_t>(in.scenes.index[row]);
      if (index >= cat.scenes.size() || cat.scenes[index].id != in.scenes.id[row])
        throw ExportError(file + ": scene " + in.scenes.id[row] + " (catalogue index " +
                          std::to_string(index) +
                          ") is not in the catalogue the run's configuration gives now");
      Stopwatch t;
      log::SceneScope scope(in.scenes.id[row]);
      RebuiltScene rs;
      try {
        rs = rebuild_scene(
            in.cfg, cat.scenes[index], in.scenes.stored(row),
            file + ": scene " + in.scenes.id[row] + " (row " + std::to_string(row) + ")");
      } catch (const SceneRebuildError& e) {
        throw ExportError(e.what());
      }
      const geometry::RayCaster obstacles(obstacle_mesh(rs.scene, collision_options(in.cfg)),
                                          in.scenes.id[row] + " obstacles");
      local.scene_seconds += t.seconds();
      ++local.scenes;
      for (std::size_t q : by_scene[row]) {
        Stopwatch ft;
        process_sequence(in, q, fb, rs, obstacles, model, groups, opt, local);
        frame_seconds += ft.seconds();
      }
    }
  } catch (const std::exception& e) {
    error = e.what();
  }
  throw_if_any_rank_failed<ExportError>(comm, error, "export failed (rank 0 reports why)");

  // Totals (every rank the same).
  std::array<std::int64_t, 3> frames{0, 0, 0}, seqs{0, 0, 0};
  for (const auto& f : local.frames) ++frames[static_cast<std::size_t>(f.split)];
  for (const auto& c : local.crops)
    ++seqs[static_cast<std::size_t>(in.scenes.split[static_cast<std::size_t>(c.scene_row)])];
  for (int s = 0; s < 3; ++s) {
    sum.frames[static_cast<std::size_t>(s)] =
        comm.allreduce(frames[static_cast<std::size_t>(s)], parallel::Op::sum);
    sum.sequences[static_cast<std::size_t>(s)] =
        comm.allreduce(seqs[static_cast<std::size_t>(s)], parallel::Op::sum);
  }
  sum.frames_seen = comm.allreduce(local.frames_seen, parallel::Op::sum);
  for (int k = 0; k < 4; ++k)
    sum.rejected[static_cast<std::size_t>(k)] =
        comm.allreduce(local.rejected[static_cast<std::size_t>(k)], parallel::Op::sum);
  sum.scenes = comm.allreduce(local.scenes, parallel::Op::sum);
  sum.scene_seconds = comm.allreduce(local.scene_seconds, parallel::Op::max);
  sum.frame_seconds = comm.allreduce(frame_seconds, parallel::Op::max);
  const std::int64_t total = sum.frames[0] + sum.frames[1] + sum.frames[2];
  if (total == 0)
    throw ExportError(file + ": no frame of the " + std::to_string(sum.candidate_sequences) +
                      " kept sequences" +
                      (split_filter >= 0 ? " of split " + opt.split : std::string()) +
                      " meets the export conditions (" + rule_text(opt.rule) + ")");

  // Global crop rows: this rank's crops follow the lower ranks'.
  const std::int64_t crop_offset = comm.exscan(static_cast<std::int64_t>(local.crops.size()));
  for (auto& f : local.frames) f.crop += crop_offset;

  // Write (collective), under a temporary name.
  Stopwatch write_time;
  std::int64_t pid = comm.is_root() ? static_cast<std::int64_t>(::getpid()) : 0;
  comm.broadcast(pid);
  const std::string tmp = output.string() + ".tmp-" + std::to_string(pid);
  try {
    auto out = h5::File::create_parallel(tmp, comm);
    const auto& root = out.root();
    h5::write_attribute(root, "export_version", kExportVersion);
    h5::write_attribute(root, "description",
                        "mogras export for learned grasp models (GNet++ data): frames of kept "
                        "sequences with a stable right-hand grasp and no scene intersection; "
                        "docs/output-format.md, Export file");
    h5::write_attribute(root, "mogras_version", mogras::version());
    h5::write_attribute(root, "mogras_commit", mogras::git_commit());
    h5::write_attribute(root, "source_file", std::filesystem::absolute(input).string());
    h5::write_attribute(root, "source_schema_version", in.schema_version);
    h5::write_attribute(root, "source_sequences_version", in.sequences_version);
    h5::write_attribute(root, "source_mogras_version", in.mogras_version);
    h5::write_attribute(root, "source_mogras_commit", in.mogras_commit);
    h5::write_attribute(root, "source_config", in.config_toml);
    h5::write_attribute(root, "scene_source", in.scene_source);
    h5::write_attribute(root, "body_model", in.body_model);
    h5::write_attribute(root, "units", "metres, radians; +Z up; right-handed; floor at z = 0");
    h5::write_attribute(root, "split", opt.split);
    h5::write_attribute(root, "split_names", "train,val,test");
    h5::write_attribute(root, "frames_per_split",
                        std::vector<std::int64_t>(sum.frames.begin(), sum.frames.end()));
    h5::write_attribute(root, "sequences_per_split",
                        std::vector<std::int64_t>(sum.sequences.begin(), sum.sequences.end()));
    h5::write_attribute(root, "definition", rule_text(opt.rule));
    h5::write_attribute(root, "min_hand_contacts",
                        static_cast<std::int64_t>(opt.rule.min_hand_contacts));
    h5::write_attribute(root, "min_fingertips", static_cast<std::int64_t>(opt.rule.min_fingertips));
    h5::write_attribute(root, "palm_counts",
                        static_cast<std::int64_t>(opt.rule.palm_counts ? 1 : 0));
    h5::write_attribute(root, "max_hand_speed", opt.rule.max_hand_speed);
    h5::write_attribute(root, "max_inside_fraction", opt.rule.max_inside_fraction);
    h5::write_attribute(root, "distinct_poses",
                        static_cast<std::int64_t>(opt.rule.distinct_poses ? 1 : 0));
    h5::write_attribute(root, "object_contact_band", in.cfg.sequences.object_contact_band);
    h5::write_attribute(root, "column_fill",
                        static_cast<std::int64_t>(in.cfg.collision.column_fill ? 1 : 0));

    h5::DatasetOptions d;
    d.chunk_rows = 0;
    auto desc = [&](std::string units, std::string what) {
      h5::DatasetOptions o = d;
      o.units = std::move(units);
      o.description = std::move(what);
      return o;
    };
    {
      auto g = root.create_group("frames");
      h5::write_attribute(g, "description", "one row per exported frame, source order");
      auto col_i64 = [&](const h5::Group& grp, const char* name, auto get, std::string what) {
        std::vector<std::int64_t> v;
        for (const auto& f : local.frames) v.push_back(get(f));
        h5::write_distributed(comm, grp, name, v, h5::one_dim, desc("", std::move(what)));
      };
      col_i64(
          g, "sequence_row", [](const FrameRow& f) { return f.sequence_row; },
          "row of the sequence in the source's /sequences");
      col_i64(
          g, "frame", [](const FrameRow& f) { return f.frame; },
          "frame index within the sequence (0 = first)");
      col_i64(
          g, "frame_row", [](const FrameRow& f) { return f.frame_row; },
          "row of the frame in the source's /sequence_frames");
      col_i64(
          g, "scene_row", [](const FrameRow& f) { return f.scene_row; },
          "row of the scene in the source's /scenes");
      col_i64(
          g, "scene_index", [](const FrameRow& f) { return f.scene_index; },
          "catalogue index of the scene");
      col_i64(
          g, "object", [](const FrameRow& f) { return f.object; },
          "row of the object in the source's /objects");
      col_i64(
          g, "crop", [](const FrameRow& f) { return f.crop; },
          "row of the frame's BEV image and voxel crop in /crops");
      {
        std::vector<std::uint8_t> split, segment;
        std::vector<std::string> scene_id, object_id;
        std::vector<std::int32_t> contacts, tips;
        std::vector<std::int8_t> palm;
        std::vector<double> yaw, speed, inside, position, pose;
        for (const auto& f : local.frames) {
          split.push_back(static_cast<std::uint8_t>(f.split));
          segment.push_back(static_cast<std::uint8_t>(f.segment));
          scene_id.push_back(in.scenes.id[static_cast<std::size_t>(f.scene_row)]);
          object_id.push_back(in.object_id[static_cast<std::size_t>(f.object)]);
          contacts.push_back(f.hand_contacts);
          tips.push_back(f.fingertips);
          palm.push_back(f.palm);
          yaw.push_back(f.object_yaw);
          speed.push_back(f.hand_speed);
          inside.push_back(f.inside_fraction);
          position.insert(position.end(), f.object_position.begin(), f.object_position.end());
          // The object pose translate(position) Rz(yaw) as a row-major 4 x 4.
          const double c = std::cos(f.object_yaw), s = std::sin(f.object_yaw);
          const double m[16] = {c, -s, 0, f.object_position[0], s, c, 0, f.object_position[1],
                                0, 0,  1, f.object_position[2], 0, 0, 0, 1};
          pose.insert(pose.end(), m, m + 16);
        }
        h5::write_distributed(comm, g, "split", split, h5::one_dim,
                              desc("", "split of the scene: 0 train, 1 val, 2 test"));
        h5::write_distributed(comm, g, "segment", segment, h5::one_dim,
                              desc("", "segment of the frame: 0 walk, 1 infill, 2 grasp (held)"));
        h5::write_distributed_strings(comm, g, "scene_id", scene_id, desc("", "scene id"));
        h5::write_distributed_strings(comm, g, "object_id", object_id, desc("", "object id"));
        h5::write_distributed(comm, g, "hand_contacts", contacts, h5::one_dim,
                              desc("", "right-hand vertices in contact with the object"));
        h5::write_distributed(comm, g, "fingertips", tips, h5::one_dim,
                              desc("", "right fingertips touching the object (0..5)"));
        h5::write_distributed(comm, g, "palm", palm, h5::one_dim,
                              desc("", "1 if a right palm vertex touches the object"));
        h5::write_distributed(comm, g, "object_yaw", yaw, h5::one_dim,
                              desc("rad", "object rotation about +Z"));
        h5::write_distributed(comm, g, "object_position", position, 3,
                              desc("m", "object frame origin (centre of its base)"));
        h5::write_distributed_shaped(comm, g, "object_pose", pose, {4, 4},
                                     desc("m",
                                          "object pose translate(position) Rz(yaw), 4 x 4 "
                                          "(object frame to world)"));
        h5::write_distributed(comm, g, "hand_speed", speed, h5::one_dim,
                              desc("m/s",
                                   "fastest right-hand vertex to the previous and the next "
                                   "frame (NaN at the sequence's ends)"));
        h5::write_distributed(comm, g, "inside_fraction", inside, h5::one_dim,
                              desc("1", "fraction of body vertices in occupied voxels"));
        const struct {
          const char* name;
          std::size_t offset, count;
          const char* units;
          const char* what;
        } params[] = {
            {"transl", 0, 3, "m", "SMPL-X transl"},
            {"global_orient", 3, 3, "rad", "SMPL-X global_orient (axis-angle)"},
            {"body_pose", 6, 63, "rad", "SMPL-X body_pose, 21 joints x axis-angle"},
            {"left_hand_pose", 69, 45, "rad", "SMPL-X left_hand_pose (full axis-angle)"},
            {"right_hand_pose", 114, 45, "rad", "SMPL-X right_hand_pose (full axis-angle)"},
        };
        for (const auto& p : params) {
          std::vector<double> v;
          for (const auto& f : local.frames)
            v.insert(v.end(), f.params.begin() + static_cast<std::ptrdiff_t>(p.offset),
                     f.params.begin() + static_cast<std::ptrdiff_t>(p.offset + p.count));
          h5::write_distributed(comm, g, p.name, v, static_cast<std::int64_t>(p.count),
                                desc(p.units, p.what));
        }
        if (model.num_betas() > 0) {
          std::vector<double> v;
          for (const auto& f : local.frames) v.insert(v.end(), f.betas.begin(), f.betas.end());
          h5::write_distributed(comm, g, "betas", v, model.num_betas(),
                                desc("",
                                     "SMPL-X shape coefficients of the frame's body (the "
                                     "source's /clips/betas of its clip; zeros: the "
                                     "template shape)"));
        }
      }
    }
    {
      // The right-hand vertex groups the contact condition uses (body::VertexGroups).
      auto bg = root.create_group("body");
      h5::write_attribute(bg, "description",
                          "right-hand vertex groups of the run's body model used by the "
                          "contact condition (rank 0 writes them)");
      const bool r0 = comm.is_root();
      auto ids = [&](const body::VertexList& l) {
        std::vector<std::int32_t> v;
        if (r0)
          for (std::uint32_t x : l) v.push_back(static_cast<std::int32_t>(x));
        return v;
      };
      h5::write_distributed(comm, bg, "right_hand", ids(groups.hand[1]), h5::one_dim,
                            desc("", "body-model vertices of the right hand"));
      h5::write_distributed(comm, bg, "right_palm", ids(groups.palm[1]), h5::one_dim,
                            desc("", "body-model vertices of the right palm"));
      std::vector<std::int32_t> tip, finger;
      if (r0)
        for (std::size_t k = 0; k < 5; ++k)
          for (std::uint32_t x : groups.fingertips[1][k]) {
            tip.push_back(static_cast<std::int32_t>(x));
            finger.push_back(static_cast<std::int32_t>(k));
          }
      h5::write_distributed(comm, bg, "right_fingertip", tip, h5::one_dim,
                            desc("", "body-model vertices of the right fingertips"));
      h5::write_distributed(comm, bg, "right_fingertip_finger", finger, h5::one_dim,
                            desc("",
                                 "finger of each right_fingertip vertex: 0 index, 1 middle, "
                                 "2 pinky, 3 ring, 4 thumb"));
    }
    {
      auto cg = root.create_group("crops");
      h5::write_attribute(cg, "description",
                          "one row per sequence with an exported frame: the scene around the "
                          "object (frames/crop points here)");
      const double h = in.cfg.collision.voxel_size;
      const auto vd = voxel_crop_dims(h, opt.crop);
      h5::write_attribute(cg, "bev_size", opt.crop.bev_size);
      h5::write_attribute(cg, "bev_pixels", static_cast<std::int64_t>(opt.crop.bev_pixels));
      h5::write_attribute(cg, "bev_pixel_size", opt.crop.bev_size / opt.crop.bev_pixels);
      h5::write_attribute(cg, "bev_top", opt.crop.bev_top);
      h5::write_attribute(cg, "bev_axes",
                          "bev[c, i, j]: row i along +y, column j along +x; pixel centre = "
                          "bev_origin[c] + bev_pixel_size * (j + 0.5, i + 0.5)");
      h5::write_attribute(cg, "voxel_size", h);
      h5::write_attribute(
          cg, "voxel_extent",
          std::vector<double>(opt.crop.voxel_extent.begin(), opt.crop.voxel_extent.end()));
      h5::write_attribute(cg, "voxel_z_min", opt.crop.voxel_z_min);
      h5::write_attribute(cg, "voxel_dims", std::vector<std::int64_t>{vd[2], vd[1], vd[0]});
      h5::write_attribute(cg, "voxel_axes",
                          "voxels[c, k, j, i]: k along +z, j along +y, i along +x; voxel (i, j, k) "
                          "is the box voxel_origin[c] + voxel_size * ([i, i+1] x [j, j+1] x [k, "
                          "k+1])");
      {
        std::vector<std::int64_t> seq, scene, first;
        std::vector<double> bo, vo;
        std::vector<float> bev;
        std::vector<std::uint8_t> vox;
        for (const auto& c : local.crops) {
          seq.push_back(c.sequence_row);
          scene.push_back(c.scene_row);
          first.insert(first.end(), c.voxel_first.begin(), c.voxel_first.end());
          bo.insert(bo.end(), c.bev_origin.begin(), c.bev_origin.end());
          vo.insert(vo.end(), c.voxel_origin.begin(), c.voxel_origin.end());
          bev.insert(bev.end(), c.bev.begin(), c.bev.end());
          vox.insert(vox.end(), c.voxels.begin(), c.voxels.end());
        }
        h5::write_distributed(comm, cg, "sequence_row", seq, h5::one_dim,
                              desc("", "row of the sequence in the source's /sequences"));
        h5::write_distributed(comm, cg, "scene_row", scene, h5::one_dim,
                              desc("", "row of the scene in the source's /scenes"));
        h5::write_distributed(comm, cg, "bev_origin", bo, 2,
                              desc("m", "x, y of the BEV image's min corner"));
        h5::write_distributed(comm, cg, "voxel_origin", vo, 3,
                              desc("m", "min corner of the voxel crop (a node of the scene grid)"));
        h5::write_distributed(comm, cg, "voxel_first", first, 3,
                              desc("", "scene-grid index (i, j, k) of crop voxel (0, 0, 0)"));
        h5::DatasetOptions z = desc("m",
                                    "BEV height image: highest obstacle surface above the "
                                    "floor per pixel, 0 where none");
        z.deflate = opt.deflate;
        z.chunk_rows = 16;
        const std::int64_t np = opt.crop.bev_pixels;
        h5::write_distributed_shaped(comm, cg, "bev", bev, {np, np}, z);
        h5::DatasetOptions zv = desc("",
                                     "occupied voxels around the object, column-filled: 1 "
                                     "occupied, 0 free");
        zv.deflate = opt.deflate;
        zv.chunk_rows = 1;
        h5::write_distributed_shaped(comm, cg, "voxels", vox, {vd[2], vd[1], vd[0]}, zv);
      }
    }
    out.close();
  } catch (...) {
    if (comm.is_root()) std::filesystem::remove(tmp);
    throw;
  }
  comm.barrier();
  if (comm.is_root()) std::filesystem::rename(tmp, output);
  comm.barrier();
  sum.write_seconds = write_time.seconds();
  sum.seconds = wall.seconds();
  return sum;
}

}  // namespace mogras::dataset

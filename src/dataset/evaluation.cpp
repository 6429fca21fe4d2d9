#include "mogras/dataset/evaluation.hpp"

#include "evaluation_tables.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>

#include "mogras/body/lbs.hpp"
#include "mogras/config/load.hpp"
#include "mogras/core/bytes.hpp"
#include "mogras/core/log.hpp"
#include "mogras/core/option_check.hpp"
#include "mogras/core/parallel_for.hpp"
#include "mogras/core/timer.hpp"
#include "mogras/dataset/body_stage.hpp"
#include "mogras/dataset/output_file.hpp"
#include "mogras/dataset/predictions.hpp"
#include "mogras/dataset/rank_errors.hpp"
#include "mogras/dataset/run_resources.hpp"
#include "mogras/dataset/scene_catalog.hpp"
#include "mogras/dataset/scene_rebuild.hpp"
#include "mogras/dataset/stage_options.hpp"
#include "mogras/eval/object_distances.hpp"
#include "mogras/io/h5/attribute.hpp"
#include "mogras/io/h5/dataset.hpp"
#include "mogras/io/h5/error.hpp"
#include "mogras/io/h5/file.hpp"
#include "mogras/io/h5/read.hpp"

namespace mogras::dataset {

namespace h5 = io::h5;

void validate(const EvaluateOptions& o) {
  OptionCheck check("evaluate");
  check.require(o.split == "all" || o.split == "train" || o.split == "val" || o.split == "test",
                "split", o.split, "train, val, test or all");
  check.require(o.self || !o.predictions.empty(), "method", "none",
                "--self or --predictions FILE (or both)");
  check.positive("max_root_distance", o.max_root_distance, "m");
  check.positive("max_rotation", o.max_rotation, "rad");
  check.positive("max_beta", o.max_beta);
  if (o.benchmark) validate(*o.benchmark);
}

namespace {

using h5::read_column;

}  // namespace

Tables read_tables(const std::filesystem::path& path) {
  const std::string name = path.string();
  const h5::File file =
      open_output_file(path, {"schema_version", "mogras_version", "config", "body_vertices"});
  const auto& root = file.root();
  for (const char* t :
       {"scenes", "objects", "sequences", "sequence_frames", "sequence_contacts", "grasps"})
    if (!root.has_group(t))
      throw EvaluationError(name + ": no /" + std::string(t) +
                            " table: the benchmark needs the samples of a run with the approach "
                            "and sequence stages (docs/sequences.md)");
  Tables t;
  std::string config_text;
  try {
    config_text = h5::read_string_attribute(root, "config");
    t.body_vertices = h5::read_attribute<std::int64_t>(root, "body_vertices");
    t.scenes = read_scene_table(root);
    t.object_id = h5::read_strings(root.open_group("objects").open_dataset("id"));
    t.seq = read_sequence_table(root);
    t.grasps = root.open_group("grasps").open_dataset("transl").rows();
  } catch (const h5::Error& e) {
    throw EvaluationError(name + ": unreadable mogras output: " + e.what());
  }
  const std::size_t n = t.scenes.rows(), s = t.seq.rows();
  if (const std::string bad = t.scenes.short_column(); !bad.empty())
    throw EvaluationError(name + ": " + bad + " (a damaged file)");
  if (const std::string bad = t.seq.short_column(); !bad.empty())
    throw EvaluationError(name + ": " + bad + " (a damaged file)");
  for (std::size_t q = 0; q < s; ++q) {
    if (t.seq.kept[q] != 1) continue;
    if (t.seq.scene_row[q] < 0 || t.seq.scene_row[q] >= static_cast<std::int64_t>(n) ||
        t.seq.object[q] < 0 || t.seq.object[q] >= static_cast<std::int64_t>(t.object_id.size()) ||
        t.seq.grasp_row[q] < 0 || t.seq.grasp_row[q] >= t.grasps || t.seq.num_frames[q] < 1 ||
        t.seq.first_frame[q] < 0)
      throw EvaluationError(name + ": /sequences row " + std::to_string(q) +
                            " refers to a scene, object, grasp or frames that do not exist");
  }
  t.cfg = config::parse_config(config_text, name + ":/config");
  return t;
}

void check_rebuilt_body(const Tables& t, const body::BodyModel& model, const std::string& file) {
  if (static_cast<std::int64_t>(model.num_vertices()) != t.body_vertices)
    throw EvaluationError(file + ": the run's body model now has " +
                          std::to_string(model.num_vertices()) + " vertices, the file says " +
                          std::to_string(t.body_vertices));
}

void check_rebuilt_object_count(const Tables& t, const RunResources& res, const std::string& file) {
  if (res.objects.size() != t.object_id.size())
    throw EvaluationError(file + ": the run's object library now has " +
                          std::to_string(res.objects.size()) + " objects, /objects has " +
                          std::to_string(t.object_id.size()));
}

std::vector<std::size_t> split_samples(const Tables& t, const std::string& split) {
  const int code = split == "train" ? 0 : split == "val" ? 1 : split == "test" ? 2 : -1;
  std::vector<std::size_t> samples;
  for (std::size_t q = 0; q < t.seq.kept.size(); ++q)
    if (t.seq.kept[q] == 1 &&
        (code < 0 || t.scenes.split[static_cast<std::size_t>(t.seq.scene_row[q])] == code))
      samples.push_back(q);
  return samples;
}

namespace {

eval::BenchmarkOptions dataset_benchmark_options(const config::RunConfig& cfg) {
  eval::BenchmarkOptions o;
  o.object_contact_band = cfg.sequences.object_contact_band;
  o.floor_contact_band = cfg.sequences.floor_contact_band;
  const auto g = synthesis_options(cfg);
  o.contact_distance = g.metrics.contact_distance;
  o.limits.max_scene_penetration = g.limits.max_scene_penetration;
  o.limits.max_floor_penetration = g.limits.max_floor_penetration;
  o.limits.max_floor_depth = g.limits.max_floor_depth;
  o.limits.max_feet_height = g.limits.max_feet_height;
  o.limits.min_fingertips = g.limits.min_fingertips;
  o.limits.require_palm = g.limits.require_palm;
  o.limits.max_hand_depth = g.limits.max_hand_depth;
  return o;
}

/// The dataset's own grasps of the samples, as a method.
MethodPredictions own_grasps(const std::filesystem::path& path, const Tables& t,
                             const std::vector<std::size_t>& samples) {
  MethodPredictions m;
  m.name = "dataset";
  m.description = "the dataset's own grasps (/grasps of each sample)";
  auto file = h5::File::open_read(path);
  const auto g = file.root().open_group("grasps");
  const auto transl = read_column<double>(g, "transl"),
             orient = read_column<double>(g, "global_orient"),
             body = read_column<double>(g, "body_pose"),
             left = read_column<double>(g, "left_hand_pose"),
             right = read_column<double>(g, "right_hand_pose");
  const auto G = static_cast<std::size_t>(t.grasps);
  if (transl.size() != 3 * G || orient.size() != 3 * G || body.size() != 63 * G ||
      left.size() != 45 * G || right.size() != 45 * G)
    throw EvaluationError(path.string() + ": /grasps pose columns of unequal length");
  for (std::size_t q : samples) {
    const auto r = static_cast<std::size_t>(t.seq.grasp_row[q]);
    m.sequence_row.push_back(static_cast<std::int64_t>(q));
    m.params.insert(m.params.end(), transl.begin() + 3 * r, transl.begin() + 3 * r + 3);
    m.params.insert(m.params.end(), orient.begin() + 3 * r, orient.begin() + 3 * r + 3);
    m.params.insert(m.params.end(), body.begin() + 63 * r, body.begin() + 63 * r + 63);
    m.params.insert(m.params.end(), left.begin() + 45 * r, left.begin() + 45 * r + 45);
    m.params.insert(m.params.end(), right.begin() + 45 * r, right.begin() + 45 * r + 45);
  }
  return m;
}

/// Why grasp k of `m` for sample q cannot be scored ("" if it can).
std::string implausible(const MethodPredictions& m, std::size_t k, const Tables& t, std::size_t q,
                        const EvaluateOptions& o) {
  static const char* names[] = {"transl", "global_orient", "body_pose", "left_hand_pose",
                                "right_hand_pose"};
  static const int first[] = {0, 3, 6, 69, 114, kGraspParams};
  const double* p = m.params.data() + static_cast<std::size_t>(kGraspParams) * k;
  for (int c = 0; c < 5; ++c)
    for (int j = first[c]; j < first[c + 1]; ++j)
      if (!std::isfinite(p[j])) return std::string("non-finite value in ") + names[c];
  for (int j = 3; j < kGraspParams; j += 3) {
    const double angle = Vec3d(p[j], p[j + 1], p[j + 2]).norm();
    if (angle > o.max_rotation) {
      char text[160];
      std::snprintf(text, sizeof text, "a joint rotation of %.3g rad (at most %.3g)", angle,
                    o.max_rotation);
      return text;
    }
  }
  const Vec3d object(t.seq.object_position[3 * q], t.seq.object_position[3 * q + 1],
                     t.seq.object_position[3 * q + 2]);
  const double d = (Vec3d(p[0], p[1], p[2]) - object).norm();
  if (d > o.max_root_distance) {
    char text[160];
    std::snprintf(text, sizeof text, "the root is %.3g m from the object (at most %.3g m)", d,
                  o.max_root_distance);
    return text;
  }
  for (int j = 0; j < m.num_betas; ++j) {
    const double b =
        m.betas[static_cast<std::size_t>(m.num_betas) * k + static_cast<std::size_t>(j)];
    if (!std::isfinite(b) || std::abs(b) > o.max_beta)
      return "shape coefficient " + std::to_string(j) + " = " + std::to_string(b) + " (at most " +
             std::to_string(o.max_beta) + " in magnitude)";
  }
  return {};
}

/// One grasp to score.
struct Job {
  std::size_t method = 0, k = 0, sample = 0;  // sample: index into the split's samples
};

void put_contact(ByteWriter& w, const eval::ContactScores& c) {
  w.put<std::uint64_t>(c.true_positives);
  w.put<std::uint64_t>(c.predicted);
  w.put<std::uint64_t>(c.truth);
  w.put(c.precision);
  w.put(c.recall);
  w.put(c.f1);
}
eval::ContactScores get_contact(ByteReader& r) {
  eval::ContactScores c;
  c.true_positives = r.get<std::uint64_t>();
  c.predicted = r.get<std::uint64_t>();
  c.truth = r.get<std::uint64_t>();
  c.precision = r.get<double>();
  c.recall = r.get<double>();
  c.f1 = r.get<double>();
  return c;
}
void put_score(ByteWriter& w, const eval::SampleScore& s) {
  const auto& p = s.scene;
  w.put<std::uint64_t>(p.vertices);
  for (int k = 0; k < eval::kGridOffsets; ++k) {
    w.put<std::uint64_t>(p.offset_inside[static_cast<std::size_t>(k)]);
    w.put(p.offset_fraction[static_cast<std::size_t>(k)]);
  }
  for (double v : {p.offset_mean, p.offset_worst, p.fine_fraction, p.exact_fraction,
                   p.exact_max_depth, p.exact_mean_depth, s.floor_penetration,
                   s.surface_penetration, s.surface_depth, s.hand_sdf_mean, s.hand_inside_fraction,
                   s.hand_mean_depth, s.hand_max_depth, s.feet_height, s.floating})
    w.put(v);
  w.put<std::uint64_t>(p.fine_inside);
  w.put<std::uint64_t>(p.exact_inside);
  w.put<std::int32_t>(s.fingertips);
  w.put<std::uint8_t>(s.palm ? 1 : 0);
  put_contact(w, s.object_contact);
  put_contact(w, s.floor_contact);
  w.put<std::uint32_t>(s.failed);
}
eval::SampleScore get_score(ByteReader& r) {
  eval::SampleScore s;
  auto& p = s.scene;
  p.vertices = r.get<std::uint64_t>();
  for (int k = 0; k < eval::kGridOffsets; ++k) {
    p.offset_inside[static_cast<std::size_t>(k)] = r.get<std::uint64_t>();
    p.offset_fraction[static_cast<std::size_t>(k)] = r.get<double>();
  }
  for (double* v :
       {&p.offset_mean, &p.offset_worst, &p.fine_fraction, &p.exact_fraction, &p.exact_max_depth,
        &p.exact_mean_depth, &s.floor_penetration, &s.surface_penetration, &s.surface_depth,
        &s.hand_sdf_mean, &s.hand_inside_fraction, &s.hand_mean_depth, &s.hand_max_depth,
        &s.feet_height, &s.floating})
    *v = r.get<double>();
  p.fine_inside = r.get<std::uint64_t>();
  p.exact_inside = r.get<std::uint64_t>();
  s.fingertips = r.get<std::int32_t>();
  s.palm = r.get<std::uint8_t>() != 0;
  s.object_contact = get_contact(r);
  s.floor_contact = get_contact(r);
  s.failed = r.get<std::uint32_t>();
  return s;
}

/// The ground-truth labels of sample q: those of its last frame (the held grasp).
eval::SampleTruth read_truth(const h5::File& file, const Tables& t, std::size_t q) {
  const std::int64_t last = t.seq.first_frame[q] + t.seq.num_frames[q] - 1;
  const auto fr = file.root().open_group("sequence_frames");
  const auto first = h5::read_rows<std::int64_t>(fr.open_dataset("first_contact"), last, 1).at(0);
  const auto no =
      h5::read_rows<std::int64_t>(fr.open_dataset("num_object_contacts"), last, 1).at(0);
  const auto nf = h5::read_rows<std::int64_t>(fr.open_dataset("num_floor_contacts"), last, 1).at(0);
  if (first < 0 || no < 0 || nf < 0 || no + nf > 20'000'000)
    throw EvaluationError("/sequence_frames row " + std::to_string(last) + " has bad contact rows");
  const auto v = h5::read_rows<std::int64_t>(
      file.root().open_group("sequence_contacts").open_dataset("vertex"), first, no + nf);
  eval::SampleTruth truth;
  for (std::int64_t i = 0; i < no + nf; ++i)
    (i < no ? truth.object : truth.floor)
        .push_back(static_cast<std::uint32_t>(v[static_cast<std::size_t>(i)]));
  std::sort(truth.object.begin(), truth.object.end());
  std::sort(truth.floor.begin(), truth.floor.end());
  return truth;
}

}  // namespace

EvaluationReport evaluate_grasps(const std::filesystem::path& path, const EvaluateOptions& opt,
                                 const parallel::Comm& comm) {
  Stopwatch wall;
  validate(opt);
  const Tables t = read_tables(path);
  const std::string file = path.string();
  EvaluationReport rep;
  rep.dataset = file;
  rep.split = opt.split;
  rep.predictions = opt.predictions.string();
  rep.options = opt.benchmark ? *opt.benchmark : dataset_benchmark_options(t.cfg);
  validate(rep.options);
  rep.fingerprint = dataset_fingerprint(t.seq.object_position, t.seq.object_yaw);
  // The samples of the split, in row order, and their index by row.
  const std::vector<std::size_t> samples = split_samples(t, opt.split);
  std::map<std::int64_t, std::size_t> sample_of;
  for (std::size_t s = 0; s < samples.size(); ++s)
    sample_of[static_cast<std::int64_t>(samples[s])] = s;
  rep.split_samples = samples.size();
  if (samples.empty())
    throw EvaluationError(file + ": no kept sample in split " + opt.split + ": nothing to score");

  // Methods, and which of their rows can be scored.
  std::vector<MethodPredictions> methods;
  if (opt.self) methods.push_back(own_grasps(path, t, samples));
  if (!opt.predictions.empty())
    for (auto& m : read_predictions(opt.predictions, rep.fingerprint,
                                    static_cast<std::int64_t>(t.seq.kept.size())))
      methods.push_back(std::move(m));
  std::vector<Job> jobs;
  rep.methods.resize(methods.size());
  for (std::size_t mi = 0; mi < methods.size(); ++mi) {
    const MethodPredictions& m = methods[mi];
    MethodResult& res = rep.methods[mi];
    res.name = m.name;
    res.description = m.description;
    std::vector<std::int64_t> seen(samples.size(), -1);
    if (!m.error.empty()) res.skipped.push_back({-1, m.error});
    for (std::size_t k = 0; k < m.size(); ++k) {
      const std::int64_t row = m.sequence_row[k];
      const auto it = sample_of.find(row);
      std::string why;
      if (row < 0 || row >= static_cast<std::int64_t>(t.seq.kept.size()))
        why = "row " + std::to_string(k) + " names sequence " + std::to_string(row) +
              ", not a row of /sequences (" + std::to_string(t.seq.kept.size()) + " rows)";
      else if (it == sample_of.end())
        why = "sequence " + std::to_string(row) + " is not a kept sample of split " + opt.split;
      else if (seen[it->second] >= 0)
        why = "predicted twice (rows " + std::to_string(seen[it->second]) + " and " +
              std::to_string(k) + " of the method; the first is scored)";
      else
        why = implausible(m, k, t, static_cast<std::size_t>(row), opt);
      if (!why.empty()) {
        res.skipped.push_back({row, why});
        continue;
      }
      seen[it->second] = static_cast<std::int64_t>(k);
      jobs.push_back({mi, k, it->second});
    }
    for (std::size_t s = 0; s < samples.size(); ++s)
      if (seen[s] < 0 &&
          std::none_of(res.skipped.begin(), res.skipped.end(), [&](const SkippedSample& x) {
            return x.sequence_row == std::int64_t(samples[s]);
          }))
        res.skipped.push_back({static_cast<std::int64_t>(samples[s]),
                               m.error.empty()
                                   ? "no prediction"
                                   : "no usable prediction (the method's columns are unusable)"});
    std::sort(res.skipped.begin(), res.skipped.end(),
              [](const SkippedSample& a, const SkippedSample& b) {
                return a.sequence_row < b.sequence_row;
              });
  }
  if (opt.strict)
    for (const auto& m : rep.methods)
      if (!m.skipped.empty())
        throw EvaluationError("method " + m.name + ": sample " +
                              std::to_string(m.skipped.front().sequence_row) + ": " +
                              m.skipped.front().reason + " (--strict; " +
                              std::to_string(m.skipped.size()) + " skipped in all)");

  // Scenes with something to score, in order, shared in contiguous blocks.
  std::map<std::size_t, std::vector<std::size_t>> jobs_of_scene;  // scene row -> job indices
  for (std::size_t j = 0; j < jobs.size(); ++j)
    jobs_of_scene[static_cast<std::size_t>(t.seq.scene_row[samples[jobs[j].sample]])].push_back(j);
  std::vector<std::size_t> scene_rows;
  std::vector<double> cost;
  for (const auto& [row, list] : jobs_of_scene) {
    scene_rows.push_back(row);
    cost.push_back(4.0 + static_cast<double>(list.size()));  // a rebuild ~ a few grasps
  }
  const auto owner = contiguous_blocks(cost, comm.size());

  const SceneCatalog cat = build_catalog_collective(t.cfg, comm);
  const body::BodyModel model = load_run_body(t.cfg, comm);
  check_rebuilt_body(t, model, file);
  const RunResources res = build_run_resources(t.cfg, model, comm);
  check_rebuilt_object_count(t, res, file);
  for (std::size_t i = 0; i < res.objects.size(); ++i)
    if (res.objects[i].id != t.object_id[i])
      throw EvaluationError(file + ": object " + std::to_string(i) + " is now " +
                            res.objects[i].id + ", /objects says " + t.object_id[i]);
  for (std::size_t q : samples) {
    const auto& o = res.objects[static_cast<std::size_t>(t.seq.object[q])];
    if (!eval::labels_decidable_outside(o.sdf, rep.options.object_contact_band))
      throw EvaluationError(file + ": object " + o.id +
                            ": its distance grid cannot decide the contact labels outside it "
                            "(its outer layer must lie farther than the contact band plus twice "
                            "the grid's error from the object; a smaller "
                            "objects.sdf_voxel_size reduces that error)");
  }
  // Exact object distances by Embree, with their support planes (closed meshes only, as the
  // dataset's exact labels), for the objects of this rank's scenes.
  std::vector<char> used(res.objects.size(), 0);
  for (std::size_t b = 0; b < scene_rows.size(); ++b)
    if (owner[b] == comm.rank())
      for (std::size_t j : jobs_of_scene[scene_rows[b]])
        used[static_cast<std::size_t>(t.seq.object[samples[jobs[j].sample]])] = 1;
  std::vector<std::unique_ptr<const eval::ObjectDistances>> distances(res.objects.size());
  for (std::size_t i = 0; i < res.objects.size(); ++i)
    if (used[i] && i < res.exact.size() && res.exact[i])
      distances[i] = std::make_unique<const eval::ObjectDistances>(
          res.objects[i].sdf, res.objects[i].mesh, res.objects[i].source);
  rep.setup_seconds = comm.allreduce(wall.seconds(), parallel::Op::max);

  // Score this rank's scenes.
  ByteWriter out;
  std::uint64_t local_records = 0, local_scenes = 0;
  double scene_seconds = 0, score_seconds = 0;
  std::string error;
  try {
    const h5::File data = h5::File::open_read(path);
    for (std::size_t b = 0; b < scene_rows.size(); ++b) {
      if (owner[b] != comm.rank()) continue;
      const std::size_t row = scene_rows[b];
      const auto index = static_cast<std::size_t>(t.scenes.index[row]);
      if (index >= cat.scenes.size() || cat.scenes[index].id != t.scenes.id[row])
        throw EvaluationError(file + ": scene " + t.scenes.id[row] + " (catalogue index " +
                              std::to_string(index) +
                              ") is not in the catalogue the run's configuration gives now");
      log::SceneScope scope(t.scenes.id[row]);
      Stopwatch sw;
      RebuiltScene rs;
      try {
        rs = rebuild_scene(
            t.cfg, cat.scenes[index], t.scenes.stored(row),
            file + ": scene " + t.scenes.id[row] + " (row " + std::to_string(row) + ")");
      } catch (const SceneRebuildError& e) {
        throw EvaluationError(e.what());
      }
      const geometry::TriMesh obstacles = obstacle_mesh(rs.scene, collision_options(t.cfg));
      ++local_scenes;
      const auto& list = jobs_of_scene[row];
      // Pose every grasp of the scene, then the field over the region they occupy.
      std::vector<body::RowMatX3d> posed(list.size());
      parallel_for(static_cast<int>(list.size()), opt.threads, [&](int i) {
        const Job& j = jobs[list[static_cast<std::size_t>(i)]];
        const std::size_t q = samples[j.sample];
        const auto& clip_betas = res.clips.clips.at(static_cast<std::size_t>(t.seq.clip[q])).betas;
        posed[static_cast<std::size_t>(i)] =
            body::pose_vertices(model, methods[j.method].pose(j.k, clip_betas));
      });
      Box3d region;
      for (const auto& v : posed)
        for (Eigen::Index r = 0; r < v.rows(); ++r) region.extend(v.row(r).transpose());
      eval::Lattice lattice;
      lattice.origin = rs.fields.occupancy.origin();
      lattice.voxel_size = rs.fields.occupancy.voxel_size();
      lattice.dims = rs.fields.occupancy.dims();
      const eval::ScenePenetrationField field(obstacles, lattice, region);
      std::vector<eval::SampleTruth> truth(list.size());
      for (std::size_t i = 0; i < list.size(); ++i)
        truth[i] = read_truth(data, t, samples[jobs[list[i]].sample]);
      scene_seconds += sw.seconds();
      sw.reset();
      std::vector<eval::SampleScore> scores(list.size());
      parallel_for(static_cast<int>(list.size()), opt.threads, [&](int i) {
        const auto u = static_cast<std::size_t>(i);
        const std::size_t q = samples[jobs[list[u]].sample];
        const auto obj = static_cast<std::size_t>(t.seq.object[q]);
        eval::PlacedObject placed;
        placed.sdf = &res.objects[obj].sdf;
        placed.exact = obj < res.exact.size() ? res.exact[obj].get() : nullptr;
        placed.rotation = Eigen::AngleAxisd(t.seq.object_yaw[q], Vec3d::UnitZ()).toRotationMatrix();
        placed.translation = Vec3d(t.seq.object_position[3 * q], t.seq.object_position[3 * q + 1],
                                   t.seq.object_position[3 * q + 2]);
        placed.exact_band = std::max(placed.exact_band, rep.options.object_contact_band + 0.005);
        scores[u] = eval::score_sample(posed[u], res.groups, placed, &field,
                                       &rs.fields.floor_surface, truth[u], rep.options,
                                       placed.exact ? distances[obj].get() : nullptr);
      });
      score_seconds += sw.seconds();
      for (std::size_t i = 0; i < list.size(); ++i) {
        const Job& j = jobs[list[i]];
        out.put<std::uint64_t>(j.method);
        out.put<std::uint64_t>(j.sample);
        put_score(out, scores[i]);
        ++local_records;
      }
    }
  } catch (const std::exception& e) {
    error = e.what();
  }
  throw_if_any_rank_failed<EvaluationError>(comm, error, "evaluation failed (rank 0 reports why)");
  rep.scenes = static_cast<std::size_t>(
      comm.allreduce(static_cast<std::int64_t>(local_scenes), parallel::Op::sum));
  rep.scored = static_cast<std::size_t>(
      comm.allreduce(static_cast<std::int64_t>(local_records), parallel::Op::sum));
  rep.scene_seconds = comm.allreduce(scene_seconds, parallel::Op::max);
  rep.score_seconds = comm.allreduce(score_seconds, parallel::Op::max);

  // Rank 0: every record, placed by (method, sample); the summaries in sample order.
  const auto gathered = comm.gatherv_bytes(out.bytes());
  if (comm.is_root()) {
    std::vector<std::vector<std::optional<eval::SampleScore>>> by(
        methods.size(), std::vector<std::optional<eval::SampleScore>>(samples.size()));
    for (const auto& bytes : gathered) {
      ByteReader r(bytes);
      while (!r.done()) {
        const auto m = static_cast<std::size_t>(r.get<std::uint64_t>());
        const auto s = static_cast<std::size_t>(r.get<std::uint64_t>());
        by.at(m).at(s) = get_score(r);
      }
    }
    for (std::size_t m = 0; m < methods.size(); ++m) {
      std::vector<eval::SampleScore> scores;
      for (std::size_t s = 0; s < samples.size(); ++s) {
        if (!by[m][s]) continue;
        const std::size_t q = samples[s];
        ScoredSample rec;
        rec.sequence_row = static_cast<std::int64_t>(q);
        rec.scene_row = t.seq.scene_row[q];
        rec.scene_id = t.scenes.id[static_cast<std::size_t>(rec.scene_row)];
        rec.object_id = t.object_id[static_cast<std::size_t>(t.seq.object[q])];
        rec.score = *by[m][s];
        scores.push_back(rec.score);
        rep.methods[m].samples.push_back(std::move(rec));
      }
      rep.methods[m].summary = eval::summarize(scores);
    }
  }
  rep.seconds = comm.allreduce(wall.seconds(), parallel::Op::max);
  return rep;
}

namespace {

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

std::string pad(std::string s, std::size_t w, bool left = false) {
  if (s.size() >= w) return s;
  return left ? s + std::string(w - s.size(), ' ') : std::string(w - s.size(), ' ') + s;
}

}  // namespace

std::string format_table(const EvaluationReport& rep) {
  std::size_t w = 8;
  for (const auto& m : rep.methods) w = std::max(w, m.name.size() + 1);
  std::string s;
  s += "Grasp benchmark (the MOGRAS paper's Table 4): split " + rep.split + ", " +
       std::to_string(rep.split_samples) + " samples; penetration in % (means over samples),\n" +
       "contacts micro-averaged over samples (docs/evaluation.md)\n";
  s += pad("method", w, true) + pad("scored", 7) + " |" + pad("scene", 8) + pad("object", 8) +
       pad("floor", 8) + " |" + pad("obj P", 6) + pad("obj R", 6) + pad("obj F1", 7) + " |" +
       pad("flr P", 6) + pad("flr R", 6) + pad("flr F1", 7) + "\n";
  for (const auto& m : rep.methods) {
    const auto& b = m.summary;
    s += pad(m.name, w, true) + pad(std::to_string(b.samples), 7) + " |" +
         pad(fmt("%.2f%%", 100 * b.scene), 8) + pad(fmt("%.2f%%", 100 * b.object), 8) +
         pad(fmt("%.3f%%", 100 * b.floor), 8) + " |" +
         pad(fmt("%.2f", b.object_contact.micro_precision), 6) +
         pad(fmt("%.2f", b.object_contact.micro_recall), 6) +
         pad(fmt("%.2f", b.object_contact.micro_f1), 7) + " |" +
         pad(fmt("%.2f", b.floor_contact.micro_precision), 6) +
         pad(fmt("%.2f", b.floor_contact.micro_recall), 6) +
         pad(fmt("%.2f", b.floor_contact.micro_f1), 7) + "\n";
  }
  s += "\nScene penetration without knowing the grid (%), exact depth (mm), hand (mm), pass rate\n";
  s += pad("method", w, true) + pad("grid", 7) + pad("8-mean", 7) + pad("worst", 7) +
       pad("1/2 h", 7) + pad("exact", 7) + pad("depth", 7) + pad("d.max", 7) + " |" +
       pad("sdf", 7) + pad("deep", 7) + " |" + pad("pass", 7) + "  failed limits\n";
  for (const auto& m : rep.methods) {
    const auto& b = m.summary;
    std::string fails;
    static const char* names[] = {"scene", "floor", "feet", "contact", "depth"};
    for (int k = 0; k < 5; ++k)
      if (b.failed[static_cast<std::size_t>(k)]) {
        if (!fails.empty()) fails += ", ";
        fails += names[k];
        fails += ' ';
        fails += std::to_string(b.failed[static_cast<std::size_t>(k)]);
      }
    s += pad(m.name, w, true) + pad(fmt("%.2f", 100 * b.scene), 7) +
         pad(fmt("%.2f", 100 * b.scene_offset_mean), 7) +
         pad(fmt("%.2f", 100 * b.scene_offset_worst), 7) + pad(fmt("%.2f", 100 * b.scene_fine), 7) +
         pad(fmt("%.2f", 100 * b.scene_exact), 7) +
         pad(fmt("%.1f", 1000 * b.scene_exact_depth_mean), 7) +
         pad(fmt("%.1f", 1000 * b.scene_exact_depth_max), 7) + " |" +
         pad(fmt("%.1f", 1000 * b.hand_sdf_mean), 7) +
         pad(fmt("%.1f", 1000 * b.hand_max_depth_mean), 7) + " |" +
         pad(fmt("%.1f%%", 100 * b.pass_rate), 7) + "  " + (fails.empty() ? "-" : fails) + "\n";
    if (!m.skipped.empty())
      s += pad("", w, true) + "skipped " + std::to_string(m.skipped.size()) + ": first sample " +
           std::to_string(m.skipped.front().sequence_row) + ": " + m.skipped.front().reason + "\n";
  }
  return s;
}

namespace {

nlohmann::json contact_json(const eval::ContactSummary& c) {
  return {{"true_positives", c.true_positives},
          {"predicted", c.predicted},
          {"truth", c.truth},
          {"micro_precision", c.micro_precision},
          {"micro_recall", c.micro_recall},
          {"micro_f1", c.micro_f1},
          {"macro_precision", c.macro_precision},
          {"macro_recall", c.macro_recall},
          {"macro_f1", c.macro_f1}};
}

}  // namespace

std::string report_json(const EvaluationReport& rep) {
  nlohmann::json j;
  j["dataset"] = rep.dataset;
  j["dataset_fingerprint"] = rep.fingerprint;
  j["predictions"] = rep.predictions;
  j["split"] = rep.split;
  j["split_samples"] = rep.split_samples;
  const auto& o = rep.options;
  j["options"] = {{"contact_distance", o.contact_distance},
                  {"object_contact_band", o.object_contact_band},
                  {"floor_contact_band", o.floor_contact_band},
                  {"max_scene_penetration", o.limits.max_scene_penetration},
                  {"max_floor_penetration", o.limits.max_floor_penetration},
                  {"max_floor_depth", o.limits.max_floor_depth},
                  {"max_feet_height", o.limits.max_feet_height},
                  {"min_fingertips", o.limits.min_fingertips},
                  {"require_palm", o.limits.require_palm},
                  {"max_hand_depth", o.limits.max_hand_depth}};
  nlohmann::json offsets = nlohmann::json::array();
  for (int k = 0; k < eval::kGridOffsets; ++k) offsets.push_back(eval::grid_offset(k));
  j["grid_offsets"] = offsets;
  j["methods"] = nlohmann::json::array();
  for (const auto& m : rep.methods) {
    const auto& b = m.summary;
    nlohmann::json skipped = nlohmann::json::array();
    for (const auto& s : m.skipped)
      skipped.push_back({{"sequence_row", s.sequence_row}, {"reason", s.reason}});
    j["methods"].push_back({{"name", m.name},
                            {"description", m.description},
                            {"scored", b.samples},
                            {"skipped", skipped},
                            {"passed", b.passed},
                            {"pass_rate", b.pass_rate},
                            {"scene_penetration", b.scene},
                            {"scene_penetration_offset_mean", b.scene_offset_mean},
                            {"scene_penetration_offset_worst", b.scene_offset_worst},
                            {"scene_penetration_fine", b.scene_fine},
                            {"scene_penetration_exact", b.scene_exact},
                            {"scene_depth_mean", b.scene_exact_depth_mean},
                            {"scene_depth_max", b.scene_exact_depth_max},
                            {"floor_penetration", b.floor},
                            {"surface_penetration", b.surface},
                            {"surface_depth_max", b.surface_depth_max},
                            {"object_penetration", b.object},
                            {"hand_sdf_mean", b.hand_sdf_mean},
                            {"hand_max_depth_mean", b.hand_max_depth_mean},
                            {"hand_max_depth_max", b.hand_max_depth_max},
                            {"object_contact", contact_json(b.object_contact)},
                            {"floor_contact", contact_json(b.floor_contact)},
                            {"fingertips", b.fingertips},
                            {"palm_rate", b.palm_rate},
                            {"feet_height", b.feet_height},
                            {"floating", b.floating},
                            {"failed",
                             {{"scene", b.failed[0]},
                              {"floor", b.failed[1]},
                              {"feet_height", b.failed[2]},
                              {"hand_contact", b.failed[3]},
                              {"hand_depth", b.failed[4]}}}});
  }
  j["timing"] = {{"seconds", rep.seconds},
                 {"setup_seconds", rep.setup_seconds},
                 {"scene_seconds", rep.scene_seconds},
                 {"score_seconds", rep.score_seconds},
                 {"scenes", rep.scenes},
                 {"scored", rep.scored}};
  return j.dump(2) + "\n";
}

std::string report_csv(const EvaluationReport& rep) {
  std::string s =
      "method,sequence_row,scene_id,object_id,pass,failed,scene_grid,scene_offset_mean,"
      "scene_offset_worst,scene_fine,scene_exact,scene_depth,floor,surface,surface_depth,"
      "object,hand_sdf_mean,hand_max_depth,fingertips,palm,object_precision,object_recall,"
      "object_f1,floor_precision,floor_recall,floor_f1,feet_height,floating\n";
  for (const auto& m : rep.methods)
    for (const auto& r : m.samples) {
      const auto& c = r.score;
      s += m.name + "," + std::to_string(r.sequence_row) + "," + r.scene_id + "," + r.object_id +
           "," + (c.pass() ? "1" : "0") + "," + eval::failed_limit_names(c.failed);
      for (double v : {c.scene.offset_fraction[0],
                       c.scene.offset_mean,
                       c.scene.offset_worst,
                       c.scene.fine_fraction,
                       c.scene.exact_fraction,
                       c.scene.exact_max_depth,
                       c.floor_penetration,
                       c.surface_penetration,
                       c.surface_depth,
                       c.hand_inside_fraction,
                       c.hand_sdf_mean,
                       c.hand_max_depth,
                       double(c.fingertips),
                       c.palm ? 1.0 : 0.0,
                       c.object_contact.precision,
                       c.object_contact.recall,
                       c.object_contact.f1,
                       c.floor_contact.precision,
                       c.floor_contact.recall,
                       c.floor_contact.f1,
                       c.feet_height,
                       c.floating}) {
        s += ',';
        s += fmt("%.9g", v);
      }
      s += '\n';
    }
  return s;
}

}  // namespace mogras::dataset

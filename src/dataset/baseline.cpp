#include "mogras/dataset/baseline.hpp"

#include <unistd.h>

#include <algorithm>

#include "evaluation_tables.hpp"
#include "mogras/body/lbs.hpp"
#include "mogras/core/option_check.hpp"
#include "mogras/core/timer.hpp"
#include "mogras/dataset/body_stage.hpp"
#include "mogras/dataset/evaluation.hpp"
#include "mogras/dataset/predictions.hpp"
#include "mogras/dataset/rank_errors.hpp"
#include "mogras/dataset/run_resources.hpp"
#include "mogras/dataset/stage_options.hpp"
#include "mogras/grasp/grasp_synthesis.hpp"
#include "mogras/io/h5/file.hpp"
#include "mogras/io/h5/read.hpp"

namespace mogras::dataset {

namespace h5 = io::h5;

BaselineSummary write_scene_agnostic_baseline(const std::filesystem::path& path,
                                              const std::filesystem::path& output,
                                              const BaselineOptions& opt,
                                              const parallel::Comm& comm) {
  Stopwatch wall;
  OptionCheck("baseline")
      .require(
          opt.split == "all" || opt.split == "train" || opt.split == "val" || opt.split == "test",
          "split", opt.split, "train, val, test or all");
  std::int64_t exists = 0;
  if (comm.is_root()) exists = std::filesystem::exists(output) ? 1 : 0;
  comm.broadcast(exists);
  if (exists && !opt.overwrite)
    throw EvaluationError(output.string() + ": exists (--overwrite replaces it)");
  const Tables t = read_tables(path);
  const std::string file = path.string();
  const std::vector<std::size_t> samples = split_samples(t, opt.split);
  if (samples.empty())
    throw EvaluationError(file + ": no kept sample in split " + opt.split + ": nothing to do");

  const body::BodyModel model = load_run_body(t.cfg, comm);
  check_rebuilt_body(t, model, file);
  const RunResources res = build_run_resources(t.cfg, model, comm);
  check_rebuilt_object_count(t, res, file);
  const grasp::SynthesisOptions sopt = synthesis_options(t.cfg);

  // This rank's contiguous block of samples.
  const auto n = static_cast<std::int64_t>(samples.size());
  const std::int64_t lo = n * comm.rank() / comm.size(), hi = n * (comm.rank() + 1) / comm.size();
  MethodPredictions m;
  m.name = "scene_agnostic";
  m.description =
      "the dataset's grasp synthesis without body-scene terms and with scene-blind selection "
      "(floor plane z = 0); mogras baseline";
  std::int64_t successes = 0;
  std::string error;
  try {
    auto data = h5::File::open_read(path);
    const auto& root = data.root();
    const auto seq = root.open_group("sequences");
    const auto ap = root.open_group("approaches");
    const auto fr = root.open_group("approach_frames");
    for (std::int64_t s = lo; s < hi; ++s) {
      const std::size_t q = samples[static_cast<std::size_t>(s)];
      const auto q64 = static_cast<std::int64_t>(q);
      const auto a = h5::read_rows<std::int64_t>(seq.open_dataset("approach_row"), q64, 1).at(0);
      const auto first = h5::read_rows<std::int64_t>(ap.open_dataset("first_frame"), a, 1).at(0);
      const auto count = h5::read_rows<std::int64_t>(ap.open_dataset("num_frames"), a, 1).at(0);
      if (count < 1 || first < 0)
        throw EvaluationError(file + ": /approaches row " + std::to_string(a) + " has no frames");
      const std::int64_t last = first + count - 1;
      const auto transl = h5::read_rows<double>(fr.open_dataset("transl"), last, 1);
      const auto orient = h5::read_rows<double>(fr.open_dataset("global_orient"), last, 1);
      const auto bodyp = h5::read_rows<double>(fr.open_dataset("body_pose"), last, 1);
      body::BodyPose start;
      start.transl = Vec3d(transl.at(0), transl.at(1), transl.at(2));
      start.global_orient = Vec3d(orient.at(0), orient.at(1), orient.at(2));
      for (std::size_t j = 0; j < start.body.size(); ++j)
        start.body[j] = Vec3d(bodyp.at(3 * j), bodyp.at(3 * j + 1), bodyp.at(3 * j + 2));
      const auto& betas = res.clips.clips.at(static_cast<std::size_t>(t.seq.clip[q])).betas;
      const auto obj = static_cast<std::size_t>(t.seq.object[q]);
      const object::Object& o = res.objects[obj];
      const Mat3d R = Eigen::AngleAxisd(t.seq.object_yaw[q], Vec3d::UnitZ()).toRotationMatrix();
      const Vec3d tr(t.seq.object_position[3 * q], t.seq.object_position[3 * q + 1],
                     t.seq.object_position[3 * q + 2]);
      grasp::GraspObject go = grasp::make_grasp_object(o.mesh, o.sdf, R, tr);
      go.exact = obj < res.exact.size() ? res.exact[obj].get() : nullptr;
      const grasp::SceneFieldsView blind;  // no scene: no residuals, no scene metric
      const grasp::GraspResult g =
          betas.empty()
              ? grasp::synthesize_grasp(res.grasp_body, body::full_pose(start), go, blind, sopt)
              : grasp::synthesize_grasp(grasp::make_grasp_body(model, res.grasp_body.groups, betas),
                                        body::full_pose(start), go, blind, sopt);
      successes += g.success ? 1 : 0;
      m.add(q64, body::body_pose(g.pose));
    }
  } catch (const std::exception& e) {
    error = e.what();
  }
  throw_if_any_rank_failed<EvaluationError>(comm, error, "baseline failed (rank 0 reports why)");
  std::int64_t pid = comm.is_root() ? static_cast<std::int64_t>(::getpid()) : 0;
  comm.broadcast(pid);
  const std::string tmp = output.string() + ".tmp-" + std::to_string(pid);
  write_predictions(tmp, {m}, dataset_fingerprint(t.seq.object_position, t.seq.object_yaw), comm);
  comm.barrier();
  if (comm.is_root()) std::filesystem::rename(tmp, output);
  comm.barrier();
  BaselineSummary sum;
  sum.grasps = comm.allreduce(static_cast<std::int64_t>(m.size()), parallel::Op::sum);
  sum.successes = comm.allreduce(successes, parallel::Op::sum);
  sum.seconds = comm.allreduce(wall.seconds(), parallel::Op::max);
  return sum;
}

}  // namespace mogras::dataset

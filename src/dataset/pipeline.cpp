#include "mogras/dataset/pipeline.hpp"

#include <fcntl.h>
#include <omp.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <memory>

#include "mogras/config/load.hpp"
#include "mogras/core/bytes.hpp"
#include "mogras/core/error.hpp"
#include "mogras/core/interrupt.hpp"
#include "mogras/core/log.hpp"
#include "mogras/core/timer.hpp"
#include "mogras/core/version.hpp"
#include "mogras/dataset/body_stage.hpp"
#include "mogras/dataset/checkpoint.hpp"
#include "mogras/dataset/output.hpp"
#include "mogras/dataset/output_path.hpp"
#include "mogras/dataset/redistribute.hpp"
#include "mogras/dataset/run_resources.hpp"
#include "mogras/dataset/scene_catalog.hpp"
#include "mogras/dataset/scene_stage.hpp"
#include "mogras/dataset/scene_store.hpp"
#include "mogras/dataset/shard.hpp"
#include "mogras/dataset/splits.hpp"
#include "mogras/dataset/stage_options.hpp"
#include "mogras/dataset/statistics.hpp"
#include "mogras/parallel/progress.hpp"
#include "mogras/parallel/work_queue.hpp"
#include "mogras/scene/scannet.hpp"

namespace mogras::dataset {

namespace {
std::string utc_now() {
  const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}
/// Inputs that every scene needs, checked once before any work: otherwise each scene would be
/// skipped for the same reason (a missing labels file, an unwritable export folder).
void check_scene_inputs(const config::RunConfig& cfg, const parallel::Comm& comm) {
  std::string error;
  if (comm.is_root()) {
    try {
      if (cfg.scenes.source == "scannet" && cfg.scenes.labels.rfind("tsv:", 0) == 0) {
        try {
          (void)scene::read_scannet_label_map(cfg.scenes.labels.substr(4));
        } catch (const Error& e) {
          throw ConfigError("scenes.labels = " + cfg.scenes.labels + ": " + e.what());
        }
      }
      if (!cfg.scenes.export_dir.empty()) {
        const std::filesystem::path dir(cfg.scenes.export_dir);
        std::error_code ec;
        std::filesystem::create_directories(dir, ec);
        if (ec || !std::filesystem::is_directory(dir))
          throw ConfigError("scenes.export_dir = " + cfg.scenes.export_dir +
                            ": cannot create the folder" + (ec ? ": " + ec.message() : ""));
        const auto probe = dir / (".mogras-write-test-" + std::to_string(::getpid()));
        const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
        if (fd < 0)
          throw ConfigError("scenes.export_dir = " + cfg.scenes.export_dir +
                            ": the folder is not writable (" + std::strerror(errno) + ")");
        ::close(fd);
        ::unlink(probe.c_str());
      }
    } catch (const ConfigError& e) {
      error = e.what();
    }
  }
  comm.broadcast(error);
  if (!error.empty()) throw ConfigError(error);
}

}  // namespace

namespace {

/// What `mogras merge` hands the pipeline: the shards' scenes and who made them.
struct MergeInput {
  CheckpointIdentity identity;
  std::vector<CommittedUnit> units;
};

/// The run (merge == nullptr) or the merge of shard files (nothing is computed).
RunSummary run_impl(const config::RunConfig& cfg, const parallel::Comm& comm,
                    const MergeInput* merge) {
  Stopwatch wall;
  RunInfo info;
  info.start_time = utc_now();
  info.config_toml = cfg.effective_toml;
  info.ranks = comm.size();
  info.threads = omp_get_max_threads();

  // Check and claim the output path before any work (a directory, a device, a path under a
  // file, the configuration itself, an existing file with overwrite = false, another run
  // writing the same path: ConfigError now, not after the scenes). Held until the end.
  // A shard run writes its shard file instead (shard.hpp).
  const ShardSpec shard = parse_shard_spec(cfg.run.shard);
  MOGRAS_CHECK(!(merge && shard.enabled()), "run_impl: a merge is not a shard");
  const std::string out_path =
      shard.enabled() ? shard_path(cfg.run.output, shard).string() : cfg.run.output;
  const OutputClaim claim(out_path, cfg.config_file, cfg.run.overwrite, comm);

  check_scene_inputs(cfg, comm);
  SceneCatalog cat = build_catalog_collective(cfg, comm);
  const auto body_model = std::make_shared<const body::BodyModel>(load_run_body(cfg, comm));
  const body::BodyModel& body = *body_model;
  info.body_source = body.source;
  info.body_vertices = body.num_vertices();
  info.body_joints = body.num_joints();
  info.body_betas = body.num_betas();
  const RunResources resources = build_run_resources(cfg, body, comm);
  for (std::size_t i = 0; i < resources.clips.clips.size(); ++i) {
    const auto& c = resources.clips.clips[i];
    std::vector<double> betas(static_cast<std::size_t>(body.num_betas()), 0.0);
    std::copy_n(c.betas.begin(), std::min(c.betas.size(), betas.size()), betas.begin());
    info.clips.push_back(
        {c.id, c.source, c.file, c.fps, c.duration(), c.num_frames(), std::move(betas)});
  }
  for (const auto& o : resources.objects) {
    ObjectInfo oi;
    oi.id = o.id;
    oi.source = o.source;
    oi.category = o.category;
    const Vec3d e = o.bounds.size();
    oi.extent = {e.x(), e.y(), e.z()};
    oi.volume = o.volume;
    oi.vertices = static_cast<std::int64_t>(o.mesh.num_vertices());
    oi.faces = static_cast<std::int64_t>(o.mesh.num_faces());
    oi.watertight = o.check.watertight ? 1 : 0;
    info.objects.push_back(oi);
  }
  info.library_failures = resources.failures;
  {
    // Splits by scene, object sets disjoint (splits.hpp): the scenes' codes go with the
    // catalogue, the objects' are those the resources restrict the placement to.
    std::vector<std::string> scene_ids, object_ids;
    for (const auto& s : cat.scenes) scene_ids.push_back(s.id);
    for (const auto& o : resources.objects) object_ids.push_back(o.id);
    const SplitOptions sopt = split_options(cfg);
    const SplitAssignment split = assign_splits_collective(scene_ids, object_ids, sopt, comm);
    MOGRAS_CHECK(split.object_split == resources.object_split,
                 "object splits of the run and of its resources differ");
    for (std::size_t i = 0; i < cat.scenes.size(); ++i) cat.scenes[i].split = split.scene_split[i];
    for (std::size_t i = 0; i < info.objects.size(); ++i)
      info.objects[i].split = split.object_split[i];
    info.splits.source = split.source;
    info.splits.proportions = split.proportions;
    info.splits.object_proportions = split.object_proportions;
    info.splits.seed = static_cast<std::int64_t>(sopt.seed);
    if (comm.is_root()) {
      for (const auto& m : split.warnings) log::warn(m);
      if (sopt.enabled)
        log::info("splits (", split.source, "): scenes ", split.scenes[0], " / ", split.scenes[1],
                  " / ", split.scenes[2], ", objects ", split.objects[0], " / ", split.objects[1],
                  " / ", split.objects[2], " (train / val / test)");
    }
  }
  info.catalogue_size = static_cast<std::int64_t>(cat.scenes.size());
  info.scene_source = cat.source;
  log::info(merge ? "merge: " : "run: ", comm.size(), " ranks x ", info.threads, " threads; ",
            cat.scenes.size(), " ", cat.source, " scenes",
            shard.enabled() ? " (shard " + cfg.run.shard + ")" : std::string(), " -> ", out_path);
  const CheckpointIdentity identity{version(), git_commit(), config::result_toml(cfg),
                                    inputs_fingerprint(cat, resources)};
  if (merge) {
    const CheckpointIdentity& m = merge->identity;
    if (m.version != identity.version || m.commit != identity.commit)
      throw ConfigError("mogras merge: the shards were made by mogras " + m.version + " (commit " +
                        m.commit + "), this is " + identity.version + " (commit " +
                        identity.commit + "); merge them with the build that made them");
    if (m.inputs != identity.inputs)
      throw ConfigError(
          "mogras merge: the inputs (scene catalogue, objects, clips or body) differ from "
          "those the shards were made from; merge them where they were computed, with the "
          "same files");
    MOGRAS_CHECK(m.config == identity.config, "merge: the shards' configuration changed");
  }

  // Finished scenes are committed to the checkpoint (checkpoint.hpp), or wait for the writer
  // in a temporary scene store next to the output (their frames and contacts on disk, the
  // rest in memory; scene_store.hpp), or in memory.
  // A shard's scenes (all of them for a whole run): what the messages count.
  const std::vector<std::size_t> shard_indices =
      shard.enabled() ? shard_scenes(cat, shard) : std::vector<std::size_t>{};
  const std::size_t total = shard.enabled() ? shard_indices.size() : cat.scenes.size();
  std::unique_ptr<Checkpoint> checkpoint;
  std::filesystem::path store_dir;
  std::unique_ptr<SceneStore> store;
  if (cfg.run.checkpoint && !merge) {
    checkpoint = std::make_unique<Checkpoint>(checkpoint_dir(out_path), identity, cfg.run.restart,
                                              cat.scenes.size(), comm);
    if (comm.is_root() && checkpoint->attempt() > 1)
      log::info("restart: ", checkpoint->committed().size(), " of ", total,
                " scenes already committed in ", checkpoint->dir().string(), " (attempt ",
                checkpoint->attempt(), checkpoint->torn() ? ", a torn record ignored" : "", ")");
  } else if (!merge && (cfg.output.store_results || shard.enabled())) {
    std::string dir, error;
    if (comm.is_root()) {
      try {
        const std::filesystem::path out(out_path);
        if (out.has_parent_path()) std::filesystem::create_directories(out.parent_path());
        dir = out.string() + ".store-" + std::to_string(::getpid());
        std::filesystem::remove_all(dir);
        std::filesystem::create_directory(dir);
      } catch (const std::exception& e) {
        error = e.what();
      }
    }
    comm.broadcast(error);
    if (!error.empty())
      throw Error(out_path + ": cannot create the scene store next to it: " + error);
    comm.broadcast(dir);
    store_dir = dir;
    store = std::make_unique<SceneStore>(
        store_dir / ("rank-" + std::to_string(comm.rank()) + ".bin"), false);
  }
  // The temporary store's folder goes when the run ends, however it ends (rank 0 made it).
  struct RemoveDir {
    const std::filesystem::path& dir;
    bool root;
    ~RemoveDir() {
      std::error_code ec;
      if (root && !dir.empty()) std::filesystem::remove_all(dir, ec);
    }
  } remove_store{store_dir, comm.is_root()};
  SceneStore* sink = checkpoint ? &checkpoint->store() : store.get();

  // The scenes left, longest first (by estimated cost, ties by index), handed out one at a
  // time to whichever rank is free (work_queue.hpp). The schedule never decides a result.
  // Scenes committed before (a checkpoint) or computed elsewhere (the shards of a merge) are
  // read back, not computed; a shard computes its own scenes only.
  static const std::vector<CommittedUnit> kNone;
  const std::vector<CommittedUnit>& prior = merge        ? merge->units
                                            : checkpoint ? checkpoint->committed()
                                                         : kNone;
  std::vector<char> committed(cat.scenes.size(), 0), wanted(cat.scenes.size(), 1);
  for (const auto& u : prior) committed[static_cast<std::size_t>(u.record.index)] = 1;
  if (shard.enabled()) {
    wanted.assign(cat.scenes.size(), 0);
    for (const std::size_t i : shard_indices) wanted[i] = 1;
  }
  std::vector<std::size_t> todo;
  for (std::size_t i = 0; i < cat.scenes.size(); ++i)
    if (!committed[i] && wanted[i]) todo.push_back(i);
  MOGRAS_CHECK(!merge || todo.empty(), "merge: " << todo.size() << " scenes in no shard");
  std::stable_sort(todo.begin(), todo.end(), [&](std::size_t a, std::size_t b) {
    return std::max(cat.scenes[a].cost, 1.0) > std::max(cat.scenes[b].cost, 1.0);
  });

  parallel::ProgressReporter progress(comm, static_cast<std::int64_t>(todo.size()), "scenes",
                                      cfg.run.progress_interval);
  parallel::WorkQueue queue(comm, static_cast<std::int64_t>(todo.size()));
  std::vector<SceneResult> computed;
  double busy = 0, commit_seconds = 0;
  Stopwatch scene_phase;
  for (;;) {
    if (interrupt_signal() != 0) {
      queue.stop();  // no rank takes a new scene
      break;
    }
    const auto k = queue.next();
    if (!k) break;
    computed.push_back(process_scene(cat.scenes[todo[static_cast<std::size_t>(*k)]], cfg,
                                     comm.rank(), &resources));
    busy += computed.back().times.total;
    if (sink) {
      Stopwatch c;
      sink->put(computed.back());
      commit_seconds += c.seconds();
    }
    progress.completed();
  }
  if (sink) sink->flush();
  const double phase = scene_phase.seconds();
  progress.finish();
  queue.close();
  const auto done = comm.allreduce(static_cast<std::int64_t>(computed.size()), parallel::Op::sum);
  if (done < static_cast<std::int64_t>(todo.size())) {
    // Stopped by a signal on some rank: everything finished is committed; nothing is written.
    const auto sig =
        comm.allreduce(static_cast<std::int64_t>(interrupt_signal()), parallel::Op::max);
    const auto kept = static_cast<std::int64_t>(prior.size()) + done;
    throw InterruptedError(
        std::string("interrupted by ") + signal_name(static_cast<int>(sig)) + ": " +
        (checkpoint
             ? std::to_string(kept) + " of " + std::to_string(total) + " scenes are committed in " +
                   checkpoint->dir().string() + "; run the same command again to continue"
             : std::string("nothing was kept (run.checkpoint = false)")) +
        "; " + out_path + " was not written");
  }
  // The committed scenes of earlier attempts join as stripped results (round-robin over the
  // ranks; redistribute_to_blocks moves them to their blocks).
  {
    Stopwatch t;
    for (std::size_t u = static_cast<std::size_t>(comm.rank()); u < prior.size();
         u += static_cast<std::size_t>(comm.size()))
      computed.push_back(load_stripped(prior[u].file, prior[u].record));
    if (!prior.empty())
      log::debug(merge ? "merge: " : "restart: ", prior.size(), " scenes read back in ",
                 t.seconds(), " s");
  }

  RunSummary sum;
  sum.scenes = static_cast<std::int64_t>(total);
  std::int64_t local_skipped = 0, local_approaches = 0, local_grasps = 0, local_successes = 0;
  for (const auto& r : computed) {
    local_skipped += r.skipped ? 1 : 0;
    local_approaches += static_cast<std::int64_t>(r.approaches.size());
    local_grasps += r.alignment.grasps;  // the scene's own counts (also in /scenes)
    local_successes += r.alignment.grasp_successes;
    sum.sequences += r.alignment.sequences;
    sum.sequences_kept += r.alignment.sequences_kept;
    for (int d = 0; d < kNumSequenceDrops; ++d)
      sum.sequence_drops[static_cast<std::size_t>(d)] +=
          r.alignment.sequence_drops[static_cast<std::size_t>(d)];
    for (const AugmentationRow& a : r.augmentations) {
      ++sum.augmentations;
      sum.augmented_points += a.num_points;
      sum.augmentation_collision_free += a.collision_free;
      sum.verified_points += a.verified ? a.num_points : 0;
      sum.verified_successes += a.verified_successes;
    }
    sum.augmentation_seconds += r.times.augmentation;
    for (const GraspRow& g : r.grasps) {
      if (!g.success) continue;
      sum.grasp_surface_fraction += g.surface_penetration;
      sum.grasp_plane_fraction += g.floor_penetration;
      sum.grasp_surface_depth = std::max(sum.grasp_surface_depth, g.surface_depth);
    }
    for (const SequenceRow& q : r.sequences) {
      if (q.drop != 0) continue;
      sum.sequence_surface_fraction += q.surface_fraction;
      sum.sequence_surface_depth = std::max(sum.sequence_surface_depth, q.surface_depth);
    }
  }
  // For the summary line only (not in the output file): the last digits of the means may
  // depend on the rank count (the order of the sums).
  sum.grasp_surface_fraction = comm.allreduce(sum.grasp_surface_fraction, parallel::Op::sum);
  sum.grasp_plane_fraction = comm.allreduce(sum.grasp_plane_fraction, parallel::Op::sum);
  sum.grasp_surface_depth = comm.allreduce(sum.grasp_surface_depth, parallel::Op::max);
  sum.sequence_surface_fraction = comm.allreduce(sum.sequence_surface_fraction, parallel::Op::sum);
  sum.sequence_surface_depth = comm.allreduce(sum.sequence_surface_depth, parallel::Op::max);
  sum.sequences = comm.allreduce(sum.sequences, parallel::Op::sum);
  sum.sequences_kept = comm.allreduce(sum.sequences_kept, parallel::Op::sum);
  for (auto& d : sum.sequence_drops) d = comm.allreduce(d, parallel::Op::sum);
  for (auto* n : {&sum.augmentations, &sum.augmented_points, &sum.augmentation_collision_free,
                  &sum.verified_points, &sum.verified_successes})
    *n = comm.allreduce(*n, parallel::Op::sum);
  sum.augmentation_seconds = comm.allreduce(sum.augmentation_seconds, parallel::Op::sum);
  sum.skipped = comm.allreduce(local_skipped, parallel::Op::sum);
  sum.approaches = comm.allreduce(local_approaches, parallel::Op::sum);
  sum.grasps = comm.allreduce(local_grasps, parallel::Op::sum);
  sum.grasp_successes = comm.allreduce(local_successes, parallel::Op::sum);
  sum.processed = sum.scenes - sum.skipped;
  if (sum.grasp_successes > 0) {
    sum.grasp_surface_fraction /= double(sum.grasp_successes);
    sum.grasp_plane_fraction /= double(sum.grasp_successes);
  }
  if (sum.sequences_kept > 0) sum.sequence_surface_fraction /= double(sum.sequences_kept);
  sum.scene_seconds = comm.allreduce(busy, parallel::Op::sum);
  sum.scene_phase_seconds = comm.allreduce(phase, parallel::Op::max);
  sum.ranks = comm.size();
  if (checkpoint) {
    // What durability costs: the records' writes and fdatasync, against the scene work.
    const double commit = comm.allreduce(commit_seconds, parallel::Op::sum);
    const auto bytes = comm.allreduce(checkpoint->store().bytes(), parallel::Op::sum);
    if (comm.is_root())
      log::info("checkpoint: ", done, " scenes committed (", bytes >> 20, " MiB) in ", commit,
                " s, ", sum.scene_seconds > 0 ? 100.0 * commit / sum.scene_seconds : 0.0,
                " % of the scene work");
  }
  sum.max_rank_seconds = comm.allreduce(busy, parallel::Op::max);
  sum.min_rank_seconds = comm.allreduce(busy, parallel::Op::min);

  if (shard.enabled()) {
    // Rank 0 copies the shard's records from every rank's store into the shard file.
    comm.barrier();  // every store is flushed
    std::string error;
    if (comm.is_root()) {
      try {
        std::vector<std::filesystem::path> stores;
        if (checkpoint) {
          stores = checkpoint_stores(checkpoint->dir());
        } else {
          for (int r = 0; r < comm.size(); ++r)
            stores.push_back(store_dir / ("rank-" + std::to_string(r) + ".bin"));
        }
        std::vector<CommittedUnit> units;
        for (auto& u : collect_units(stores, cat.scenes.size(), "the stores of " + out_path))
          if (wanted[static_cast<std::size_t>(u.record.index)]) units.push_back(std::move(u));
        MOGRAS_CHECK(units.size() == shard_indices.size(),
                     "shard: " << units.size() << " of " << shard_indices.size() << " stored");
        ShardHeader h;
        h.identity = identity;
        h.effective_config = cfg.effective_toml;
        h.shard = shard;
        h.catalogue_size = static_cast<std::int64_t>(cat.scenes.size());
        for (const std::size_t i : shard_indices) h.scenes.push_back(static_cast<std::int64_t>(i));
        write_shard_file(out_path, h, units, cfg.run.overwrite);
      } catch (const std::exception& e) {
        error = describe_exception(e);
      }
    }
    comm.broadcast(error);
    if (!error.empty()) throw Error(out_path + ": the shard file was not written: " + error);
    if (checkpoint) checkpoint->remove(comm);
    sum.wall_seconds = wall.seconds();
    sum.output = out_path;
    sum.shard = true;
    return sum;
  }

  auto block = redistribute_to_blocks(comm, std::move(computed), cat.scenes.size());
  if (sum.processed == 0 && !cfg.run.allow_empty) {
    // Nothing to write: keep any existing output instead of replacing it by an empty one (and
    // no checkpoint: running again would end the same way).
    if (checkpoint) checkpoint->remove(comm);
    std::string first;  // rank 0's block starts with the first scene
    if (comm.is_root() && !block.empty() && block.front().skipped)
      first = "; the first, " + block.front().id + " (stage '" + block.front().skip_stage +
              "'): " + block.front().skip_reason;
    comm.broadcast(first);
    throw EmptyRunError("every one of the " + std::to_string(sum.scenes) +
                        " scenes was skipped, so no output was written (" + out_path +
                        " is unchanged)" + first +
                        ". Set run.allow_empty = true to write an empty dataset anyway");
  }
  {
    std::vector<std::uint8_t> object_split;
    for (const auto& o : info.objects) object_split.push_back(o.split);
    info.statistics = gather_statistics(comm, block, object_split);
    sum.statistics = info.statistics;
  }
  info.end_time = utc_now();
  info.wall_seconds = wall.seconds();
  OutputOptions out;
  out.deflate = static_cast<int>(cfg.output.compression);
  out.chunk_rows = cfg.output.chunk_rows;
  out.batch_bytes = cfg.output.batch_mb << 20;
  out.overwrite = cfg.run.overwrite;
  const auto report = write_run_output(out_path, comm, block, info, out);
  comm.barrier();  // every rank has read back its stored results before the store goes
  if (checkpoint) checkpoint->remove(comm);
  for (const auto& w : report.not_collective) log::warn("HDF5 write was not collective: ", w);
  log::debug(report.collective, " of ", report.datasets, " datasets written collectively");
  sum.wall_seconds = wall.seconds();
  sum.output = out_path;
  sum.report = cfg.run.report;
  sum.body = body_model;
  sum.report_previews = static_cast<int>(cfg.run.report_previews);
  return sum;
}

}  // namespace

RunSummary run_pipeline(const config::RunConfig& cfg, const parallel::Comm& comm) {
  return run_impl(cfg, comm, nullptr);
}

RunSummary merge_shards(const std::string& output, const std::vector<std::string>& shard_files,
                        const std::vector<std::string>& overrides, const parallel::Comm& comm) {
  // Rank 0 reads and checks the shard files; every rank gets the units and the configuration.
  std::string error, config_text, origin;
  MergeInput in;
  std::vector<std::uint8_t> bytes;
  if (comm.is_root()) {
    try {
      std::vector<ShardFile> shards;
      for (const auto& f : shard_files) shards.push_back(read_shard_file(f));
      in.units = merge_units(shards);
      in.identity = shards.front().header.identity;
      config_text = shards.front().header.effective_config;
      origin = "the configuration stored in " + shard_files.front();
    } catch (const Error& e) {
      error = e.what();
    }
    ByteWriter w;
    w.put(in.identity.version);
    w.put(in.identity.commit);
    w.put(in.identity.config);
    w.put<std::uint64_t>(in.identity.inputs);
    w.put<std::uint64_t>(in.units.size());
    for (const auto& u : in.units) {
      w.put(u.file);
      w.put(u.record);
    }
    bytes = std::move(w.bytes());
  }
  comm.broadcast(error);
  if (!error.empty()) throw ConfigError(error);
  comm.broadcast(config_text);
  comm.broadcast(origin);
  comm.broadcast_bytes(bytes);
  ByteReader r(bytes);
  r.get(in.identity.version);
  r.get(in.identity.commit);
  r.get(in.identity.config);
  in.identity.inputs = r.get<std::uint64_t>();
  in.units.resize(r.get<std::uint64_t>());
  for (auto& u : in.units) {
    r.get(u.file);
    u.record = r.get<StoredRecord>();
  }
  // The shards' configuration, writing `output` as the single run would (only keys that
  // cannot change results may be overridden).
  std::vector<std::string> ov;
  for (const auto& o : overrides) {
    const std::string key = o.substr(0, o.find('='));
    if (config::key_affects_results(key))
      throw ConfigError("mogras merge --set " + key +
                        ": this key changes results, so the shards cannot be merged with it; only "
                        "keys such as run.overwrite and output.* may be set");
    ov.push_back(o);
  }
  ov.push_back("run.output=" + output);
  ov.push_back("run.shard=");
  const config::RunConfig cfg = config::parse_config(config_text, origin, ov);
  return run_impl(cfg, comm, &in);
}

}  // namespace mogras::dataset

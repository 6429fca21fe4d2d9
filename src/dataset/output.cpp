#include "mogras/dataset/output.hpp"
#include "mogras/dataset/output_path.hpp"

#include <unistd.h>

#include <cstdio>
#include <functional>
#include <memory>

#include "mogras/core/error.hpp"
#include "mogras/core/log.hpp"
#include "mogras/core/version.hpp"
#include "mogras/dataset/scene_store.hpp"
#include "mogras/grasp/grasp_problem.hpp"
#include "mogras/io/h5/attribute.hpp"
#include "mogras/io/h5/file.hpp"
#include "mogras/io/h5/group.hpp"
#include "mogras/io/h5/write.hpp"
#include "mogras/scene/labels.hpp"

namespace mogras::dataset {

namespace h5 = io::h5;

namespace {

/// The dataset options of a table column: the run's compression and chunking, and its
/// documentation attributes.
h5::DatasetOptions column_options(const OutputOptions& o, const std::string& units,
                                  const std::string& description) {
  h5::DatasetOptions d;
  d.deflate = o.deflate;
  d.chunk_rows = o.chunk_rows;
  d.units = units;
  d.description = description;
  return d;
}

/// Writes the columns of one table: each column a dataset whose rows are this rank's rows.
template <class Row>
class TableWriter {
 public:
  TableWriter(const parallel::Comm& comm, h5::Group group, const std::vector<const Row*>& rows,
              const OutputOptions& o, OutputReport& report)
      : comm_(comm), group_(std::move(group)), rows_(rows), opt_(o), report_(report) {}

  /// `get(row, out)` appends `ncols` values (one for a 1-D column).
  template <class T>
  void column(const std::string& name, std::int64_t ncols, const std::string& units,
              const std::string& description,
              const std::function<void(const Row&, std::vector<T>&)>& get) {
    std::vector<T> values;
    values.reserve(rows_.size() * static_cast<std::size_t>(std::max<std::int64_t>(ncols, 1)));
    for (const Row* r : rows_) get(*r, values);
    auto w = h5::write_distributed(comm_, group_, name, values, ncols,
                                   column_options(opt_, units, description));
    record(w.report, name);
  }

  void strings(const std::string& name, const std::string& description,
               const std::function<std::string(const Row&)>& get) {
    std::vector<std::string> values;
    for (const Row* r : rows_) values.push_back(get(*r));
    auto w = h5::write_distributed_strings(comm_, group_, name, values,
                                           column_options(opt_, "", description));
    record(w.report, name);
  }

  const h5::Group& group() const { return group_; }

 private:
  void record(const h5::WriteReport& rep, const std::string& name) {
    ++report_.datasets;
    if (rep.collective())
      ++report_.collective;
    else
      report_.not_collective.push_back(group_.path() + "/" + name + ": " + rep.describe());
  }
  const parallel::Comm& comm_;
  h5::Group group_;
  const std::vector<const Row*>& rows_;
  const OutputOptions& opt_;
  OutputReport& report_;
};

/// The columns of one of the large tables (frames, contacts), written in batches: every dataset
/// is created with its final row count, then each batch writes this rank's rows at their rows
/// of the file. Every rank must call write() the same number of times (with no rows if need be).
template <class Row>
class RowTableWriter {
 public:
  RowTableWriter(const parallel::Comm& comm, h5::Group group, std::int64_t total_rows,
                 const OutputOptions& o, OutputReport& report)
      : comm_(comm), group_(std::move(group)), total_(total_rows), opt_(o), report_(report) {}

  template <class T>
  void column(const std::string& name, std::int64_t ncols, const std::string& units,
              const std::string& description,
              const std::function<void(const Row&, std::vector<T>&)>& get) {
    datasets_.push_back(std::make_unique<h5::Dataset>(h5::create_dataset<T>(
        group_, name, total_, ncols, column_options(opt_, units, description))));
    const h5::Dataset* ds = datasets_.back().get();
    const std::int64_t per_row = std::max<std::int64_t>(ncols, 1);
    ++report_.datasets;
    ++report_.collective;  // until a write of it is not
    writers_.push_back([this, ds, get, per_row, name, reported = false](
                           const std::vector<const Row*>& rows, std::int64_t offset) mutable {
      std::vector<T> values;
      values.reserve(rows.size() * static_cast<std::size_t>(per_row));
      for (const Row* r : rows) get(*r, values);
      const auto w = h5::write_rows(comm_, *ds, values, offset,
                                    static_cast<std::int64_t>(rows.size()), per_row);
      if (!w.collective() && !reported) {
        reported = true;
        --report_.collective;
        report_.not_collective.push_back(group_.path() + "/" + name + ": " + w.describe());
      }
    });
  }

  /// Writes `rows` (this rank's, consecutive) starting at row `offset` of every column.
  void write(const std::vector<const Row*>& rows, std::int64_t offset) {
    for (auto& w : writers_) w(rows, offset);
  }
  const h5::Group& group() const { return group_; }

 private:
  const parallel::Comm& comm_;
  h5::Group group_;
  std::int64_t total_;
  const OutputOptions& opt_;
  OutputReport& report_;
  std::vector<std::unique_ptr<h5::Dataset>> datasets_;
  std::vector<std::function<void(const std::vector<const Row*>&, std::int64_t)>> writers_;
};

template <class T, std::size_t N>
void append(std::vector<T>& out, const std::array<T, N>& a) {
  out.insert(out.end(), a.begin(), a.end());
}

void write_scenes(OutputReport& rep, const parallel::Comm& comm, const h5::Group& root,
                  const std::vector<const SceneResult*>& rows, const OutputOptions& o) {
  TableWriter<SceneResult> t(comm, root.create_group("scenes"), rows, o, rep);
  using R = SceneResult;
  using I = std::int64_t;
  t.column<I>("index", h5::one_dim, "",
              "catalogue index of the scene (position in sorted id order)",
              [](const R& r, auto& v) { v.push_back(r.index); });
  t.strings("id", "scene id", [](const R& r) { return r.id; });
  t.strings("source", "folder the scene was read from, or 'procedural'",
            [](const R& r) { return r.source; });
  t.column<std::uint8_t>("split", h5::one_dim, "",
                         "split of the scene: 0 train, 1 val, 2 test (names in /splits)",
                         [](const R& r, auto& v) { v.push_back(r.split); });
  t.column<I>("num_vertices", h5::one_dim, "", "mesh vertices",
              [](const R& r, auto& v) { v.push_back(r.summary.num_vertices); });
  t.column<I>("num_faces", h5::one_dim, "", "mesh triangles",
              [](const R& r, auto& v) { v.push_back(r.summary.num_faces); });
  t.column<I>("num_instances", h5::one_dim, "", "object instances (ScanNet aggregation segGroups)",
              [](const R& r, auto& v) { v.push_back(r.summary.num_instances); });
  t.column<I>("label_histogram", scene::nyu40::num_classes, "",
              "vertices per NYU40 class id 0..40 (column = class id)",
              [](const R& r, auto& v) { append(v, r.summary.label_histogram); });
  t.column<I>("invalid_labels", h5::one_dim, "",
              "vertices whose label was outside 0..40 (counted as unlabeled)",
              [](const R& r, auto& v) { v.push_back(r.summary.invalid_labels); });
  t.column<I>("floor_vertices", h5::one_dim, "", "vertices labelled floor (2) or floor mat (20)",
              [](const R& r, auto& v) { v.push_back(r.summary.floor_vertices); });
  t.column<double>("floor_z_mean", h5::one_dim, "m", "mean z of floor vertices",
                   [](const R& r, auto& v) { v.push_back(r.summary.floor_z_mean); });
  t.column<double>("floor_z_std", h5::one_dim, "m", "standard deviation of floor-vertex z",
                   [](const R& r, auto& v) { v.push_back(r.summary.floor_z_std); });
  t.column<double>("floor_abs_z_mean", h5::one_dim, "m", "mean |z| of floor vertices",
                   [](const R& r, auto& v) { v.push_back(r.summary.floor_abs_z_mean); });
  t.column<double>("floor_z_min", h5::one_dim, "m", "lowest floor-vertex z",
                   [](const R& r, auto& v) { v.push_back(r.summary.floor_z_min); });
  t.column<double>("floor_z_max", h5::one_dim, "m", "highest floor-vertex z",
                   [](const R& r, auto& v) { v.push_back(r.summary.floor_z_max); });
  t.column<double>("bbox_min", 3, "m", "axis-aligned bounding box, min corner (x, y, z)",
                   [](const R& r, auto& v) { append(v, r.summary.bbox_min); });
  t.column<double>("bbox_max", 3, "m", "axis-aligned bounding box, max corner (x, y, z)",
                   [](const R& r, auto& v) { append(v, r.summary.bbox_max); });
  t.column<double>("translation", 3, "m",
                   "translation applied on load (minus the mean floor vertex when centring)",
                   [](const R& r, auto& v) { append(v, r.summary.translation); });
  t.column<std::int8_t>("floor_refined", h5::one_dim, "",
                        "1 if the floor refinement was applied (floor.enabled)",
                        [](const R& r, auto& v) { v.push_back(r.floor.applied); });
  t.column<std::int8_t>("floor_coarse_applied", h5::one_dim, "",
                        "1 if the coarse global plane alignment was applied",
                        [](const R& r, auto& v) { v.push_back(r.floor.coarse_applied); });
  t.column<double>("floor_coarse_tilt", h5::one_dim, "rad", "tilt of the global floor plane",
                   [](const R& r, auto& v) { v.push_back(r.floor.coarse_tilt); });
  t.column<double>("floor_coarse_offset", h5::one_dim, "m",
                   "height of the global floor plane at the floor centroid",
                   [](const R& r, auto& v) { v.push_back(r.floor.coarse_offset); });
  t.column<I>("floor_window_grid", 2, "", "window grid size (nx, ny)", [](const R& r, auto& v) {
    v.push_back(r.floor.grid_nx);
    v.push_back(r.floor.grid_ny);
  });
  t.column<I>("floor_interpolated_windows", h5::one_dim, "",
              "windows whose transform was interpolated from neighbours",
              [](const R& r, auto& v) { v.push_back(r.floor.interpolated_windows); });
  t.column<double>("refined_floor_z_mean", h5::one_dim, "m",
                   "mean z of floor vertices after refinement",
                   [](const R& r, auto& v) { v.push_back(r.floor.after_z_mean); });
  t.column<double>("refined_floor_z_std", h5::one_dim, "m",
                   "standard deviation of floor-vertex z after refinement",
                   [](const R& r, auto& v) { v.push_back(r.floor.after_z_std); });
  t.column<double>("refined_floor_abs_z_mean", h5::one_dim, "m",
                   "mean |z| of floor vertices after refinement",
                   [](const R& r, auto& v) { v.push_back(r.floor.after_abs_z_mean); });
  I local_windows = 0;
  for (const auto* r : rows) local_windows += static_cast<I>(r->floor_windows.size());
  I wrunning = comm.exscan(local_windows);
  t.column<I>("floor_window_offset", h5::one_dim, "",
              "row of the scene's first window in /floor_windows",
              [&wrunning](const R& r, auto& v) {
                v.push_back(wrunning);
                wrunning += static_cast<I>(r.floor_windows.size());
              });
  t.column<double>("voxel_size", h5::one_dim, "m", "edge of the occupancy voxels",
                   [](const R& r, auto& v) { v.push_back(r.collision.voxel_size); });
  t.column<double>("voxel_origin", 3, "m", "min corner of the voxel grid",
                   [](const R& r, auto& v) { append(v, r.collision.origin); });
  t.column<I>("voxel_dims", 3, "", "voxel grid size (nx, ny, nz)",
              [](const R& r, auto& v) { append(v, r.collision.dims); });
  t.column<I>("occupied_voxels", h5::one_dim, "",
              "occupied voxels after rasterisation and column fill",
              [](const R& r, auto& v) { v.push_back(r.collision.occupied_voxels); });
  t.column<double>("occupied_fraction", h5::one_dim, "1", "occupied voxels / all voxels",
                   [](const R& r, auto& v) { v.push_back(r.collision.occupied_fraction); });
  t.column<double>("sdf_min", h5::one_dim, "m", "smallest signed distance (deepest inside)",
                   [](const R& r, auto& v) { v.push_back(r.collision.sdf_min); });
  t.column<double>("sdf_max", h5::one_dim, "m", "largest signed distance (farthest from anything)",
                   [](const R& r, auto& v) { v.push_back(r.collision.sdf_max); });
  const auto count = [&t](const std::string& name, const std::string& doc,
                          std::int64_t AlignmentCounts::*m) {
    t.column<I>(name, h5::one_dim, "", doc,
                [m](const R& r, auto& v) { v.push_back(r.alignment.*m); });
  };
  count("high_receptacles", "receptacles not used: above alignment.max_receptacle_height",
        &AlignmentCounts::high_receptacles);
  count("covered_receptacles",
        "receptacles not used: occupied space 10 cm above their centroid (e.g. lower shelves)",
        &AlignmentCounts::covered_receptacles);
  count("align_pairs", "(receptacle, clip) pairs tried by the alignment", &AlignmentCounts::pairs);
  count("align_candidates", "rigid motions evaluated by the alignment",
        &AlignmentCounts::candidates);
  count("align_accepted", "alignments that met every constraint", &AlignmentCounts::accepted);
  count("align_rejected_reach", "candidates outside the reach band of the receptacle",
        &AlignmentCounts::rejected_reach);
  count("align_rejected_facing", "candidates not facing the target point",
        &AlignmentCounts::rejected_facing);
  count("align_rejected_free_space", "candidates whose pelvis path left the free-space map",
        &AlignmentCounts::rejected_free_space);
  count("align_rejected_subsample", "candidates rejected on subsampled body vertices",
        &AlignmentCounts::rejected_subsample);
  count("align_rejected_full", "candidates rejected on all body vertices",
        &AlignmentCounts::rejected_full);
  count("align_rejected_feet", "candidates whose soles left the floor",
        &AlignmentCounts::rejected_feet);
  count("objects_placed", "approaches with an object placed", &AlignmentCounts::objects_placed);
  count("placement_failures", "approaches where no placement was found",
        &AlignmentCounts::placement_failures);
  count("grasps", "grasps synthesised (approaches with an object)", &AlignmentCounts::grasps);
  count("grasp_successes", "grasps meeting every hard limit", &AlignmentCounts::grasp_successes);
  count("sequences", "samples built (one per grasp)", &AlignmentCounts::sequences);
  count("sequences_kept", "samples that passed the quality filter",
        &AlignmentCounts::sequences_kept);
  {
    std::string names;
    for (int d = 0; d < kNumSequenceDrops; ++d)
      names += (d ? "," : "") + std::string(sequence_drop_name(static_cast<SequenceDrop>(d)));
    t.column<I>("sequence_drops", kNumSequenceDrops, "",
                "samples by outcome: kept, then each drop reason (names in the attribute "
                "sequence_drop_names of /scenes)",
                [](const R& r, auto& v) { append(v, r.alignment.sequence_drops); });
    h5::write_attribute(t.group(), "sequence_drop_names", names);
  }
  t.column<I>("receptacle_count", h5::one_dim, "", "receptacle surface patches",
              [](const R& r, auto& v) { v.push_back(static_cast<I>(r.receptacles.size())); });
  t.column<double>("receptacle_area", h5::one_dim, "m^2", "total area of the receptacle patches",
                   [](const R& r, auto& v) {
                     double a = 0;
                     for (const auto& p : r.receptacles) a += p.area;
                     v.push_back(a);
                   });
  // Row of the scene's first receptacle in /receptacles (CSR offsets, with the exscan of the
  // receptacle counts of lower ranks).
  I local_total = 0;
  for (const auto* r : rows) local_total += static_cast<I>(r->receptacles.size());
  I running = comm.exscan(local_total);
  t.column<I>("receptacle_offset", h5::one_dim, "",
              "row of the scene's first receptacle in /receptacles",
              [&running](const R& r, auto& v) {
                v.push_back(running);
                running += static_cast<I>(r.receptacles.size());
              });
}

struct ReceptacleRef {
  const SceneResult* scene;
  std::int64_t scene_row;
  const ReceptacleRow* row;
};

void write_receptacles(OutputReport& rep, const parallel::Comm& comm, const h5::Group& root,
                       const std::vector<const SceneResult*>& scenes, const OutputOptions& o) {
  const std::int64_t first_row = comm.exscan(static_cast<std::int64_t>(scenes.size()));
  std::vector<ReceptacleRef> refs;
  for (std::size_t i = 0; i < scenes.size(); ++i)
    for (const auto& rc : scenes[i]->receptacles)
      refs.push_back({scenes[i], first_row + static_cast<std::int64_t>(i), &rc});
  std::vector<const ReceptacleRef*> rows;
  for (const auto& r : refs) rows.push_back(&r);
  TableWriter<ReceptacleRef> t(comm, root.create_group("receptacles"), rows, o, rep);
  using R = ReceptacleRef;
  using I = std::int64_t;
  t.column<I>("scene_row", h5::one_dim, "", "row of the scene in /scenes",
              [](const R& r, auto& v) { v.push_back(r.scene_row); });
  t.column<I>("scene_index", h5::one_dim, "", "catalogue index of the scene",
              [](const R& r, auto& v) { v.push_back(r.scene->index); });
  t.column<I>("instance", h5::one_dim, "",
              "instance index in the scene (-1: from label connectivity, no aggregation)",
              [](const R& r, auto& v) { v.push_back(r.row->instance); });
  t.column<std::int32_t>("label", h5::one_dim, "", "NYU40 class id",
                         [](const R& r, auto& v) { v.push_back(r.row->label); });
  t.column<double>("height", h5::one_dim, "m", "area-weighted mean z of the surface",
                   [](const R& r, auto& v) { v.push_back(r.row->height); });
  t.column<double>("area", h5::one_dim, "m^2", "surface area",
                   [](const R& r, auto& v) { v.push_back(r.row->area); });
  t.column<double>("centroid", 3, "m", "area-weighted centroid",
                   [](const R& r, auto& v) { append(v, r.row->centroid); });
  t.column<double>("bbox_min", 3, "m", "bounding box of the surface, min corner",
                   [](const R& r, auto& v) { append(v, r.row->bbox_min); });
  t.column<double>("bbox_max", 3, "m", "bounding box of the surface, max corner",
                   [](const R& r, auto& v) { append(v, r.row->bbox_max); });
}

struct WindowRef {
  const SceneResult* scene;
  std::int64_t scene_row;
  const FloorWindowRow* row;
};

void write_floor_windows(OutputReport& rep, const parallel::Comm& comm, const h5::Group& root,
                         const std::vector<const SceneResult*>& scenes, const OutputOptions& o) {
  const std::int64_t first_row = comm.exscan(static_cast<std::int64_t>(scenes.size()));
  std::vector<WindowRef> refs;
  for (std::size_t i = 0; i < scenes.size(); ++i)
    for (const auto& w : scenes[i]->floor_windows)
      refs.push_back({scenes[i], first_row + static_cast<std::int64_t>(i), &w});
  std::vector<const WindowRef*> rows;
  for (const auto& r : refs) rows.push_back(&r);
  TableWriter<WindowRef> t(comm, root.create_group("floor_windows"), rows, o, rep);
  using R = WindowRef;
  using I = std::int64_t;
  h5::write_attribute(t.group(), "description",
                      "floor refinement windows, row-major over each scene's window grid "
                      "(index = iy * nx + ix); transform p' = R(rx, ry) (p - c) + c + tz e_z "
                      "about the centre c = (cx, cy, 0)");
  t.column<I>("scene_row", h5::one_dim, "", "row of the scene in /scenes",
              [](const R& r, auto& v) { v.push_back(r.scene_row); });
  t.column<double>("center", 2, "m", "window centre (x, y)",
                   [](const R& r, auto& v) { append(v, r.row->center); });
  t.column<double>("half_size", h5::one_dim, "m", "half the window side",
                   [](const R& r, auto& v) { v.push_back(r.row->half_size); });
  t.column<I>("floor_vertices", h5::one_dim, "", "floor vertices inside the window",
              [](const R& r, auto& v) { v.push_back(r.row->floor_vertices); });
  t.column<double>("tz", h5::one_dim, "m", "vertical translation",
                   [](const R& r, auto& v) { v.push_back(r.row->tz); });
  t.column<double>("rx", h5::one_dim, "rad", "rotation about +X (through the centre)",
                   [](const R& r, auto& v) { v.push_back(r.row->rx); });
  t.column<double>("ry", h5::one_dim, "rad", "rotation about +Y (through the centre)",
                   [](const R& r, auto& v) { v.push_back(r.row->ry); });
  t.column<std::int32_t>("iterations", h5::one_dim, "", "ICP iterations",
                         [](const R& r, auto& v) { v.push_back(r.row->iterations); });
  t.column<std::int8_t>("converged", h5::one_dim, "", "1 if the ICP met the tolerance",
                        [](const R& r, auto& v) { v.push_back(r.row->converged); });
  t.column<std::int8_t>("interpolated", h5::one_dim, "",
                        "1 if the transform was interpolated from neighbours",
                        [](const R& r, auto& v) { v.push_back(r.row->interpolated); });
  t.column<double>("rms_before", h5::one_dim, "m", "RMS floor z in the window before the fit",
                   [](const R& r, auto& v) { v.push_back(r.row->rms_before); });
  t.column<double>("rms_after", h5::one_dim, "m", "RMS residual after the fit",
                   [](const R& r, auto& v) { v.push_back(r.row->rms_after); });
  t.column<double>("inlier_fraction", h5::one_dim, "1",
                   "fraction of window floor vertices with a non-zero robust weight",
                   [](const R& r, auto& v) { v.push_back(r.row->inlier_fraction); });
}

struct ApproachRef {
  const SceneResult* scene;
  std::int64_t scene_row, receptacle_row, frame_row;
  const ApproachRow* row;
};

void write_approaches(OutputReport& rep, const parallel::Comm& comm, const h5::Group& root,
                      const std::vector<const SceneResult*>& scenes, const OutputOptions& o) {
  std::int64_t n_rec = 0, n_frames = 0;
  for (const auto* sc : scenes) {
    n_rec += static_cast<std::int64_t>(sc->receptacles.size());
    n_frames += row_counts(*sc).approach_frames;
  }
  const std::int64_t first_scene = comm.exscan(static_cast<std::int64_t>(scenes.size()));
  std::int64_t rec_row = comm.exscan(n_rec);
  std::int64_t frame_row = comm.exscan(n_frames);
  std::vector<ApproachRef> refs;
  for (std::size_t i = 0; i < scenes.size(); ++i) {
    const SceneResult& sc = *scenes[i];
    for (const auto& a : sc.approaches)
      refs.push_back({&sc, first_scene + static_cast<std::int64_t>(i), rec_row + a.receptacle,
                      frame_row + a.first_frame, &a});
    rec_row += static_cast<std::int64_t>(sc.receptacles.size());
    frame_row += row_counts(sc).approach_frames;
  }
  std::vector<const ApproachRef*> rows;
  for (const auto& r : refs) rows.push_back(&r);
  {
    TableWriter<ApproachRef> t(comm, root.create_group("approaches"), rows, o, rep);
    using R = ApproachRef;
    using I = std::int64_t;
    h5::write_attribute(t.group(), "description",
                        "walking clips aligned to end facing a receptacle, with the object placed "
                        "on it; the clip was moved by x -> Rz(yaw) x + translation (SMPL-X "
                        "parameters re-posed about the rest pelvis); its frames are rows "
                        "first_frame .. first_frame + num_frames - 1 of /approach_frames");
    t.column<I>("scene_row", h5::one_dim, "", "row of the scene in /scenes",
                [](const R& r, auto& v) { v.push_back(r.scene_row); });
    t.column<I>("scene_index", h5::one_dim, "", "catalogue index of the scene",
                [](const R& r, auto& v) { v.push_back(r.scene->index); });
    t.column<I>("receptacle_row", h5::one_dim, "", "row of the receptacle in /receptacles",
                [](const R& r, auto& v) { v.push_back(r.receptacle_row); });
    t.column<std::int32_t>("clip", h5::one_dim, "", "row of the walking clip in /clips",
                           [](const R& r, auto& v) { v.push_back(r.row->clip); });
    t.column<std::int32_t>("object", h5::one_dim, "",
                           "row of the placed object in /objects (-1: no placement found)",
                           [](const R& r, auto& v) { v.push_back(r.row->object); });
    t.column<double>("yaw", h5::one_dim, "rad", "rotation about +Z applied to the clip",
                     [](const R& r, auto& v) { v.push_back(r.row->yaw); });
    t.column<double>("translation", 3, "m", "translation applied after the rotation",
                     [](const R& r, auto& v) { append(v, r.row->translation); });
    t.column<double>("end_pelvis", 3, "m", "pelvis joint of the last frame",
                     [](const R& r, auto& v) { append(v, r.row->end_pelvis); });
    t.column<double>("target_point", 3, "m", "receptacle point the walk ends facing",
                     [](const R& r, auto& v) { append(v, r.row->target_point); });
    t.column<double>("facing_error", h5::one_dim, "rad",
                     "angle between the last frame's forward direction and the target",
                     [](const R& r, auto& v) { v.push_back(r.row->facing_error); });
    t.column<double>("edge_distance", h5::one_dim, "m",
                     "distance in the plane from the receptacle surface edge to the pelvis",
                     [](const R& r, auto& v) { v.push_back(r.row->edge_distance); });
    t.column<double>("max_penetration", h5::one_dim, "m",
                     "deepest body vertex inside the scene's collision field, all frames",
                     [](const R& r, auto& v) { v.push_back(r.row->max_penetration); });
    t.column<double>("inside_fraction", h5::one_dim, "1",
                     "largest per-frame fraction of body vertices in occupied voxels",
                     [](const R& r, auto& v) { v.push_back(r.row->inside_fraction); });
    t.column<double>("max_sole_deviation", h5::one_dim, "m",
                     "largest distance of a planted sole from the floor",
                     [](const R& r, auto& v) { v.push_back(r.row->max_sole_deviation); });
    t.column<double>("object_position", 3, "m",
                     "object frame origin (centre of its base) in the scene",
                     [](const R& r, auto& v) { append(v, r.row->object_position); });
    t.column<double>("object_yaw", h5::one_dim, "rad", "object rotation about +Z",
                     [](const R& r, auto& v) { v.push_back(r.row->object_yaw); });
    t.column<double>("object_gap", h5::one_dim, "m",
                     "largest gap between the object's base and the support surface",
                     [](const R& r, auto& v) { v.push_back(r.row->object_gap); });
    t.column<double>("object_penetration", h5::one_dim, "m",
                     "deepest object point below the support surface",
                     [](const R& r, auto& v) { v.push_back(r.row->object_penetration); });
    t.column<I>("first_frame", h5::one_dim, "", "first row in /approach_frames",
                [](const R& r, auto& v) { v.push_back(r.frame_row); });
    t.column<I>("num_frames", h5::one_dim, "", "frames of the approach (30 fps)",
                [](const R& r, auto& v) { v.push_back(r.row->num_frames); });
  }
}

struct GraspRef {
  const SceneResult* scene;
  std::int64_t scene_row, approach_row, contact_row;
  const GraspRow* row;
};

void write_grasps(OutputReport& rep, const parallel::Comm& comm, const h5::Group& root,
                  const std::vector<const SceneResult*>& scenes, const OutputOptions& o) {
  std::int64_t n_app = 0, n_contacts = 0;
  for (const auto* sc : scenes) {
    n_app += static_cast<std::int64_t>(sc->approaches.size());
    n_contacts += row_counts(*sc).grasp_contacts;
  }
  const std::int64_t first_scene = comm.exscan(static_cast<std::int64_t>(scenes.size()));
  std::int64_t app_row = comm.exscan(n_app);
  std::int64_t contact_row = comm.exscan(n_contacts);
  std::vector<GraspRef> refs;
  for (std::size_t i = 0; i < scenes.size(); ++i) {
    const SceneResult& sc = *scenes[i];
    for (const auto& g : sc.grasps)
      refs.push_back({&sc, first_scene + static_cast<std::int64_t>(i), app_row + g.approach,
                      contact_row + g.first_contact, &g});
    app_row += static_cast<std::int64_t>(sc.approaches.size());
    contact_row += row_counts(sc).grasp_contacts;
  }
  std::vector<const GraspRef*> rows;
  for (const auto& r : refs) rows.push_back(&r);
  {
    TableWriter<GraspRef> t(comm, root.create_group("grasps"), rows, o, rep);
    using R = GraspRef;
    using I = std::int64_t;
    h5::write_attribute(t.group(), "description",
                        "full-body grasps of the placed object at the end of each approach "
                        "(scene-aware multi-start least squares); the body's contact vertices "
                        "are rows first_contact .. first_contact + num_contacts - 1 of "
                        "/grasp_contacts");
    std::string blocks;
    for (int b = 0; b < kGraspBlocks; ++b) {
      if (b > 0) blocks += ',';
      blocks += grasp::block_name(static_cast<grasp::Block>(b));
    }
    h5::write_attribute(t.group(), "block_names", blocks);
    t.column<I>("scene_row", h5::one_dim, "", "row of the scene in /scenes",
                [](const R& r, auto& v) { v.push_back(r.scene_row); });
    t.column<I>("approach_row", h5::one_dim, "", "row of the approach in /approaches",
                [](const R& r, auto& v) { v.push_back(r.approach_row); });
    t.column<std::int8_t>("success", h5::one_dim, "",
                          "1 if the chosen grasp meets every hard limit (grasp.max_*)",
                          [](const R& r, auto& v) { v.push_back(r.row->success); });
    t.column<std::int8_t>("template", h5::one_dim, "", "grasp template: 0 power, 1 tripod, 2 pinch",
                          [](const R& r, auto& v) { v.push_back(r.row->kind); });
    t.strings("start", "start the chosen grasp was solved from (posture/approach)",
              [](const R& r) { return std::string(r.row->start.data()); });
    t.column<double>("transl", 3, "m", "SMPL-X transl",
                     [](const R& r, auto& v) { append(v, r.row->transl); });
    t.column<double>("global_orient", 3, "rad", "SMPL-X global_orient (axis-angle)",
                     [](const R& r, auto& v) { append(v, r.row->global_orient); });
    t.column<double>("body_pose", 63, "rad", "SMPL-X body_pose, 21 joints x axis-angle",
                     [](const R& r, auto& v) { append(v, r.row->body_pose); });
    t.column<double>("left_hand_pose", 45, "rad", "SMPL-X left_hand_pose (full axis-angle)",
                     [](const R& r, auto& v) { append(v, r.row->left_hand_pose); });
    t.column<double>("right_hand_pose", 45, "rad", "SMPL-X right_hand_pose (full axis-angle)",
                     [](const R& r, auto& v) { append(v, r.row->right_hand_pose); });
    t.column<double>("scene_penetration", h5::one_dim, "1",
                     "fraction of body vertices in occupied scene voxels (column-filled)",
                     [](const R& r, auto& v) { v.push_back(r.row->scene_penetration); });
    t.column<double>("floor_penetration", h5::one_dim, "1",
                     "fraction of foot vertices below the floor",
                     [](const R& r, auto& v) { v.push_back(r.row->floor_penetration); });
    t.column<double>("hand_mean_depth", h5::one_dim, "m",
                     "mean depth of the hand vertices inside the object",
                     [](const R& r, auto& v) { v.push_back(r.row->hand_mean_depth); });
    t.column<double>("hand_max_depth", h5::one_dim, "m", "deepest hand vertex inside the object",
                     [](const R& r, auto& v) { v.push_back(r.row->hand_max_depth); });
    t.column<double>("fingertip_distance", 5, "m",
                     "distance of each fingertip to the object (index, middle, pinky, ring, "
                     "thumb)",
                     [](const R& r, auto& v) { append(v, r.row->fingertip_distance); });
    t.column<double>("palm_distance", h5::one_dim, "m", "palm centre to the object surface",
                     [](const R& r, auto& v) { v.push_back(r.row->palm_distance); });
    t.column<double>("feet_height", h5::one_dim, "m", "height of the lower foot above the floor",
                     [](const R& r, auto& v) { v.push_back(r.row->feet_height); });
    t.column<double>("surface_penetration", h5::one_dim, "1",
                     "fraction of foot vertices below the local floor surface",
                     [](const R& r, auto& v) { v.push_back(r.row->surface_penetration); });
    t.column<double>("surface_depth", h5::one_dim, "m",
                     "deepest foot vertex below the local floor surface",
                     [](const R& r, auto& v) { v.push_back(r.row->surface_depth); });
    t.column<double>("feet_surface_height", h5::one_dim, "m",
                     "the worse foot's lowest sole vertex, distance to the floor surface",
                     [](const R& r, auto& v) { v.push_back(r.row->feet_surface_height); });
    t.column<std::int32_t>("fingertips_in_contact", h5::one_dim, "",
                           "fingertips within 5 mm of the object",
                           [](const R& r, auto& v) { v.push_back(r.row->fingertips_in_contact); });
    t.column<std::int8_t>("palm_contact", h5::one_dim, "", "1 if the palm is within 5 mm",
                          [](const R& r, auto& v) { v.push_back(r.row->palm_contact); });
    t.column<std::int32_t>("candidates", h5::one_dim, "", "starts solved",
                           [](const R& r, auto& v) { v.push_back(r.row->candidates); });
    t.column<std::int32_t>("accepted_candidates", h5::one_dim, "",
                           "starts whose solution met every hard limit",
                           [](const R& r, auto& v) { v.push_back(r.row->accepted_candidates); });
    t.column<std::int32_t>("iterations", h5::one_dim, "", "solver iterations over all starts",
                           [](const R& r, auto& v) { v.push_back(r.row->iterations); });
    t.column<std::int32_t>("failed_limits", h5::one_dim, "",
                           "hard limits the chosen grasp violates, bit flags: 1 scene "
                           "penetration, 2 floor penetration, 4 feet height, 8 hand contact "
                           "(fingertips or palm), 16 hand depth; 0 = success",
                           [](const R& r, auto& v) { v.push_back(r.row->failed_limits); });
    t.column<std::int8_t>("hand_resolve", h5::one_dim, "",
                          "hand-only contact re-solve of the chosen start: 0 not run, 1 run and "
                          "not kept, 2 run and kept",
                          [](const R& r, auto& v) { v.push_back(r.row->hand_resolve); });
    t.column<double>("initial_cost", h5::one_dim, "",
                     "least-squares cost of the chosen start before solving",
                     [](const R& r, auto& v) { v.push_back(r.row->initial_cost); });
    t.column<double>("cost", h5::one_dim, "", "final least-squares cost of the chosen start",
                     [](const R& r, auto& v) { v.push_back(r.row->cost); });
    t.column<double>("block_costs", kGraspBlocks, "",
                     "final cost per residual block of the chosen start (names, in order, in "
                     "the /grasps attribute block_names; they sum to cost)",
                     [](const R& r, auto& v) { append(v, r.row->block_costs); });
    t.column<I>("first_contact", h5::one_dim, "", "first row in /grasp_contacts",
                [](const R& r, auto& v) { v.push_back(r.contact_row); });
    t.column<I>("num_contacts", h5::one_dim, "", "body vertices within 2 cm of the object",
                [](const R& r, auto& v) { v.push_back(r.row->num_contacts); });
  }
}

struct SequenceRef {
  const SceneResult* scene;
  std::int64_t scene_row, approach_row, grasp_row, frame_row;
  const SequenceRow* row;
  const ApproachRow* approach;
};
struct SequenceFrameRef {
  std::int64_t sequence_row, contact_row;
  const SequenceFrame* frame;
};

void write_sequences(OutputReport& rep, const parallel::Comm& comm, const h5::Group& root,
                     const std::vector<const SceneResult*>& scenes, const OutputOptions& o) {
  std::int64_t n_app = 0, n_grasp = 0, n_frames = 0;
  for (const auto* sc : scenes) {
    n_app += static_cast<std::int64_t>(sc->approaches.size());
    n_grasp += static_cast<std::int64_t>(sc->grasps.size());
    n_frames += row_counts(*sc).sequence_frames;
  }
  const std::int64_t first_scene = comm.exscan(static_cast<std::int64_t>(scenes.size()));
  std::int64_t app_row = comm.exscan(n_app), grasp_row = comm.exscan(n_grasp);
  std::int64_t frame_row = comm.exscan(n_frames);
  std::vector<SequenceRef> refs;
  for (std::size_t i = 0; i < scenes.size(); ++i) {
    const SceneResult& sc = *scenes[i];
    for (const auto& q : sc.sequences)
      refs.push_back({&sc, first_scene + static_cast<std::int64_t>(i), app_row + q.approach,
                      q.grasp >= 0 ? grasp_row + q.grasp : -1,
                      q.num_frames > 0 ? frame_row + q.first_frame : -1, &q,
                      &sc.approaches[static_cast<std::size_t>(q.approach)]});
    app_row += static_cast<std::int64_t>(sc.approaches.size());
    grasp_row += static_cast<std::int64_t>(sc.grasps.size());
    frame_row += row_counts(sc).sequence_frames;
  }
  std::vector<const SequenceRef*> rows;
  for (const auto& r : refs) rows.push_back(&r);
  {
    TableWriter<SequenceRef> t(comm, root.create_group("sequences"), rows, o, rep);
    using R = SequenceRef;
    using I = std::int64_t;
    h5::write_attribute(t.group(), "description",
                        "one sample per grasp: the approach's walk up to a boundary frame, the "
                        "infill to the grasp and the held grasp as one motion (docs/sequences.md); "
                        "kept samples have frames first_frame .. first_frame + num_frames - 1 of "
                        "/sequence_frames, dropped ones (kept = 0) their reason and no frames");
    h5::write_attribute(t.group(), "version", std::int64_t{3});
    t.column<I>("scene_row", h5::one_dim, "", "row of the scene in /scenes",
                [](const R& r, auto& v) { v.push_back(r.scene_row); });
    t.column<I>("scene_index", h5::one_dim, "", "catalogue index of the scene",
                [](const R& r, auto& v) { v.push_back(r.scene->index); });
    t.column<I>("approach_row", h5::one_dim, "", "row of the approach in /approaches",
                [](const R& r, auto& v) { v.push_back(r.approach_row); });
    t.column<I>("grasp_row", h5::one_dim, "", "row of the grasp in /grasps",
                [](const R& r, auto& v) { v.push_back(r.grasp_row); });
    t.column<I>("receptacle", h5::one_dim, "", "receptacle index within the scene",
                [](const R& r, auto& v) { v.push_back(r.approach->receptacle); });
    t.column<I>("clip", h5::one_dim, "", "row of the walking clip in /clips",
                [](const R& r, auto& v) { v.push_back(r.approach->clip); });
    t.column<I>("object", h5::one_dim, "", "row of the object in /objects",
                [](const R& r, auto& v) { v.push_back(r.approach->object); });
    t.column<double>("object_position", 3, "m", "object frame origin (centre of its base)",
                     [](const R& r, auto& v) { append(v, r.approach->object_position); });
    t.column<double>("object_yaw", h5::one_dim, "rad", "object rotation about +Z",
                     [](const R& r, auto& v) { v.push_back(r.approach->object_yaw); });
    t.column<std::int8_t>("kept", h5::one_dim, "", "1 if the sample passed the quality filter",
                          [](const R& r, auto& v) { v.push_back(r.row->drop == 0 ? 1 : 0); });
    t.strings("drop_reason", "kept, or the first quality check it failed (docs/sequences.md)",
              [](const R& r) {
                return std::string(sequence_drop_name(static_cast<SequenceDrop>(r.row->drop)));
              });
    t.column<std::int8_t>("forward_correction", h5::one_dim, "",
                          "0 none, 1 walk trimmed (boundary before the walk's last double "
                          "support), 2 another grasp candidate chosen",
                          [](const R& r, auto& v) { v.push_back(r.row->forward_correction); });
    t.column<std::int8_t>("repairs", h5::one_dim, "",
                          "infills re-planned after one entering the scene or the object",
                          [](const R& r, auto& v) { v.push_back(r.row->repairs); });
    t.column<std::int32_t>("grasp_candidate", h5::one_dim, "", "grasp candidate used",
                           [](const R& r, auto& v) { v.push_back(r.row->candidate); });
    t.column<I>("first_frame", h5::one_dim, "", "first row in /sequence_frames (-1: dropped)",
                [](const R& r, auto& v) { v.push_back(r.frame_row); });
    t.column<I>("num_frames", h5::one_dim, "", "walk + infill + grasp frames (0: dropped)",
                [](const R& r, auto& v) { v.push_back(r.row->num_frames); });
    t.column<std::int32_t>("walk_frames", h5::one_dim, "",
                           "frames of the walk (approach frames 0 .. walk_frames - 1)",
                           [](const R& r, auto& v) { v.push_back(r.row->walk_frames); });
    t.column<std::int32_t>("infill_frames", h5::one_dim, "", "frames of the infill",
                           [](const R& r, auto& v) { v.push_back(r.row->infill_frames); });
    t.column<std::int32_t>("grasp_frames", h5::one_dim, "", "frames of the held grasp pose",
                           [](const R& r, auto& v) { v.push_back(r.row->grasp_frames); });
    t.column<std::int32_t>("trimmed_frames", h5::one_dim, "",
                           "approach frames after the boundary, not used",
                           [](const R& r, auto& v) { v.push_back(r.row->trimmed_frames); });
    t.column<std::int32_t>("steps", h5::one_dim, "", "foot steps in the infill",
                           [](const R& r, auto& v) { v.push_back(r.row->steps); });
    const auto num = [&t](const std::string& name, const std::string& unit, const std::string& doc,
                          double SequenceRow::*m) {
      t.column<double>(name, h5::one_dim, unit, doc,
                       [m](const R& r, auto& v) { v.push_back(r.row->*m); });
    };
    num("fps", "1/s", "frame rate", &SequenceRow::fps);
    num("infill_duration", "s", "duration of the infill", &SequenceRow::infill_duration);
    num("infill_distance", "m", "pelvis chord from the boundary to the grasp, horizontal",
        &SequenceRow::infill_distance);
    num("forward", "m", "grasp pelvis ahead of the boundary pelvis along its heading",
        &SequenceRow::forward);
    num("lateral", "m", "grasp pelvis to the left (+) of the boundary heading",
        &SequenceRow::lateral);
    num("turn", "rad", "heading change from the boundary to the grasp", &SequenceRow::turn);
    num("scene_depth", "m", "deepest body vertex inside the scene, infill frames",
        &SequenceRow::scene_depth);
    num("inside_fraction", "1", "largest fraction of body vertices in occupied voxels, infill",
        &SequenceRow::inside_fraction);
    num("object_depth", "m", "deepest body vertex inside the object, infill frames",
        &SequenceRow::object_depth);
    num("floor_penetration", "m", "deepest foot or lower-leg vertex below the floor, infill",
        &SequenceRow::floor_penetration);
    num("surface_depth", "m",
        "deepest foot or lower-leg vertex below the floor surface, all frames",
        &SequenceRow::surface_depth);
    num("surface_fraction", "1",
        "fraction of foot and lower-leg vertex-frames below the floor surface, all frames",
        &SequenceRow::surface_fraction);
    num("sole_gap", "m", "largest height of the lower sole above the floor surface, all frames",
        &SequenceRow::sole_gap);
    num("floating", "m", "highest lower foot in an infill frame with both feet off the floor",
        &SequenceRow::floating);
    t.column<std::int32_t>("floating_frames", h5::one_dim, "",
                           "infill frames with both feet off the floor",
                           [](const R& r, auto& v) { v.push_back(r.row->floating_frames); });
    num("walk_skating", "m/s", "fastest planted sole vertex in the walk frames",
        &SequenceRow::walk_skating);
    num("infill_skating", "m/s", "fastest planted sole vertex in the infill",
        &SequenceRow::infill_skating);
    num("infill_mean_skating", "m/s", "mean speed of planted sole vertices in the infill",
        &SequenceRow::infill_mean_skating);
    num("boundary_velocity_jump", "m/s", "largest joint velocity change at the boundary frame",
        &SequenceRow::boundary_velocity_jump);
    num("walk_velocity_jump", "m/s",
        "the walk's own largest joint velocity change (frames 1 .. boundary - 1)",
        &SequenceRow::walk_velocity_jump);
    num("grasp_velocity_jump", "m/s", "largest joint velocity change at the first grasp frame",
        &SequenceRow::grasp_velocity_jump);
    num("max_velocity_jump", "m/s", "largest joint velocity change, infill and both ends",
        &SequenceRow::max_velocity_jump);
    num("max_acceleration_jump", "m/s^2", "largest joint acceleration change, infill",
        &SequenceRow::max_acceleration_jump);
    num("ik_error", "m", "largest miss of a planted ankle target", &SequenceRow::ik_error);
  }
}

/// The four large tables (/approach_frames, /grasp_contacts, /sequence_frames,
/// /sequence_contacts), written in batches of at most OutputOptions::batch_bytes of results per
/// rank: a stored result (scene_store.hpp) is read back for its batch only. Row offsets are the
/// exclusive scans of the scenes' row counts, as the small tables that refer to them use.
void write_row_tables(OutputReport& rep, const parallel::Comm& comm, const h5::Group& root,
                      const std::vector<const SceneResult*>& scenes, const OutputOptions& o) {
  using I = std::int64_t;
  RowCounts local;
  I n_seq = 0;
  for (const auto* sc : scenes) {
    const RowCounts c = row_counts(*sc);
    local.approach_frames += c.approach_frames;
    local.grasp_contacts += c.grasp_contacts;
    local.sequence_frames += c.sequence_frames;
    local.sequence_contacts += c.sequence_contacts;
    n_seq += static_cast<I>(sc->sequences.size());
  }
  RowCounts first;  // this rank's first row of each table
  first.approach_frames = comm.exscan(local.approach_frames);
  first.grasp_contacts = comm.exscan(local.grasp_contacts);
  first.sequence_frames = comm.exscan(local.sequence_frames);
  first.sequence_contacts = comm.exscan(local.sequence_contacts);
  const I first_seq = comm.exscan(n_seq);
  const auto total = [&comm](I n) { return comm.allreduce(n, parallel::Op::sum); };

  RowTableWriter<ApproachFrame> af(comm, root.create_group("approach_frames"),
                                   total(local.approach_frames), o, rep);
  {
    auto& t = af;
    using F = ApproachFrame;
    h5::write_attribute(t.group(), "description",
                        "SMPL-X parameters of every approach frame (hands, jaw, eyes: zero); "
                        "Z-up world of the scene");
    t.column<double>("transl", 3, "m", "SMPL-X transl",
                     [](const F& f, auto& v) { append(v, f.transl); });
    t.column<double>("global_orient", 3, "rad", "SMPL-X global_orient (axis-angle)",
                     [](const F& f, auto& v) { append(v, f.global_orient); });
    t.column<double>("body_pose", 63, "rad", "SMPL-X body_pose, 21 joints x axis-angle",
                     [](const F& f, auto& v) { append(v, f.body_pose); });
  }
  RowTableWriter<std::uint32_t> gc(comm, root.create_group("grasp_contacts"),
                                   total(local.grasp_contacts), o, rep);
  gc.column<std::int32_t>(
      "vertex", h5::one_dim, "", "body-model vertex within 2 cm of the object surface",
      [](const std::uint32_t& c, auto& v) { v.push_back(static_cast<std::int32_t>(c)); });
  RowTableWriter<SequenceFrameRef> sf(comm, root.create_group("sequence_frames"),
                                      total(local.sequence_frames), o, rep);
  {
    auto& t = sf;
    using F = SequenceFrameRef;
    h5::write_attribute(t.group(), "description",
                        "SMPL-X parameters of every frame of every kept sequence (jaw and eyes "
                        "zero; Z-up world of the scene) and its contact labels: rows "
                        "first_contact .. + num_object_contacts - 1 of /sequence_contacts touch "
                        "the object, the next num_floor_contacts the floor");
    t.column<I>("sequence_row", h5::one_dim, "", "row of the sequence in /sequences",
                [](const F& f, auto& v) { v.push_back(f.sequence_row); });
    t.column<std::int8_t>("segment", h5::one_dim, "", "0 walk, 1 infill, 2 grasp",
                          [](const F& f, auto& v) { v.push_back(f.frame->segment); });
    t.column<double>("transl", 3, "m", "SMPL-X transl",
                     [](const F& f, auto& v) { append(v, f.frame->transl); });
    t.column<double>("global_orient", 3, "rad", "SMPL-X global_orient (axis-angle)",
                     [](const F& f, auto& v) { append(v, f.frame->global_orient); });
    t.column<double>("body_pose", 63, "rad", "SMPL-X body_pose, 21 joints x axis-angle",
                     [](const F& f, auto& v) { append(v, f.frame->body_pose); });
    t.column<double>("left_hand_pose", 45, "rad", "SMPL-X left_hand_pose (full axis-angle)",
                     [](const F& f, auto& v) { append(v, f.frame->left_hand_pose); });
    t.column<double>("right_hand_pose", 45, "rad", "SMPL-X right_hand_pose (full axis-angle)",
                     [](const F& f, auto& v) { append(v, f.frame->right_hand_pose); });
    t.column<I>("first_contact", h5::one_dim, "", "first row in /sequence_contacts",
                [](const F& f, auto& v) { v.push_back(f.contact_row); });
    t.column<std::int32_t>("num_object_contacts", h5::one_dim, "",
                           "body vertices within sequences.object_contact_band of the object",
                           [](const F& f, auto& v) { v.push_back(f.frame->num_object_contacts); });
    t.column<std::int32_t>("num_floor_contacts", h5::one_dim, "",
                           "foot and lower-leg vertices within sequences.floor_contact_band of "
                           "the floor",
                           [](const F& f, auto& v) { v.push_back(f.frame->num_floor_contacts); });
  }
  RowTableWriter<std::uint32_t> sc_(comm, root.create_group("sequence_contacts"),
                                    total(local.sequence_contacts), o, rep);
  sc_.column<std::int32_t>(
      "vertex", h5::one_dim, "", "body-model vertex in contact (object, then floor, per frame)",
      [](const std::uint32_t& c, auto& v) { v.push_back(static_cast<std::int32_t>(c)); });

  // Batches of consecutive scenes of at most batch_bytes (a scene alone may be larger).
  std::vector<std::size_t> batch_begin{0};
  {
    std::int64_t bytes = 0;
    for (std::size_t i = 0; i < scenes.size(); ++i) {
      const RowCounts c = row_counts(*scenes[i]);
      const std::int64_t b =
          c.approach_frames * static_cast<I>(sizeof(ApproachFrame)) +
          (c.grasp_contacts + c.sequence_contacts) * static_cast<I>(sizeof(std::uint32_t)) +
          c.sequence_frames * static_cast<I>(sizeof(SequenceFrame));
      if (bytes > 0 && bytes + b > o.batch_bytes) {
        batch_begin.push_back(i);
        bytes = 0;
      }
      bytes += b;
    }
    batch_begin.push_back(scenes.size());
  }
  const auto my_batches = static_cast<I>(batch_begin.size() - 1);
  const I batches = comm.allreduce(my_batches, parallel::Op::max);
  RowCounts at = first;
  I seq_row = first_seq;
  for (I k = 0; k < batches; ++k) {
    std::vector<SceneResult> loaded;  // the stored results of this batch, read back
    std::vector<const SceneResult*> batch;
    if (k < my_batches) {
      const std::size_t lo = batch_begin[static_cast<std::size_t>(k)];
      const std::size_t hi = batch_begin[static_cast<std::size_t>(k) + 1];
      loaded.reserve(hi - lo);
      for (std::size_t i = lo; i < hi; ++i) {
        if (scenes[i]->stored.stripped) {
          loaded.push_back(load_stored(*scenes[i]));
          batch.push_back(&loaded.back());
        } else {
          batch.push_back(scenes[i]);
        }
      }
    }
    std::vector<const ApproachFrame*> afr;
    std::vector<const std::uint32_t*> gcr, scr;
    std::vector<SequenceFrameRef> frefs;
    I contact_row = at.sequence_contacts;
    for (const SceneResult* s : batch) {
      for (const auto& f : s->approach_frames) afr.push_back(&f);
      for (const auto& c : s->grasp_contacts) gcr.push_back(&c);
      for (std::size_t q = 0; q < s->sequences.size(); ++q) {
        const SequenceRow& row = s->sequences[q];
        for (std::int32_t f = 0; f < row.num_frames; ++f) {
          const SequenceFrame& fr =
              s->sequence_frames[static_cast<std::size_t>(row.first_frame + f)];
          frefs.push_back({seq_row + static_cast<I>(q), contact_row + fr.first_contact, &fr});
        }
      }
      for (const auto& c : s->sequence_contacts) scr.push_back(&c);
      seq_row += static_cast<I>(s->sequences.size());
      contact_row += static_cast<I>(s->sequence_contacts.size());
    }
    std::vector<const SequenceFrameRef*> sfr;
    for (const auto& r : frefs) sfr.push_back(&r);
    af.write(afr, at.approach_frames);
    gc.write(gcr, at.grasp_contacts);
    sf.write(sfr, at.sequence_frames);
    sc_.write(scr, at.sequence_contacts);
    at.approach_frames += static_cast<I>(afr.size());
    at.grasp_contacts += static_cast<I>(gcr.size());
    at.sequence_frames += static_cast<I>(sfr.size());
    at.sequence_contacts += static_cast<I>(scr.size());
  }
}

struct AugmentationRef {
  const SceneResult* scene;
  std::int64_t scene_row, approach_row, grasp_row, sequence_row, point_row;
  const AugmentationRow* row;
};

void write_augmentations(OutputReport& rep, const parallel::Comm& comm, const h5::Group& root,
                         const std::vector<const SceneResult*>& scenes, const OutputOptions& o) {
  std::int64_t n_app = 0, n_grasp = 0, n_seq = 0, n_points = 0;
  for (const auto* sc : scenes) {
    n_app += static_cast<std::int64_t>(sc->approaches.size());
    n_grasp += static_cast<std::int64_t>(sc->grasps.size());
    n_seq += static_cast<std::int64_t>(sc->sequences.size());
    n_points += static_cast<std::int64_t>(sc->augmentation_points.size());
  }
  const std::int64_t first_scene = comm.exscan(static_cast<std::int64_t>(scenes.size()));
  std::int64_t app_row = comm.exscan(n_app), grasp_row = comm.exscan(n_grasp);
  std::int64_t seq_row = comm.exscan(n_seq), point_row = comm.exscan(n_points);
  std::vector<AugmentationRef> refs;
  std::vector<const AugmentationPoint*> points;
  for (std::size_t i = 0; i < scenes.size(); ++i) {
    const SceneResult& sc = *scenes[i];
    for (const auto& a : sc.augmentations)
      refs.push_back({&sc, first_scene + static_cast<std::int64_t>(i), app_row + a.approach,
                      grasp_row + a.grasp, a.sequence >= 0 ? seq_row + a.sequence : -1,
                      point_row + a.first_point, &a});
    for (const auto& p : sc.augmentation_points) points.push_back(&p);
    app_row += static_cast<std::int64_t>(sc.approaches.size());
    grasp_row += static_cast<std::int64_t>(sc.grasps.size());
    seq_row += static_cast<std::int64_t>(sc.sequences.size());
    point_row += static_cast<std::int64_t>(sc.augmentation_points.size());
  }
  std::vector<const AugmentationRef*> rows;
  for (const auto& r : refs) rows.push_back(&r);
  {
    TableWriter<AugmentationRef> t(comm, root.create_group("augmentation"), rows, o, rep);
    using R = AugmentationRef;
    using I = std::int64_t;
    h5::write_attribute(t.group(), "description",
                        "augmented grasp pelvis positions (the paper's appendix A), one row per "
                        "sample with a successful grasp: the points left after each filter and "
                        "the kept ones, rows first_point .. first_point + num_points - 1 of "
                        "/augmentation_points (docs/dataset.md)");
    h5::write_attribute(t.group(), "version", std::int64_t{1});
    t.column<I>("scene_row", h5::one_dim, "", "row of the scene in /scenes",
                [](const R& r, auto& v) { v.push_back(r.scene_row); });
    t.column<I>("approach_row", h5::one_dim, "", "row of the approach in /approaches",
                [](const R& r, auto& v) { v.push_back(r.approach_row); });
    t.column<I>("grasp_row", h5::one_dim, "", "row of the grasp in /grasps",
                [](const R& r, auto& v) { v.push_back(r.grasp_row); });
    t.column<I>("sequence_row", h5::one_dim, "",
                "row of the sample in /sequences (-1: sequences.enabled = false)",
                [](const R& r, auto& v) { v.push_back(r.sequence_row); });
    t.column<double>("object_centre", 3, "m",
                     "centre of the ball: the object's bounding-box centre",
                     [](const R& r, auto& v) { append(v, r.row->object_centre); });
    t.column<double>("pelvis", 3, "m", "pelvis joint of the grasp pose",
                     [](const R& r, auto& v) { append(v, r.row->pelvis); });
    const auto count = [&t](const std::string& name, const std::string& doc,
                            std::int64_t AugmentationRow::*m) {
      t.column<I>(name, h5::one_dim, "", doc, [m](const R& r, auto& v) { v.push_back(r.row->*m); });
    };
    count("sampled", "points drawn in the ball (augmentation.samples)", &AugmentationRow::sampled);
    count("not_above_receptacle", "of those, not over the receptacle's footprint",
          &AugmentationRow::not_above_receptacle);
    count("near_floor", "of those, at a height above the floor in range, over measured floor",
          &AugmentationRow::near_floor);
    count("in_band", "of those, within augmentation.height_band of the grasp pelvis height",
          &AugmentationRow::in_band);
    count("collision_free", "of those, with a free standing-room cuboid",
          &AugmentationRow::collision_free);
    count("kept", "of those, chosen by farthest-point sampling (num_points)",
          &AugmentationRow::kept);
    t.column<std::int8_t>("verified", h5::one_dim, "",
                          "1 when a grasp was synthesised from every kept point "
                          "(augmentation.verify)",
                          [](const R& r, auto& v) { v.push_back(r.row->verified); });
    t.column<std::int32_t>("verified_successes", h5::one_dim, "",
                           "kept points whose grasp meets every hard limit (0 unless verified)",
                           [](const R& r, auto& v) { v.push_back(r.row->verified_successes); });
    t.column<I>("first_point", h5::one_dim, "", "first row in /augmentation_points",
                [](const R& r, auto& v) { v.push_back(r.point_row); });
    t.column<I>("num_points", h5::one_dim, "", "rows in /augmentation_points",
                [](const R& r, auto& v) { v.push_back(r.row->num_points); });
  }
  TableWriter<AugmentationPoint> t(comm, root.create_group("augmentation_points"), points, o, rep);
  using P = AugmentationPoint;
  h5::write_attribute(t.group(), "description",
                      "the kept augmented pelvis positions of every /augmentation row, in the "
                      "order farthest-point sampling chose them");
  h5::write_attribute(t.group(), "version", std::int64_t{1});
  t.column<double>("position", 3, "m", "pelvis position",
                   [](const P& p, auto& v) { append(v, p.position); });
  t.column<double>("yaw", h5::one_dim, "rad",
                   "facing direction about +Z from +X: towards the object's centre",
                   [](const P& p, auto& v) { v.push_back(p.yaw); });
  t.column<std::int64_t>("sample", h5::one_dim, "", "index of the point among those drawn",
                         [](const P& p, auto& v) { v.push_back(p.sample); });
  t.column<std::int8_t>("grasp_success", h5::one_dim, "",
                        "the grasp synthesised from here meets every hard limit (-1: not "
                        "verified)",
                        [](const P& p, auto& v) { v.push_back(p.success); });
  t.column<std::int32_t>("failed_limits", h5::one_dim, "",
                         "hard limits that grasp violates, bit flags as /grasps failed_limits "
                         "(-1: not verified)",
                         [](const P& p, auto& v) { v.push_back(p.failed_limits); });
}

/// Library tables: identical on every rank, written by rank 0 alone (other ranks add 0 rows).
void write_libraries(OutputReport& rep, const parallel::Comm& comm, const h5::Group& root,
                     const RunInfo& info, const OutputOptions& o) {
  std::vector<const ClipInfo*> clips;
  std::vector<const ObjectInfo*> objects;
  if (comm.is_root()) {
    for (const auto& c : info.clips) clips.push_back(&c);
    for (const auto& b : info.objects) objects.push_back(&b);
  }
  {
    TableWriter<ClipInfo> t(comm, root.create_group("clips"), clips, o, rep);
    using R = ClipInfo;
    t.strings("id", "clip id (stable; sorted)", [](const R& r) { return r.id; });
    t.strings("source", "procedural, amass, babel or bvh", [](const R& r) { return r.source; });
    t.strings("file", "file the clip was read from (empty for procedural walks)",
              [](const R& r) { return r.file; });
    t.column<double>("fps", h5::one_dim, "1/s", "frame rate",
                     [](const R& r, auto& v) { v.push_back(r.fps); });
    t.column<double>("duration", h5::one_dim, "s", "first to last frame",
                     [](const R& r, auto& v) { v.push_back(r.duration); });
    t.column<std::int64_t>("frames", h5::one_dim, "", "number of frames",
                           [](const R& r, auto& v) { v.push_back(r.frames); });
    if (info.body_betas > 0)
      t.column<double>(
          "betas", info.body_betas, "",
          "SMPL-X shape coefficients the clip's frames (and its grasps and sequences) are "
          "posed with, zero-padded to body_betas; zeros: the model's template shape",
          [](const R& r, auto& v) { v.insert(v.end(), r.betas.begin(), r.betas.end()); });
  }
  {
    std::vector<const LibraryFailure*> failures;
    if (comm.is_root())
      for (const auto& f : info.library_failures) failures.push_back(&f);
    TableWriter<LibraryFailure> t(comm, root.create_group("library_failures"), failures, o, rep);
    using R = LibraryFailure;
    t.strings("kind", "clip or object", [](const R& r) { return r.kind; });
    t.strings("file", "the source (file, or builtin:<name>)", [](const R& r) { return r.file; });
    t.strings("reason", "why it was not used: file, place and what was expected",
              [](const R& r) { return r.reason; });
  }
  TableWriter<ObjectInfo> t(comm, root.create_group("objects"), objects, o, rep);
  using R = ObjectInfo;
  t.strings("id", "object id", [](const R& r) { return r.id; });
  t.strings("source", "mesh file, or 'built-in'", [](const R& r) { return r.source; });
  t.strings("category", "object category", [](const R& r) { return r.category; });
  t.column<double>("extent", 3, "m", "bounding box size in the object frame",
                   [](const R& r, auto& v) { append(v, r.extent); });
  t.column<double>("volume", h5::one_dim, "m^3", "enclosed volume",
                   [](const R& r, auto& v) { v.push_back(r.volume); });
  t.column<std::int64_t>("vertices", h5::one_dim, "", "mesh vertices",
                         [](const R& r, auto& v) { v.push_back(r.vertices); });
  t.column<std::int64_t>("faces", h5::one_dim, "", "mesh triangles",
                         [](const R& r, auto& v) { v.push_back(r.faces); });
  t.column<std::int8_t>("watertight", h5::one_dim, "", "1 if the mesh is closed and manifold",
                        [](const R& r, auto& v) { v.push_back(r.watertight); });
  t.column<std::uint8_t>("split", h5::one_dim, "",
                         "split whose scenes may use the object: 0 train, 1 val, 2 test, 255 none",
                         [](const R& r, auto& v) { v.push_back(r.split); });
}

/// /splits: attributes only (the codes are the split columns of /scenes and /objects).
void write_splits(const h5::Group& root, const RunInfo& info) {
  const h5::Group g = root.create_group("splits");
  h5::write_attribute(g, "description",
                      "train / val / test by scene with disjoint object sets: the codes are "
                      "/scenes/split and /objects/split (docs/dataset.md)");
  std::string names;
  for (const auto& n : split_names()) names += (names.empty() ? "" : ",") + n;
  h5::write_attribute(g, "names", names);
  h5::write_attribute(
      g, "proportions",
      std::vector<double>(info.splits.proportions.begin(), info.splits.proportions.end()));
  h5::write_attribute(g, "object_proportions",
                      std::vector<double>(info.splits.object_proportions.begin(),
                                          info.splits.object_proportions.end()));
  h5::write_attribute(g, "source", info.splits.source);
  h5::write_attribute(g, "seed", info.splits.seed);
}

/// /statistics: rows train, val, test, all (statistics.hpp), written by rank 0.
void write_statistics(OutputReport& rep, const parallel::Comm& comm, const h5::Group& root,
                      const RunInfo& info, const OutputOptions& o) {
  std::vector<const SplitStatistics*> rows;
  if (comm.is_root())
    for (const auto& r : info.statistics.rows) rows.push_back(&r);
  TableWriter<SplitStatistics> t(comm, root.create_group("statistics"), rows, o, rep);
  using R = SplitStatistics;
  using I = std::int64_t;
  h5::write_attribute(t.group(), "description",
                      "the dataset per split (rows train, val, test, all): samples, frames, "
                      "scenes, objects, drops by reason and quality figures of the kept "
                      "samples, computed from the other tables (docs/dataset.md)");
  h5::write_attribute(t.group(), "version", std::int64_t{1});
  t.strings("split", "train, val, test, or all", [](const R& r) { return r.name; });
  const auto count = [&](const char* name, const char* description, I R::*field) {
    t.column<I>(name, h5::one_dim, "", description,
                [field](const R& r, auto& v) { v.push_back(r.*field); });
  };
  count("scenes", "processed scenes (rows of /scenes)", &R::scenes);
  count("scenes_with_samples", "scenes with at least one kept sample", &R::scenes_with_samples);
  count("objects", "library objects of the split's object set (/objects/split)", &R::objects);
  count("objects_used", "distinct objects of the kept samples", &R::objects_used);
  count("attempted", "samples tried (rows of /sequences)", &R::attempted);
  count("samples", "kept motion samples", &R::samples);
  count("frames", "frames of the kept samples", &R::frames);
  count("grasps", "grasps synthesised (rows of /grasps)", &R::grasps);
  count("grasp_successes", "grasps meeting every hard limit", &R::grasp_successes);
  t.column<double>("mean_frames", h5::one_dim, "", "frames per kept sample",
                   [](const R& r, auto& v) { v.push_back(r.mean_frames); });
  t.column<double>("mean_seconds", h5::one_dim, "s", "duration per kept sample",
                   [](const R& r, auto& v) { v.push_back(r.mean_seconds); });
  for (int d = 1; d < kNumSequenceDrops; ++d) {
    const std::string name = sequence_drop_name(static_cast<SequenceDrop>(d));
    t.column<I>("drop_" + name, h5::one_dim, "",
                "samples dropped for " + name + " (/sequences/drop_reason)",
                [d](const R& r, auto& v) { v.push_back(r.drops[static_cast<std::size_t>(d)]); });
  }
  for (std::size_t f = 0; f < static_cast<std::size_t>(kNumQualityFigures); ++f) {
    const QualityFigure& q = quality_figures()[f];
    const std::string c = q.column;
    t.column<double>(c + "_mean", h5::one_dim, q.units,
                     "mean over the kept samples of /sequences/" + c + " (" + q.description + ")",
                     [f](const R& r, auto& v) { v.push_back(r.quality_mean[f]); });
    t.column<double>(c + "_max", h5::one_dim, q.units,
                     "max over the kept samples of /sequences/" + c,
                     [f](const R& r, auto& v) { v.push_back(r.quality_max[f]); });
  }
}

void write_skipped(OutputReport& rep, const parallel::Comm& comm, const h5::Group& root,
                   const std::vector<const SceneResult*>& rows, const OutputOptions& o) {
  TableWriter<SceneResult> t(comm, root.create_group("skipped"), rows, o, rep);
  using R = SceneResult;
  t.column<std::int64_t>("index", h5::one_dim, "", "catalogue index of the scene",
                         [](const R& r, auto& v) { v.push_back(r.index); });
  t.strings("id", "scene id", [](const R& r) { return r.id; });
  t.strings("source", "folder the scene was read from, or 'procedural'",
            [](const R& r) { return r.source; });
  t.strings("stage",
            "pipeline stage that failed (load, validate, floor, collision, receptacles, "
            "approaches, export)",
            [](const R& r) { return r.skip_stage; });
  t.strings("reason", "error message naming the file, the place and what was expected",
            [](const R& r) { return r.skip_reason; });
}

void write_timing(OutputReport& rep, const parallel::Comm& comm, const h5::Group& root,
                  const std::vector<const SceneResult*>& rows, const OutputOptions& o) {
  TableWriter<SceneResult> t(comm, root.create_group("timing"), rows, o, rep);
  using R = SceneResult;
  h5::write_attribute(t.group(), "description",
                      "per-scene timing and placement, rows as /scenes then /skipped order "
                      "merged by catalogue index; varies between runs (not part of the dataset)");
  t.column<std::int64_t>("index", h5::one_dim, "", "catalogue index of the scene",
                         [](const R& r, auto& v) { v.push_back(r.index); });
  t.column<std::int32_t>("rank", h5::one_dim, "", "MPI rank that processed the scene",
                         [](const R& r, auto& v) { v.push_back(r.times.rank); });
  t.column<std::int32_t>("threads", h5::one_dim, "", "OpenMP threads of that rank",
                         [](const R& r, auto& v) { v.push_back(r.times.threads); });
  t.column<double>("load", h5::one_dim, "s", "load and summary time",
                   [](const R& r, auto& v) { v.push_back(r.times.load); });
  t.column<double>("floor", h5::one_dim, "s", "floor refinement",
                   [](const R& r, auto& v) { v.push_back(r.times.floor); });
  t.column<double>("collision", h5::one_dim, "s", "voxelisation, column fill and distance field",
                   [](const R& r, auto& v) { v.push_back(r.times.collision); });
  t.column<double>("receptacles", h5::one_dim, "s", "receptacle extraction",
                   [](const R& r, auto& v) { v.push_back(r.times.receptacles); });
  t.column<double>("alignment", h5::one_dim, "s", "walk-to-scene alignment",
                   [](const R& r, auto& v) { v.push_back(r.times.alignment); });
  t.column<double>("placement", h5::one_dim, "s", "object placement",
                   [](const R& r, auto& v) { v.push_back(r.times.placement); });
  t.column<double>("grasp", h5::one_dim, "s", "grasp synthesis",
                   [](const R& r, auto& v) { v.push_back(r.times.grasp); });
  t.column<double>("infill", h5::one_dim, "s", "sequence stage: boundary, infill and its checks",
                   [](const R& r, auto& v) { v.push_back(r.times.infill); });
  t.column<double>("contacts", h5::one_dim, "s",
                   "sequence stage: posing every frame, contacts, metrics, filter",
                   [](const R& r, auto& v) { v.push_back(r.times.contacts); });
  t.column<double>("augmentation", h5::one_dim, "s",
                   "augmented grasp positions, with their verifying grasps",
                   [](const R& r, auto& v) { v.push_back(r.times.augmentation); });
  t.column<double>("total", h5::one_dim, "s", "whole scene",
                   [](const R& r, auto& v) { v.push_back(r.times.total); });
}

void write_root_attributes(const h5::Group& root, const RunInfo& info, std::int64_t processed,
                           std::int64_t skipped) {
  h5::write_attribute(root, "schema_version", static_cast<std::int64_t>(kSchemaVersion));
  h5::write_attribute(root, "mogras_version", version());
  h5::write_attribute(root, "mogras_commit", git_commit());
  h5::write_attribute(root, "config", info.config_toml);
  h5::write_attribute(root, "units", "metres, radians, seconds; +Z up; right-handed");
  h5::write_attribute(root, "scene_source", info.scene_source);
  h5::write_attribute(root, "body_model", info.body_source);
  h5::write_attribute(root, "body_vertices", info.body_vertices);
  h5::write_attribute(root, "body_joints", info.body_joints);
  h5::write_attribute(root, "body_betas", info.body_betas);
  h5::write_attribute(root, "catalogue_size", info.catalogue_size);
  h5::write_attribute(root, "scenes_processed", processed);
  h5::write_attribute(root, "scenes_skipped", skipped);
  h5::write_attribute(root, "ranks", static_cast<std::int64_t>(info.ranks));
  h5::write_attribute(root, "threads", static_cast<std::int64_t>(info.threads));
  h5::write_attribute(root, "start_time", info.start_time);
  h5::write_attribute(root, "end_time", info.end_time);
  h5::write_attribute(root, "wall_seconds", info.wall_seconds);
}

}  // namespace

OutputReport write_run_output(const std::filesystem::path& path, const parallel::Comm& comm,
                              const std::vector<SceneResult>& local, const RunInfo& info,
                              const OutputOptions& options) {
  // One temporary name for all ranks, chosen by rank 0. Every file-system step that only
  // rank 0 performs shares its outcome, so a failure throws on every rank instead of leaving
  // the others waiting in a collective call.
  const auto on_root = [&comm, &path](const std::function<void()>& step) {
    std::string error;
    if (comm.is_root()) {
      try {
        step();
      } catch (const std::exception& e) {
        error = e.what();
        if (error.empty()) error = "unknown error";
      }
    }
    comm.broadcast(error);
    if (!error.empty()) throw Error(path.string() + ": cannot write the output file: " + error);
  };
  std::string tmp;
  on_root([&] {
    if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path());
    tmp = path.string() + ".tmp-" + std::to_string(::getpid());
  });
  comm.broadcast(tmp);

  std::vector<const SceneResult*> done, skipped, all;
  for (const auto& r : local) {
    (r.skipped ? skipped : done).push_back(&r);
    all.push_back(&r);
  }
  const std::int64_t n_done =
      comm.allreduce(static_cast<std::int64_t>(done.size()), parallel::Op::sum);
  const std::int64_t n_skipped =
      comm.allreduce(static_cast<std::int64_t>(skipped.size()), parallel::Op::sum);

  OutputReport report;
  try {
    auto file = h5::File::create_parallel(tmp, comm);
    if (options.fault_injection) options.fault_injection("created", tmp);
    {
      const h5::Group& root = file.root();
      write_root_attributes(root, info, n_done, n_skipped);
      write_scenes(report, comm, root, done, options);
      write_receptacles(report, comm, root, done, options);
      write_floor_windows(report, comm, root, done, options);
      write_approaches(report, comm, root, done, options);
      write_grasps(report, comm, root, done, options);
      write_sequences(report, comm, root, done, options);
      write_row_tables(report, comm, root, done, options);
      write_augmentations(report, comm, root, done, options);
      write_libraries(report, comm, root, info, options);
      write_splits(root, info);
      write_statistics(report, comm, root, info, options);
      write_skipped(report, comm, root, skipped, options);
      write_timing(report, comm, root, all, options);
    }
    file.close();
    if (options.fault_injection) options.fault_injection("written", tmp);
  } catch (...) {
    // No collective here: the failure may be local to this rank (main then aborts the run).
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    throw;
  }
  on_root([&] { publish_output(tmp, path, options.overwrite); });
  return report;
}

}  // namespace mogras::dataset

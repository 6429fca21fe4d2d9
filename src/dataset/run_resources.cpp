#include "mogras/dataset/run_resources.hpp"

#include <cstdio>

#include "mogras/core/bytes.hpp"
#include "mogras/core/error.hpp"
#include "mogras/core/log.hpp"
#include "mogras/core/parallel_for.hpp"
#include "mogras/core/timer.hpp"
#include "mogras/dataset/stage_options.hpp"
#include "mogras/object/object_library.hpp"

namespace mogras::dataset {

namespace {

// Objects travel between ranks as bytes (native layout; one run only).
template <class M>
void put_matrix(ByteWriter& w, const M& m) {
  for (Eigen::Index i = 0; i < m.size(); ++i) w.put<typename M::Scalar>(m.data()[i]);
}
template <class M>
void get_matrix(ByteReader& r, M& m) {
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = r.get<typename M::Scalar>();
}
template <class V>
void put_vectors(ByteWriter& w, const std::vector<V>& v) {
  w.put<std::uint64_t>(v.size());
  for (const auto& x : v) put_matrix(w, x);
}
template <class V>
void get_vectors(ByteReader& r, std::vector<V>& v) {
  v.resize(r.get<std::uint64_t>());
  for (auto& x : v) get_matrix(r, x);
}

void put_object(ByteWriter& w, const object::Object& o) {
  w.put(o.id);
  w.put(o.source);
  w.put(o.category);
  put_vectors(w, o.mesh.vertices);
  w.put(o.mesh.faces);
  w.put(o.mesh.colors);
  put_vectors(w, o.mesh.normals);
  put_matrix(w, o.bounds.lo);
  put_matrix(w, o.bounds.hi);
  w.put(o.volume);
  put_matrix(w, o.centroid);
  w.put(o.surface_area);
  w.put(o.check);
  put_matrix(w, o.source_to_object);
  put_matrix(w, o.sdf.origin());
  w.put(o.sdf.voxel_size());
  w.put(o.sdf.dims());
  const auto v = o.sdf.values();
  w.put(std::vector<float>(v.begin(), v.end()));
  w.put(o.sdf_stats);
}

object::Object get_object(ByteReader& r) {
  object::Object o;
  r.get(o.id);
  r.get(o.source);
  r.get(o.category);
  get_vectors(r, o.mesh.vertices);
  r.get(o.mesh.faces);
  r.get(o.mesh.colors);
  get_vectors(r, o.mesh.normals);
  get_matrix(r, o.bounds.lo);
  get_matrix(r, o.bounds.hi);
  o.volume = r.get<double>();
  get_matrix(r, o.centroid);
  o.surface_area = r.get<double>();
  o.check = r.get<object::MeshCheck>();
  get_matrix(r, o.source_to_object);
  Vec3d origin;
  get_matrix(r, origin);
  const auto h = r.get<double>();
  const auto dims = r.get<std::array<int, 3>>();
  std::vector<float> values;
  r.get(values);
  if (!values.empty()) o.sdf = geometry::DistanceField(origin, h, dims, values);
  o.sdf_stats = r.get<object::SdfStats>();
  return o;
}

}  // namespace

bool approaches_enabled(const config::RunConfig& cfg) {
  return cfg.alignment.enabled && cfg.collision.signed_distance;
}

RunResources build_run_resources(const config::RunConfig& cfg, const body::BodyModel& body,
                                 const parallel::Comm& comm) {
  RunResources res;
  res.body = &body;
  if (!approaches_enabled(cfg)) return res;
  res.groups = body::make_vertex_groups(body);

  Stopwatch t;
  res.clips = motion::build_clip_library(body, clip_library_options(cfg));
  for (const auto& f : res.clips.failures) {
    // The reason names the file (InputError); otherwise prefix it.
    if (comm.is_root())
      log::warn("clip source skipped: ",
                f.reason.find(f.file) == std::string::npos ? f.file + ": " + f.reason : f.reason);
    res.failures.push_back({"clip", f.file, f.reason});
  }
  const auto aopt = alignment_options(cfg);
  res.prepared.reserve(res.clips.clips.size());
  for (std::size_t i = 0; i < res.clips.clips.size(); ++i)
    res.prepared.push_back(
        motion::prepare_clip(body, res.groups, res.clips.clips[i], static_cast<int>(i), aopt));
  res.clip_seconds = t.seconds();
  if (res.clips.clips.empty())
    throw ConfigError(
        "no walking clip could be loaded (clips.procedural = 0 and every clip file failed; "
        "see the warnings above)");

  t.reset();
  // Objects are built round-robin over the ranks (object i on rank i % size), a rank's share
  // in parallel over its threads (mesh generation, simplification and the SDF; each object's
  // build is deterministic and thread-count independent), then broadcast from their builder,
  // so every rank holds the same library.
  const auto lopt = object_library_options(cfg);
  const auto entries = object_entries(cfg);
  const auto ranks = static_cast<std::size_t>(comm.size());
  std::vector<std::size_t> mine;
  for (std::size_t i = static_cast<std::size_t>(comm.rank()); i < entries.size(); i += ranks)
    mine.push_back(i);
  std::vector<std::vector<std::uint8_t>> built(entries.size());
  parallel_for(static_cast<int>(mine.size()), 0, [&](int k) {
    const std::size_t i = mine[static_cast<std::size_t>(k)];
    ByteWriter w;
    try {
      const object::Object o = object::load_objects({entries[i]}, lopt).front();
      w.put<std::uint8_t>(1);
      put_object(w, o);
    } catch (const ConfigError& e) {
      w.put<std::uint8_t>(2);  // a configuration mistake (unknown built-in): stops the run
      w.put(std::string(e.what()));
    } catch (const Error& e) {
      w.put<std::uint8_t>(0);
      w.put(std::string(e.what()));
    } catch (const std::exception& e) {
      // std::bad_alloc and the like say nothing of the object: name it.
      w.put<std::uint8_t>(0);
      w.put(entries[i] + ": " + describe_exception(e));
    }
    built[i] = std::move(w.bytes());
  });
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const int builder = static_cast<int>(i % ranks);
    std::vector<std::uint8_t> bytes = std::move(built[i]);
    comm.broadcast_bytes(bytes, builder);
    ByteReader rd(bytes);
    const auto status = rd.get<std::uint8_t>();
    if (status != 1) {
      std::string reason;
      rd.get(reason);
      if (status == 2) throw ConfigError(reason);
      if (comm.is_root()) log::warn("object skipped: ", reason);
      res.failures.push_back({"object", entries[i], reason});
      continue;
    }
    object::Object o = get_object(rd);
    o.id = object::unique_object_id(res.objects, o.id);  // as load_objects, in entry order
    res.objects.push_back(std::move(o));
  }
  res.object_seconds = t.seconds();
  if (res.objects.empty())
    throw ConfigError(
        "no object could be loaded (objects.builtin and objects.files give none that loads; see "
        "the warnings above)");
  {
    std::vector<std::string> ids;
    for (const auto& o : res.objects) ids.push_back(o.id);
    res.object_split = assign_object_splits(ids, split_options(cfg));
    for (std::size_t s = 0; s < kNumSplits; ++s)
      res.split_objects[s] = split_objects(res.object_split, static_cast<std::uint8_t>(s));
  }
  if (cfg.grasp.enabled) {
    res.grasp_body = grasp::make_grasp_body(body);
    res.exact.resize(res.objects.size());
    parallel_for(static_cast<int>(res.objects.size()), 0, [&](int i) {
      const object::Object& o = res.objects[static_cast<std::size_t>(i)];
      if (o.check.watertight)
        res.exact[static_cast<std::size_t>(i)] =
            std::make_unique<const geometry::MeshPredicates>(o.mesh, o.source);
    });
  }
  if (comm.is_root()) {
    char line[160];
    std::snprintf(line, sizeof line, "libraries: %zu clips (%.2f s), %zu objects (%.2f s)",
                  res.clips.clips.size(), res.clip_seconds, res.objects.size(), res.object_seconds);
    log::info(line);
  }
  return res;
}

}  // namespace mogras::dataset

#include "mogras/dataset/preview.hpp"

#include <cmath>
#include <optional>

#include "mogras/body/lbs.hpp"
#include "mogras/config/load.hpp"
#include "mogras/core/error.hpp"
#include "mogras/core/option_check.hpp"
#include "mogras/dataset/body_stage.hpp"
#include "mogras/dataset/output_file.hpp"
#include "mogras/dataset/scene_catalog.hpp"
#include "mogras/dataset/scene_rebuild.hpp"
#include "mogras/dataset/stage_options.hpp"
#include "mogras/io/h5/attribute.hpp"
#include "mogras/io/h5/error.hpp"
#include "mogras/io/h5/file.hpp"
#include "mogras/io/h5/group.hpp"
#include "mogras/io/h5/read.hpp"
#include "mogras/io/mesh_io.hpp"
#include "mogras/object/object_library.hpp"
#include "mogras/parallel/comm.hpp"
#include "mogras/scene/labels.hpp"
#include "mogras/viz/camera.hpp"
#include "mogras/viz/colormap.hpp"
#include "mogras/viz/render.hpp"
#include "mogras/viz/scene_render.hpp"
#include "mogras/viz/xdmf.hpp"

namespace mogras::dataset {

namespace fs = std::filesystem;
namespace h5 = io::h5;

void validate(const PreviewOptions& o) {
  OptionCheck check("render");
  check.require(o.kind == "grasp" || o.kind == "sequence" || o.kind == "scene", "kind", o.kind,
                "grasp, sequence or scene");
  check.require(o.row >= 0, "row", o.row, ">= 0");
  check.require(o.width >= 32 && o.width <= 4096, "width", o.width, "32 .. 4096");
  check.require(o.height >= 32 && o.height <= 4096, "height", o.height, "32 .. 4096");
  check.require(o.frames >= 1 && o.frames <= 32, "frames", o.frames, "1 .. 32");
  check.require(o.samples >= 1 && o.samples <= 4, "samples", o.samples, "1 .. 4");
  check.require(o.colours == "semantic" || o.colours == "scan", "colours", o.colours,
                "semantic or scan");
}

namespace {

constexpr viz::Rgb kSkin{222, 184, 150}, kObject{240, 200, 40};

template <class T>
std::vector<T> rows(const h5::Group& g, const std::string& name, std::int64_t row, std::int64_t n) {
  return h5::read_rows<T>(g.open_dataset(name), row, n);
}

/// The shape a clip's samples are posed with (/clips/betas; empty in files without it).
std::vector<double> clip_betas(const h5::Group& root, std::int64_t clip) {
  if (clip < 0 || !root.has_dataset("clips/betas")) return {};
  const h5::Dataset ds = root.open_dataset("clips/betas");
  if (clip >= ds.rows()) return {};
  return h5::read_rows<double>(ds, clip, 1);
}

body::BodyPose pose_at(const h5::Group& g, std::int64_t row) {
  const auto t = rows<double>(g, "transl", row, 1), o = rows<double>(g, "global_orient", row, 1),
             b = rows<double>(g, "body_pose", row, 1),
             l = rows<double>(g, "left_hand_pose", row, 1),
             r = rows<double>(g, "right_hand_pose", row, 1);
  body::BodyPose p;
  p.transl = Vec3d(t[0], t[1], t[2]);
  p.global_orient = Vec3d(o[0], o[1], o[2]);
  for (std::size_t j = 0; j < 21; ++j) p.body[j] = Vec3d(b[3 * j], b[3 * j + 1], b[3 * j + 2]);
  for (std::size_t j = 0; j < 15; ++j) {
    p.left_hand[j] = Vec3d(l[3 * j], l[3 * j + 1], l[3 * j + 2]);
    p.right_hand[j] = Vec3d(r[3 * j], r[3 * j + 1], r[3 * j + 2]);
  }
  return p;
}

geometry::TriMesh posed_mesh(const body::BodyModel& model, const body::BodyPose& pose) {
  const body::RowMatX3d v = body::pose_vertices(model, pose);
  geometry::TriMesh m;
  m.vertices.reserve(static_cast<std::size_t>(v.rows()));
  for (Eigen::Index i = 0; i < v.rows(); ++i) m.vertices.push_back(v.row(i).cast<float>());
  m.faces = model.faces;
  return m;
}

/// The library entry of /objects row `row` (ids as the run's library gave them, in entry
/// order; entries that failed in the run are skipped by matching the ids).
object::Object load_object(const config::RunConfig& cfg, const std::vector<std::string>& ids,
                           std::int64_t row, const std::string& where) {
  const auto entries = object_entries(cfg);
  const auto lopt = object_library_options(cfg);
  std::vector<object::Object> taken;  // ids only, for unique_object_id
  std::size_t next = 0;
  for (const auto& e : entries) {
    std::string id;
    if (e.rfind("builtin:", 0) == 0)
      id = e.substr(8);
    else
      id = fs::path(e).stem().string();
    object::Object stub;
    stub.id = object::unique_object_id(taken, id);
    if (next < ids.size() && stub.id == ids[next]) {
      if (static_cast<std::int64_t>(next) == row) {
        object::Object o = object::load_objects({e}, lopt).front();
        o.id = stub.id;
        return o;
      }
      taken.push_back(stub);
      ++next;
    }
  }
  throw Error(where + ": object row " + std::to_string(row) + " (" +
              (row < static_cast<std::int64_t>(ids.size()) ? ids[static_cast<std::size_t>(row)]
                                                           : std::string("?")) +
              ") is not in the run's object library as configured now");
}

geometry::TriMesh placed(const object::Object& o, const Vec3d& position, double yaw) {
  geometry::TriMesh m = o.mesh;
  const double c = std::cos(yaw), s = std::sin(yaw);
  for (auto& v : m.vertices) {
    const Vec3d p = v.cast<double>();
    v = Vec3d(c * p.x() - s * p.y() + position.x(), s * p.x() + c * p.y() + position.y(),
              p.z() + position.z())
            .cast<float>();
  }
  return m;
}

Box3d bounds(const geometry::TriMesh& m) {
  Box3d b;
  for (const auto& v : m.vertices) b.extend(v.cast<double>());
  return b;
}

/// Views tiled left to right with a caption strip under each and a title above.
viz::Image tile(const std::vector<viz::Image>& views, const std::vector<std::string>& captions,
                const std::string& title) {
  const int w = views.front().width(), h = views.front().height(), gap = 6, cap = 22, top = 26;
  viz::Image out(static_cast<int>(views.size()) * (w + gap) + gap, top + h + cap + gap,
                 viz::kPaper);
  out.text(gap, 6, title, viz::kInk, 2);
  for (std::size_t k = 0; k < views.size(); ++k) {
    const int x0 = gap + static_cast<int>(k) * (w + gap);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) out.set(x0 + x, top + y, views[k].at(x, y));
    out.text(x0 + 2, top + h + 6, captions[k], viz::kInk, 2);
  }
  return out;
}

}  // namespace

namespace {

/// What a preview shows, read and rebuilt from the output file.
struct Sample {
  std::string scene_id, caption;
  std::vector<std::string> captions;  ///< per body (sequence frames)
  RebuiltScene rs;
  std::vector<geometry::TriMesh> bodies;
  geometry::TriMesh object;
  Vec3d object_position = Vec3d::Zero();
  // Read only for the viewer files (`viewer`):
  std::vector<double> times;                       ///< per body, s from the sequence's start
  std::vector<std::vector<std::uint8_t>> contact;  ///< per body, per vertex: 0, 1 object, 2 floor
  std::vector<float> floor_shift;                  ///< per scene vertex: refined - loaded z (m)
};

/// Per-vertex contact codes of `n` vertices from a CSR block of a contacts table.
std::vector<std::uint8_t> contact_codes(const h5::Group& contacts, std::int64_t first,
                                        std::int64_t n_object, std::int64_t n_floor, std::size_t n,
                                        const std::string& where) {
  std::vector<std::uint8_t> code(n, 0);
  const auto v = rows<std::int32_t>(contacts, "vertex", first, n_object + n_floor);
  for (std::size_t k = 0; k < v.size(); ++k) {
    if (v[k] < 0 || static_cast<std::size_t>(v[k]) >= n)
      throw Error(where + ": contact vertex " + std::to_string(v[k]) + " of a " +
                  std::to_string(n) + "-vertex body");
    auto& c = code[static_cast<std::size_t>(v[k])];
    if (c == 0) c = static_cast<std::int64_t>(k) < n_object ? 1 : 2;
  }
  return code;
}

h5::File open_output(const fs::path& path) {
  h5::File file = open_output_file(path);
  if (!file.root().has_group("scenes"))
    throw NotOutputError(path.string() + ": a mogras output without a /scenes table");
  return file;
}

config::RunConfig stored_config(const h5::File& file, const std::string& name) {
  return config::parse_config(h5::read_string_attribute(file.root(), "config"), name + ":/config");
}

Sample load_sample(const fs::path& path, const PreviewOptions& opt, const body::BodyModel* given,
                   bool every_frame = false, bool viewer = false) {
  validate(opt);
  const std::string name = path.string();
  const h5::File file = open_output(path);
  const auto& root = file.root();
  const config::RunConfig cfg = stored_config(file, name);
  const auto table = [&](const std::string& t) {
    if (!root.has_group(t))
      throw ConfigError(name + ": no /" + t + " table (a run without that stage)");
    return root.open_group(t);
  };
  const auto check_row = [&](const h5::Group& g, const std::string& t) {
    const std::int64_t n = g.open_dataset(t == "scenes" ? "id" : "scene_row").rows();
    if (opt.row >= n)
      throw ConfigError(name + ": /" + t + " has " + std::to_string(n) + " rows, no row " +
                        std::to_string(opt.row));
  };

  // What to draw: the scene row, the body poses, the object and where it stands.
  std::int64_t scene_row = opt.row, object_row = -1;
  Vec3d object_position = Vec3d::Zero();
  double object_yaw = 0;
  std::vector<body::BodyPose> poses;
  std::vector<std::string> captions;
  std::string caption;
  struct ContactRows {
    std::string table;
    std::int64_t first, n_object, n_floor;
  };
  std::vector<ContactRows> contact_rows;  // viewer: per pose
  std::vector<double> times;              // viewer: per pose
  if (opt.kind == "grasp") {
    const h5::Group g = table("grasps");
    check_row(g, "grasps");
    scene_row = rows<std::int64_t>(g, "scene_row", opt.row, 1)[0];
    const std::int64_t ap = rows<std::int64_t>(g, "approach_row", opt.row, 1)[0];
    const h5::Group a = table("approaches");
    object_row = rows<std::int64_t>(a, "object", ap, 1)[0];
    const auto p = rows<double>(a, "object_position", ap, 1);
    object_position = Vec3d(p[0], p[1], p[2]);
    object_yaw = rows<double>(a, "object_yaw", ap, 1)[0];
    poses.push_back(pose_at(g, opt.row));
    poses.back().betas = clip_betas(root, rows<std::int64_t>(a, "clip", ap, 1)[0]);
    if (viewer && root.has_group("grasp_contacts"))
      contact_rows.push_back({"grasp_contacts",
                              rows<std::int64_t>(g, "first_contact", opt.row, 1)[0],
                              rows<std::int64_t>(g, "num_contacts", opt.row, 1)[0], 0});
    const bool ok = rows<std::int64_t>(g, "success", opt.row, 1)[0] != 0;
    caption =
        "GRASP " + std::to_string(opt.row) + (ok ? " (MEETS EVERY LIMIT)" : " (FAILS A LIMIT)");
  } else if (opt.kind == "sequence") {
    const h5::Group q = table("sequences");
    check_row(q, "sequences");
    scene_row = rows<std::int64_t>(q, "scene_row", opt.row, 1)[0];
    const std::int64_t first = rows<std::int64_t>(q, "first_frame", opt.row, 1)[0];
    const std::int64_t n = rows<std::int64_t>(q, "num_frames", opt.row, 1)[0];
    if (n <= 0)
      throw ConfigError(name + ": sequence " + std::to_string(opt.row) +
                        " was dropped and has no frames (its drop_reason says why)");
    object_row = rows<std::int64_t>(q, "object", opt.row, 1)[0];
    const auto p = rows<double>(q, "object_position", opt.row, 1);
    object_position = Vec3d(p[0], p[1], p[2]);
    object_yaw = rows<double>(q, "object_yaw", opt.row, 1)[0];
    const h5::Group fr = table("sequence_frames");
    const auto segments = rows<std::int64_t>(fr, "segment", first, n);
    std::vector<std::int64_t> which;
    if (opt.frame >= 0) {
      if (opt.frame >= n)
        throw ConfigError(name + ": sequence " + std::to_string(opt.row) + " has " +
                          std::to_string(n) + " frames, no frame " + std::to_string(opt.frame));
      which.push_back(opt.frame);
    } else {
      const auto k = every_frame ? n : std::min<std::int64_t>(opt.frames, n);
      for (std::int64_t i = 0; i < k; ++i)
        which.push_back(
            k == 1 ? n - 1
                   : static_cast<std::int64_t>(std::lround(double(i) * (n - 1.0) / double(k - 1))));
    }
    const char* seg_name[3] = {"WALK", "INFILL", "GRASP"};
    const double fps = rows<double>(q, "fps", opt.row, 1)[0];
    const std::vector<double> betas =
        clip_betas(root, rows<std::int64_t>(q, "clip", opt.row, 1)[0]);
    for (const std::int64_t f : which) {
      poses.push_back(pose_at(fr, first + f));
      poses.back().betas = betas;
      times.push_back(fps > 0 ? double(f) / fps : double(f));
      if (viewer && root.has_group("sequence_contacts"))
        contact_rows.push_back({"sequence_contacts",
                                rows<std::int64_t>(fr, "first_contact", first + f, 1)[0],
                                rows<std::int64_t>(fr, "num_object_contacts", first + f, 1)[0],
                                rows<std::int64_t>(fr, "num_floor_contacts", first + f, 1)[0]});
      const auto s = segments[static_cast<std::size_t>(f)];
      captions.push_back("FRAME " + std::to_string(f) + " " + (s >= 0 && s < 3 ? seg_name[s] : ""));
    }
    caption = "SEQUENCE " + std::to_string(opt.row) + ", " + std::to_string(n) + " FRAMES";
  } else {
    check_row(table("scenes"), "scenes");
    caption = "SCENE";
  }

  // The scene, rebuilt and checked against its row.
  const h5::Group sc = root.open_group("scenes");
  const auto nscenes = sc.open_dataset("id").rows();
  if (scene_row < 0 || scene_row >= nscenes)
    throw Error(name + ": row " + std::to_string(opt.row) + " names scene row " +
                std::to_string(scene_row) + " of " + std::to_string(nscenes));
  StoredScene stored;
  stored.id = h5::read_strings(sc.open_dataset("id"))[static_cast<std::size_t>(scene_row)];
  const auto index = rows<std::int64_t>(sc, "index", scene_row, 1)[0];
  stored.num_vertices = rows<std::int64_t>(sc, "num_vertices", scene_row, 1)[0];
  stored.num_faces = rows<std::int64_t>(sc, "num_faces", scene_row, 1)[0];
  stored.occupied_voxels = rows<std::int64_t>(sc, "occupied_voxels", scene_row, 1)[0];
  stored.voxel_size = rows<double>(sc, "voxel_size", scene_row, 1)[0];
  const auto vo = rows<double>(sc, "voxel_origin", scene_row, 1);
  const auto vd = rows<std::int64_t>(sc, "voxel_dims", scene_row, 1);
  for (std::size_t k = 0; k < 3; ++k) {
    stored.voxel_origin[k] = vo[k];
    stored.voxel_dims[k] = vd[k];
  }
  const SceneCatalog cat = build_catalog(cfg);
  if (index < 0 || index >= static_cast<std::int64_t>(cat.scenes.size()) ||
      cat.scenes[static_cast<std::size_t>(index)].id != stored.id)
    throw Error(name + ": scene " + stored.id +
                " is not in the catalogue the run's configuration gives now");
  Sample out;
  const SceneRef& ref = cat.scenes[static_cast<std::size_t>(index)];
  out.rs = rebuild_scene(cfg, ref, stored, name + ": scene " + stored.id);
  if (viewer) {
    const scene::Scene loaded = load_scene(ref, cfg);
    const auto& a = loaded.mesh.vertices;
    const auto& b = out.rs.scene.mesh.vertices;
    out.floor_shift.resize(b.size(), 0.0f);
    for (std::size_t k = 0; k < b.size() && k < a.size(); ++k)
      out.floor_shift[k] = b[k].z() - a[k].z();
  }

  // The body and the object.
  std::vector<geometry::TriMesh> bodies;
  if (!poses.empty()) {
    std::optional<body::BodyModel> own;
    if (!given) own.emplace(load_run_body(cfg, parallel::Comm::self()));
    const body::BodyModel& model = given ? *given : *own;
    for (const auto& p : poses) bodies.push_back(posed_mesh(model, p));
  }
  geometry::TriMesh object_mesh;
  if (object_row >= 0) {
    const auto ids = h5::read_strings(root.open_group("objects").open_dataset("id"));
    object_mesh = placed(load_object(cfg, ids, object_row, name), object_position, object_yaw);
  }

  out.scene_id = stored.id;
  out.caption = caption;
  out.captions = std::move(captions);
  out.bodies = std::move(bodies);
  out.object = std::move(object_mesh);
  out.object_position = object_position;
  out.times = std::move(times);
  for (std::size_t k = 0; k < contact_rows.size() && k < out.bodies.size(); ++k) {
    const auto& c = contact_rows[k];
    out.contact.push_back(contact_codes(root.open_group(c.table), c.first, c.n_object, c.n_floor,
                                        out.bodies[k].num_vertices(), name + ": /" + c.table));
  }
  return out;
}

}  // namespace

body::BodyModel preview_body(const fs::path& path) {
  const h5::File file = open_output(path);
  return load_run_body(stored_config(file, path.string()), parallel::Comm::self());
}

viz::Image render_preview(const fs::path& path, const PreviewOptions& opt, PreviewInfo* info,
                          const body::BodyModel* body) {
  Sample smp = load_sample(path, opt, body);
  const RebuiltScene& rs = smp.rs;
  std::vector<viz::Rgb> scan;  // the scan's vertex colours (--colours scan)
  if (opt.colours == "scan") {
    const auto& m = rs.scene.mesh;
    if (m.colors.size() != m.num_vertices())
      throw ConfigError(path.string() + ": scene " + smp.scene_id +
                        " has no vertex colours (--colours scan); use semantic");
    scan.reserve(m.colors.size());
    for (const auto& c : m.colors) scan.push_back({c[0], c[1], c[2]});
  }
  const viz::SceneMeshes parts = viz::scene_meshes(rs.scene, scan);
  const std::vector<geometry::TriMesh>& bodies = smp.bodies;
  const geometry::TriMesh& object_mesh = smp.object;
  const Vec3d& object_position = smp.object_position;
  std::vector<std::string> captions = std::move(smp.captions);
  const std::string& caption = smp.caption;
  // The cameras and the views.
  viz::RenderOptions ro;
  ro.samples = opt.samples;
  ro.shadows = opt.shadows;
  Box3d focus;
  for (const auto& b : bodies) {
    const Box3d bb = bounds(b);
    focus.extend(bb.lo);
    focus.extend(bb.hi);
  }
  if (!object_mesh.vertices.empty()) {
    const Box3d ob = bounds(object_mesh);
    focus.extend(ob.lo);
    focus.extend(ob.hi);
  }
  Vec2d facing(0, 1);
  if (!object_mesh.vertices.empty() && !bodies.empty()) {
    // The body faces the object: view it from the object's side.
    const Box3d last = bounds(bodies.back());
    const Vec3d c = 0.5 * (last.lo + last.hi);
    const Vec2d d(object_position.x() - c.x(), object_position.y() - c.y());
    if (d.norm() > 1e-6) facing = d.normalized();
  }
  std::vector<viz::Image> views;
  const auto draw = [&](const viz::Camera& cam, const geometry::TriMesh* person,
                        const Box3d* around = nullptr) {
    std::vector<viz::RenderMesh> meshes = parts.meshes;
    if (person) {
      viz::RenderMesh b;
      b.mesh = person;
      b.colour = kSkin;
      meshes.push_back(b);
    }
    if (!object_mesh.vertices.empty()) {
      viz::RenderMesh o;
      o.mesh = &object_mesh;
      o.colour = kObject;
      meshes.push_back(o);
    }
    viz::RenderOptions r = ro;
    const Box3d& f = around ? *around : focus;
    if (opt.cutaway && !f.empty()) {
      r.focus_centre = 0.5 * (f.lo + f.hi);
      r.focus_radius = 0.5 * f.size().norm() + 0.1;
    }
    return viz::render(meshes, cam, r);
  };
  if (opt.kind == "scene") {
    Box3d room;
    for (const auto& v : rs.scene.mesh.vertices) room.extend(v.cast<double>());
    room.hi.z() = std::min(room.hi.z(), room.lo.z() + 1.2);  // frame the furniture, not the walls
    for (const Vec3d& d : {Vec3d(-0.6, -1.0, 1.3), Vec3d(1.0, 0.6, 1.3)})
      views.push_back(draw(viz::frame_box(room, d, opt.width, opt.height, 0.8, 0.95), nullptr));
    captions = {"FROM THE SOUTH-WEST", "FROM THE NORTH-EAST"};
  } else if (opt.kind == "grasp" || opt.frame >= 0) {
    const auto cams = viz::three_views(focus, facing, opt.width, opt.height);
    const std::string what = captions.empty() ? std::string() : captions.front() + ", ";
    captions.clear();
    const char* view_name[3] = {"FRONT", "SIDE", "ABOVE"};
    for (int k = 0; k < 3; ++k) {
      views.push_back(draw(cams[static_cast<std::size_t>(k)], &bodies.front()));
      captions.push_back(what + view_name[k]);
    }
  } else {
    // A strip: each frame framed around its body (and the object once the body is within
    // reach of it), all from the same direction, so the body stays large along a long walk.
    const Box3d ob = object_mesh.vertices.empty() ? Box3d() : bounds(object_mesh);
    for (const auto& b : bodies) {
      Box3d around = bounds(b);
      if (!ob.empty()) {
        const Vec3d c = 0.5 * (around.lo + around.hi), o = 0.5 * (ob.lo + ob.hi);
        if (Vec2d(o.x() - c.x(), o.y() - c.y()).norm() < 1.5) {
          around.extend(ob.lo);
          around.extend(ob.hi);
        }
      }
      const viz::Camera cam = viz::three_views(around, facing, opt.width, opt.height)[0];
      views.push_back(draw(cam, &b, &around));
    }
  }
  if (info) {
    info->scene_id = smp.scene_id;
    info->caption = caption;
    info->views = static_cast<int>(views.size());
  }
  return tile(views, captions, smp.scene_id + ": " + caption);
}

namespace {

/// `mogras render --export DIR --format xdmf`: DIR/sample.h5 + DIR/sample.xmf.
PreviewInfo export_viewer(Sample& smp, const PreviewOptions& opt, const fs::path& dir) {
  viz::ViewerFiles vf;
  const geometry::TriMesh& scene = smp.rs.scene.mesh;
  {
    viz::ViewerMesh m;
    m.name = "scene";
    m.mesh.vertices = scene.vertices;
    m.mesh.faces = scene.faces;
    if (scene.colors.size() == scene.num_vertices()) {
      viz::PointField c{"colour", 3, {}, {}};
      c.u.reserve(3 * scene.num_vertices());
      for (const auto& rgba : scene.colors) c.u.insert(c.u.end(), {rgba[0], rgba[1], rgba[2]});
      m.fields.push_back(std::move(c));
    }
    const auto& labels = smp.rs.scene.labels;
    if (labels.size() == scene.num_vertices()) {
      viz::PointField l{"nyu40", 1, {}, {}};
      l.u.assign(labels.begin(), labels.end());
      m.fields.push_back(std::move(l));
    }
    vf.meshes.push_back(std::move(m));
  }
  {
    // The refined floor: the faces whose three vertices are floor, with how far refinement moved
    // each vertex (mm).
    viz::ViewerMesh m;
    m.name = "floor";
    const auto& labels = smp.rs.scene.labels;
    std::vector<std::uint32_t> map(scene.num_vertices(), geometry::kNoFace);
    viz::PointField shift{"refinement_mm", 1, {}, {}};
    for (const Face& f : scene.faces) {
      bool floor = labels.size() == scene.num_vertices();
      for (int k = 0; k < 3 && floor; ++k)
        floor = scene::is_floor(labels[f[static_cast<std::size_t>(k)]]);
      if (!floor) continue;
      Face g;
      for (int k = 0; k < 3; ++k) {
        const auto v = f[static_cast<std::size_t>(k)];
        if (map[v] == geometry::kNoFace) {
          map[v] = static_cast<std::uint32_t>(m.mesh.vertices.size());
          m.mesh.vertices.push_back(scene.vertices[v]);
          shift.f.push_back(v < smp.floor_shift.size() ? 1000.0f * smp.floor_shift[v] : 0.0f);
        }
        g[static_cast<std::size_t>(k)] = map[v];
      }
      m.mesh.faces.push_back(g);
    }
    if (!m.mesh.vertices.empty()) m.fields.push_back(std::move(shift));
    vf.meshes.push_back(std::move(m));
  }
  if (!smp.object.vertices.empty()) {
    viz::ViewerMesh m;
    m.name = "object";
    m.mesh = smp.object;
    vf.meshes.push_back(std::move(m));
  }
  const auto contact_field = [&](std::size_t k) {
    std::vector<viz::PointField> f;
    if (k < smp.contact.size()) f.push_back({"contact", 1, {}, smp.contact[k]});
    return f;
  };
  if (opt.kind == "sequence" && opt.frame < 0) {
    viz::ViewerSeries q;
    q.name = "body";
    q.triangles = smp.bodies.front().faces;
    for (std::size_t k = 0; k < smp.bodies.size(); ++k) {
      q.points.push_back(std::move(smp.bodies[k].vertices));
      q.times.push_back(smp.times[k]);
      if (!smp.contact.empty()) q.fields.push_back(contact_field(k));
    }
    vf.series.push_back(std::move(q));
  } else if (!smp.bodies.empty()) {
    viz::ViewerMesh m;
    m.name = "body";
    m.mesh = std::move(smp.bodies.front());
    m.fields = contact_field(0);
    vf.meshes.push_back(std::move(m));
  }
  fs::create_directories(dir);
  viz::write_viewer_files(dir / "sample", vf);
  PreviewInfo info;
  info.scene_id = smp.scene_id;
  info.caption = smp.caption + ": sample.xmf + sample.h5 (" + std::to_string(vf.meshes.size()) +
                 " meshes" +
                 (vf.series.empty()
                      ? std::string()
                      : ", " + std::to_string(vf.series.front().points.size()) + " body frames") +
                 ")";
  info.views = static_cast<int>(vf.meshes.size() + vf.series.size());
  return info;
}

}  // namespace

PreviewInfo export_sample(const fs::path& path, const PreviewOptions& opt, const fs::path& dir,
                          const std::string& format, double scene_crop,
                          const body::BodyModel* body) {
  if (format != "ply" && format != "obj" && format != "xdmf")
    throw ConfigError("render option format = \"" + format + "\": expected ply, obj or xdmf");
  if (!(scene_crop >= 0.0))
    throw ConfigError("render option scene_crop = " + std::to_string(scene_crop) +
                      ": expected >= 0 (m)");
  const bool every_frame = opt.kind == "sequence" && opt.frame < 0;
  if (format == "xdmf") {
    Sample smp = load_sample(path, opt, body, every_frame, true);
    return export_viewer(smp, opt, dir);
  }
  Sample smp = load_sample(path, opt, body, every_frame);
  fs::create_directories(dir);
  const std::string ext = "." + format;
  std::vector<std::string> written;
  const auto write = [&](const std::string& stem, const geometry::TriMesh& m) {
    io::write_mesh(dir / (stem + ext), m);
    written.push_back(stem + ext);
  };
  Box3d focus;
  for (std::size_t k = 0; k < smp.bodies.size(); ++k) {
    char stem[32];
    std::snprintf(stem, sizeof stem, "body_%04zu", k);
    write(smp.bodies.size() == 1 ? std::string("body") : std::string(stem), smp.bodies[k]);
    for (const auto& v : smp.bodies[k].vertices) focus.extend(v.cast<double>());
  }
  if (!smp.object.vertices.empty()) {
    write("object", smp.object);
    for (const auto& v : smp.object.vertices) focus.extend(v.cast<double>());
  }
  // The scene: whole for --scene, else the faces within scene_crop of the body and object's
  // box (0: none).
  const geometry::TriMesh& scene = smp.rs.scene.mesh;
  if (opt.kind == "scene" || scene_crop > 0) {
    geometry::TriMesh crop;
    std::vector<std::uint32_t> map(scene.num_vertices(), geometry::kNoFace);
    const Vec3d lo = focus.lo - Vec3d::Constant(scene_crop),
                hi = focus.hi + Vec3d::Constant(scene_crop);
    const bool whole = opt.kind == "scene";
    const bool colours = scene.colors.size() == scene.num_vertices();
    for (const Face& f : scene.faces) {
      bool keep = whole;
      for (int k = 0; k < 3 && !keep; ++k) {
        const Vec3d p = scene.vertices[f[static_cast<std::size_t>(k)]].cast<double>();
        keep = (p.array() >= lo.array()).all() && (p.array() <= hi.array()).all();
      }
      if (!keep) continue;
      Face g;
      for (int k = 0; k < 3; ++k) {
        std::uint32_t& m = map[f[static_cast<std::size_t>(k)]];
        if (m == geometry::kNoFace) {
          m = static_cast<std::uint32_t>(crop.vertices.size());
          crop.vertices.push_back(scene.vertices[f[static_cast<std::size_t>(k)]]);
          if (colours) crop.colors.push_back(scene.colors[f[static_cast<std::size_t>(k)]]);
        }
        g[static_cast<std::size_t>(k)] = m;
      }
      crop.faces.push_back(g);
    }
    write(whole ? "scene" : "scene_crop", crop);
  }
  PreviewInfo info;
  info.scene_id = smp.scene_id;
  info.caption = smp.caption + ": " + std::to_string(written.size()) + " " + format + " files";
  info.views = static_cast<int>(written.size());
  return info;
}

}  // namespace mogras::dataset

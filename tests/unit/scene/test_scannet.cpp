#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <string>

#include "expect_error.hpp"
#include "mogras/core/angles.hpp"
#include "mogras/core/error.hpp"
#include "mogras/io/ply.hpp"
#include "mogras/scene/procedural.hpp"
#include "mogras/scene/scannet.hpp"
#include "test_paths.hpp"

using namespace mogras;
using namespace mogras::scene;
namespace fs = std::filesystem;

namespace {

using mogras::test::expect_input_error;

// A 5 x 5 floor grid (labels floor) plus a unit-ish box on it (label table, instance 0)
// and a small quad labelled chair (instance 1).
Scene tiny_scene(const std::string& id) {
  Scene s;
  s.id = id;
  s.source = "test";
  for (int y = 0; y < 5; ++y)
    for (int x = 0; x < 5; ++x) {
      s.mesh.vertices.emplace_back(0.5f * x, 0.5f * y, 0.01f * float((x + y) % 3));
      s.labels.push_back(nyu40::floor);
      s.instance.push_back(-1);
    }
  for (std::uint32_t y = 0; y < 4; ++y)
    for (std::uint32_t x = 0; x < 4; ++x) {
      const std::uint32_t a = y * 5 + x;
      s.mesh.faces.push_back({a, a + 1, a + 6});
      s.mesh.faces.push_back({a, a + 6, a + 5});
    }
  auto quad = [&](Label l, int inst, float x0, float z) {
    const auto b = static_cast<std::uint32_t>(s.mesh.vertices.size());
    for (auto [dx, dy] : {std::pair{0.f, 0.f}, {0.4f, 0.f}, {0.4f, 0.4f}, {0.f, 0.4f}}) {
      s.mesh.vertices.emplace_back(x0 + dx, 0.5f + dy, z);
      s.labels.push_back(l);
      s.instance.push_back(inst);
    }
    s.mesh.faces.push_back({b, b + 1, b + 2});
    s.mesh.faces.push_back({b, b + 2, b + 3});
  };
  quad(nyu40::table, 0, 0.5f, 0.75f);
  quad(nyu40::chair, 1, 1.5f, 0.45f);
  s.instances.push_back({0, 0, "table", nyu40::table});
  s.instances.push_back({1, 1, "chair", nyu40::chair});
  s.mesh.colors.assign(s.mesh.vertices.size(), {10, 20, 30, 255});
  return s;
}

fs::path labels_path(const fs::path& root, const std::string& id) {
  return root / id / (id + "_vh_clean_2.labels.ply");
}
fs::path file_of(const fs::path& root, const std::string& id, const std::string& suffix) {
  return root / id / (id + suffix);
}

void write_file(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out << text;
}

ScanNetOptions raw_options() {
  ScanNetOptions o;
  o.center_on_floor = false;
  return o;
}

}  // namespace

TEST(ScanNet, ProceduralRoundTrip) {
  const fs::path root = test::scratch_dir();
  ProceduralOptions opt;
  opt.room_x = {3.0, 4.5};
  opt.room_y = {3.0, 4.0};
  const Scene s = build_scene(make_room_spec(opt, 17, 2));
  write_scannet_scene(s, root);
  const std::string id = s.id;
  for (const char* suffix :
       {"_vh_clean_2.ply", "_vh_clean_2.labels.ply", "_vh_clean_2.0.010000.segs.json",
        ".aggregation.json", ".txt", ".floor_truth.json"})
    EXPECT_TRUE(fs::is_regular_file(file_of(root, id, suffix))) << suffix;
  for (const auto& e : fs::directory_iterator(root / id))
    EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos) << e.path();
  EXPECT_EQ(scannet_vertex_count(root / id), s.num_vertices());

  // The colour mesh is plain ScanNet: float xyz, uchar rgba, no label.
  const io::PlyData color = io::read_ply_header(file_of(root, id, "_vh_clean_2.ply"));
  ASSERT_NE(color.find("vertex"), nullptr);
  EXPECT_LT(color.find("vertex")->find("label"), 0);
  EXPECT_GE(color.find("vertex")->find("alpha"), 0);
  EXPECT_EQ(color.format, "binary_little_endian");

  // Uncentred: everything as written.
  const Scene r = read_scannet_scene(root / id, raw_options());
  EXPECT_EQ(r.id, id);
  ASSERT_EQ(r.num_vertices(), s.num_vertices());
  EXPECT_EQ(r.mesh.vertices, s.mesh.vertices);
  EXPECT_EQ(r.mesh.faces, s.mesh.faces);
  EXPECT_EQ(r.mesh.colors, s.mesh.colors);
  EXPECT_EQ(r.labels, s.labels);
  EXPECT_EQ(r.instance, s.instance);
  EXPECT_EQ(r.invalid_label_count, 0u);
  ASSERT_EQ(r.instances.size(), s.instances.size());
  for (std::size_t k = 0; k < s.instances.size(); ++k) {
    EXPECT_EQ(r.instances[k].raw_label, s.instances[k].raw_label);
    EXPECT_EQ(r.instances[k].nyu40, s.instances[k].nyu40);
    EXPECT_EQ(r.instances[k].id, s.instances[k].id);
    EXPECT_EQ(r.instances[k].object_id, s.instances[k].object_id);
  }
  EXPECT_TRUE(r.axis_alignment.isIdentity());
  EXPECT_TRUE(r.translation_applied.isZero());
  ASSERT_TRUE(r.floor_truth.has_value());
  EXPECT_EQ(r.floor_truth->to_json(), s.floor_truth->to_json());

  // Centred on the floor (HUMANISE): shifted by minus the mean floor vertex.
  const Scene c = read_scannet_scene(root / id);
  Vec3d mean = Vec3d::Zero();
  std::size_t n = 0;
  for (std::size_t v = 0; v < s.num_vertices(); ++v)
    if (is_floor(s.labels[v])) {
      mean += s.mesh.vertices[v].cast<double>();
      ++n;
    }
  mean /= double(n);
  EXPECT_LT((c.translation_applied + mean).norm(), 1e-9);
  const Vec3d t = c.translation_applied;
  for (std::size_t v = 0; v < s.num_vertices(); ++v)
    ASSERT_LT((c.mesh.vertices[v].cast<double>() - (s.mesh.vertices[v].cast<double>() + t))
                  .cwiseAbs()
                  .maxCoeff(),
              2e-6);
  EXPECT_EQ(c.labels, s.labels);
  EXPECT_EQ(c.instance, s.instance);
  // The ground truth moved with the mesh: observed floor = warp + noise in both frames.
  ASSERT_TRUE(c.floor_truth.has_value());
  for (double x : {0.3, 1.1, 2.7})
    for (double y : {0.2, 1.9, 2.8})
      EXPECT_NEAR(c.floor_truth->height(x + t.x(), y + t.y()), s.floor_truth->height(x, y) + t.z(),
                  1e-12);
  double zmean = 0;
  for (std::size_t v = 0; v < c.num_vertices(); ++v)
    if (is_floor(c.labels[v])) zmean += c.mesh.vertices[v].z();
  EXPECT_NEAR(zmean / double(n), 0.0, 1e-5);
}

TEST(ScanNet, NoFloorLeavesSceneUntranslated) {
  const fs::path root = test::scratch_dir();
  Scene s = tiny_scene("scene0005_00");
  for (auto& l : s.labels)
    if (l == nyu40::floor) l = nyu40::wall;
  write_scannet_scene(s, root);
  const Scene r = read_scannet_scene(root / s.id);
  EXPECT_TRUE(r.translation_applied.isZero());
  EXPECT_EQ(r.mesh.vertices, s.mesh.vertices);
  EXPECT_FALSE(r.floor_truth.has_value());
}

TEST(ScanNet, FindScenesWithAndWithoutList) {
  const fs::path root = test::scratch_dir();
  for (const char* id : {"scene0001_00", "scene0000_00", "scene0002_01"})
    write_scannet_scene(tiny_scene(id), root);
  fs::create_directories(root / "notes");
  fs::create_directories(root / "scene0009_00");  // no labels mesh: not a scene
  write_file(root / "readme.txt", "hello\n");
  const auto all = find_scannet_scenes(root);
  ASSERT_EQ(all.size(), 3u);
  EXPECT_EQ(all[0].filename(), "scene0000_00");
  EXPECT_EQ(all[1].filename(), "scene0001_00");
  EXPECT_EQ(all[2].filename(), "scene0002_01");

  const fs::path list = root / "list.txt";
  write_file(list, "# test split\nscene0002_01\n\n  scene0000_00   # trailing comment\n");
  const auto some = find_scannet_scenes(root, list);
  ASSERT_EQ(some.size(), 2u);
  EXPECT_EQ(some[0].filename(), "scene0000_00");
  EXPECT_EQ(some[1].filename(), "scene0002_01");

  write_file(list, "scene0000_00\nscene0777_00\nscene0009_00\n");
  expect_input_error([&] { find_scannet_scenes(root, list); }, list, "scene0777_00");
  expect_input_error([&] { find_scannet_scenes(root, list); }, list, "scene0009_00");
  write_file(list, "# nothing\n");
  expect_input_error([&] { find_scannet_scenes(root, list); }, list, "no scene ids");
  expect_input_error([&] { find_scannet_scenes(root / "absent"); }, root / "absent",
                     "not a directory");
}

TEST(ScanNet, InvalidLabelsAreCountedAsUnlabeled) {
  const fs::path root = test::scratch_dir();
  Scene s = tiny_scene("scene0003_00");
  s.labels[3] = 149;
  s.labels[7] = 50;
  s.labels[25] = 149;  // a table vertex: the table stays a table by majority
  write_scannet_scene(s, root);
  const Scene r = read_scannet_scene(root / s.id, raw_options());
  EXPECT_EQ(r.invalid_label_count, 3u);
  EXPECT_EQ(r.labels[3], nyu40::unlabeled);
  EXPECT_EQ(r.labels[7], nyu40::unlabeled);
  EXPECT_EQ(r.labels[25], nyu40::unlabeled);
  EXPECT_EQ(r.labels[4], nyu40::floor);
  ASSERT_EQ(r.instances.size(), 2u);
  EXPECT_EQ(r.instances[0].nyu40, nyu40::table);
  EXPECT_EQ(r.instances[1].nyu40, nyu40::chair);
}

TEST(ScanNet, BadInputsNameTheFile) {
  const fs::path root = test::scratch_dir();
  const Scene s = tiny_scene("scene0004_00");
  const std::string id = s.id;
  const fs::path dir = root / id;
  auto fresh = [&] {
    fs::remove_all(dir);
    write_scannet_scene(s, root);
  };
  auto read = [&] { return read_scannet_scene(dir, raw_options()); };

  // Vertex count differs between the labels mesh and the colour mesh.
  fresh();
  {
    geometry::TriMesh m;
    m.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    m.faces = {{0, 1, 2}};
    io::write_ply(file_of(root, id, "_vh_clean_2.ply"), m);
    try {
      read();
      ADD_FAILURE() << "no error";
    } catch (const InputError& e) {
      const std::string w = e.what();
      EXPECT_NE(w.find(labels_path(root, id).string()), std::string::npos) << w;
      EXPECT_NE(w.find(file_of(root, id, "_vh_clean_2.ply").string()), std::string::npos) << w;
    }
  }
  // segIndices of the wrong length, or not integers.
  fresh();
  const fs::path segs = file_of(root, id, "_vh_clean_2.0.010000.segs.json");
  write_file(segs, R"({"sceneId": "scene0004_00", "segIndices": [0, 1, 2]})");
  expect_input_error(read, segs, "expected 33");
  std::string seg_text = R"({"sceneId": "x", "segIndices": [)";
  for (std::size_t i = 0; i < s.num_vertices(); ++i)
    seg_text += (i ? ", " : "") + std::string(i == 5 ? "1.5" : "0");
  write_file(segs, seg_text + "]}");
  expect_input_error(read, segs, "segIndices[5]");
  write_file(segs, R"({"sceneId": "x"})");
  expect_input_error(read, segs, "segIndices");
  // Aggregation without its segment file.
  fresh();
  fs::remove(segs);
  expect_input_error(read, file_of(root, id, ".aggregation.json"), "segs.json");
  // Malformed aggregation JSON, and well-formed JSON of the wrong shape.
  fresh();
  const fs::path agg = file_of(root, id, ".aggregation.json");
  write_file(agg, R"({"sceneId": "x", "segGroups": [ {"id": 0,)");
  expect_input_error(read, agg, "malformed JSON");
  write_file(
      agg,
      R"({"sceneId": "x", "segGroups": [{"id": 0, "objectId": 0, "segments": 3, "label": "table"}]})");
  expect_input_error(read, agg, "segGroups[0].segments");
  write_file(agg,
             R"({"sceneId": "x", "segGroups": [{"id": 0, "segments": [0], "label": "table"}]})");
  expect_input_error(read, agg, "objectId");
  write_file(agg, R"({"sceneId": "x", "groups": []})");
  expect_input_error(read, agg, "segGroups");
  // Bad axisAlignment lines.
  fresh();
  const fs::path txt = file_of(root, id, ".txt");
  write_file(txt, "sceneType = Office\naxisAlignment = 1 0 0 0 0 1 0 0 0 0 1 0 0 0 0\n");
  expect_input_error(read, txt, "15 numbers");
  write_file(txt, "axisAlignment = 1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1 0\n");
  expect_input_error(read, txt, "17 numbers");
  write_file(txt, "axisAlignment = 1 0 0 nan 0 1 0 0 0 0 1 0 0 0 0 1\n");
  expect_input_error(read, txt, "not finite");
  write_file(txt, "axisAlignment = 1 0 0 0 0 1 0 0 0 0 1 0 0 0 x 1\n");
  expect_input_error(read, txt, "not a number");
  write_file(txt, "axisAlignment = 1 0 0 0 0 1 0 0 0 0 1 0 0 0 1 1\n");
  expect_input_error(read, txt, "last row");
  write_file(txt, "just words\n");
  expect_input_error(read, txt, "key = value");
  // Bad floor truth.
  fresh();
  const fs::path ft = file_of(root, id, ".floor_truth.json");
  write_file(ft, "{\"offset\": 1");
  expect_input_error(read, ft, "malformed JSON");
  // Missing labels mesh.
  fresh();
  fs::remove(labels_path(root, id));
  expect_input_error(read, labels_path(root, id), "not found");
  expect_input_error([&] { scannet_vertex_count(dir); }, labels_path(root, id), "not found");
  // A labels mesh without the label property.
  fresh();
  {
    geometry::TriMesh m = s.mesh;
    io::write_ply(labels_path(root, id), m);
    expect_input_error(read, labels_path(root, id), "label");
  }
  // A non-finite coordinate.
  fresh();
  fs::remove(file_of(root, id, "_vh_clean_2.ply"));
  write_file(labels_path(root, id),
             "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
             "property float z\nproperty ushort label\nelement face 1\n"
             "property list uchar int vertex_indices\nend_header\n"
             "0 0 0 2\n1 0 0 2\n0 nan 0 2\n3 0 1 2\n");
  expect_input_error(read, labels_path(root, id), "vertex 2");
  // Found with the fuzz targets (tests/fuzz/fuzz_json.cpp): a number that overflows a double is a
  // JSON error, not an escaping nlohmann::json::out_of_range; a deeply nested value where an
  // integer belongs is described without recursing through it (json::dump overflowed the
  // stack); an alignment whose translation overflows float refuses the scene.
  fresh();
  write_file(agg, R"({"sceneId": "x", "segGroups": [{"id": 1e400}]})");
  expect_input_error(read, agg, "number overflow");
  fresh();
  const std::size_t depth = 200000;
  seg_text =
      R"({"sceneId": "x", "segIndices": [)" + std::string(depth, '[') + std::string(depth, ']');
  for (std::size_t i = 1; i < s.num_vertices(); ++i) seg_text += ", 0";
  write_file(segs, seg_text + "]}");
  expect_input_error(read, segs, "segIndices[0]: expected an integer, found '[[[[");
  fresh();
  write_file(txt, "axisAlignment = 1 0 0 1e39 0 1 0 0 0 0 1 0 0 0 0 1\n");
  {
    ScanNetOptions aligned = raw_options();
    aligned.apply_axis_alignment = true;
    expect_input_error([&] { read_scannet_scene(dir, aligned); }, txt,
                       "not finite after the axis alignment");
  }
  // Unknown label convention is a configuration error.
  fresh();
  ScanNetOptions bad;
  bad.label_convention = "nyu41";
  EXPECT_THROW(read_scannet_scene(dir, bad), ConfigError);
}

TEST(ScanNet, AxisAlignmentApplied) {
  const fs::path root = test::scratch_dir();
  ProceduralOptions opt;
  opt.room_x = {3.0, 3.5};
  opt.room_y = {3.0, 3.5};
  const Scene s = build_scene(make_room_spec(opt, 8, 1));
  write_scannet_scene(s, root);
  Mat4d M = Mat4d::Identity();
  M.topLeftCorner<3, 3>() = Eigen::AngleAxisd(kPi / 2, Vec3d::UnitZ()).toRotationMatrix();
  M.topRightCorner<3, 1>() = Vec3d(1.5, -2.0, 0.25);
  std::string line = "axisAlignment =";
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) {
      line += ' ';
      line += std::to_string(M(r, c));
    }
  write_file(file_of(root, s.id, ".txt"), "sceneType = Bedroom\n" + line + "\n");
  // Stored but not applied by default.
  const Scene kept = read_scannet_scene(root / s.id, raw_options());
  EXPECT_FALSE(kept.axis_alignment_applied);
  EXPECT_LT((kept.axis_alignment - M).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_EQ(kept.mesh.vertices, s.mesh.vertices);
  ScanNetOptions o = raw_options();
  o.apply_axis_alignment = true;
  const Scene r = read_scannet_scene(root / s.id, o);
  EXPECT_TRUE(r.axis_alignment_applied);
  for (std::size_t v = 0; v < s.num_vertices(); v += 97) {
    const Vec3d p = s.mesh.vertices[v].cast<double>();
    const Vec3d q = (r.axis_alignment * p.homogeneous()).head<3>();
    ASSERT_LT((r.mesh.vertices[v].cast<double>() - q).norm(), 1e-5);
    // Floor heights stay explained by the transformed ground truth.
    ASSERT_NEAR(r.floor_truth->height(q.x(), q.y()), s.floor_truth->height(p.x(), p.y()) + 0.25,
                1e-9);
  }
  // A tilting alignment cannot carry the floor truth along: refused, naming the .txt.
  write_file(file_of(root, s.id, ".txt"),
             "axisAlignment = 1 0 0 0 0 0.995004 -0.0998334 0 0 0.0998334 0.995004 0 0 0 0 1\n");
  expect_input_error([&] { read_scannet_scene(root / s.id, o); }, file_of(root, s.id, ".txt"),
                     "floor truth");
}

TEST(ScanNet, TsvLabelMapConvertsScanNetIds) {
  const fs::path root = test::scratch_dir();
  const fs::path tsv = root / "labels.tsv";
  write_file(tsv,
             "id\traw_category\tcategory\tcount\tnyu40id\teigen13id\tnyu40class\n"
             "1\twall\twall\t8277\t1\t12\twall\n"
             "2\tchair\tchair\t4646\t5\t4\tchair\n"
             "3\tfloor\tfloor\t2920\t2\t5\tfloor\n"
             "4\ttable\ttable\t1756\t7\t10\ttable\n"
             "9\tdesk\tdesk\t680\t14\t10\tdesk\n"
             "35\tkitchen counter\tcounter\t108\t12\t6\tcounter\n"
             "\n");
  const ScanNetLabelMap map = read_scannet_label_map(tsv);
  EXPECT_EQ(map.id_to_nyu40.size(), 6u);
  EXPECT_EQ(map.id_to_nyu40.at(35), nyu40::counter);
  EXPECT_EQ(map.raw_to_nyu40.at("kitchen counter"), nyu40::counter);

  // A v1-style scene: the label property holds ScanNet ids.
  Scene s = tiny_scene("scene0010_00");
  for (auto& l : s.labels) l = l == nyu40::floor ? 3 : l;
  for (std::size_t v = 25; v < 29; ++v) s.labels[v] = 4;  // table
  for (std::size_t v = 29; v < 33; ++v) s.labels[v] = 0;  // chair quad left unlabeled
  s.labels[1] = 35;
  s.labels[2] = 9;
  s.labels[3] = 77;  // not in the map
  write_scannet_scene(s, root);
  ScanNetOptions o = raw_options();
  o.label_convention = "tsv:" + tsv.string();
  const Scene r = read_scannet_scene(root / s.id, o);
  EXPECT_EQ(r.labels[0], nyu40::floor);
  EXPECT_EQ(r.labels[1], nyu40::counter);
  EXPECT_EQ(r.labels[2], nyu40::desk);
  EXPECT_EQ(r.labels[3], nyu40::unlabeled);
  EXPECT_EQ(r.labels[26], nyu40::table);
  EXPECT_EQ(r.labels[30], nyu40::unlabeled);
  EXPECT_EQ(r.invalid_label_count, 1u);
  ASSERT_EQ(r.instances.size(), 2u);
  EXPECT_EQ(r.instances[0].nyu40, nyu40::table);  // majority of mapped labels
  EXPECT_EQ(r.instances[1].nyu40, nyu40::chair);  // no labelled vertex: from its raw label
  // Read as NYU40 instead, the same ids mean other classes (3 = cabinet).
  const Scene n = read_scannet_scene(root / s.id, raw_options());
  EXPECT_EQ(n.labels[0], nyu40::cabinet);
  EXPECT_EQ(n.invalid_label_count, 1u);  // only 77

  // Malformed tables.
  write_file(tsv, "id\traw_category\tcategory\n1\twall\twall\n");
  expect_input_error([&] { read_scannet_label_map(tsv); }, tsv, "nyu40id");
  write_file(tsv, "id\traw_category\tnyu40id\n1\twall\t1\n2\tchair\tfive\n");
  expect_input_error([&] { read_scannet_label_map(tsv); }, tsv, "line 3");
  write_file(tsv, "id\traw_category\tnyu40id\n1\twall\t41\n");
  expect_input_error([&] { read_scannet_label_map(tsv); }, tsv, "0..40");
  write_file(tsv, "id\traw_category\tnyu40id\n1\twall\n");
  expect_input_error([&] { read_scannet_label_map(tsv); }, tsv, "columns");
  expect_input_error([&] { read_scannet_scene(root / s.id, o); }, tsv, "columns");
}

TEST(ScanNet, ValidatorChecksTheLabelConvention) {
  ScanNetOptions o;
  EXPECT_NO_THROW(validate(o));
  o.label_convention = "tsv:labels.tsv";  // the file is read by the reader, not checked here
  EXPECT_NO_THROW(validate(o));
  for (const char* bad : {"tsv:", "nyu", "NYU40", "", "labels.tsv"}) {
    o.label_convention = bad;
    try {
      validate(o);
      ADD_FAILURE() << bad << " accepted";
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("ScanNet scenes option label_convention = "),
                std::string::npos)
          << e.what();
    }
  }
}

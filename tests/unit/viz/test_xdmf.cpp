// Viewer files (viz/xdmf.hpp): the HDF5 file holds exactly the meshes given, every dataset the
// XDMF document references exists with the dimensions it states, the time steps come back to
// the bit, and what a reader would misread is refused before anything is written. (ParaView's
// own readers load a real sample in e2e.viewers, tests/regression/check_xdmf.py.)
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "mogras/core/error.hpp"
#include "mogras/io/h5/file.hpp"
#include "mogras/io/h5/group.hpp"
#include "mogras/io/h5/read.hpp"
#include "mogras/viz/xdmf.hpp"

using namespace mogras;
using namespace mogras::viz;
namespace fs = std::filesystem;
namespace h5 = mogras::io::h5;

namespace {

struct Scratch {
  fs::path dir = fs::temp_directory_path() / ("mogras-xdmf-" + std::to_string(::getpid()));
  Scratch() { fs::create_directories(dir); }
  ~Scratch() { fs::remove_all(dir); }
};

geometry::TriMesh tetra(float shift) {
  geometry::TriMesh m;
  m.vertices = {Vec3f(shift, 0, 0), Vec3f(shift + 1, 0, 0), Vec3f(shift, 1, 0), Vec3f(shift, 0, 1)};
  m.faces = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  return m;
}

ViewerFiles sample(int frames) {
  ViewerFiles f;
  ViewerMesh a{"scene", tetra(0), {}};
  a.fields.push_back({"colour", 3, {}, {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12}});
  a.fields.push_back({"height", 1, {0.5f, 1.5f, 2.5f, 3.5f}, {}});
  f.meshes.push_back(a);
  f.meshes.push_back({"object", tetra(5), {}});
  if (frames > 0) {
    ViewerSeries s;
    s.name = "body";
    s.triangles = tetra(0).faces;
    for (int k = 0; k < frames; ++k) {
      s.points.push_back(tetra(0.25f * float(k)).vertices);
      s.times.push_back(double(k) / 30.0);
      s.fields.push_back({{"contact", 1, {}, {std::uint8_t(k), 0, 1, 2}}});
    }
    f.series.push_back(s);
  }
  return f;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

int count(const std::string& text, const std::string& what) {
  int n = 0;
  for (auto p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
  return n;
}

/// Every `<DataItem Dimensions="D..." ...>FILE:/path</DataItem>` of `xml`: the dataset exists in
/// the HDF5 file with those dimensions. Returns the number of references.
int check_references(const std::string& xml, const fs::path& h5_path) {
  const h5::File file = h5::File::open_read(h5_path);
  const std::regex item(R"re(<DataItem Dimensions="([0-9 ]+)"[^>]*>([^<:]+):([^<]+)</DataItem>)re");
  int n = 0;
  for (auto it = std::sregex_iterator(xml.begin(), xml.end(), item); it != std::sregex_iterator();
       ++it, ++n) {
    const std::string dims = (*it)[1], name = (*it)[2], path = (*it)[3];
    EXPECT_EQ(name, h5_path.filename().string());
    EXPECT_TRUE(file.root().has_dataset(path)) << path;
    if (!file.root().has_dataset(path)) continue;
    std::ostringstream d;
    const auto shape = file.root().open_dataset(path).dims();
    for (std::size_t k = 0; k < shape.size(); ++k) d << (k ? " " : "") << shape[k];
    EXPECT_EQ(d.str(), dims) << path;
  }
  return n;
}

}  // namespace

TEST(Xdmf, StaticMeshesRoundTripAndEveryReferenceResolves) {
  Scratch t;
  const ViewerFiles f = sample(0);
  write_viewer_files(t.dir / "grasp", f);
  const std::string xml = slurp(t.dir / "grasp.xmf");
  EXPECT_EQ(count(xml, "GridType=\"Uniform\""), 2);
  EXPECT_EQ(count(xml, "CollectionType=\"Spatial\""), 1);
  EXPECT_EQ(count(xml, "<Time "), 0);
  EXPECT_EQ(count(xml, "TopologyType=\"Triangle\" NumberOfElements=\"4\""), 2);
  // points, triangles of 2 meshes, 2 fields of the first
  EXPECT_EQ(check_references(xml, t.dir / "grasp.h5"), 6);

  const h5::File file = h5::File::open_read(t.dir / "grasp.h5");
  const auto pts = h5::read_all<float>(file.root().open_dataset("object/points"));
  ASSERT_EQ(pts.values.size(), 12u);
  for (std::size_t v = 0; v < 4; ++v)
    for (int c = 0; c < 3; ++c)
      EXPECT_EQ(pts.values[3 * v + std::size_t(c)], f.meshes[1].mesh.vertices[v][c]);
  const auto tri = h5::read_all<std::int32_t>(file.root().open_dataset("scene/triangles"));
  for (std::size_t k = 0; k < 4; ++k)
    for (std::size_t c = 0; c < 3; ++c)
      EXPECT_EQ(tri.values[3 * k + c], std::int32_t(f.meshes[0].mesh.faces[k][c]));
  const auto col = h5::read_all<std::uint8_t>(file.root().open_dataset("scene/colour"));
  EXPECT_EQ(col.values, f.meshes[0].fields[0].u);
  const auto h = h5::read_all<float>(file.root().open_dataset("scene/height"));
  EXPECT_EQ(h.values, f.meshes[0].fields[1].f);
  EXPECT_FALSE(fs::exists(t.dir / "grasp.h5.tmp"));
  EXPECT_FALSE(fs::exists(t.dir / "grasp.xmf.tmp"));
}

TEST(Xdmf, SeriesIsATemporalCollectionOfEveryMeshPerStep) {
  Scratch t;
  const ViewerFiles f = sample(3);
  write_viewer_files(t.dir / "seq", f);
  const std::string xml = slurp(t.dir / "seq.xmf");
  EXPECT_EQ(count(xml, "CollectionType=\"Temporal\""), 1);
  EXPECT_EQ(count(xml, "CollectionType=\"Spatial\""), 3);
  EXPECT_EQ(count(xml, "GridType=\"Uniform\""), 3 * 3);  // scene, object, body per step
  // Per step: 2 + 4 (scene: points, triangles, 2 fields), 2 (object), 3 (body + contact).
  EXPECT_EQ(check_references(xml, t.dir / "seq.h5"), 3 * 9);
  // The steps' times, to the bit, in order.
  const std::regex time(R"re(<Time Value="([^"]+)"/>)re");
  std::vector<double> times;
  for (auto it = std::sregex_iterator(xml.begin(), xml.end(), time); it != std::sregex_iterator();
       ++it)
    times.push_back(std::strtod((*it)[1].str().c_str(), nullptr));
  EXPECT_EQ(times, f.series[0].times);
  // Each frame's own points; the triangles once.
  const h5::File file = h5::File::open_read(t.dir / "seq.h5");
  for (std::size_t k = 0; k < 3; ++k) {
    char g[32];
    std::snprintf(g, sizeof g, "body/frame_%04zu/points", k);
    const auto p = h5::read_all<float>(file.root().open_dataset(g));
    EXPECT_EQ(p.values[0], f.series[0].points[k][0].x()) << g;
    std::snprintf(g, sizeof g, "body/frame_%04zu/contact", k);
    EXPECT_EQ(h5::read_all<std::uint8_t>(file.root().open_dataset(g)).values,
              f.series[0].fields[k][0].u);
  }
  EXPECT_EQ(h5::read_all<double>(file.root().open_dataset("body/time")).values, f.series[0].times);
  EXPECT_FALSE(file.root().exists("body/frame_0000/triangles"));
}

TEST(Xdmf, RefusesWhatAReaderWouldMisreadAndWritesNothing) {
  Scratch t;
  const auto refused = [&](ViewerFiles f, const std::string& part) {
    try {
      write_viewer_files(t.dir / "bad", f);
      ADD_FAILURE() << "accepted; expected an error with \"" << part << "\"";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
    }
    EXPECT_FALSE(fs::exists(t.dir / "bad.h5"));
    EXPECT_FALSE(fs::exists(t.dir / "bad.xmf"));
    EXPECT_FALSE(fs::exists(t.dir / "bad.h5.tmp"));
  };
  ViewerFiles f = sample(2);
  f.meshes[1].name = "my object";
  refused(f, "not an identifier");
  f = sample(2);
  f.meshes[1].name = "scene";
  refused(f, "repeated");
  f = sample(2);
  f.meshes[0].mesh.faces[2][1] = 4;
  refused(f, "triangle 2 names point 4 of 4");
  f = sample(2);
  f.meshes[0].fields[1].f.pop_back();
  refused(f, "field height has 3 values, expected 4");
  f = sample(2);
  f.meshes[0].fields[1].u = {1, 2, 3, 4};
  refused(f, "exactly one of float or uint8");
  f = sample(2);
  f.meshes[0].fields[0].name = "points";
  refused(f, "reserved");
  f = sample(3);
  f.series[0].times[2] = f.series[0].times[1];
  refused(f, "frame 2: time");
  f = sample(3);
  f.series[0].points[1].pop_back();
  refused(f, "frame 1: 3 points, frame 0 has 4");
  f = sample(3);
  f.series[0].fields[2][0].name = "touch";
  refused(f, "frame 2: its fields differ");
  f = sample(1);
  f.series[0].points.clear();
  f.series[0].times.clear();
  f.series[0].fields.clear();
  refused(f, "no frames");
  // A folder that does not exist: an error naming the file, nothing left behind.
  EXPECT_THROW(write_viewer_files(t.dir / "missing" / "x", sample(1)), Error);
  EXPECT_FALSE(fs::exists(t.dir / "missing"));
}

// Pictures (docs/pictures.md): the PNG round trip and its refusals, the drawing primitives, and
// the floor map of constructed floors, checked by image properties (colours where the floor
// projects, the background elsewhere, the colour bar's ends, the windows) rather than against
// a stored image.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "box_scene.hpp"
#include "mogras/core/error.hpp"
#include "mogras/viz/camera.hpp"
#include "mogras/viz/colormap.hpp"
#include "mogras/viz/floor_map.hpp"
#include "mogras/viz/image.hpp"
#include "mogras/viz/png.hpp"
#include "mogras/viz/render.hpp"
#include "mogras/viz/scene_render.hpp"

using namespace mogras;
using namespace mogras::viz;
namespace fs = std::filesystem;

namespace {

struct TempDir {
  fs::path dir = fs::temp_directory_path() / ("mogras-viz-" + std::to_string(::getpid()));
  TempDir() {
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  ~TempDir() { fs::remove_all(dir); }
};

/// A floor of n x n quads of size `cell` from (0, 0), heights z(x, y), labelled floor (2).
struct Floor {
  geometry::TriMesh mesh;
  std::vector<scene::Label> labels;
};
template <class F>
Floor grid_floor(int n, double cell, F z) {
  Floor f;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      const double x = i * cell, y = j * cell;
      f.mesh.vertices.push_back(Vec3f(float(x), float(y), float(z(x, y))));
      f.labels.push_back(2);
    }
  const auto id = [&](int i, int j) { return std::uint32_t(j * (n + 1) + i); };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      f.mesh.faces.push_back(Face{id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      f.mesh.faces.push_back(Face{id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return f;
}

bool reddish(Rgb c) {
  return c.r > c.b + 40;
}
bool bluish(Rgb c) {
  return c.b > c.r + 40;
}
bool near_white(Rgb c) {
  return c.r > 225 && c.g > 225 && c.b > 225;
}

/// With MOGRAS_TEST_IMAGES=DIR, the tests' pictures are written there to be looked at.
void keep(const Image& img, const std::string& name) {
  if (const char* dir = std::getenv("MOGRAS_TEST_IMAGES"))
    write_png(fs::path(dir) / (name + ".png"), img);
}

}  // namespace

TEST(Png, RoundTripKeepsEveryPixel) {
  TempDir t;
  Image img(37, 23, {1, 2, 3});
  for (int y = 0; y < img.height(); ++y)
    for (int x = 0; x < img.width(); ++x)
      img.set(x, y, {std::uint8_t(7 * x), std::uint8_t(11 * y), std::uint8_t(x ^ y)});
  write_png(t.dir / "a.png", img);
  const Image back = read_png(t.dir / "a.png");
  ASSERT_EQ(back.width(), 37);
  ASSERT_EQ(back.height(), 23);
  EXPECT_EQ(back.bytes(), img.bytes());
  // No temporary file is left.
  int files = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(t.dir)) ++files;
  EXPECT_EQ(files, 1);
}

TEST(Png, RefusesWhatIsNotAPng) {
  TempDir t;
  Image img(8, 8);
  write_png(t.dir / "a.png", img);
  std::string bytes(fs::file_size(t.dir / "a.png"), '\0');
  std::ifstream(t.dir / "a.png", std::ios::binary).read(bytes.data(), long(bytes.size()));
  std::ofstream(t.dir / "cut.png", std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  EXPECT_THROW(read_png(t.dir / "cut.png"), InputError);
  std::ofstream(t.dir / "text.png") << "not a png at all";
  EXPECT_THROW(read_png(t.dir / "text.png"), InputError);
  EXPECT_THROW(read_png(t.dir / "missing.png"), InputError);
  EXPECT_THROW(read_png(t.dir), InputError);
  EXPECT_THROW(Image(0, 5), Error);
  EXPECT_THROW(Image(40000, 5), Error);
}

TEST(Image, DrawingStaysInItsBoxesAndClips) {
  Image img(40, 30, kPaper);
  img.fill_rect(5, 6, 9, 8, kInk);
  for (int y = 0; y < 30; ++y)
    for (int x = 0; x < 40; ++x)
      EXPECT_EQ(img.at(x, y) == kInk, x >= 5 && x < 9 && y >= 6 && y < 8) << x << "," << y;
  img.fill_rect(-10, -10, 100, 2, kInk);  // clipped, no crash
  EXPECT_EQ(img.at(39, 1), kInk);
  EXPECT_EQ(img.at(39, 2), kPaper);
  Image t(80, 20, kPaper);
  const int end = t.text(2, 3, "Ab1", kInk, 2);
  EXPECT_EQ(end, 2 + Image::text_width("Ab1", 2));
  int inked = 0;
  for (int y = 0; y < 20; ++y)
    for (int x = 0; x < 80; ++x)
      if (t.at(x, y) == kInk) {
        ++inked;
        EXPECT_TRUE(x >= 2 && x < end && y >= 3 && y < 3 + Image::text_height(2)) << x << "," << y;
      }
  EXPECT_GT(inked, 40);
  Image l(10, 10, kPaper);
  l.line(0, 0, 9, 9, kInk);
  for (int k = 0; k < 10; ++k) EXPECT_EQ(l.at(k, k), kInk);
}

TEST(Colormap, EndsAndMiddle) {
  EXPECT_TRUE(bluish(diverging(-1.0)));
  EXPECT_TRUE(reddish(diverging(1.0)));
  EXPECT_TRUE(near_white(diverging(0.0)));
  EXPECT_EQ(diverging(5.0), diverging(1.0));  // clamped
  EXPECT_EQ(diverging(std::nan("")), kMissing);
}

TEST(FloorHeights, KnownPlaneAndNothingOutside) {
  // A tilted plane z = 0.01 x over [0, 2] x [0, 1]: each covered pixel centre gets its height.
  const Floor f = grid_floor(4, 0.5, [](double x, double) { return 0.01 * x; });
  const double ppm = 10, x0 = -0.5, y1 = 2.5;
  const int w = 30, h = 30;
  const auto z = floor_heights(f.mesh, f.labels, x0, y1, ppm, w, h);
  for (int py = 0; py < h; ++py)
    for (int px = 0; px < w; ++px) {
      const double x = x0 + (px + 0.5) / ppm, y = y1 - (py + 0.5) / ppm;
      const float v = z[std::size_t(py * w + px)];
      if (x > 0 && x < 2 && y > 0 && y < 2) {
        ASSERT_FALSE(std::isnan(v)) << x << "," << y;
        EXPECT_NEAR(v, 0.01 * x, 1e-6);
      } else if (x < -0.01 || x > 2.01 || y < -0.01 || y > 2.01) {
        EXPECT_TRUE(std::isnan(v)) << x << "," << y;
      }
    }
  // Faces with a non-floor vertex are not floor.
  Floor h2 = f;
  for (auto& l : h2.labels) l = 5;
  const auto none = floor_heights(h2.mesh, h2.labels, x0, y1, ppm, w, h);
  for (const float v : none) EXPECT_TRUE(std::isnan(v));
}

TEST(FloorMap, ShowsTheBumpBeforeAndAFlatFloorAfter) {
  // Before: a 2 x 2 m floor with a +2 cm plateau over x, y in [0.5, 1.0] and a -2 cm dip over
  // [1.2, 1.7] x [1.2, 1.7]; after: flat. One window per quadrant, the last interpolated.
  const auto bump = [](double x, double y) {
    if (x >= 0.5 && x <= 1.0 && y >= 0.5 && y <= 1.0) return 0.02;
    if (x >= 1.2 && x <= 1.7 && y >= 1.2 && y <= 1.7) return -0.02;
    return 0.0;
  };
  const Floor before = grid_floor(40, 0.05, bump);
  const Floor after = grid_floor(40, 0.05, [](double, double) { return 0.0; });
  scene::FloorRefineResult r;
  for (int k = 0; k < 4; ++k) {
    scene::FloorWindow w;
    w.center = Vec2d(0.5 + (k % 2), 0.5 + (k / 2));
    w.half_size = 0.25;
    w.interpolated = k == 3;
    r.windows.push_back(w);
  }
  FloorMapOptions opt;
  opt.title = "test";
  FloorMapLayout L;
  const Image img = floor_map(before.mesh, after.mesh, before.labels, r, opt, &L);
  keep(img, "floor_map");
  EXPECT_NEAR(L.range, 0.02, 1e-12);  // the 99th percentile of |z| before, whole mm
  const auto pixel = [&](int panel, double x, double y) {
    const int px = L.panel_left[std::size_t(panel)] + int(std::floor((x - L.x0) * L.ppm));
    const int py = L.panel_top[std::size_t(panel)] + int(std::floor((L.y1 - y) * L.ppm));
    return img.at(px, py);
  };
  EXPECT_TRUE(reddish(pixel(0, 0.7, 0.62)));     // the plateau, before
  EXPECT_TRUE(bluish(pixel(0, 1.45, 1.33)));     // the dip, before
  EXPECT_TRUE(near_white(pixel(0, 0.2, 1.8)));   // flat, before
  EXPECT_TRUE(near_white(pixel(1, 0.7, 0.62)));  // flat after
  EXPECT_TRUE(near_white(pixel(1, 1.45, 1.33)));
  EXPECT_EQ(pixel(0, -0.03, 1.0), kMissing);  // beside the floor: no floor
  // The colour bar: red at the top, blue at the bottom.
  EXPECT_TRUE(reddish(img.at(L.bar_left + L.bar_width / 2, L.bar_top + 1)));
  EXPECT_TRUE(bluish(img.at(L.bar_left + L.bar_width / 2, L.bar_top + L.bar_height - 2)));
  // The windows on the "after" panel: centres dark (fitted) or magenta (interpolated), and
  // their outlines.
  EXPECT_EQ(pixel(1, 0.5, 0.5), kInk);
  const Rgb interpolated = pixel(1, 1.5, 1.5);
  EXPECT_TRUE(interpolated.r > 150 && interpolated.g < 60 && interpolated.b > 150);
  EXPECT_FALSE(near_white(pixel(1, 0.25 + 0.5 / L.ppm, 0.5)));  // a window's left edge
  EXPECT_TRUE(near_white(pixel(0, 0.25 + 0.5 / L.ppm, 1.8)));   // not on the "before" panel
  // A scene without floor faces is refused.
  Floor walls = before;
  for (auto& l : walls.labels) l = 1;
  EXPECT_THROW(floor_map(walls.mesh, walls.mesh, walls.labels, r, opt), Error);
}

namespace {

using test::box_mesh;

double brightness(Rgb c) {
  return double(c.r) + c.g + c.b;
}

}  // namespace

TEST(Camera, ProjectionInvertsTheRays) {
  Camera c;
  c.eye = Vec3d(1.0, -2.5, 1.7);
  c.target = Vec3d(0.2, 0.3, 0.8);
  c.width = 320;
  c.height = 200;
  for (const auto& px : {Vec2d(0.5, 0.5), Vec2d(160, 100), Vec2d(319.5, 10.25), Vec2d(17, 190)}) {
    const geometry::Ray r = c.ray(px.x(), px.y());
    const auto back = c.project(r.origin + 3.7 * r.direction);
    ASSERT_TRUE(back.has_value());
    EXPECT_NEAR(back->x(), px.x(), 1e-9);
    EXPECT_NEAR(back->y(), px.y(), 1e-9);
  }
  EXPECT_FALSE(c.project(c.eye - c.forward()).has_value());  // behind the eye
  // The target projects to the image centre; framing keeps a box's corners inside the image.
  const auto centre = c.project(c.target);
  EXPECT_NEAR(centre->x(), 160, 1e-9);
  EXPECT_NEAR(centre->y(), 100, 1e-9);
  Box3d b;
  b.extend(Vec3d(-0.4, -0.2, 0.0));
  b.extend(Vec3d(0.3, 0.5, 1.8));
  for (const Camera& v : three_views(b, Vec2d(0, 1), 320, 200))
    for (int k = 0; k < 8; ++k) {
      const Vec3d p((k & 1) ? b.hi.x() : b.lo.x(), (k & 2) ? b.hi.y() : b.lo.y(),
                    (k & 4) ? b.hi.z() : b.lo.z());
      const auto q = v.project(p);
      ASSERT_TRUE(q.has_value());
      EXPECT_TRUE(q->x() > 0 && q->x() < 320 && q->y() > 0 && q->y() < 200) << k;
    }
}

TEST(Render, ObjectWhereItProjectsBackgroundElsewhereShadowDarker) {
  // A gray ground quad (4 x 4 m) with a red 0.4 m cube on it; the light from +x, high.
  const geometry::TriMesh ground = box_mesh(Vec3d(-2, -2, -0.02), Vec3d(2, 2, 0));
  const geometry::TriMesh cube = box_mesh(Vec3d(-0.2, -0.2, 0), Vec3d(0.2, 0.2, 0.4));
  std::vector<RenderMesh> meshes(2);
  meshes[0].mesh = &ground;
  meshes[0].colour = {180, 180, 180};
  meshes[1].mesh = &cube;
  meshes[1].colour = {220, 30, 30};
  RenderOptions opt;
  opt.light = Vec3d(1.0, 0.0, 1.0);  // 45 degrees: the cube's shadow falls towards -x
  Camera cam;
  cam.eye = Vec3d(0.0, -3.0, 2.5);
  cam.target = Vec3d(0, 0, 0.2);
  cam.width = 160;
  cam.height = 120;
  const Image img = render(meshes, cam, opt);
  keep(img, "render_cube");
  const auto at = [&](const Vec3d& p) {
    const auto q = cam.project(p);
    return img.at(int(q->x()), int(q->y()));
  };
  const Rgb top = at(Vec3d(0, 0, 0.4));
  EXPECT_TRUE(top.r > 150 && top.g < 60 && top.b < 60);  // the cube's lit top
  EXPECT_EQ(img.at(2, 2), opt.background);               // the sky: nothing hit
  const Rgb lit = at(Vec3d(0.6, 0.0, 0.0)), shade = at(Vec3d(-0.45, 0.0, 0.0));
  EXPECT_EQ(lit.r, lit.g);                              // the gray ground
  EXPECT_GT(brightness(lit), 1.5 * brightness(shade));  // the shadow side is darker
  // Without shadows the two ground points are lit alike.
  opt.shadows = false;
  const Image flat = render(meshes, cam, opt);
  const auto q1 = cam.project(Vec3d(0.6, 0, 0)), q2 = cam.project(Vec3d(-0.45, 0, 0));
  EXPECT_EQ(flat.at(int(q1->x()), int(q1->y())), flat.at(int(q2->x()), int(q2->y())));
}

TEST(Render, CutawayRemovesTheWallInFront) {
  // A blue wall between the eye and a red cube hides it, unless the wall may be cut away.
  const geometry::TriMesh cube = box_mesh(Vec3d(-0.2, -0.2, 0), Vec3d(0.2, 0.2, 0.4));
  const geometry::TriMesh wall = box_mesh(Vec3d(-1.5, -1.1, 0), Vec3d(1.5, -1.0, 2.0));
  std::vector<RenderMesh> meshes(2);
  meshes[0].mesh = &cube;
  meshes[0].colour = {220, 30, 30};
  meshes[1].mesh = &wall;
  meshes[1].colour = {30, 30, 220};
  meshes[1].cut = true;
  Camera cam;
  cam.eye = Vec3d(0, -3, 0.3);
  cam.target = Vec3d(0, 0, 0.2);
  cam.width = 80;
  cam.height = 60;
  RenderOptions opt;
  const auto q = cam.project(Vec3d(0, -0.2, 0.2));
  const Rgb hidden = render(meshes, cam, opt).at(int(q->x()), int(q->y()));
  EXPECT_GT(hidden.b, hidden.r);
  opt.focus_centre = Vec3d(0, 0, 0.2);
  opt.focus_radius = 0.5;
  const Rgb shown = render(meshes, cam, opt).at(int(q->x()), int(q->y()));
  EXPECT_GT(shown.r, shown.b);
  // Bad input.
  meshes[0].face_colours.assign(3, Rgb{});
  EXPECT_THROW(render(meshes, cam, opt), Error);
  EXPECT_THROW(render({}, cam, opt), Error);
}

TEST(SceneMeshes, SplitsByWhatTheFacesAre) {
  // Four triangles: floor, wall, ceiling, chair; the last with mixed labels (majority chair).
  scene::Scene s;
  s.id = "t";
  for (int k = 0; k < 12; ++k) s.mesh.vertices.push_back(Vec3f(float(k), float(k % 3), 0.f));
  const scene::Label l[12] = {2, 2, 2, 1, 1, 1, 22, 22, 22, 5, 5, 7};
  for (int k = 0; k < 12; ++k) s.labels.push_back(l[k]);
  for (std::uint32_t f = 0; f < 4; ++f) s.mesh.faces.push_back(Face{3 * f, 3 * f + 1, 3 * f + 2});
  const SceneMeshes m = scene_meshes(s);
  ASSERT_EQ(m.meshes.size(), 3u);  // structure, floor, the rest; no ceiling
  std::size_t faces = 0;
  for (const RenderMesh& r : m.meshes) {
    faces += r.mesh->faces.size();
    ASSERT_EQ(r.mesh->faces.size(), 1u);
    const Face& f = r.mesh->faces[0];
    const scene::Label lab = s.labels[f[0]];
    const bool wall = lab == 1, floor = lab == 2, chair = lab == 5;
    EXPECT_TRUE(wall || floor || chair) << lab;
    EXPECT_EQ(r.cut, wall);
    EXPECT_EQ(r.casts_shadow, chair);
    EXPECT_TRUE(!chair || r.face_colours[0] == semantic_colour(5));  // by the majority
  }
  EXPECT_EQ(faces, 3u);
  // Vertex colours give the mean of a face's three.
  std::vector<Rgb> vc(12, Rgb{30, 60, 90});
  vc[9] = {90, 0, 30};
  const SceneMeshes c = scene_meshes(s, vc);
  for (const RenderMesh& r : c.meshes) {
    if (s.labels[r.mesh->faces[0][0]] == 5) {
      EXPECT_EQ(r.face_colours[0], (Rgb{50, 40, 70}));
    }
  }
  vc.pop_back();
  EXPECT_THROW(scene_meshes(s, vc), Error);
  EXPECT_NE(semantic_colour(40), semantic_colour(38));  // classes off the palette differ
}

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <set>
#include <string>

#include "expect_error.hpp"
#include "mogras/core/angles.hpp"
#include "mogras/core/error.hpp"
#include "mogras/scene/procedural.hpp"

using namespace mogras;
using namespace mogras::scene;

namespace {

bool same_bytes(const Scene& a, const Scene& b) {
  auto eq = [](const auto& x, const auto& y) {
    return x.size() == y.size() &&
           (x.empty() || std::memcmp(x.data(), y.data(), x.size() * sizeof(x[0])) == 0);
  };
  return eq(a.mesh.vertices, b.mesh.vertices) && eq(a.mesh.faces, b.mesh.faces) &&
         eq(a.mesh.colors, b.mesh.colors) && eq(a.labels, b.labels) && eq(a.instance, b.instance);
}

bool is_floor_furniture(Label l) {
  using namespace nyu40;
  return l == cabinet || l == bed || l == chair || l == sofa || l == table || l == counter ||
         l == desk || l == shelves || l == dresser || l == nightstand;
}

struct Stats {
  double mean = 0, std = 0;
};
Stats stats(const std::vector<double>& v) {
  Stats s;
  for (double x : v) s.mean += x;
  s.mean /= static_cast<double>(v.size());
  for (double x : v) s.std += (x - s.mean) * (x - s.mean);
  s.std = std::sqrt(s.std / static_cast<double>(v.size()));
  return s;
}

}  // namespace

TEST(Procedural, DeterministicFromSeedAndIndex) {
  const ProceduralOptions opt;
  const Scene a = build_scene(make_room_spec(opt, 42, 3));
  const Scene b = build_scene(make_room_spec(opt, 42, 3));
  EXPECT_EQ(a.id, "proc0003_00");
  EXPECT_TRUE(same_bytes(a, b));
  EXPECT_EQ(a.floor_truth->to_json(), b.floor_truth->to_json());
  const Scene c = build_scene(make_room_spec(opt, 42, 4));
  const Scene d = build_scene(make_room_spec(opt, 43, 3));
  EXPECT_EQ(c.id, "proc0004_00");
  EXPECT_FALSE(same_bytes(a, c));
  EXPECT_FALSE(same_bytes(a, d));
}

TEST(Procedural, EstimatedVertexCountIsExactAndTypical) {
  const ProceduralOptions opt;
  std::vector<std::size_t> counts;
  for (int i = 0; i < 12; ++i) {
    const RoomSpec spec = make_room_spec(opt, 7, i);
    const Scene s = build_scene(spec);
    EXPECT_EQ(estimated_vertex_count(spec), s.num_vertices()) << spec.id;
    counts.push_back(s.num_vertices());
  }
  std::sort(counts.begin(), counts.end());
  const std::size_t median = counts[counts.size() / 2];
  EXPECT_GE(median, 30000u);
  EXPECT_LE(median, 150000u);
  EXPECT_GE(counts.front(), 10000u);
  EXPECT_LE(counts.back(), 250000u);
}

TEST(Procedural, RoomsAndWarpsInTheirRanges) {
  const ProceduralOptions opt;
  int with_step = 0, with_ceiling = 0, with_door = 0;
  const double max_slope = std::tan(radians(opt.max_tilt_deg));
  const int n = 200;
  for (int i = 0; i < n; ++i) {
    const RoomSpec r = make_room_spec(opt, 99, i);
    EXPECT_GE(r.size.x(), opt.room_x.lo);
    EXPECT_LE(r.size.x(), opt.room_x.hi);
    EXPECT_GE(r.size.y(), opt.room_y.lo);
    EXPECT_LE(r.size.y(), opt.room_y.hi);
    EXPECT_GE(r.size.z(), opt.room_height.lo);
    EXPECT_LE(r.size.z(), opt.room_height.hi);
    const FloorWarp& w = r.warp;
    EXPECT_LE(std::hypot(w.slope_x, w.slope_y), max_slope + 1e-15);
    EXPECT_GE(static_cast<int>(w.waves.size()), opt.min_waves);
    EXPECT_LE(static_cast<int>(w.waves.size()), opt.max_waves);
    for (const auto& wave : w.waves) {
      EXPECT_GE(wave.amplitude, opt.wave_amplitude.lo);
      EXPECT_LE(wave.amplitude, opt.wave_amplitude.hi);
      const double length = 2 * kPi / std::hypot(wave.kx, wave.ky);
      EXPECT_GE(length, opt.wave_length.lo - 1e-12);
      EXPECT_LE(length, opt.wave_length.hi + 1e-12);
    }
    EXPECT_LE(w.steps.size(), 1u);
    for (const auto& s : w.steps) {
      EXPECT_GE(std::fabs(s.height), opt.step_height.lo);
      EXPECT_LE(std::fabs(s.height), opt.step_height.hi);
      EXPECT_NEAR(std::hypot(s.nx, s.ny), 1.0, 1e-12);
      // The step line crosses the room.
      const double lo = std::min(
          {0.0, s.nx * r.size.x(), s.ny * r.size.y(), s.nx * r.size.x() + s.ny * r.size.y()});
      const double hi = std::max(
          {0.0, s.nx * r.size.x(), s.ny * r.size.y(), s.nx * r.size.x() + s.ny * r.size.y()});
      EXPECT_GT(s.d, lo);
      EXPECT_LT(s.d, hi);
    }
    EXPECT_GE(w.noise_sigma, opt.noise_sigma.lo);
    EXPECT_LE(w.noise_sigma, opt.noise_sigma.hi);
    with_step += !w.steps.empty();
    with_ceiling += r.ceiling;
    with_door += std::any_of(r.openings.begin(), r.openings.end(),
                             [](const WallOpening& o) { return o.label == nyu40::door; });
  }
  EXPECT_NEAR(with_step / double(n), opt.step_probability, 0.1);
  EXPECT_NEAR(with_ceiling / double(n), opt.ceiling_probability, 0.1);
  EXPECT_NEAR(with_door / double(n), opt.door_probability, 0.1);
}

TEST(Procedural, MeshesValidWithLabelsAndInstances) {
  const ProceduralOptions opt;
  std::set<std::string> raw_seen;
  for (int i = 0; i < 8; ++i) {
    const RoomSpec spec = make_room_spec(opt, 5, i);
    const Scene s = build_scene(spec);
    SCOPED_TRACE(s.id);
    ASSERT_NO_THROW(s.mesh.validate(s.id));
    ASSERT_EQ(s.labels.size(), s.num_vertices());
    ASSERT_EQ(s.instance.size(), s.num_vertices());
    ASSERT_EQ(s.mesh.colors.size(), s.num_vertices());
    EXPECT_EQ(s.source, "procedural");
    for (const auto& v : s.mesh.vertices) ASSERT_TRUE(v.allFinite());
    std::array<std::size_t, nyu40::num_classes> hist{};
    for (Label l : s.labels) {
      ASSERT_TRUE(is_valid_label(l));
      ++hist[l];
    }
    EXPECT_GT(hist[nyu40::floor], 1000u);
    EXPECT_GT(hist[nyu40::wall], 1000u);
    EXPECT_GT(hist[nyu40::table], 100u);
    EXPECT_EQ(hist[nyu40::unlabeled], 0u);
    // Every instance is non-empty and its vertices carry its class.
    std::vector<std::size_t> count(s.instances.size(), 0);
    for (std::size_t v = 0; v < s.num_vertices(); ++v) {
      const int in = s.instance[v];
      if (in < 0) {
        const Label l = s.labels[v];
        EXPECT_TRUE(l == nyu40::floor || l == nyu40::wall || l == nyu40::ceiling) << l;
        continue;
      }
      ASSERT_LT(in, static_cast<int>(s.instances.size()));
      ++count[static_cast<std::size_t>(in)];
      ASSERT_EQ(s.labels[v], s.instances[static_cast<std::size_t>(in)].nyu40);
    }
    for (std::size_t k = 0; k < count.size(); ++k) {
      EXPECT_GT(count[k], 0u) << s.instances[k].raw_label;
      EXPECT_FALSE(s.instances[k].raw_label.empty());
      EXPECT_EQ(s.instances[k].id, static_cast<int>(k));
      raw_seen.insert(s.instances[k].raw_label);
    }
    // Faces: non-degenerate; floor faces point up; wall faces point into the room.
    for (std::size_t f = 0; f < s.mesh.num_faces(); ++f) {
      const auto& F = s.mesh.faces[f];
      const Vec3d n = geometry::face_normal_scaled(s.mesh, f);
      ASSERT_GT(n.norm(), 0.0);
      const Label l = s.labels[F[0]];
      if (l != s.labels[F[1]] || l != s.labels[F[2]]) continue;
      if (l == nyu40::floor) {  // up, give or take noise and steps across a 5 cm face
        ASSERT_GT(n.normalized().z(), 0.5);
      } else if (l == nyu40::wall) {
        const Vec3d c =
            (s.mesh.vertices[F[0]] + s.mesh.vertices[F[1]] + s.mesh.vertices[F[2]]).cast<double>() /
            3.0;
        // Inward normal of the nearest wall plane.
        const double d[4] = {c.y(), spec.size.x() - c.x(), spec.size.y() - c.y(), c.x()};
        const Vec3d inward[4] = {{0, 1, 0}, {-1, 0, 0}, {0, -1, 0}, {1, 0, 0}};
        const auto k = std::min_element(d, d + 4) - d;
        ASSERT_GT(n.normalized().dot(inward[k]), 0.9);
      } else if (l == nyu40::ceiling) {
        ASSERT_LT(n.normalized().z(), -0.9);
      }
    }
  }
  for (const char* raw : {"table", "door", "chair"}) EXPECT_TRUE(raw_seen.count(raw)) << raw;
}

TEST(Procedural, FurnitureDoesNotOverlapAndLeavesFreeSpace) {
  const ProceduralOptions opt;
  for (int i = 0; i < 10; ++i) {
    const RoomSpec spec = make_room_spec(opt, 21, i);
    const Scene s = build_scene(spec);
    SCOPED_TRACE(s.id);
    // Footprints (x-y boxes) of the pieces standing on the floor.
    struct Box2 {
      double x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
    };
    std::map<int, Box2> boxes;
    for (std::size_t v = 0; v < s.num_vertices(); ++v) {
      const int in = s.instance[v];
      if (in < 0 || !is_floor_furniture(s.labels[v])) continue;
      auto& b = boxes[in];
      const auto& p = s.mesh.vertices[v];
      b.x0 = std::min(b.x0, double(p.x()));
      b.y0 = std::min(b.y0, double(p.y()));
      b.x1 = std::max(b.x1, double(p.x()));
      b.y1 = std::max(b.y1, double(p.y()));
    }
    ASSERT_GE(boxes.size(), 1u);
    for (auto a = boxes.begin(); a != boxes.end(); ++a) {
      EXPECT_GE(a->second.x0, -1e-4);
      EXPECT_GE(a->second.y0, -1e-4);
      EXPECT_LE(a->second.x1, spec.size.x() + 1e-4);
      EXPECT_LE(a->second.y1, spec.size.y() + 1e-4);
      for (auto b = std::next(a); b != boxes.end(); ++b) {
        const bool overlap =
            a->second.x0 < b->second.x1 - 1e-4 && b->second.x0 < a->second.x1 - 1e-4 &&
            a->second.y0 < b->second.y1 - 1e-4 && b->second.y0 < a->second.y1 - 1e-4;
        EXPECT_FALSE(overlap) << s.instances[size_t(a->first)].raw_label << " and "
                              << s.instances[size_t(b->first)].raw_label;
      }
    }
    // Free floor on a 10 cm grid: most of it, and most of that in one connected region.
    const double cell = 0.1;
    const int nx = int(spec.size.x() / cell), ny = int(spec.size.y() / cell);
    std::vector<char> freec(size_t(nx * ny), 1);
    for (int y = 0; y < ny; ++y)
      for (int x = 0; x < nx; ++x) {
        const double cx = (x + 0.5) * cell, cy = (y + 0.5) * cell;
        for (const auto& [id, b] : boxes)
          if (cx >= b.x0 && cx <= b.x1 && cy >= b.y0 && cy <= b.y1) freec[size_t(y * nx + x)] = 0;
      }
    std::size_t nfree = std::count(freec.begin(), freec.end(), 1);
    EXPECT_GT(double(nfree) / double(nx * ny), 0.5);
    std::vector<int> comp(freec.size(), -1);
    std::size_t largest = 0;
    for (std::size_t start = 0; start < freec.size(); ++start) {
      if (!freec[start] || comp[start] >= 0) continue;
      std::vector<std::size_t> stack{start};
      comp[start] = int(start);
      std::size_t size = 0;
      while (!stack.empty()) {
        const std::size_t c = stack.back();
        stack.pop_back();
        ++size;
        const int x = int(c % size_t(nx)), y = int(c / size_t(nx));
        const int nb[4][2] = {{x + 1, y}, {x - 1, y}, {x, y + 1}, {x, y - 1}};
        for (const auto& q : nb) {
          if (q[0] < 0 || q[1] < 0 || q[0] >= nx || q[1] >= ny) continue;
          const std::size_t k = size_t(q[1] * nx + q[0]);
          if (freec[k] && comp[k] < 0) {
            comp[k] = int(start);
            stack.push_back(k);
          }
        }
      }
      largest = std::max(largest, size);
    }
    EXPECT_GT(double(largest) / double(nfree), 0.9);
  }
}

TEST(Procedural, FloorIsWarpedAsRecorded) {
  const ProceduralOptions opt;
  double sum_std = 0;
  const int n = 6;
  for (int i = 0; i < n; ++i) {
    const Scene s = build_scene(make_room_spec(opt, 1234, i));
    SCOPED_TRACE(s.id);
    ASSERT_TRUE(s.floor_truth.has_value());
    const FloorWarp& w = *s.floor_truth;
    std::vector<double> z, residual;
    for (std::size_t v = 0; v < s.num_vertices(); ++v) {
      if (!is_floor(s.labels[v])) continue;
      const auto& p = s.mesh.vertices[v];
      z.push_back(p.z());
      residual.push_back(p.z() - w.height(p.x(), p.y()));
    }
    // What remains after removing the recorded warp is the sensor noise.
    const Stats r = stats(residual);
    EXPECT_LT(std::fabs(r.mean), 4 * w.noise_sigma / std::sqrt(double(residual.size())) + 1e-6);
    EXPECT_NEAR(r.std, w.noise_sigma, 0.05 * w.noise_sigma);
    // The floor is not flat: centimetres of deviation.
    const Stats fz = stats(z);
    EXPECT_GT(fz.std, 0.004);
    EXPECT_LT(fz.std, 0.12);
    sum_std += fz.std;
  }
  EXPECT_GT(sum_std / n, 0.01);
  EXPECT_LT(sum_std / n, 0.06);
}

TEST(Procedural, PrimitivesTessellateAsSpecified) {
  ProceduralOptions opt;
  RoomSpec spec = make_room_spec(opt, 3, 0);
  spec.primitives.clear();
  spec.instances.clear();
  spec.openings.clear();
  spec.mats.clear();
  spec.warp = FloorWarp{};  // flat, noiseless: exact geometry
  spec.furniture_spacing = 0.1;
  const std::size_t room_only = estimated_vertex_count(spec);
  spec.instances.push_back({0, 0, "box", nyu40::box});
  spec.instances.push_back({1, 1, "bottle", nyu40::otherprop});
  Primitive box;
  box.kind = Primitive::Kind::box;
  box.base = {1.0, 1.5, 0.0};
  box.yaw = kPi / 2;
  box.size = {0.4, 0.2, 0.1};
  box.label = nyu40::box;
  box.instance = 0;
  Primitive cyl;
  cyl.kind = Primitive::Kind::cylinder;
  cyl.base = {2.0, 1.0, 0.3};
  cyl.size = {0.1, 0.1, 0.2};
  cyl.label = nyu40::otherprop;
  cyl.instance = 1;
  spec.primitives = {box, cyl};
  // Box 0.4 x 0.2 x 0.1 at 0.1 m: 4 x 2 x 1 segments -> 2*15 + 2*10 + 2*6 = 62 vertices.
  // Cylinder r 0.1, h 0.2: 8 segments (minimum), 2 rings -> 8*3 + 2*9 = 42 vertices.
  EXPECT_EQ(estimated_vertex_count(spec), room_only + 62 + 42);
  const Scene s = build_scene(spec);
  ASSERT_EQ(s.num_vertices(), room_only + 62 + 42);
  for (int in = 0; in < 2; ++in) {
    Box3d b;
    Vec3d c = Vec3d::Zero();
    std::size_t cnt = 0;
    for (std::size_t v = 0; v < s.num_vertices(); ++v)
      if (s.instance[v] == in) {
        b.extend(s.mesh.vertices[v].cast<double>());
        c += s.mesh.vertices[v].cast<double>();
        ++cnt;
      }
    ASSERT_GT(cnt, 0u);
    // Both are convex: every face normal points away from the centre of the bounding box.
    c = (b.lo + b.hi) / 2;
    std::size_t faces = 0;
    for (std::size_t f = 0; f < s.mesh.num_faces(); ++f) {
      const auto& F = s.mesh.faces[f];
      if (s.instance[F[0]] != in) continue;
      ++faces;
      const Vec3d fc =
          (s.mesh.vertices[F[0]] + s.mesh.vertices[F[1]] + s.mesh.vertices[F[2]]).cast<double>() /
          3.0;
      EXPECT_GT(geometry::face_normal_scaled(s.mesh, f).dot(fc - c), 0.0);
    }
    EXPECT_GT(faces, 0u);
    if (in == 0) {  // rotated by 90 degrees: 0.2 along x, 0.4 along y
      EXPECT_NEAR(b.lo.x(), 0.9, 1e-6);
      EXPECT_NEAR(b.hi.x(), 1.1, 1e-6);
      EXPECT_NEAR(b.lo.y(), 1.3, 1e-6);
      EXPECT_NEAR(b.hi.y(), 1.7, 1e-6);
      EXPECT_NEAR(b.lo.z(), 0.0, 1e-6);
      EXPECT_NEAR(b.hi.z(), 0.1, 1e-6);
    } else {
      EXPECT_NEAR(b.lo.x(), 1.9, 1e-6);
      EXPECT_NEAR(b.hi.x(), 2.1, 1e-6);
      EXPECT_NEAR(b.lo.z(), 0.3, 1e-6);
      EXPECT_NEAR(b.hi.z(), 0.5, 1e-6);
    }
  }
  // Flat and noiseless: the floor is exactly z = 0.
  for (std::size_t v = 0; v < s.num_vertices(); ++v)
    if (s.labels[v] == nyu40::floor) {
      ASSERT_EQ(s.mesh.vertices[v].z(), 0.0f);
    }
}

TEST(Procedural, RejectsBadOptions) {
  ProceduralOptions o;
  o.floor_spacing = 0.0;
  EXPECT_THROW(make_room_spec(o, 1, 0), ConfigError);
  o = {};
  o.room_x = {5.0, 4.0};
  EXPECT_THROW(make_room_spec(o, 1, 0), ConfigError);
  o = {};
  o.max_furniture = 2;
  o.min_furniture = 3;
  EXPECT_THROW(make_room_spec(o, 1, 0), ConfigError);
}

// The public validator: each bound accepted on its inside, rejected just outside, naming the
// option.
TEST(Procedural, ValidatorBoundsAreExact) {
  const auto rejects = [](auto edit, const std::string& key) {
    mogras::test::expect_option_refused<ProceduralOptions>(
        edit, "procedural scenes option " + key + " = ");
  };
  const auto accepts = [](auto edit) {
    ProceduralOptions o;
    edit(o);
    EXPECT_NO_THROW(validate(o));
  };
  accepts([](ProceduralOptions&) {});
  accepts([](ProceduralOptions& o) { o.room_x = {2.5, 2.5}; });
  rejects([](ProceduralOptions& o) { o.room_x = {std::nextafter(2.5, 0.0), 4.0}; }, "room_x");
  rejects([](ProceduralOptions& o) { o.room_y = {4.0, 3.0}; }, "room_y");
  rejects([](ProceduralOptions& o) { o.room_height = {2.1, 3.0}; }, "room_height");
  accepts([](ProceduralOptions& o) { o.floor_spacing = 0.005; });
  accepts([](ProceduralOptions& o) { o.floor_spacing = 1.0; });
  rejects([](ProceduralOptions& o) { o.floor_spacing = 1.01; }, "floor_spacing");
  rejects([](ProceduralOptions& o) { o.wall_spacing = 0.004; }, "wall_spacing");
  accepts([](ProceduralOptions& o) { o.max_tilt_deg = std::nextafter(45.0, 0.0); });
  rejects([](ProceduralOptions& o) { o.max_tilt_deg = 45.0; }, "max_tilt_deg");
  accepts([](ProceduralOptions& o) { o.max_coverage = 1.0; });
  rejects([](ProceduralOptions& o) { o.max_coverage = 0.0; }, "max_coverage");
  rejects([](ProceduralOptions& o) { o.max_furniture = o.min_furniture - 1; }, "max_furniture");
  rejects([](ProceduralOptions& o) { o.min_waves = -1; }, "min_waves");
  rejects([](ProceduralOptions& o) { o.max_windows = -1; }, "max_windows");
  rejects([](ProceduralOptions& o) { o.wave_length = {0.05, 1.0}; }, "wave_length");
  rejects([](ProceduralOptions& o) { o.noise_sigma = {-0.001, 0.0}; }, "noise_sigma");
  rejects([](ProceduralOptions& o) { o.clearance = -0.1; }, "clearance");
  accepts([](ProceduralOptions& o) { o.step_probability = 1.0; });
  rejects([](ProceduralOptions& o) { o.step_probability = 1.5; }, "step_probability");
  rejects([](ProceduralOptions& o) { o.door_probability = -0.1; }, "door_probability");
}

TEST(Procedural, ScanLikeRoomsHaveTheDefectsOfRealScans) {
  // The properties of ScanNet v2 *_vh_clean_2 meshes (issue 13): a decimated floor of 100-300
  // vertices per m^2, a fifth or more of the vertices unlabelled, floor-labelled vertices up to
  // 0.3 m above the floor, unscanned floor, partial scans; the clean layout is the same room.
  ProceduralOptions opt;
  opt.scan_like = true;
  const ProceduralOptions clean;
  int cut_rooms = 0, rooms = 0;
  double holed_total = 0, whole_total = 0;
  for (int index = 0; index < 8; ++index) {
    SCOPED_TRACE(testing::Message() << "room " << index);
    const RoomSpec spec = make_room_spec(opt, 7, index);
    const RoomSpec cspec = make_room_spec(clean, 7, index);
    EXPECT_EQ(spec.size, cspec.size);  // the same layout: the defects draw from their own stream
    ASSERT_TRUE(spec.scan.enabled);
    EXPECT_FALSE(cspec.scan.enabled);
    const Scene s = build_scene(spec);
    const Scene again = build_scene(make_room_spec(opt, 7, index));
    EXPECT_TRUE(same_bytes(s, again));
    EXPECT_LE(s.num_vertices(), estimated_vertex_count(spec));
    s.mesh.validate("scan-like");
    // Every vertex is used by a face (the holes' vertices are dropped).
    std::vector<char> used(s.num_vertices(), 0);
    for (const auto& f : s.mesh.faces)
      for (auto v : f) used[v] = 1;
    EXPECT_EQ(std::count(used.begin(), used.end(), 0), 0);
    // Unlabelled fraction.
    const auto unl = std::count(s.labels.begin(), s.labels.end(), nyu40::unlabeled);
    EXPECT_GE(static_cast<double>(unl), 0.2 * static_cast<double>(s.num_vertices()));
    // Floor-labelled vertices: on the floor at 100-300 per m^2 of scanned floor, and some
    // well above it (clutter, mislabelled bottoms), none above 0.3 m (+ noise).
    const FloorWarp& w = *s.floor_truth;
    std::size_t on = 0, above = 0;
    double highest = 0;
    for (std::size_t i = 0; i < s.num_vertices(); ++i) {
      if (s.labels[i] != nyu40::floor) continue;
      const Vec3f& p = s.mesh.vertices[i];
      const double h = p.z() - w.height(p.x(), p.y());
      if (std::abs(h) < 0.02) ++on;
      if (h > 0.04) ++above;
      highest = std::max(highest, h);
    }
    const auto floor_area_of = [&w](const Scene& sc) {  // faces with every vertex on the floor
      double area = 0;
      for (std::size_t f = 0; f < sc.mesh.num_faces(); ++f) {
        bool flat = true;
        for (auto v : sc.mesh.faces[f]) {
          const Vec3f& p = sc.mesh.vertices[v];
          flat = flat && std::abs(p.z() - w.height(p.x(), p.y())) < 0.02;
        }
        if (flat) area += 0.5 * geometry::face_normal_scaled(sc.mesh, f).norm();
      }
      return area;
    };
    const double floor_area = floor_area_of(s);
    const double room_area = spec.size.x() * spec.size.y();
    // Unscanned floor: the same room without holes and cut has more floor.
    RoomSpec whole = spec;
    whole.scan.floor_holes.clear();
    whole.scan.cut_axis = -1;
    const double whole_area = floor_area_of(build_scene(whole));
    EXPECT_LE(floor_area, whole_area);
    holed_total += floor_area;
    whole_total += whole_area;
    const double density = static_cast<double>(on) / floor_area;
    std::printf(
        "scan-like room %d: %zu vertices, %.1f %% unlabelled, %.0f floor vertices per m^2 "
        "over %.1f of %.1f m^2, %zu floor-labelled vertices above 4 cm (highest %.3f m), "
        "cut %d\n",
        index, s.num_vertices(),
        100.0 * static_cast<double>(unl) / static_cast<double>(s.num_vertices()), density,
        floor_area, room_area, above, highest, spec.scan.cut_axis);
    EXPECT_GT(density, 80.0);
    EXPECT_LT(density, 300.0);
    EXPECT_GT(above, 0u);
    EXPECT_LT(highest, 0.3 + 0.03);
    // A cut room keeps only its side of the cut.
    if (spec.scan.cut_axis >= 0) {
      ++cut_rooms;
      const int a = spec.scan.cut_axis;
      for (const auto& f : s.mesh.faces) {
        double c = 0;
        for (auto v : f) c += s.mesh.vertices[v][a] / 3.0;
        EXPECT_TRUE(spec.scan.cut_high ? c <= spec.scan.cut + 1e-6 : c >= spec.scan.cut - 1e-6);
      }
    }
    ++rooms;
  }
  EXPECT_EQ(rooms, 8);
  EXPECT_LT(holed_total, 0.95 * whole_total);  // unscanned floor: under furniture, door, edge
  EXPECT_GT(cut_rooms, 0);
  EXPECT_LT(cut_rooms, 8);
  // The clean rooms are unchanged by the option's existence (no defects drawn).
  const Scene c = build_scene(make_room_spec(clean, 7, 0));
  EXPECT_EQ(std::count(c.labels.begin(), c.labels.end(), nyu40::unlabeled), 0);
}

#include "mogras/scene/procedural.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <optional>
#include <sstream>

#include "mogras/core/angles.hpp"
#include "mogras/core/error.hpp"
#include "mogras/core/option_check.hpp"
#include "mogras/core/rng.hpp"

namespace mogras::scene {

namespace {

// Stream tags: layout, warp and noise are drawn from independent streams so that changing
// one (e.g. the furniture rules) leaves the others unchanged.
constexpr std::uint64_t kLayoutStream = 0x6c61796f7574ULL, kWarpStream = 0x77617270ULL,
                        kNoiseStream = 0x6e6f697365ULL, kScanStream = 0x7363616eULL,
                        kScanLabelStream = 0x7363616c6162ULL;

// ---------------------------------------------------------------------------------------
// Tessellation counts: shared by the builder and estimated_vertex_count, so both agree.

int segments(double length, double spacing) {
  return std::max(1, static_cast<int>(std::ceil(length / spacing - 1e-9)));
}
int cylinder_segments(double radius, double spacing) {
  return std::clamp(static_cast<int>(std::ceil(2.0 * kPi * radius / spacing - 1e-9)), 8, 64);
}
std::size_t grid_count(int nu, int nv) {
  return static_cast<std::size_t>(nu + 1) * static_cast<std::size_t>(nv + 1);
}
std::size_t primitive_vertex_count(const Primitive& p, double s) {
  if (p.kind == Primitive::Kind::box) {
    const int nx = segments(p.size.x(), s), ny = segments(p.size.y(), s),
              nz = segments(p.size.z(), s);
    return grid_count(nx, ny) * (p.bottom_face ? 2 : 1) + 2 * grid_count(nx, nz) +
           2 * grid_count(ny, nz);
  }
  const auto n = static_cast<std::size_t>(cylinder_segments(p.size.x(), s));
  const auto nz = static_cast<std::size_t>(segments(p.size.z(), s));
  return n * (nz + 1) + (n + 1) * (p.bottom_face ? 2 : 1);
}

// Walls: 0: y = 0 (+x), 1: x = X (+y), 2: y = Y (-x), 3: x = 0 (-y); counter-clockwise
// seen from above, so the room is on the left: inward = z x direction.
struct WallFrame {
  Vec2d start, dir, inward;
  double length;
};
WallFrame wall_frame(int w, const Vec3d& size) {
  const double X = size.x(), Y = size.y();
  switch (w) {
    case 0:
      return {{0, 0}, {1, 0}, {0, 1}, X};
    case 1:
      return {{X, 0}, {0, 1}, {-1, 0}, Y};
    case 2:
      return {{X, Y}, {-1, 0}, {0, -1}, X};
    default:
      return {{0, Y}, {0, -1}, {1, 0}, Y};
  }
}

// ---------------------------------------------------------------------------------------
// Layout: pieces of furniture built from parts in a local frame (x = width, y = depth with
// the back at -y, z up), then placed with a yaw that is a multiple of 90 degrees.

struct Rect {
  double x0, y0, x1, y1;
  double area() const { return (x1 - x0) * (y1 - y0); }
  Rect grown(double g) const { return {x0 - g, y0 - g, x1 + g, y1 + g}; }
  bool overlaps(const Rect& o) const { return x0 < o.x1 && o.x0 < x1 && y0 < o.y1 && o.y0 < y1; }
  bool inside(const Rect& o) const { return x0 >= o.x0 && y0 >= o.y0 && x1 <= o.x1 && y1 <= o.y1; }
};

struct Part {
  Primitive::Kind kind;
  Vec3d base;
  double yaw;
  Vec3d size;
  bool bottom;
  Label label;
  int member;
};
struct Surface {  ///< where clutter may rest, in the piece frame
  Rect rect;
  double z, max_height;
  int member;
  bool books_only;
};
struct Member {
  std::string raw;
  Label label;
};
struct Piece {
  std::vector<Member> members;
  std::vector<Part> parts;
  std::vector<Surface> tops;
  bool against_wall = false;

  int member(std::string raw, Label l) {
    members.push_back({std::move(raw), l});
    return static_cast<int>(members.size()) - 1;
  }
  void box(int m, Label l, Vec3d base, Vec3d size, bool bottom, double yaw = 0) {
    parts.push_back({Primitive::Kind::box, base, yaw, size, bottom, l, m});
  }
  void cylinder(int m, Label l, Vec3d base, double r, double h, bool bottom) {
    parts.push_back({Primitive::Kind::cylinder, base, 0.0, Vec3d(r, r, h), bottom, l, m});
  }
  /// Appends `other` placed at `offset` rotated by `yaw` (multiple of 90 degrees).
  void merge(const Piece& other, const Vec3d& offset, double yaw) {
    const int m0 = static_cast<int>(members.size());
    members.insert(members.end(), other.members.begin(), other.members.end());
    const Eigen::AngleAxisd R(yaw, Vec3d::UnitZ());
    for (Part p : other.parts) {
      p.base = offset + R * p.base;
      p.yaw += yaw;
      p.member += m0;
      parts.push_back(p);
    }
    for (Surface s : other.tops) {
      s.rect = rotate_rect(s.rect, yaw, offset);
      s.z += offset.z();
      s.member += m0;
      tops.push_back(s);
    }
  }
  static Rect rotate_rect(const Rect& r, double yaw, const Vec3d& offset) {
    const Eigen::Rotation2Dd R(yaw);
    Rect o{1e300, 1e300, -1e300, -1e300};
    for (const Vec2d& c :
         {Vec2d(r.x0, r.y0), Vec2d(r.x1, r.y0), Vec2d(r.x0, r.y1), Vec2d(r.x1, r.y1)}) {
      const Vec2d q = R * c + offset.head<2>();
      o = {std::min(o.x0, q.x()), std::min(o.y0, q.y()), std::max(o.x1, q.x()),
           std::max(o.y1, q.y())};
    }
    return o;
  }
  /// Bounding rectangle of the parts in the piece frame.
  Rect footprint() const {
    Rect f{1e300, 1e300, -1e300, -1e300};
    for (const auto& p : parts) {
      const Rect local =
          p.kind == Primitive::Kind::box
              ? Rect{-p.size.x() / 2, -p.size.y() / 2, p.size.x() / 2, p.size.y() / 2}
              : Rect{-p.size.x(), -p.size.x(), p.size.x(), p.size.x()};
      const Rect r = rotate_rect(local, p.yaw, p.base);
      f = {std::min(f.x0, r.x0), std::min(f.y0, r.y0), std::max(f.x1, r.x1), std::max(f.y1, r.y1)};
    }
    return f;
  }
};

double U(Rng& rng, Range r) {
  return rng.uniform(r.lo, r.hi);
}

Piece make_chair(Rng& rng) {
  Piece p;
  const bool office = rng.bernoulli(0.3);
  const int m = p.member(office ? "office chair" : "chair", nyu40::chair);
  const double w = rng.uniform(0.42, 0.5), d = rng.uniform(0.42, 0.5);
  const double seat_h = rng.uniform(0.43, 0.47), seat_t = 0.04, leg = 0.035;
  for (int sx : {-1, 1})
    for (int sy : {-1, 1})
      p.box(m, nyu40::chair, {sx * (w / 2 - leg / 2 - 0.01), sy * (d / 2 - leg / 2 - 0.01), 0.0},
            {leg, leg, seat_h - seat_t}, false);
  p.box(m, nyu40::chair, {0, 0, seat_h - seat_t}, {w, d, seat_t}, true);
  const double back_h = rng.uniform(0.35, 0.45);
  p.box(m, nyu40::chair, {0, -d / 2 + 0.02, seat_h}, {w, 0.04, back_h}, false);
  return p;
}

Piece make_table_group(Rng& rng, bool allow_chairs) {
  Piece g;
  const int m = g.member(rng.bernoulli(0.2) ? "coffee table" : "table", nyu40::table);
  const bool coffee = g.members[m].raw == "coffee table";
  const double w = coffee ? rng.uniform(0.8, 1.2) : rng.uniform(0.8, 1.6);
  const double d = coffee ? rng.uniform(0.5, 0.7) : rng.uniform(0.6, 1.0);
  const double h = coffee ? rng.uniform(0.4, 0.48) : rng.uniform(0.72, 0.78);
  const double t = rng.uniform(0.03, 0.05), leg = rng.uniform(0.04, 0.06), inset = 0.05;
  const bool round_legs = rng.bernoulli(0.3);
  for (int sx : {-1, 1})
    for (int sy : {-1, 1}) {
      const Vec3d b(sx * (w / 2 - inset), sy * (d / 2 - inset), 0.0);
      if (round_legs)
        g.cylinder(m, nyu40::table, b, leg / 2, h - t, false);
      else
        g.box(m, nyu40::table, b, {leg, leg, h - t}, false);
    }
  g.box(m, nyu40::table, {0, 0, h - t}, {w, d, t}, true);
  g.tops.push_back({{-w / 2 + 0.05, -d / 2 + 0.05, w / 2 - 0.05, d / 2 - 0.05}, h, 0.5, m, false});
  if (!allow_chairs || coffee) return g;
  // Chairs facing the table from its sides (local +y of a chair is its front).
  for (int side = 0; side < 4; ++side) {
    if (!rng.bernoulli(0.6)) continue;
    const Piece chair = make_chair(rng);
    const Rect cf = chair.footprint();
    const double gap = rng.uniform(0.05, 0.15), cd = cf.y1 - cf.y0;
    switch (side) {
      case 0:
        g.merge(chair, {0, -d / 2 - gap - cd / 2, 0}, 0.0);
        break;
      case 1:
        g.merge(chair, {0, d / 2 + gap + cd / 2, 0}, kPi);
        break;
      case 2:
        g.merge(chair, {-w / 2 - gap - cd / 2, 0, 0}, 1.5 * kPi);
        break;
      default:
        g.merge(chair, {w / 2 + gap + cd / 2, 0, 0}, 0.5 * kPi);
        break;
    }
  }
  return g;
}

Piece make_desk_group(Rng& rng) {
  Piece g;
  g.against_wall = true;
  const int m = g.member("desk", nyu40::desk);
  const double w = rng.uniform(1.0, 1.6), d = rng.uniform(0.55, 0.75), h = rng.uniform(0.72, 0.76);
  const double t = 0.03, panel = 0.02;
  g.box(m, nyu40::desk, {0, 0, h - t}, {w, d, t}, true);
  for (int sx : {-1, 1})
    g.box(m, nyu40::desk, {sx * (w / 2 - panel / 2), 0, 0}, {panel, d, h - t}, false);
  g.box(m, nyu40::desk, {0, -d / 2 + panel / 2 + 0.02, 0.3}, {w - 2 * panel, panel, h - t - 0.3},
        true);
  g.tops.push_back({{-w / 2 + 0.05, -d / 2 + 0.05, w / 2 - 0.05, d / 2 - 0.05}, h, 0.6, m, false});
  if (rng.bernoulli(0.8)) {
    const Piece chair = make_chair(rng);
    const Rect cf = chair.footprint();
    g.merge(chair,
            {rng.uniform(-w / 4, w / 4), d / 2 + rng.uniform(0.05, 0.2) + (cf.y1 - cf.y0) / 2, 0},
            kPi);
  }
  return g;
}

// A single closed-top box against the wall (counter, cabinet, dresser, nightstand).
Piece make_block(Rng& rng, const std::string& raw, Label l, Range w, Range d, Range h,
                 double clutter_below) {
  Piece g;
  g.against_wall = true;
  const int m = g.member(raw, l);
  const double W = U(rng, w), D = U(rng, d), H = U(rng, h);
  g.box(m, l, {0, 0, 0}, {W, D, H}, false);
  if (H < clutter_below)
    g.tops.push_back(
        {{-W / 2 + 0.04, -D / 2 + 0.04, W / 2 - 0.04, D / 2 - 0.04}, H, 0.5, m, false});
  return g;
}

Piece make_shelves(Rng& rng) {
  Piece g;
  g.against_wall = true;
  const int m = g.member(rng.bernoulli(0.3) ? "bookshelf" : "shelf", nyu40::shelves);
  const double w = rng.uniform(0.8, 1.2), d = rng.uniform(0.28, 0.4), h = rng.uniform(1.2, 2.0);
  const double side = 0.02, back = 0.015, board = 0.02;
  for (int sx : {-1, 1})
    g.box(m, nyu40::shelves, {sx * (w / 2 - side / 2), 0, 0}, {side, d, h}, false);
  g.box(m, nyu40::shelves, {0, -d / 2 + back / 2, 0}, {w - 2 * side, back, h}, false);
  const int n = static_cast<int>(rng.uniform_int(3, 5));
  const double z0 = 0.05, z1 = h - board, pitch = (z1 - z0) / (n - 1);
  for (int i = 0; i < n; ++i) {
    const double z = z0 + i * pitch;
    g.box(m, nyu40::shelves, {0, back / 2, z}, {w - 2 * side, d - back, board}, true);
    const Rect r{-w / 2 + side + 0.01, -d / 2 + back + 0.01, w / 2 - side - 0.01, d / 2 - 0.01};
    if (i + 1 < n)
      g.tops.push_back({r, z + board, pitch - board - 0.03, m, true});
    else if (h < 1.6)
      g.tops.push_back({r, z + board, 0.4, m, false});
  }
  return g;
}

Piece make_bed_group(Rng& rng) {
  Piece g;
  g.against_wall = true;
  const int m = g.member("bed", nyu40::bed);
  const double w = rng.uniform(0.9, 1.8), L = rng.uniform(1.9, 2.1), h = rng.uniform(0.4, 0.55);
  const double head_t = 0.06, head_h = rng.uniform(0.9, 1.1);
  g.box(m, nyu40::bed, {0, 0, 0}, {w, L, h}, false);
  g.box(m, nyu40::bed, {0, -L / 2 - head_t / 2, 0}, {w, head_t, head_h}, false);
  const int pillows = w > 1.3 ? 2 : 1;
  for (int i = 0; i < pillows; ++i) {
    const int pm = g.member("pillow", nyu40::pillow);
    const double pw = std::min(0.6, w / pillows - 0.1);
    const double x = pillows == 1 ? 0.0 : (i == 0 ? -w / 4 : w / 4);
    g.box(pm, nyu40::pillow, {x, -L / 2 + 0.25, h}, {pw, 0.35, 0.12}, true);
  }
  for (int sx : {-1, 1}) {
    if (!rng.bernoulli(0.5)) continue;
    Piece ns = make_block(rng, "nightstand", nyu40::nightstand, {0.4, 0.55}, {0.35, 0.45},
                          {0.45, 0.65}, 1.0);
    const Rect f = ns.footprint();
    const double back = -L / 2 - head_t;
    ns.against_wall = false;
    g.merge(ns, {sx * (w / 2 + 0.05 + (f.x1 - f.x0) / 2), back + (f.y1 - f.y0) / 2, 0}, 0.0);
  }
  return g;
}

Piece make_sofa(Rng& rng) {
  Piece g;
  g.against_wall = true;
  const int m = g.member(rng.bernoulli(0.5) ? "sofa" : "couch", nyu40::sofa);
  const double w = rng.uniform(1.6, 2.2), d = rng.uniform(0.85, 0.95);
  const double back_t = 0.2, arm = 0.18, seat_h = 0.42;
  g.box(m, nyu40::sofa, {0, back_t / 2, 0}, {w - 2 * arm, d - back_t, seat_h}, false);
  g.box(m, nyu40::sofa, {0, -d / 2 + back_t / 2, 0}, {w, back_t, 0.8}, false);
  for (int sx : {-1, 1})
    g.box(m, nyu40::sofa, {sx * (w / 2 - arm / 2), back_t / 2, 0}, {arm, d - back_t, 0.6}, false);
  return g;
}

// Small objects on a surface of a placed piece; each is its own member (instance).
void add_clutter(Rng& rng, Piece& g, const Surface& s, double probability) {
  if (!rng.bernoulli(probability)) return;
  const double area = std::max(0.0, s.rect.area());
  if (area < 0.02 || s.max_height < 0.05) return;
  struct Disc {
    Vec2d c;
    double r;
  };
  std::vector<Disc> used;
  auto place = [&](double r) -> std::optional<Vec2d> {
    if (s.rect.x1 - s.rect.x0 < 2 * r || s.rect.y1 - s.rect.y0 < 2 * r) return std::nullopt;
    for (int attempt = 0; attempt < 12; ++attempt) {
      const Vec2d c(rng.uniform(s.rect.x0 + r, s.rect.x1 - r),
                    rng.uniform(s.rect.y0 + r, s.rect.y1 - r));
      bool ok = true;
      for (const auto& u : used) ok = ok && (c - u.c).norm() >= r + u.r + 0.02;
      if (ok) {
        used.push_back({c, r});
        return c;
      }
    }
    return std::nullopt;
  };
  const int count =
      static_cast<int>(rng.uniform_int(1, std::clamp(static_cast<int>(area / 0.12), 1, 4)));
  bool lamp_done = false;
  for (int i = 0; i < count; ++i) {
    const double kind = rng.uniform();
    if (s.books_only || kind < 0.35) {  // books: a box lying flat or standing
      const double bw = rng.uniform(0.12, 0.3), bd = rng.uniform(0.15, 0.25);
      const double bh = std::min(s.max_height - 0.01, rng.uniform(0.03, 0.25));
      if (bh < 0.02) continue;
      const double r = 0.5 * std::hypot(bw, bd);
      if (auto c = place(r)) {
        const int m = g.member("books", nyu40::books);
        g.box(m, nyu40::books, {c->x(), c->y(), s.z}, {bw, bd, bh}, true,
              s.books_only ? 0.0 : rng.uniform(0, kPi));
      }
    } else if (kind < 0.5 && !lamp_done && s.max_height >= 0.45) {
      const double shade_r = rng.uniform(0.1, 0.15), stem = rng.uniform(0.22, 0.3),
                   shade_h = rng.uniform(0.12, 0.16);
      if (auto c = place(shade_r)) {
        lamp_done = true;
        const int m = g.member("lamp", nyu40::lamp);
        const Vec3d b(c->x(), c->y(), s.z);
        g.cylinder(m, nyu40::lamp, b, 0.07, 0.02, true);
        g.cylinder(m, nyu40::lamp, b + Vec3d(0, 0, 0.02), 0.012, stem, false);
        g.cylinder(m, nyu40::lamp, b + Vec3d(0, 0, 0.02 + stem), shade_r, shade_h, true);
      }
    } else if (kind < 0.75) {  // box-like object
      const double bx = rng.uniform(0.06, 0.25), by = rng.uniform(0.06, 0.25);
      const double bh = std::min(s.max_height - 0.01, rng.uniform(0.05, 0.3));
      if (bh < 0.03) continue;
      if (auto c = place(0.5 * std::hypot(bx, by))) {
        const int m = g.member("object", nyu40::otherprop);
        g.box(m, nyu40::otherprop, {c->x(), c->y(), s.z}, {bx, by, bh}, true, rng.uniform(0, kPi));
      }
    } else {  // bottle or cup
      const double r = rng.uniform(0.03, 0.05);
      const double h = std::min(s.max_height - 0.01, rng.uniform(0.08, 0.28));
      if (h < 0.05) continue;
      if (auto c = place(r)) {
        const int m = g.member(h > 0.16 ? "bottle" : "cup", nyu40::otherprop);
        g.cylinder(m, nyu40::otherprop, {c->x(), c->y(), s.z}, r, h, true);
      }
    }
  }
}

FloorWarp make_warp(const ProceduralOptions& o, const Vec3d& size, std::uint64_t seed, int index) {
  Rng rng({seed, static_cast<std::uint64_t>(index), kWarpStream});
  FloorWarp w;
  w.offset = U(rng, o.offset);
  const double slope = std::tan(rng.uniform(0.0, radians(o.max_tilt_deg)));
  const double dir = rng.uniform(0.0, 2 * kPi);
  w.slope_x = slope * std::cos(dir);
  w.slope_y = slope * std::sin(dir);
  const int nw = static_cast<int>(rng.uniform_int(o.min_waves, o.max_waves));
  for (int i = 0; i < nw; ++i) {
    const double a = U(rng, o.wave_amplitude), k = 2 * kPi / U(rng, o.wave_length);
    const double th = rng.uniform(0.0, 2 * kPi);
    w.waves.push_back({a, k * std::cos(th), k * std::sin(th), rng.uniform(0.0, 2 * kPi)});
  }
  if (rng.bernoulli(o.step_probability)) {
    FloorWarp::Step s;
    const double th = rng.uniform(0.0, 2 * kPi);
    s.nx = std::cos(th);
    s.ny = std::sin(th);
    const double px = rng.uniform(0.2, 0.8) * size.x(), py = rng.uniform(0.2, 0.8) * size.y();
    s.d = s.nx * px + s.ny * py;
    s.height = U(rng, o.step_height) * (rng.bernoulli(0.5) ? 1.0 : -1.0);
    s.width = rng.bernoulli(o.ramp_probability) ? U(rng, o.ramp_width) : 0.0;
    w.steps.push_back(s);
  }
  w.noise_sigma = U(rng, o.noise_sigma);
  return w;
}

// ---------------------------------------------------------------------------------------
// Mesh building.

struct Builder {
  Scene& s;
  void grid(const Vec3d& o, const Vec3d& u, const Vec3d& v, int nu, int nv, Label l, int inst) {
    const auto base = static_cast<std::uint32_t>(s.mesh.vertices.size());
    for (int j = 0; j <= nv; ++j)
      for (int i = 0; i <= nu; ++i) {
        const Vec3d p = o + (static_cast<double>(i) / nu) * u + (static_cast<double>(j) / nv) * v;
        push(p, l, inst);
      }
    const auto row = static_cast<std::uint32_t>(nu + 1);
    for (int j = 0; j < nv; ++j)
      for (int i = 0; i < nu; ++i) {
        const std::uint32_t a = base + static_cast<std::uint32_t>(j) * row + i;
        // (a, a+1, a+row+1) and (a, a+row+1, a+row): normal along u x v.
        s.mesh.faces.push_back({a, a + 1, a + row + 1});
        s.mesh.faces.push_back({a, a + row + 1, a + row});
      }
  }
  void push(const Vec3d& p, Label l, int inst) {
    s.mesh.vertices.push_back(p.cast<float>());
    s.labels.push_back(l);
    s.instance.push_back(inst);
  }
  void primitive(const Primitive& p, double sp) {
    const Eigen::AngleAxisd Rz(p.yaw, Vec3d::UnitZ());
    const Mat3d R = Rz.toRotationMatrix();
    auto W = [&](const Vec3d& local) { return Vec3d(p.base + R * local); };
    auto D = [&](const Vec3d& local) { return Vec3d(R * local); };
    if (p.kind == Primitive::Kind::box) {
      const double a = p.size.x() / 2, b = p.size.y() / 2, h = p.size.z();
      const int nx = segments(p.size.x(), sp), ny = segments(p.size.y(), sp), nz = segments(h, sp);
      const Vec3d X(2 * a, 0, 0), Y(0, 2 * b, 0), Z(0, 0, h);
      grid(W({-a, -b, h}), D(X), D(Y), nx, ny, p.label, p.instance);                     // top, +z
      if (p.bottom_face) grid(W({-a, -b, 0}), D(Y), D(X), ny, nx, p.label, p.instance);  // -z
      grid(W({-a, b, 0}), D(Z), D(X), nz, nx, p.label, p.instance);                      // +y
      grid(W({-a, -b, 0}), D(X), D(Z), nx, nz, p.label, p.instance);                     // -y
      grid(W({a, -b, 0}), D(Y), D(Z), ny, nz, p.label, p.instance);                      // +x
      grid(W({-a, -b, 0}), D(Z), D(Y), nz, ny, p.label, p.instance);                     // -x
      return;
    }
    const double r = p.size.x(), h = p.size.z();
    const int n = cylinder_segments(r, sp), nz = segments(h, sp);
    const auto base = static_cast<std::uint32_t>(s.mesh.vertices.size());
    auto ring = [&](int k, double z) {
      const double th = 2 * kPi * k / n;
      return W({r * std::cos(th), r * std::sin(th), z});
    };
    for (int j = 0; j <= nz; ++j)
      for (int k = 0; k < n; ++k) push(ring(k, h * j / nz), p.label, p.instance);
    const auto un = static_cast<std::uint32_t>(n);
    for (std::uint32_t j = 0; j < static_cast<std::uint32_t>(nz); ++j)
      for (std::uint32_t k = 0; k < un; ++k) {
        const std::uint32_t a = base + j * un + k, b = base + j * un + (k + 1) % un;
        s.mesh.faces.push_back({a, b, b + un});
        s.mesh.faces.push_back({a, b + un, a + un});
      }
    auto cap = [&](double z, bool up) {
      const auto c = static_cast<std::uint32_t>(s.mesh.vertices.size());
      push(W({0, 0, z}), p.label, p.instance);
      for (int k = 0; k < n; ++k) push(ring(k, z), p.label, p.instance);
      for (std::uint32_t k = 0; k < un; ++k) {
        const std::uint32_t a = c + 1 + k, b = c + 1 + (k + 1) % un;
        if (up)
          s.mesh.faces.push_back({c, a, b});
        else
          s.mesh.faces.push_back({c, b, a});
      }
    };
    cap(h, true);
    if (p.bottom_face) cap(0.0, false);
  }
};

std::array<std::uint8_t, 3> palette(Label l) {
  static constexpr std::array<std::array<std::uint8_t, 3>, nyu40::num_classes> c = {
      {{0, 0, 0},       {174, 199, 232}, {152, 223, 138}, {31, 119, 180},  {255, 187, 120},
       {188, 189, 34},  {140, 86, 75},   {255, 152, 150}, {214, 39, 40},   {197, 176, 213},
       {148, 103, 189}, {196, 156, 148}, {23, 190, 207},  {178, 76, 76},   {247, 182, 210},
       {66, 188, 102},  {219, 219, 141}, {140, 57, 197},  {202, 185, 52},  {51, 176, 203},
       {200, 54, 131},  {92, 193, 61},   {78, 71, 183},   {172, 114, 82},  {255, 127, 14},
       {91, 163, 138},  {153, 98, 156},  {140, 153, 101}, {158, 218, 229}, {100, 125, 154},
       {178, 127, 135}, {120, 185, 128}, {146, 111, 194}, {44, 160, 44},   {112, 128, 144},
       {96, 207, 209},  {227, 119, 194}, {213, 92, 176},  {94, 106, 211},  {82, 84, 163},
       {100, 85, 144}}};
  return is_valid_label(l) ? c[l] : c[0];
}

}  // namespace

void validate(const ProceduralOptions& o) {
  const OptionCheck check("procedural scenes");
  const auto range = [&](const char* key, Range r, double min_lo) {
    if (!(r.lo >= min_lo && r.hi >= r.lo && std::isfinite(r.hi))) {
      std::ostringstream shown, expected;
      shown.precision(17);
      shown << "[" << r.lo << ", " << r.hi << "]";
      expected << min_lo << " <= lo <= hi (finite)";
      check.fail(key, shown.str(), expected.str());
    }
  };
  range("room_x", o.room_x, 2.5);
  range("room_y", o.room_y, 2.5);
  range("room_height", o.room_height, 2.2);
  check.in_closed("floor_spacing", o.floor_spacing, 0.005, 1.0, "m");
  check.in_closed("wall_spacing", o.wall_spacing, 0.005, 1.0, "m");
  check.in_closed("furniture_spacing", o.furniture_spacing, 0.005, 1.0, "m");
  check.at_least("min_furniture", o.min_furniture, 0);
  check.at_least("max_furniture", o.max_furniture, o.min_furniture);
  check.at_least("min_waves", o.min_waves, 0);
  check.at_least("max_waves", o.max_waves, o.min_waves);
  check.at_least("max_windows", o.max_windows, 0);
  range("wave_amplitude", o.wave_amplitude, 0.0);
  range("wave_length", o.wave_length, 0.1);
  range("step_height", o.step_height, 0.0);
  range("ramp_width", o.ramp_width, 0.0);
  range("noise_sigma", o.noise_sigma, 0.0);
  range("offset", o.offset, -1e3);
  check.in_right_open("max_tilt_deg", o.max_tilt_deg, 0.0, 45.0, "degrees");
  check.in_left_open("max_coverage", o.max_coverage, 0.0, 1.0);
  check.non_negative("clearance", o.clearance, "m");
  check.in_closed("ceiling_probability", o.ceiling_probability, 0.0, 1.0);
  check.in_closed("door_probability", o.door_probability, 0.0, 1.0);
  check.in_closed("floor_mat_probability", o.floor_mat_probability, 0.0, 1.0);
  check.in_closed("clutter_probability", o.clutter_probability, 0.0, 1.0);
  check.in_closed("step_probability", o.step_probability, 0.0, 1.0);
  check.in_closed("ramp_probability", o.ramp_probability, 0.0, 1.0);
  check.in_closed("scan_floor_spacing", o.scan_floor_spacing, 0.005, 1.0, "m");
  check.in_closed("unlabelled_fraction", o.unlabelled_fraction, 0.0, 0.9);
  range("floor_clutter", o.floor_clutter, 0.0);
  check.in_closed("mislabel_probability", o.mislabel_probability, 0.0, 1.0);
  check.in_closed("mislabel_height", o.mislabel_height, 0.0, 2.0, "m");
  check.in_closed("door_hole_probability", o.door_hole_probability, 0.0, 1.0);
  check.in_closed("edge_hole_probability", o.edge_hole_probability, 0.0, 1.0);
  check.in_closed("partial_probability", o.partial_probability, 0.0, 1.0);
}

namespace {

/// The defects of a scan-like room, from their own stream (the clean layout is unchanged).
void draw_scan_defects(const ProceduralOptions& opt, RoomSpec& spec) {
  Rng rng({spec.seed, static_cast<std::uint64_t>(spec.index), kScanStream});
  ScanDefects& d = spec.scan;
  d.enabled = true;
  d.unlabelled_fraction = opt.unlabelled_fraction;
  d.mislabel_height = opt.mislabel_height;
  const double X = spec.size.x(), Y = spec.size.y();
  // Unscanned floor under every piece standing on the floor (its footprint shrunk by 5 cm).
  for (const auto& p : spec.primitives) {
    if (p.base.z() > 1e-9 || p.bottom_face) continue;
    const double c = std::abs(std::cos(p.yaw)), s = std::abs(std::sin(p.yaw));
    const double hx =
        p.kind == Primitive::Kind::box ? 0.5 * (c * p.size.x() + s * p.size.y()) : p.size.x();
    const double hy =
        p.kind == Primitive::Kind::box ? 0.5 * (s * p.size.x() + c * p.size.y()) : p.size.x();
    if (hx > 0.05 && hy > 0.05)
      d.floor_holes.push_back({p.base.x() - hx + 0.05, p.base.y() - hy + 0.05,
                               p.base.x() + hx - 0.05, p.base.y() + hy - 0.05});
  }
  // At the door and along a wall at the scan's edge.
  for (const auto& op : spec.openings) {
    if (op.label != nyu40::door || !rng.bernoulli(opt.door_hole_probability)) continue;
    const double depth = rng.uniform(0.2, 0.6);
    const double a = op.u0, b = op.u1;
    switch (op.wall) {
      case 0:
        d.floor_holes.push_back({a, 0, b, depth});
        break;
      case 1:
        d.floor_holes.push_back({X - depth, a, X, b});
        break;
      case 2:
        d.floor_holes.push_back({X - b, Y - depth, X - a, Y});
        break;
      default:
        d.floor_holes.push_back({0, Y - b, depth, Y - a});
        break;
    }
  }
  if (rng.bernoulli(opt.edge_hole_probability)) {
    const int w = static_cast<int>(rng.uniform_int(0, 3));
    const double band = rng.uniform(0.1, 0.5);
    const ScanDefects::Rect r[4] = {
        {0, 0, X, band}, {X - band, 0, X, Y}, {0, Y - band, X, Y}, {0, 0, band, Y}};
    d.floor_holes.push_back(r[w]);
  }
  // Floor-labelled clutter: cables and rugs (thin) and small things up to 0.3 m.
  const int n = static_cast<int>(rng.uniform_int(
      static_cast<std::int64_t>(opt.floor_clutter.lo),
      static_cast<std::int64_t>(std::max(opt.floor_clutter.lo, opt.floor_clutter.hi))));
  for (int i = 0; i < n; ++i) {
    Primitive p;
    p.kind = Primitive::Kind::box;
    const bool thin = rng.bernoulli(0.5);
    p.size = {rng.uniform(0.05, thin ? 1.0 : 0.4), rng.uniform(0.02, thin ? 0.6 : 0.4),
              thin ? rng.uniform(0.005, 0.02) : rng.uniform(0.05, 0.3)};
    p.base = {rng.uniform(0.3, X - 0.3), rng.uniform(0.3, Y - 0.3), 0.0};
    p.yaw = rng.uniform(0.0, kPi);
    p.bottom_face = false;
    p.label = nyu40::floor;
    p.instance = -1;
    spec.primitives.push_back(p);
  }
  // Mislabelled furniture bottoms.
  for (const auto& inst : spec.instances)
    if (inst.nyu40 != nyu40::floor_mat && inst.nyu40 != nyu40::door &&
        inst.nyu40 != nyu40::window && rng.bernoulli(opt.mislabel_probability))
      d.mislabelled.push_back(inst.id);
  // A partial scan: a vertical cut keeping 55-85 % of the room.
  if (rng.bernoulli(opt.partial_probability)) {
    d.cut_axis = static_cast<int>(rng.uniform_int(0, 1));
    d.cut_high = rng.bernoulli(0.5);
    const double keep = rng.uniform(0.55, 0.85), L = spec.size[d.cut_axis];
    d.cut = d.cut_high ? keep * L : (1.0 - keep) * L;
  }
}

/// Label noise and removed geometry of a scan-like room (coordinates before the warp: x, y are
/// unchanged by it; z is taken before it).
void apply_scan_defects(const RoomSpec& spec, Scene& s, std::vector<float> z0) {
  const ScanDefects& d = spec.scan;
  const std::size_t V = s.mesh.vertices.size();
  for (std::size_t i = 0; i < V; ++i)
    if (s.instance[i] >= 0 && z0[i] < d.mislabel_height &&
        std::find(d.mislabelled.begin(), d.mislabelled.end(), s.instance[i]) != d.mislabelled.end())
      s.labels[i] = nyu40::floor;
  // Holes in the floor and the cut; then the vertices no face uses are dropped.
  std::vector<Face> kept;
  kept.reserve(s.mesh.faces.size());
  for (const Face& f : s.mesh.faces) {
    Vec3d c = Vec3d::Zero();
    bool floor = true;
    for (auto v : f) {
      c += s.mesh.vertices[v].cast<double>();
      floor = floor && z0[v] < 0.005 &&
              (s.labels[v] == nyu40::floor || s.labels[v] == nyu40::floor_mat ||
               s.labels[v] == nyu40::unlabeled);
    }
    c /= 3.0;
    bool drop = false;
    if (d.cut_axis >= 0) drop = d.cut_high ? c[d.cut_axis] > d.cut : c[d.cut_axis] < d.cut;
    if (!drop && floor)
      for (const auto& h : d.floor_holes)
        if (c.x() > h.x0 && c.x() < h.x1 && c.y() > h.y0 && c.y() < h.y1) drop = true;
    if (!drop) kept.push_back(f);
  }
  std::vector<std::int64_t> map(V, -1);
  for (const Face& f : kept)
    for (auto v : f) map[v] = 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < V; ++i)
    if (map[i] == 0) {
      map[i] = static_cast<std::int64_t>(n);
      s.mesh.vertices[n] = s.mesh.vertices[i];
      if (!s.mesh.colors.empty()) s.mesh.colors[n] = s.mesh.colors[i];
      s.labels[n] = s.labels[i];
      s.instance[n] = s.instance[i];
      z0[n] = z0[i];
      ++n;
    }
  s.mesh.vertices.resize(n);
  if (!s.mesh.colors.empty()) s.mesh.colors.resize(n);
  s.labels.resize(n);
  s.instance.resize(n);
  z0.resize(n);
  for (Face& f : kept)
    for (auto& v : f) v = static_cast<std::uint32_t>(map[v]);
  s.mesh.faces = std::move(kept);
  // Unlabelled patches around random vertices until the fraction is reached.
  const std::size_t Vn = s.mesh.vertices.size();
  Rng rng({spec.seed, static_cast<std::uint64_t>(spec.index), kScanLabelStream});
  std::size_t unlabelled = 0;
  for (std::size_t i = 0; i < Vn; ++i) unlabelled += s.labels[i] == nyu40::unlabeled ? 1 : 0;
  const double r2 = d.patch_radius * d.patch_radius;
  for (int guard = 0; guard < 100000 && static_cast<double>(unlabelled) <
                                            d.unlabelled_fraction * static_cast<double>(Vn);
       ++guard) {
    const auto c = s.mesh.vertices[static_cast<std::size_t>(
        rng.uniform_int(0, static_cast<std::int64_t>(Vn) - 1))];
    for (std::size_t i = 0; i < Vn; ++i) {
      const Vec3f& p = s.mesh.vertices[i];
      const float dx = p.x() - c.x(), dy = p.y() - c.y(), dz = z0[i] - c.z();
      if (s.labels[i] != nyu40::unlabeled && dx * dx + dy * dy + dz * dz <= r2) {
        s.labels[i] = nyu40::unlabeled;
        ++unlabelled;
      }
    }
  }
}

}  // namespace

RoomSpec make_room_spec(const ProceduralOptions& opt, std::uint64_t seed, int index) {
  validate(opt);
  MOGRAS_CHECK(index >= 0 && index <= 9999,
               "procedural scene index " << index << " not in 0..9999");
  RoomSpec spec;
  char id[32];
  std::snprintf(id, sizeof id, "proc%04d_00", index);
  spec.id = id;
  spec.seed = seed;
  spec.index = index;
  spec.floor_spacing = opt.scan_like ? opt.scan_floor_spacing : opt.floor_spacing;
  spec.wall_spacing = opt.wall_spacing;
  spec.furniture_spacing = opt.furniture_spacing;

  Rng rng({seed, static_cast<std::uint64_t>(index), kLayoutStream});
  const double X = U(rng, opt.room_x), Y = U(rng, opt.room_y), H = U(rng, opt.room_height);
  spec.size = {X, Y, H};
  spec.ceiling = rng.bernoulli(opt.ceiling_probability);
  auto new_instance = [&](const std::string& raw, Label l) {
    const int id_ = static_cast<int>(spec.instances.size());
    spec.instances.push_back({id_, id_, raw, l});
    return id_;
  };

  // Door (with a reserved clearance in front of it) and windows.
  std::vector<Rect> reserved;
  if (rng.bernoulli(opt.door_probability)) {
    const int w = static_cast<int>(rng.uniform_int(0, 3));
    const WallFrame f = wall_frame(w, spec.size);
    const double width = rng.uniform(0.8, 0.95);
    const double u0 = rng.uniform(0.2, f.length - width - 0.2);
    spec.openings.push_back(
        {w, u0, u0 + width, 0.0, std::min(H - 0.1, rng.uniform(2.0, 2.1)), nyu40::door, -1});
    spec.openings.back().instance = new_instance("door", nyu40::door);
    const Vec2d a = f.start + f.dir * (u0 - 0.1),
                b = f.start + f.dir * (u0 + width + 0.1) + f.inward * 1.0;
    reserved.push_back({std::min(a.x(), b.x()), std::min(a.y(), b.y()), std::max(a.x(), b.x()),
                        std::max(a.y(), b.y())});
  }
  const int windows = static_cast<int>(rng.uniform_int(0, opt.max_windows));
  for (int i = 0; i < windows; ++i) {
    const int w = static_cast<int>(rng.uniform_int(0, 3));
    const WallFrame f = wall_frame(w, spec.size);
    const double width = rng.uniform(0.6, std::min(1.6, f.length - 0.6));
    const double u0 = rng.uniform(0.3, f.length - width - 0.3);
    const double z0 = rng.uniform(0.8, 1.0), z1 = std::min(H - 0.2, z0 + rng.uniform(1.0, 1.4));
    bool clash = false;
    for (const auto& o : spec.openings)
      clash = clash || (o.wall == w && u0 < o.u1 + 0.2 && o.u0 < u0 + width + 0.2);
    if (clash) continue;
    spec.openings.push_back({w, u0, u0 + width, z0, z1, nyu40::window, -1});
    spec.openings.back().instance = new_instance("window", nyu40::window);
  }
  if (rng.bernoulli(opt.floor_mat_probability)) {
    const double mw = rng.uniform(0.8, std::min(2.0, X - 0.6));
    const double md = rng.uniform(0.6, std::min(1.4, Y - 0.6));
    const double x0 = rng.uniform(0.3, X - mw - 0.3), y0 = rng.uniform(0.3, Y - md - 0.3);
    spec.mats.push_back({x0, y0, x0 + mw, y0 + md, new_instance("rug", nyu40::floor_mat)});
  }

  // Furniture: the first piece is always a table (group); the rest by weighted kind.
  const Rect room{0, 0, X, Y};
  const Rect interior = room.grown(-opt.clearance);
  std::vector<Rect> placed;
  double covered = 0;
  bool bed_done = false, sofa_done = false;
  auto try_place = [&](Piece g, bool force) -> bool {
    const Rect f = g.footprint();
    const double fw = f.x1 - f.x0, fd = f.y1 - f.y0;
    if (!force && covered + fw * fd > opt.max_coverage * X * Y) return false;
    const int attempts = force ? 1 : 30;
    for (int attempt = 0; attempt < attempts; ++attempt) {
      double yaw;
      Vec3d T;
      if (force) {  // last resort for the table: room centre, ignore reservations
        yaw = 0;
        T = {X / 2 - (f.x0 + f.x1) / 2, Y / 2 - (f.y0 + f.y1) / 2, 0};
      } else if (g.against_wall) {
        const int w = static_cast<int>(rng.uniform_int(0, 3));
        const WallFrame wf = wall_frame(w, spec.size);
        const double lo = -f.x0 + 0.05, hi = wf.length - f.x1 - 0.05;
        if (hi < lo) continue;
        const double u = rng.uniform(lo, hi), v = rng.uniform(0.02, 0.05) - f.y0;
        yaw = 0.5 * kPi * w;
        const Vec2d t = wf.start + wf.dir * u + wf.inward * v;
        T = {t.x(), t.y(), 0};
      } else {
        yaw = 0.5 * kPi * static_cast<double>(rng.uniform_int(0, 3));
        const Rect r = Piece::rotate_rect(f, yaw, Vec3d::Zero());
        const double lx = interior.x0 - r.x0, hx = interior.x1 - r.x1;
        const double ly = interior.y0 - r.y0, hy = interior.y1 - r.y1;
        if (hx < lx || hy < ly) continue;
        T = {rng.uniform(lx, hx), rng.uniform(ly, hy), 0};
      }
      const Rect wr = Piece::rotate_rect(f, yaw, T);
      if (!force) {
        if (!wr.inside(room)) continue;
        bool ok = true;
        for (const auto& r : placed) ok = ok && !wr.grown(opt.clearance).overlaps(r);
        for (const auto& r : reserved) ok = ok && !wr.overlaps(r);
        if (!ok) continue;
      }
      // Accepted: clutter on its surfaces, then instances and primitives.
      const std::size_t ntops = g.tops.size();
      for (std::size_t i = 0; i < ntops; ++i) {
        const Surface s = g.tops[i];
        add_clutter(rng, g, s, opt.clutter_probability);
      }
      std::vector<int> inst(g.members.size());
      for (std::size_t m = 0; m < g.members.size(); ++m)
        inst[m] = new_instance(g.members[m].raw, g.members[m].label);
      const Eigen::AngleAxisd R(yaw, Vec3d::UnitZ());
      for (const auto& p : g.parts) {
        Primitive q;
        q.kind = p.kind;
        q.base = T + R * p.base;
        q.yaw = std::remainder(yaw + p.yaw, 2 * kPi);
        q.size = p.size;
        q.bottom_face = p.bottom;
        q.label = p.label;
        q.instance = inst[static_cast<std::size_t>(p.member)];
        spec.primitives.push_back(q);
      }
      placed.push_back(wr);
      covered += wr.area();
      return true;
    }
    return false;
  };

  const int target = static_cast<int>(rng.uniform_int(opt.min_furniture, opt.max_furniture));
  if (target > 0) {
    bool table = false;
    for (int attempt = 0; attempt < 12 && !table; ++attempt)
      table = try_place(make_table_group(rng, attempt < 6), false);
    if (!table) try_place(make_table_group(rng, false), true);
  }
  for (int n = 1; n < target; ++n) {
    struct Kind {
      const char* name;
      double weight;
    };
    static constexpr std::array<Kind, 10> kinds = {{{"table", 2.0},
                                                    {"desk", 2.0},
                                                    {"chair", 1.0},
                                                    {"shelves", 2.0},
                                                    {"cabinet", 2.0},
                                                    {"dresser", 1.0},
                                                    {"nightstand", 1.0},
                                                    {"counter", 1.0},
                                                    {"bed", 0.6},
                                                    {"sofa", 0.6}}};
    double total = 0;
    for (const auto& k : kinds) total += k.weight;
    double pick = rng.uniform(0.0, total);
    std::string kind = kinds.back().name;
    for (const auto& k : kinds) {
      if (pick < k.weight) {
        kind = k.name;
        break;
      }
      pick -= k.weight;
    }
    if ((kind == "bed" && bed_done) || (kind == "sofa" && sofa_done)) kind = "cabinet";
    Piece g;
    if (kind == "table")
      g = make_table_group(rng, true);
    else if (kind == "desk")
      g = make_desk_group(rng);
    else if (kind == "chair")
      g = make_chair(rng);
    else if (kind == "shelves")
      g = make_shelves(rng);
    else if (kind == "cabinet")
      g = rng.bernoulli(0.3)
              ? make_block(rng, "cabinet", nyu40::cabinet, {0.5, 1.0}, {0.4, 0.6}, {1.6, 2.0}, 1.2)
              : make_block(rng, rng.bernoulli(0.5) ? "cabinet" : "kitchen cabinet", nyu40::cabinet,
                           {0.5, 1.2}, {0.4, 0.6}, {0.7, 0.9}, 1.2);
    else if (kind == "dresser")
      g = make_block(rng, "dresser", nyu40::dresser, {0.9, 1.6}, {0.45, 0.55}, {0.75, 1.05}, 1.2);
    else if (kind == "nightstand")
      g = make_block(rng, "nightstand", nyu40::nightstand, {0.4, 0.55}, {0.35, 0.45}, {0.45, 0.65},
                     1.0);
    else if (kind == "counter")
      g = make_block(rng, "kitchen counter", nyu40::counter, {1.2, 3.0}, {0.55, 0.65}, {0.86, 0.92},
                     1.2);
    else if (kind == "bed")
      g = make_bed_group(rng);
    else
      g = make_sofa(rng);
    const bool ok = try_place(std::move(g), false);
    if (ok && kind == "bed") bed_done = true;
    if (ok && kind == "sofa") sofa_done = true;
  }

  spec.warp = make_warp(opt, spec.size, seed, index);
  if (opt.scan_like) draw_scan_defects(opt, spec);
  return spec;
}

std::size_t estimated_vertex_count(const RoomSpec& spec) {
  const double X = spec.size.x(), Y = spec.size.y(), H = spec.size.z();
  std::size_t n = grid_count(segments(X, spec.floor_spacing), segments(Y, spec.floor_spacing));
  const int nh = segments(H, spec.wall_spacing);
  for (int w = 0; w < 4; ++w)
    n += grid_count(nh, segments(wall_frame(w, spec.size).length, spec.wall_spacing));
  if (spec.ceiling) n += grid_count(segments(Y, spec.wall_spacing), segments(X, spec.wall_spacing));
  for (const auto& p : spec.primitives) n += primitive_vertex_count(p, spec.furniture_spacing);
  return n;
}

Scene build_scene(const RoomSpec& spec) {
  MOGRAS_CHECK(spec.size.minCoeff() > 0 && spec.size.allFinite(),
               "procedural room " << spec.id << " has a non-positive size");
  MOGRAS_CHECK(spec.floor_spacing > 0 && spec.wall_spacing > 0 && spec.furniture_spacing > 0,
               "procedural room " << spec.id << " has a non-positive mesh spacing");
  for (const auto& p : spec.primitives)
    MOGRAS_CHECK(p.instance >= -1 && p.instance < static_cast<int>(spec.instances.size()) &&
                     p.size.minCoeff() > 0,
                 "procedural room " << spec.id << ": bad primitive");
  Scene s;
  s.id = spec.id;
  s.source = "procedural";
  const std::size_t nv = estimated_vertex_count(spec);
  s.mesh.vertices.reserve(nv);
  s.labels.reserve(nv);
  s.instance.reserve(nv);
  Builder b{s};
  const double X = spec.size.x(), Y = spec.size.y(), H = spec.size.z();

  // Floor, with floor mats as relabelled regions.
  std::size_t v0 = s.mesh.vertices.size();
  b.grid({0, 0, 0}, {X, 0, 0}, {0, Y, 0}, segments(X, spec.floor_spacing),
         segments(Y, spec.floor_spacing), nyu40::floor, -1);
  for (std::size_t i = v0; i < s.mesh.vertices.size(); ++i) {
    const Vec3f& p = s.mesh.vertices[i];
    for (const auto& m : spec.mats)
      if (p.x() >= m.x0 && p.x() <= m.x1 && p.y() >= m.y0 && p.y() <= m.y1) {
        s.labels[i] = nyu40::floor_mat;
        s.instance[i] = m.instance;
      }
  }
  // Walls (facing into the room), with doors and windows as relabelled regions.
  for (int w = 0; w < 4; ++w) {
    const WallFrame f = wall_frame(w, spec.size);
    v0 = s.mesh.vertices.size();
    const Vec3d o(f.start.x(), f.start.y(), 0.0), d(f.dir.x(), f.dir.y(), 0.0);
    b.grid(o, {0, 0, H}, d * f.length, segments(H, spec.wall_spacing),
           segments(f.length, spec.wall_spacing), nyu40::wall, -1);
    for (std::size_t i = v0; i < s.mesh.vertices.size(); ++i) {
      const Vec3d p = s.mesh.vertices[i].cast<double>();
      const double u = (p.head<2>() - f.start).dot(f.dir), z = p.z();
      for (const auto& op : spec.openings)
        if (op.wall == w && u >= op.u0 && u <= op.u1 && z >= op.z0 && z <= op.z1) {
          s.labels[i] = op.label;
          s.instance[i] = op.instance;
        }
    }
  }
  if (spec.ceiling)
    b.grid({0, 0, H}, {0, Y, 0}, {X, 0, 0}, segments(Y, spec.wall_spacing),
           segments(X, spec.wall_spacing), nyu40::ceiling, -1);
  for (const auto& p : spec.primitives) b.primitive(p, spec.furniture_spacing);
  MOGRAS_CHECK(s.mesh.vertices.size() == nv,
               "procedural room " << spec.id << ": vertex count " << s.mesh.vertices.size()
                                  << " differs from the estimate " << nv);

  // Colours per label, shaded per instance.
  s.mesh.colors.resize(nv);
  for (std::size_t i = 0; i < nv; ++i) {
    const auto c = palette(s.labels[i]);
    const double shade =
        s.instance[i] < 0
            ? 1.0
            : 0.8 + 0.4 * static_cast<double>(hash_string(std::to_string(s.instance[i])) % 256) /
                        255.0;
    for (int k = 0; k < 3; ++k)
      s.mesh.colors[i][static_cast<std::size_t>(k)] =
          static_cast<std::uint8_t>(std::clamp(c[static_cast<std::size_t>(k)] * shade, 0.0, 255.0));
    s.mesh.colors[i][3] = 255;
  }

  // The floor warp and sensor noise, on every vertex.
  std::vector<float> z0;
  if (spec.scan.enabled) {
    z0.reserve(nv);
    for (const auto& v : s.mesh.vertices) z0.push_back(v.z());
  }
  Rng noise({spec.seed, static_cast<std::uint64_t>(spec.index), kNoiseStream});
  const double sigma = spec.warp.noise_sigma;
  for (auto& v : s.mesh.vertices) {
    const double z =
        v.z() + spec.warp.height(v.x(), v.y()) + (sigma > 0 ? sigma * noise.normal() : 0.0);
    v.z() = static_cast<float>(z);
  }

  if (spec.scan.enabled) apply_scan_defects(spec, s, z0);
  s.instances = spec.instances;
  s.floor_truth = spec.warp;
  s.mesh.validate(s.id);
  return s;
}

}  // namespace mogras::scene

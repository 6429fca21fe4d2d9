#include "mogras/io/obj.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "mogras/core/error.hpp"
#include "mogras/io/mesh_io.hpp"
#include "text_scan.hpp"

namespace mogras::io {

namespace {

using detail::is_space;
using detail::quote;
using detail::Tokens;

bool parse_double(std::string_view tok, double& out) {
  if (tok.size() > 1 && tok[0] == '+' && tok[1] != '-') tok.remove_prefix(1);
  const char* e = tok.data() + tok.size();
  const auto r = std::from_chars(tok.data(), e, out);
  if (tok.empty() || r.ptr != e) return false;
  if (r.ec == std::errc::result_out_of_range) {  // underflow reads as the tiny value or 0
    out = std::strtod(std::string(tok).c_str(), nullptr);
    return std::abs(out) < 1.0;
  }
  return r.ec == std::errc();
}

// A token already parsed as `d` by parse_double, correctly rounded to float (out of float's
// range: the double rounded to float, i.e. +-inf or a tiny value).
float parse_float(std::string_view tok, double d) {
  if (tok.size() > 1 && tok[0] == '+') tok.remove_prefix(1);
  float f = 0;
  const auto r = std::from_chars(tok.data(), tok.data() + tok.size(), f);
  return r.ec == std::errc() ? f : static_cast<float>(d);
}

bool parse_int(std::string_view tok, long long& out) {
  const char* e = tok.data() + tok.size();
  const auto r = std::from_chars(tok.data(), e, out);
  return !tok.empty() && r.ptr == e && r.ec == std::errc();
}

class ObjParser {
 public:
  ObjParser(std::string file, std::string_view text) : file_(std::move(file)), text_(text) {}

  geometry::TriMesh run() {
    std::string_view line;
    while (next_logical_line(line)) statement(line);
    if (!mesh_.vertices.empty() && colored_ == mesh_.vertices.size()) {
      const float scale = max_color_ <= 1.0f ? 255.0f : 1.0f;
      mesh_.colors.resize(rgb_.size());
      for (std::size_t i = 0; i < rgb_.size(); ++i) {
        for (int j = 0; j < 3; ++j)
          mesh_.colors[i][j] = static_cast<std::uint8_t>(std::lround(rgb_[i][j] * scale));
        mesh_.colors[i][3] = 255;
      }
    }
    return std::move(mesh_);
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(file_, "line " + std::to_string(line_start_), what);
  }

  // One physical line without its line break; false at the end.
  bool next_physical(std::string_view& line) {
    if (pos_ >= text_.size()) return false;
    const std::size_t nl = text_.find('\n', pos_);
    const std::size_t end = nl == std::string_view::npos ? text_.size() : nl;
    line = text_.substr(pos_, end - pos_);
    pos_ = nl == std::string_view::npos ? text_.size() : nl + 1;
    ++line_no_;
    while (!line.empty() && is_space(line.back())) line.remove_suffix(1);
    return true;
  }

  // Joins lines ending in a backslash; strips the comment.
  bool next_logical_line(std::string_view& line) {
    if (!next_physical(line)) return false;
    line_start_ = line_no_;
    if (!line.empty() && line.back() == '\\') {
      joined_.assign(line.substr(0, line.size() - 1));
      std::string_view more;
      for (;;) {
        if (!next_physical(more)) break;
        joined_ += ' ';
        if (!more.empty() && more.back() == '\\') {
          joined_.append(more.substr(0, more.size() - 1));
          continue;
        }
        joined_.append(more);
        break;
      }
      line = joined_;
    }
    if (const auto h = line.find('#'); h != std::string_view::npos) line = line.substr(0, h);
    return true;
  }

  // Up to `max` finite numbers; their tokens go to `toks` if given.
  std::size_t numbers(Tokens& t, double* out, std::size_t max, const char* what,
                      std::string_view* toks = nullptr) {
    std::size_t n = 0;
    std::string_view tok;
    while (t.next(tok)) {
      if (n == max)
        fail(std::string("too many values for '") + what + "' (at most " + std::to_string(max) +
             ")");
      if (!parse_double(tok, out[n])) fail("expected a number, found " + quote(tok));
      if (!std::isfinite(out[n])) fail("value " + quote(tok) + " is not finite");
      if (toks) toks[n] = tok;
      ++n;
    }
    return n;
  }

  // Resolves a 1-based or negative (relative) OBJ index against `count` defined items.
  std::uint32_t resolve(std::string_view tok, std::size_t count, const char* what) const {
    long long i = 0;
    if (!parse_int(tok, i)) fail(std::string("bad ") + what + " index " + quote(tok));
    if (i == 0) fail(std::string(what) + " index 0 is invalid (OBJ indices start at 1)");
    const long long n = static_cast<long long>(count);
    const long long r = i > 0 ? i - 1 : n + i;
    if (r < 0 || r >= n)
      fail(std::string(what) + " index " + std::to_string(i) + " out of range (" +
           std::to_string(count) + " defined so far)");
    return static_cast<std::uint32_t>(r);
  }

  void statement(std::string_view line) {
    Tokens t(line);
    std::string_view kw;
    if (!t.next(kw)) return;
    if (kw == "v") {
      double v[7];
      std::string_view toks[7];
      const std::size_t n = numbers(t, v, 7, "v", toks);
      if (n != 3 && n != 4 && n != 6 && n != 7)
        fail("'v' needs x y z [w] [r g b], found " + std::to_string(n) + " values");
      if (mesh_.vertices.size() >= std::numeric_limits<std::uint32_t>::max())
        fail("too many vertices for 32-bit indices");
      Vec3f p;
      for (int j = 0; j < 3; ++j) p[j] = parse_float(toks[j], v[j]);  // one rounding, to float
      if (!p.allFinite()) fail("vertex coordinate overflows float");
      mesh_.vertices.push_back(p);
      std::array<float, 3> c{0, 0, 0};
      if (n >= 6) {
        const std::size_t o = n - 3;
        for (int j = 0; j < 3; ++j) {
          const double x = v[o + j];
          if (x < 0 || x > 255) fail("vertex colour " + quote(toks[o + j]) + " outside 0..255");
          c[j] = static_cast<float>(x);
          max_color_ = std::max(max_color_, c[j]);
        }
        ++colored_;
      }
      rgb_.push_back(c);
    } else if (kw == "vt") {
      double v[3];
      const std::size_t n = numbers(t, v, 3, "vt");
      if (n < 1) fail("'vt' needs 1 to 3 values");
      ++num_vt_;
    } else if (kw == "vn") {
      double v[3];
      if (numbers(t, v, 3, "vn") != 3) fail("'vn' needs 3 values");
      ++num_vn_;
    } else if (kw == "f") {
      corners_.clear();
      std::string_view tok;
      while (t.next(tok)) {
        if (corners_.size() == kMaxPolygonVertices)
          fail("face with more than " + std::to_string(kMaxPolygonVertices) +
               " vertices; at most that many per polygon are read (triangulate the mesh first)");
        corners_.push_back(corner(tok));
      }
      if (corners_.size() < 3)
        fail("face has " + std::to_string(corners_.size()) + " vertices, need at least 3");
      for (std::size_t j = 1; j + 1 < corners_.size(); ++j)
        mesh_.faces.push_back({corners_[0], corners_[j], corners_[j + 1]});
    }
    // Everything else (o, g, s, usemtl, mtllib, l, p, vp, curves, ...) is ignored.
  }

  // a, a/b, a//c, a/b/c
  std::uint32_t corner(std::string_view tok) const {
    const std::size_t s1 = tok.find('/');
    const std::string_view a = tok.substr(0, s1);
    const std::uint32_t v = resolve(a, mesh_.vertices.size(), "vertex");
    if (s1 == std::string_view::npos) return v;
    const std::string_view rest = tok.substr(s1 + 1);
    const std::size_t s2 = rest.find('/');
    const std::string_view b = rest.substr(0, s2);
    if (s2 == std::string_view::npos) {
      resolve(b, num_vt_, "texture coordinate");
      return v;
    }
    const std::string_view c = rest.substr(s2 + 1);
    if (!b.empty()) resolve(b, num_vt_, "texture coordinate");
    if (c.find('/') != std::string_view::npos)
      fail("malformed face vertex " + quote(tok) + ", expected a, a/b, a//c or a/b/c");
    resolve(c, num_vn_, "normal");
    return v;
  }

  std::string file_;
  std::string_view text_;
  std::size_t pos_ = 0, line_no_ = 0, line_start_ = 0;
  std::string joined_;
  geometry::TriMesh mesh_;
  std::vector<std::array<float, 3>> rgb_;
  std::size_t colored_ = 0, num_vt_ = 0, num_vn_ = 0;
  float max_color_ = 0;
  std::vector<std::uint32_t> corners_;
};

void append_float(std::string& out, float v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

}  // namespace

geometry::TriMesh read_obj(const std::filesystem::path& path) {
  const FileBytes bytes = read_file_bytes(path);
  return ObjParser(path.string(), bytes.view()).run();
}

void write_obj(const std::filesystem::path& path, const geometry::TriMesh& mesh) {
  mesh.validate("write_obj " + path.string());
  const bool colors = !mesh.colors.empty();
  std::string out = "# written by mogras\n";
  out.reserve(mesh.num_vertices() * (colors ? 64 : 36) + mesh.num_faces() * 24 + 32);
  for (std::size_t i = 0; i < mesh.num_vertices(); ++i) {
    out += 'v';
    for (int j = 0; j < 3; ++j) {
      out += ' ';
      append_float(out, mesh.vertices[i][j]);
    }
    if (colors)
      for (int j = 0; j < 3; ++j) {
        out += ' ';
        append_float(out, static_cast<float>(mesh.colors[i][j]) / 255.0f);
      }
    out += '\n';
  }
  char buf[16];
  for (const auto& f : mesh.faces) {
    out += 'f';
    for (auto idx : f) {
      out += ' ';
      const auto r = std::to_chars(buf, buf + sizeof buf, static_cast<std::uint64_t>(idx) + 1);
      out.append(buf, r.ptr);
    }
    out += '\n';
  }
  write_file_atomic(path, out);
}

}  // namespace mogras::io

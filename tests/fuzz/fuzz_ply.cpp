// libFuzzer target: the PLY reader (io/ply.hpp). The input is a .ply file; it goes through
// read_ply, read_ply_header, mesh_from_ply and read_ply_mesh (the direct binary path), which
// must agree with each other; an accepted mesh must be valid and survive write_ply and a
// second read unchanged. docs/robustness.md, "Fuzzing".
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "fuzz_support.hpp"
#include "mogras/geometry/mesh.hpp"
#include "mogras/io/ply.hpp"

namespace {

using mogras::fuzz::accepts;
using namespace mogras;

void check_mesh(const geometry::TriMesh& m) {
  const std::size_t nv = m.num_vertices();
  for (const auto& v : m.vertices) FUZZ_CHECK(v.allFinite());
  for (const auto& f : m.faces)
    for (auto i : f) FUZZ_CHECK(i < nv);
  FUZZ_CHECK(m.colors.empty() || m.colors.size() == nv);
  FUZZ_CHECK(m.normals.empty() || m.normals.size() == nv);
  for (const auto& n : m.normals) FUZZ_CHECK(n.allFinite());
}

// Equal, a NaN (a float or double property may hold one) matching any NaN.
bool same_values(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (!(a[i] == b[i] || (std::isnan(a[i]) && std::isnan(b[i])))) return false;
  return true;
}

bool same_mesh(const geometry::TriMesh& a, const geometry::TriMesh& b) {
  return a.vertices == b.vertices && a.faces == b.faces && a.colors == b.colors &&
         a.normals == b.normals;
}

void check_data(const io::PlyData& d) {
  FUZZ_CHECK(d.format == "ascii" || d.format == "binary_little_endian" ||
             d.format == "binary_big_endian");
  for (const auto& e : d.elements) {
    const std::size_t np = e.properties.size();
    FUZZ_CHECK(e.columns.size() == np && e.list_offsets.size() == np && e.list_values.size() == np);
    if (np == 0) continue;
    for (std::size_t k = 0; k < np; ++k) {
      if (!e.properties[k].is_list) {
        FUZZ_CHECK(e.columns[k].size() == e.count);
        continue;
      }
      const auto& off = e.list_offsets[k];
      FUZZ_CHECK(off.size() == e.count + 1 && off.front() == 0);
      for (std::size_t r = 0; r < e.count; ++r) FUZZ_CHECK(off[r] <= off[r + 1]);
      FUZZ_CHECK(off.back() == e.list_values[k].size());
    }
  }
}

bool same_header(const io::PlyData& a, const io::PlyData& b) {
  if (a.format != b.format || a.comments != b.comments || a.obj_info != b.obj_info ||
      a.elements.size() != b.elements.size())
    return false;
  for (std::size_t i = 0; i < a.elements.size(); ++i) {
    const auto &x = a.elements[i], &y = b.elements[i];
    if (x.name != y.name || x.count != y.count || x.properties.size() != y.properties.size())
      return false;
    for (std::size_t k = 0; k < x.properties.size(); ++k) {
      const auto &p = x.properties[k], &q = y.properties[k];
      if (p.name != q.name || p.type != q.type || p.is_list != q.is_list ||
          (p.is_list && p.count_type != q.count_type))
        return false;
    }
  }
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  const auto path = mogras::fuzz::scratch_file("in.ply", bytes);

  io::PlyData ply;
  const bool parsed = accepts([&] { ply = io::read_ply(path); });
  io::PlyData header;
  const bool header_ok = accepts([&] { header = io::read_ply_header(path); });
  if (parsed) {
    check_data(ply);
    FUZZ_CHECK(header_ok && same_header(ply, header));
  }

  geometry::TriMesh from_data;
  const bool mesh_ok =
      parsed && accepts([&] { from_data = io::mesh_from_ply(ply, path.string()); });
  if (mesh_ok) check_mesh(from_data);

  // read_ply_mesh is documented as mesh_from_ply(read_ply(path)), with a "label" column when
  // the vertex element has a scalar one.
  std::vector<std::string> extra;
  if (parsed)
    if (const auto* v = ply.find("vertex");
        v && v->find("label") >= 0 && !v->properties[v->find("label")].is_list)
      extra.push_back("label");
  io::PlyMesh direct;
  const bool direct_ok = accepts([&] { direct = io::read_ply_mesh(path, extra); });
  FUZZ_CHECK(direct_ok == mesh_ok);
  if (!direct_ok) return 0;
  FUZZ_CHECK(same_mesh(direct.mesh, from_data));
  if (!extra.empty()) {
    const auto* v = ply.find("vertex");
    FUZZ_CHECK(direct.vertex_columns.size() == 1 &&
               same_values(direct.vertex_columns[0], v->columns[v->find("label")]));
  }

  // The writer takes every mesh the reader accepts, and reading its file gives it back.
  const auto out = mogras::fuzz::scratch_dir() / "out.ply";
  FUZZ_CHECK(accepts([&] { io::write_ply(out, direct.mesh); }));
  io::PlyMesh again;
  FUZZ_CHECK(accepts([&] { again = io::read_ply_mesh(out); }));
  FUZZ_CHECK(same_mesh(again.mesh, direct.mesh));
  return 0;
}

// libFuzzer target: the Wavefront OBJ reader (io/obj.hpp). The input is an .obj file, read with
// read_obj and through read_mesh (by extension); an accepted mesh must be valid, and write_obj
// followed by read_obj must give it back. docs/robustness.md, "Fuzzing".
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "fuzz_support.hpp"
#include "mogras/geometry/mesh.hpp"
#include "mogras/io/mesh_io.hpp"
#include "mogras/io/obj.hpp"

namespace {

using mogras::fuzz::accepts;
using namespace mogras;

bool same_mesh(const geometry::TriMesh& a, const geometry::TriMesh& b) {
  return a.vertices == b.vertices && a.faces == b.faces && a.colors == b.colors &&
         a.normals == b.normals;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  const auto path = mogras::fuzz::scratch_file("in.obj", bytes);

  geometry::TriMesh m;
  const bool ok = accepts([&] { m = io::read_obj(path); });
  geometry::TriMesh by_ext;
  FUZZ_CHECK(accepts([&] { by_ext = io::read_mesh(path); }) == ok);
  if (!ok) return 0;
  FUZZ_CHECK(same_mesh(m, by_ext));

  const std::size_t nv = m.num_vertices();
  for (const auto& v : m.vertices) FUZZ_CHECK(v.allFinite());
  for (const auto& f : m.faces)
    for (auto i : f) FUZZ_CHECK(i < nv);
  FUZZ_CHECK(m.colors.empty() || m.colors.size() == nv);
  FUZZ_CHECK(m.normals.empty());  // OBJ normals are per corner: not stored
  FUZZ_CHECK(accepts([&] { m.validate("fuzz"); }));

  const auto out = mogras::fuzz::scratch_dir() / "out.obj";
  FUZZ_CHECK(accepts([&] { io::write_obj(out, m); }));
  geometry::TriMesh again;
  FUZZ_CHECK(accepts([&] { again = io::read_obj(out); }));
  FUZZ_CHECK(same_mesh(again, m));
  return 0;
}

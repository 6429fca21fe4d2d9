// bad_input_probe KIND FILE [ARG]: runs one of the readers the pipeline uses on FILE, as the
// pipeline calls it, for the hostile-input corpus (run_bad_input.sh, docs/robustness.md).
// Prints "ok: ..." and exits 0 if the input is accepted; "error: <message>" and exits 1 for a
// mogras error (the clear message the corpus checks); "unexpected: <message>" and exits 4
// for any other exception. A crash, a hang or a memory blow-up is the test's failure.
// KIND: mesh, object, bvh, bvh-clip, amass-clip, babel (ARG: the AMASS root), body, npz,
// scannet (FILE: a scene folder; axisAlignment applied), scene-list, config.
#include <cstdio>
#include <exception>
#include <string>

#include "mogras/body/model_io.hpp"
#include "mogras/body/skin.hpp"
#include "mogras/config/load.hpp"
#include "mogras/core/error.hpp"
#include "mogras/dataset/splits.hpp"
#include "mogras/io/bvh.hpp"
#include "mogras/io/mesh_io.hpp"
#include "mogras/io/npz.hpp"
#include "mogras/motion/clip_library.hpp"
#include "mogras/object/object_library.hpp"
#include "mogras/scene/scannet.hpp"

namespace {

using namespace mogras;

/// The clip library with one procedural walk and the file: a bad file must be recorded as a
/// library failure naming it, never abort the library (a failure -> exit 1 with the reason).
int clip_library(const std::string& kind, const std::string& file, const std::string& arg) {
  const body::BodyModel model = body::make_builtin_body();
  motion::ClipLibraryOptions o;
  o.procedural_count = 1;
  if (kind == "bvh-clip") o.bvh_files = {file};
  if (kind == "amass-clip") o.amass_files = {file};
  if (kind == "babel") {
    o.babel_files = {file};
    o.amass_root = arg;
  }
  const motion::ClipLibrary lib = motion::build_clip_library(model, o);
  if (lib.clips.empty()) {
    std::printf("unexpected: the procedural walk was lost with the bad file\n");
    return 4;
  }
  if (!lib.failures.empty()) {
    for (const auto& f : lib.failures)
      std::printf("error: [%s] %s\n", f.file.c_str(), f.reason.c_str());
    return 1;
  }
  std::printf("ok: %zu clips\n", lib.clips.size());
  return 0;
}

int probe(const std::string& kind, const std::string& file, const std::string& arg) {
  if (kind == "mesh") {
    const auto m = io::read_mesh(file);
    std::printf("ok: %zu vertices, %zu faces\n", m.vertices.size(), m.faces.size());
  } else if (kind == "object") {
    const auto o = object::load_object(file);
    std::printf("ok: volume %g m^3\n", o.volume);
  } else if (kind == "bvh") {
    const auto b = io::read_bvh(file);
    std::printf("ok: %zu joints, %d frames\n", b.joints.size(), b.num_frames);
  } else if (kind == "bvh-clip" || kind == "amass-clip" || kind == "babel") {
    return clip_library(kind, file, arg);
  } else if (kind == "body") {
    const auto m = body::load_body_model(file);
    std::printf("ok: %d vertices\n", static_cast<int>(m.num_vertices()));
  } else if (kind == "npz") {
    const auto a = io::read_npz(file);
    std::printf("ok: %zu arrays\n", a.size());
  } else if (kind == "scannet") {
    scene::ScanNetOptions o;
    o.apply_axis_alignment = true;
    if (!arg.empty()) o.label_convention = arg;
    const auto s = scene::read_scannet_scene(file, o);
    std::printf("ok: %zu vertices\n", s.num_vertices());
  } else if (kind == "scene-list") {
    std::printf("ok: %zu ids\n", dataset::read_scene_list(file).size());
  } else if (kind == "config") {
    (void)config::load_config_file(file);
    std::printf("ok\n");
  } else {
    std::printf("unexpected: unknown kind %s\n", kind.c_str());
    return 4;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: bad_input_probe KIND FILE [ARG]\n");
    return 64;
  }
  try {
    return probe(argv[1], argv[2], argc > 3 ? argv[3] : "");
  } catch (const mogras::Error& e) {
    std::printf("error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::printf("unexpected: %s\n", mogras::describe_exception(e).c_str());
    return 4;
  }
}

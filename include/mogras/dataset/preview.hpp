#pragma once
// `mogras render`: rendered previews of a run's samples from its output file alone
// (docs/pictures.md). The scene is rebuilt from the run's stored configuration and checked
// against its /scenes row (scene_rebuild.hpp), the body posed from the stored SMPL-X
// parameters with the run's body model, the object rebuilt from its library entry and placed
// where /approaches (or /sequences) put it; viz::render draws them.
// - a grasp (/grasps row): three views (front-left, right, above) side by side;
// - a sequence (/sequences row): a strip of frames evenly spaced over it, all from one
//   direction, each framed around its body (and the object once within reach); or one frame in
//   three views;
// - a scene (/scenes row): the room from two high corners, no body.
#include <cstdint>
#include <filesystem>
#include <string>

#include "mogras/body/lbs.hpp"
#include "mogras/viz/image.hpp"

namespace mogras::dataset {

struct PreviewOptions {
  std::string kind = "grasp";     ///< "grasp", "sequence" or "scene"
  std::int64_t row = 0;           ///< row of /grasps, /sequences or /scenes
  int width = 480, height = 360;  ///< of each view
  int frames = 6;                 ///< sequence: frames in the strip
  std::int64_t frame = -1;        ///< sequence: one frame (index in the sequence) in 3 views
  int samples = 1;                ///< n x n rays per pixel
  bool cutaway = true;            ///< look through walls in front of the body
  bool shadows = true;
  std::string colours = "semantic";  ///< the scene's: "semantic" (by class) or "scan" (vertex)
};
/// Throws ConfigError naming the option: kind one of grasp, sequence, scene; row >= 0; width
/// and height in [32, 4096]; frames in [1, 32]; samples in [1, 4]; colours semantic or scan.
void validate(const PreviewOptions& o);

struct PreviewInfo {
  std::string scene_id, caption;  ///< what the picture shows
  int views = 0;
};

/// The run's body model, as its stored configuration gives it (built-in or body.model), for
/// several previews of one file: building the built-in body takes a few seconds, so callers
/// that draw many samples load it once and pass it on. NotOutputError as render_preview.
body::BodyModel preview_body(const std::filesystem::path& output);

/// The picture (views tiled left to right, each with a caption). Throws NotOutputError (not a
/// mogras output), ConfigError (a row that does not exist, a dropped sequence without frames)
/// or Error (the scene or object cannot be rebuilt) naming the file and the row. `body`: the
/// run's body model from preview_body (null: loaded here).
viz::Image render_preview(const std::filesystem::path& output, const PreviewOptions& options,
                          PreviewInfo* info = nullptr, const body::BodyModel* body = nullptr);

/// The same sample as meshes for Blender and MeshLab (`mogras render --export DIR`): `body`
/// (a grasp, or one frame), `body_0000`, `body_0001`, ... (every frame of a sequence), `object`,
/// and `scene_crop` (the scene's faces with a vertex within `scene_crop` m of the box of the
/// bodies and the object; 0: none) or, for a scene, `scene` (all of it, with its vertex
/// colours); `format` "ply" (binary) or "obj". World coordinates, metres, Z up. Errors as
/// render_preview; ConfigError for a bad format or crop.
/// `format` "xdmf": DIR/sample.h5 + DIR/sample.xmf for ParaView and VisIt (viz/xdmf.hpp): the
/// whole scene (vertex colours, NYU40 labels), its refined floor (the floor faces, with how far
/// refinement moved each vertex in mm), the object, and the body (a grasp or one frame) or the
/// sequence's bodies as a time series (t = frame / fps); bodies carry their contact labels
/// (0 none, 1 object, 2 floor) from the output file. scene_crop is ignored.
PreviewInfo export_sample(const std::filesystem::path& output, const PreviewOptions& options,
                          const std::filesystem::path& dir, const std::string& format = "ply",
                          double scene_crop = 0.0, const body::BodyModel* body = nullptr);

}  // namespace mogras::dataset

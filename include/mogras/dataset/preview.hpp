#pragma once
// `mogras render`: rendered previews of a run's samples from its output file alone
// (docs/pictures.md). The scene is rebuilt from the run's stored configuration and checked
// against its /scenes row (scene_rebuild.hpp), the body posed from the stored SMPL-X
// parameters with the run's body model, the object rebuilt from its library entry and placed
// where /approaches (or /sequences) put it; viz::render draws them.
// - a grasp (/grasps row): three views (front-left, right, above) side by side;
// - a sequence (/sequences row): a strip of frames evenly spaced over it, from one camera that
//   frames the whole motion; or one frame in three views;
// - a scene (/scenes row): the room from two high corners, no body.
#include <cstdint>
#include <filesystem>
#include <string>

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
};
/// Throws ConfigError naming the option: kind one of grasp, sequence, scene; row >= 0; width
/// and height in [32, 4096]; frames in [1, 32]; samples in [1, 4].
void validate(const PreviewOptions& o);

struct PreviewInfo {
  std::string scene_id, caption;  ///< what the picture shows
  int views = 0;
};

/// The picture (views tiled left to right, each with a caption). Throws NotOutputError (not a
/// mogras output), ConfigError (a row that does not exist, a dropped sequence without frames)
/// or Error (the scene or object cannot be rebuilt) naming the file and the row.
viz::Image render_preview(const std::filesystem::path& output, const PreviewOptions& options,
                          PreviewInfo* info = nullptr);

/// The same sample as meshes for Blender and MeshLab (`mogras render --export DIR`): `body`
/// (a grasp, or one frame), `body_0000`, `body_0001`, ... (every frame of a sequence), `object`,
/// and `scene_crop` (the scene's faces with a vertex within `scene_crop` m of the box of the
/// bodies and the object; 0: none) or, for a scene, `scene` (all of it, with its vertex
/// colours); `format` "ply" (binary) or "obj". World coordinates, metres, Z up. Errors as
/// render_preview; ConfigError for a bad format or crop.
PreviewInfo export_sample(const std::filesystem::path& output, const PreviewOptions& options,
                          const std::filesystem::path& dir, const std::string& format = "ply",
                          double scene_crop = 0.0);

}  // namespace mogras::dataset

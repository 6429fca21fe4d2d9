#pragma once
// A smooth vertical deformation of a scan's floor, z_observed = z_true + height(x, y).
// Procedural scenes apply one to every vertex (as reconstruction drift deforms a whole scan)
// and store it as ground truth, so floor refinement can be scored.
// See docs/scenes.md, "Procedural rooms".
#include <string>
#include <vector>

namespace mogras::scene {

struct FloorWarp {
  double offset = 0.0;   ///< constant height, m
  double slope_x = 0.0;  ///< dz/dx (tilt), dimensionless
  double slope_y = 0.0;  ///< dz/dy
  struct Wave {          ///< amplitude * sin(kx x + ky y + phase)
    double amplitude = 0, kx = 0, ky = 0, phase = 0;
  };
  std::vector<Wave> waves;
  struct Step {  ///< height * smoothstep((nx x + ny y - d) / width); width 0 = sharp step
    double nx = 1, ny = 0, d = 0, height = 0, width = 0;
  };
  std::vector<Step> steps;
  double noise_sigma = 0.0;  ///< standard deviation of the sensor noise added to z, m

  /// Height of the warp at (x, y), metres.
  double height(double x, double y) const;
  /// Every parameter finite.
  bool is_finite() const;
  /// JSON text (the `*.floor_truth.json` file of procedural scenes) and its parser.
  std::string to_json() const;
  static FloorWarp from_json(const std::string& text, const std::string& file);
};

}  // namespace mogras::scene

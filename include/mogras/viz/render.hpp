#pragma once
// The CPU renderer of the previews (docs/pictures.md): Embree ray casting of a few triangle
// meshes (the scene, the body, the object), each face with its colour, Lambert shading from
// one directional light plus ambient, hard shadows, and a cutaway that removes the faces of
// `cut` meshes between the camera and a focus (walls in front of the body). One primary ray
// per pixel centre (or an n x n grid per pixel), OpenMP over rows. No GPU, no display.
#include <vector>

#include "mogras/geometry/mesh.hpp"
#include "mogras/viz/camera.hpp"
#include "mogras/viz/image.hpp"

namespace mogras::viz {

struct RenderMesh {
  const geometry::TriMesh* mesh = nullptr;
  Rgb colour{200, 200, 200};      ///< of every face, unless face_colours is given
  std::vector<Rgb> face_colours;  ///< one per face (e.g. semantic colours), or empty
  bool casts_shadow = true;
  bool cut = false;  ///< may be cut away between the camera and RenderOptions::focus
};

struct RenderOptions {
  Vec3d light = Vec3d(0.35, -0.45, 1.0);  ///< direction towards the light (need not be unit)
  double ambient = 0.35;                  ///< share of the colour lit without the light
  /// Share of the lit part that comes from the eye (a headlight, never shadowed), so that
  /// surfaces facing the camera but not the light keep their colour readable.
  double headlight = 0.3;
  bool shadows = true;
  Rgb background{232, 236, 242};
  int samples = 1;  ///< n x n rays per pixel, averaged (1: pixel centres)
  /// Cutaway: faces of `cut` meshes nearer to the eye than (distance to focus_centre -
  /// focus_radius) are ignored by primary rays (not by shadow rays). Off when focus_radius <= 0.
  Vec3d focus_centre = Vec3d::Zero();
  double focus_radius = 0.0;
};

/// Renders the meshes; throws mogras::Error for a mesh with bad indices, non-finite
/// coordinates or face colours of the wrong count, or nothing to render.
Image render(const std::vector<RenderMesh>& meshes, const Camera& camera,
             const RenderOptions& options);

}  // namespace mogras::viz

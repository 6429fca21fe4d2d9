#pragma once
// HUMANISE's scene convention: translate a scene by minus the mean of its floor vertices
// (labels 2 floor, 20 floor mat), so the floor sits near z = 0. Used for ScanNet scans and the
// built-in rooms alike.
// See docs/scenes.md, "Sources".
#include "mogras/scene/scene.hpp"

namespace mogras::scene {

/// Translates mesh (and floor_truth) by minus the mean floor vertex and records the
/// translation in Scene::translation_applied (accumulated). Returns false and leaves the
/// scene untouched if it has no floor vertex.
bool center_on_floor(Scene& s);

}  // namespace mogras::scene

#pragma once
// NYU40 semantic classes (the label convention of ScanNet v2 *.labels.ply) and the label sets
// the pipeline uses.
// See docs/scenes.md, "Sources".
#include <cstdint>
#include <string_view>

namespace mogras::scene {

using Label = std::uint16_t;

namespace nyu40 {
inline constexpr Label unlabeled = 0, wall = 1, floor = 2, cabinet = 3, bed = 4, chair = 5,
                       sofa = 6, table = 7, door = 8, window = 9, bookshelf = 10, picture = 11,
                       counter = 12, blinds = 13, desk = 14, shelves = 15, curtain = 16,
                       dresser = 17, pillow = 18, mirror = 19, floor_mat = 20, clothes = 21,
                       ceiling = 22, books = 23, refrigerator = 24, television = 25, paper = 26,
                       towel = 27, shower_curtain = 28, box = 29, whiteboard = 30, person = 31,
                       nightstand = 32, toilet = 33, sink = 34, lamp = 35, bathtub = 36, bag = 37,
                       otherstructure = 38, otherfurniture = 39, otherprop = 40;
inline constexpr int num_classes = 41;  ///< ids 0..40
}  // namespace nyu40

/// Lower-case NYU40 class name ("unlabeled" for 0, "invalid" outside 0..40).
std::string_view label_name(Label l);
inline bool is_valid_label(Label l) {
  return l < nyu40::num_classes;
}
inline bool is_floor(Label l) {
  return l == nyu40::floor || l == nyu40::floor_mat;
}
inline bool is_wall(Label l) {
  return l == nyu40::wall || l == nyu40::window;
}
/// Occupied for collision: everything except floor, floor mat, ceiling and unlabeled
/// (HUMANISE's convention).
inline bool is_collision_occupied(Label l) {
  return is_valid_label(l) && l != nyu40::unlabeled && !is_floor(l) && l != nyu40::ceiling;
}

}  // namespace mogras::scene

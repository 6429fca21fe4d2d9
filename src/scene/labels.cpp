#include "mogras/scene/labels.hpp"

#include <array>

namespace mogras::scene {

std::string_view label_name(Label l) {
  static constexpr std::array<std::string_view, nyu40::num_classes> names = {
      "unlabeled",  "wall",    "floor",      "cabinet",        "bed",
      "chair",      "sofa",    "table",      "door",           "window",
      "bookshelf",  "picture", "counter",    "blinds",         "desk",
      "shelves",    "curtain", "dresser",    "pillow",         "mirror",
      "floor mat",  "clothes", "ceiling",    "books",          "refrigerator",
      "television", "paper",   "towel",      "shower curtain", "box",
      "whiteboard", "person",  "nightstand", "toilet",         "sink",
      "lamp",       "bathtub", "bag",        "otherstructure", "otherfurniture",
      "otherprop"};
  return is_valid_label(l) ? names[l] : std::string_view("invalid");
}

}  // namespace mogras::scene

#pragma once
// Loading objects: any PLY / OBJ mesh (io/mesh_io.hpp) or a built-in shape
// (procedural_objects.hpp), checked for size and units, turned into an Object (object.hpp).
// Details: docs/objects.md; the rules in full at the top of object/object_library.cpp.
#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "mogras/object/object.hpp"

namespace mogras::object {

enum class SizePolicy { reject, rescale };
enum class SizeMeasure { diagonal, largest_extent };

struct LibraryOptions {
  double max_size = 0.3;   ///< m
  double min_size = 0.01;  ///< m
  SizeMeasure size_measure = SizeMeasure::diagonal;
  SizePolicy size_policy = SizePolicy::reject;
  double unit_scale = 1.0;  ///< multiplies the file's coordinates
  /// The mesh axis that points up at rest: +z, -z, +y, -y, +x, -x ("z", "y", "x" mean the
  /// + axes) or "auto" (detect_up_axis, with a warning when it is not +z).
  std::string up_axis = "auto";
  bool stable_rest = false;  ///< rest on the most stable convex-hull face instead
  ObjectOptions object;
};

/// Throws ConfigError naming the first bad option: 0 <= min_size <= max_size, unit_scale > 0,
/// up_axis one of auto, +z, -z, +y, -y, +x, -x, z, y, x, and validate(object).
void validate(const LibraryOptions& options);

/// The rotation taking `up_axis` to +Z (rule 2 in object/object_library.cpp; "z", "y", "x" are
/// the + axes). Throws ConfigError for other strings (also for "auto").
Mat3d up_axis_rotation(const std::string& up_axis);

/// The up axis of a mesh at rest, among the six axis-aligned ones (rule 2): the one whose
/// bottom support polygon holds the projected centre of mass farthest inside, +z unless
/// another is clearly better (by 25 % and 1 mm). `margins` (optional) receives each axis'
/// margin in m, in the order +z, +y, -z, -y, +x, -x (negative: it would tip over).
std::string detect_up_axis(const geometry::TriMesh& mesh, std::array<double, 6>* margins = nullptr);

/// The rotation (about the origin) that puts the most stable convex-hull face of `mesh` (in
/// its current orientation) at the bottom, facing -Z (rule 2). `stability` receives the
/// distance (m) from the projected centre of mass to the nearest support-polygon edge.
Mat3d stable_rest_rotation(const geometry::TriMesh& mesh, double* stability = nullptr);

/// Loads one mesh file (rules in object/object_library.cpp); id and category = the file stem.
Object load_object(const std::filesystem::path& path, const LibraryOptions& options = {});

/// Loads every entry in order: "builtin:<name>" or a mesh path. Ids are the built-in name or
/// the file stem, made unique by unique_object_id in entry order.
std::vector<Object> load_objects(const std::vector<std::string>& entries,
                                 const LibraryOptions& options = {});

/// `id` if no object in `taken` has it, else the first free of id_2, id_3, ...
std::string unique_object_id(const std::vector<Object>& taken, const std::string& id);

}  // namespace mogras::object

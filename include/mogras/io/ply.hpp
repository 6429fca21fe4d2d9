#pragma once
// PLY reader and writer. Reads ASCII, binary_little_endian and binary_big_endian files with
// any elements, any scalar property set and order, and list properties with any count/index
// types (char/uchar/short/ushort/int/uint/float/double and the int8..float64 spellings).
// Writes binary little-endian.
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "mogras/geometry/mesh.hpp"

namespace mogras::io {

enum class PlyType : std::uint8_t { int8, uint8, int16, uint16, int32, uint32, float32, float64 };

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::float32;  ///< value type (of the items, for a list)
  bool is_list = false;
  PlyType count_type = PlyType::uint8;  ///< list only
};

struct PlyElement {
  std::string name;
  std::size_t count = 0;
  std::vector<PlyProperty> properties;
  /// Scalar properties: one column of `count` values per property (empty for lists).
  std::vector<std::vector<double>> columns;
  /// List properties: CSR layout, offsets has count+1 entries (empty for scalars).
  std::vector<std::vector<std::uint64_t>> list_offsets;
  std::vector<std::vector<double>> list_values;

  /// Index of the property, or -1.
  int find(const std::string& property) const;
};

struct PlyData {
  std::string format;  ///< "ascii", "binary_little_endian", "binary_big_endian"
  std::vector<std::string> comments;
  std::vector<PlyElement> elements;

  const PlyElement* find(const std::string& element) const;
};

/// Reads the whole file. Throws InputError naming the file, the element/row/line and what was
/// expected on any malformed or truncated input.
PlyData read_ply(const std::filesystem::path& path);
/// Reads only the header (elements and properties, no data): cheap size estimates.
PlyData read_ply_header(const std::filesystem::path& path);

/// Builds a triangle mesh from the `vertex` (x, y, z; optional red/green/blue/alpha and
/// nx/ny/nz) and `face` (vertex_indices or vertex_index; polygons fan-triangulated) elements.
geometry::TriMesh mesh_from_ply(const PlyData& ply, const std::string& context);

/// An extra per-vertex scalar property to write (e.g. ScanNet's `ushort label`).
struct PlyVertexProperty {
  std::string name;
  PlyType type;
  std::span<const double> values;  ///< one per vertex
};

/// Writes binary little-endian PLY: float x y z, uchar red green blue alpha (if colors),
/// float nx ny nz (if normals), the extra properties, and faces as `list uchar int`.
void write_ply(const std::filesystem::path& path, const geometry::TriMesh& mesh,
               std::span<const PlyVertexProperty> extra = {},
               std::span<const std::string> comments = {});

}  // namespace mogras::io

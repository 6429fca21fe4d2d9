#pragma once
// PLY reader and writer. Reads ASCII, binary_little_endian and binary_big_endian files with
// any elements, any scalar property set and order, and list properties with any count/index
// types (char/uchar/short/ushort/int/uint/float/double and the int8..float64 spellings).
// Headers may use CRLF line endings and contain comment and obj_info lines. Every element is
// read and kept (unknown ones too). ASCII data must hold one element row per line (blank
// lines are skipped); bytes after the last element of a binary file are ignored.
// Writes binary little-endian.
// ScanNet meshes: docs/scenes.md; object meshes: docs/objects.md.
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "mogras/geometry/mesh.hpp"

namespace mogras::io {

enum class PlyType : std::uint8_t { int8, uint8, int16, uint16, int32, uint32, float32, float64 };

/// Size in bytes of one value.
std::size_t ply_type_size(PlyType t);
/// The canonical header spelling ("char", "uchar", ..., "double").
std::string_view ply_type_name(PlyType t);

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::float32;  ///< value type (of the items, for a list)
  bool is_list = false;
  PlyType count_type = PlyType::uint8;  ///< list only (always an integer type)
};

/// One element with its data. The three data vectors are indexed by property index (each has
/// properties.size() entries); the entry of the other kind is left empty. Values are stored
/// as double, which holds every PLY type exactly.
struct PlyElement {
  std::string name;
  std::size_t count = 0;
  std::vector<PlyProperty> properties;
  /// Scalar properties: one column of `count` values per property (empty for lists).
  std::vector<std::vector<double>> columns;
  /// List properties: CSR layout, offsets has count+1 entries (empty for scalars); the items
  /// of row r are list_values[p][list_offsets[p][r] .. list_offsets[p][r+1]).
  std::vector<std::vector<std::uint64_t>> list_offsets;
  std::vector<std::vector<double>> list_values;

  /// Index of the property, or -1.
  int find(const std::string& property) const;
};

struct PlyData {
  std::string format;                 ///< "ascii", "binary_little_endian", "binary_big_endian"
  std::vector<std::string> comments;  ///< text after "comment " (header order)
  std::vector<std::string> obj_info;  ///< text after "obj_info "
  std::vector<PlyElement> elements;   ///< file order

  const PlyElement* find(const std::string& element) const;
};

/// Reads the whole file (in one read). Throws InputError naming the file, the
/// element/row/line and what was expected on any malformed or truncated input.
PlyData read_ply(const std::filesystem::path& path);
/// Reads only the header (elements and properties, no data): cheap size estimates.
PlyData read_ply_header(const std::filesystem::path& path);

/// Builds a triangle mesh from the `vertex` (x, y, z of any numeric type; optional
/// red/green/blue[/alpha] (alpha 255 if absent; integer types 0..255, float types 0..1) and
/// nx/ny/nz) and the optional `face` element (vertex_indices or vertex_index; polygons
/// fan-triangulated (0,i,i+1)). Throws InputError naming `context` and the vertex or face on
/// missing x/y/z, non-finite coordinates or normals, faces with fewer than 3 indices and
/// indices out of range.
geometry::TriMesh mesh_from_ply(const PlyData& ply, const std::string& context);

/// A mesh read straight from a PLY file, with the requested extra vertex properties.
struct PlyMesh {
  geometry::TriMesh mesh;
  std::vector<std::vector<double>> vertex_columns;  ///< one per requested name, in order
};

/// The same mesh as mesh_from_ply(read_ply(path), path.string()), plus the named scalar
/// vertex properties (InputError if one is missing), e.g. {"label"} for ScanNet's labels
/// file. Binary files are decoded straight into the mesh without per-property double columns
/// (the fast path for large scenes; read_mesh uses it); ASCII files, and binary files whose
/// vertex element has list properties or comes after the face element, go through read_ply.
PlyMesh read_ply_mesh(const std::filesystem::path& path,
                      std::span<const std::string> vertex_columns = {});

/// An extra per-vertex scalar property to write (e.g. ScanNet's `ushort label`).
struct PlyVertexProperty {
  std::string name;
  PlyType type;
  std::span<const double> values;  ///< one per vertex, representable in `type`
};

/// Writes binary little-endian PLY: float x y z, uchar red green blue alpha (if colors),
/// float nx ny nz (if normals), the extra properties, and faces as `list uchar int
/// vertex_indices`. Writes `<path>.tmp` and renames it, so a failure never leaves a partial
/// file at `path`. Throws Error on an invalid mesh or extra property, or if writing fails.
void write_ply(const std::filesystem::path& path, const geometry::TriMesh& mesh,
               std::span<const PlyVertexProperty> extra = {},
               std::span<const std::string> comments = {});

}  // namespace mogras::io

#pragma once
// Viewer files for ParaView and VisIt: triangle meshes written to an HDF5 file with an XDMF 3
// sidecar (.xmf) that references its datasets, so `paraview sample.xmf` opens them directly
// (docs/pictures.md, "ParaView and VisIt"). Static meshes become Uniform grids; a series of
// meshes with one topology (a body over time) becomes a Temporal collection whose frames share
// one triangle dataset and each have their own points. Point attributes are float32 scalars or
// vectors, or uint8 (labels, RGB colours).
//
// The HDF5 layout, per mesh NAME (series: one `frame_KKKK` group per frame under NAME):
//   /NAME/points     N x 3 float32 (m)     /NAME/triangles  M x 3 int32 (0-based)
//   /NAME/<field>    N or N x C            /NAME/time       F float64 (s; series only)
// Both files are written atomically (temporary names, then rename), the HDF5 file first.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "mogras/geometry/mesh.hpp"

namespace mogras::viz {

/// A per-point attribute: `components` values per point (1 scalar, 3 vector or colour), either
/// float32 (`f`) or uint8 (`u`); exactly one of them is filled.
struct PointField {
  std::string name;
  int components = 1;
  std::vector<float> f;
  std::vector<std::uint8_t> u;
};

struct ViewerMesh {
  std::string name;  ///< a plain identifier: letters, digits, '_' (the HDF5 group and grid name)
  geometry::TriMesh mesh;
  std::vector<PointField> fields;
};

/// Frames of one topology at increasing times (a sequence's bodies).
struct ViewerSeries {
  std::string name;
  std::vector<Face> triangles;                  ///< shared by every frame
  std::vector<std::vector<Vec3f>> points;       ///< per frame, same count each
  std::vector<double> times;                    ///< per frame, s, increasing
  std::vector<std::vector<PointField>> fields;  ///< per frame (may be empty)
};

struct ViewerFiles {
  std::vector<ViewerMesh> meshes;
  std::vector<ViewerSeries> series;
};

/// Throws Error naming the mesh for what a reader would misread: names that are empty, not
/// identifiers or repeated, triangles indexing past the points, fields whose size is not
/// components x points (or both or neither of f and u filled), series with no frames, frames of
/// different point counts or fields, times that are not finite and increasing.
void validate(const ViewerFiles& files);

/// The XDMF document for `files` whose datasets live in `h5_name` (a file name relative to the
/// .xmf file's folder).
std::string xdmf_document(const ViewerFiles& files, const std::string& h5_name);

/// Writes `stem.h5` and `stem.xmf` (stem a path without extension). Error naming the file when
/// either cannot be written; nothing is left under the final names then.
void write_viewer_files(const std::filesystem::path& stem, const ViewerFiles& files);

}  // namespace mogras::viz

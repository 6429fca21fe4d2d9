#include "mogras/viz/xdmf.hpp"

#include <cmath>
#include <cstdio>
#include <set>
#include <sstream>
#include <system_error>

#include "mogras/core/error.hpp"
#include "mogras/io/h5/attribute.hpp"
#include "mogras/io/h5/error.hpp"
#include "mogras/io/h5/file.hpp"
#include "mogras/io/h5/group.hpp"
#include "mogras/io/h5/write.hpp"
#include "mogras/io/mesh_io.hpp"
#include "mogras/parallel/comm.hpp"

namespace mogras::viz {

namespace fs = std::filesystem;
namespace h5 = io::h5;

namespace {

bool is_identifier(const std::string& s) {
  if (s.empty() || s.size() > 64) return false;
  for (const char c : s)
    if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_'))
      return false;
  return true;
}

void check_fields(const std::vector<PointField>& fields, std::size_t points,
                  const std::string& what) {
  std::set<std::string> names{"points", "triangles", "time"};
  for (const auto& f : fields) {
    if (!is_identifier(f.name) || !names.insert(f.name).second)
      throw Error(what + ": field name \"" + f.name +
                  "\" is not an identifier, repeated or reserved (points, triangles, time)");
    if (f.components != 1 && f.components != 3)
      throw Error(what + ": field " + f.name + " has " + std::to_string(f.components) +
                  " components, expected 1 or 3");
    if (f.f.empty() == f.u.empty() && points > 0)
      throw Error(what + ": field " + f.name + " must have exactly one of float or uint8 values");
    const std::size_t n = f.f.empty() ? f.u.size() : f.f.size();
    if (n != points * static_cast<std::size_t>(f.components))
      throw Error(what + ": field " + f.name + " has " + std::to_string(n) + " values, expected " +
                  std::to_string(points * static_cast<std::size_t>(f.components)));
  }
}

void check_triangles(const std::vector<Face>& faces, std::size_t points, const std::string& what) {
  for (std::size_t k = 0; k < faces.size(); ++k)
    for (const auto v : faces[k])
      if (v >= points)
        throw Error(what + ": triangle " + std::to_string(k) + " names point " + std::to_string(v) +
                    " of " + std::to_string(points));
}

/// A DataItem referencing `path` in the HDF5 file.
std::string item(const std::string& h5, const std::string& path, std::size_t rows, int cols,
                 const char* number_type, int precision) {
  std::ostringstream s;
  s << "<DataItem Dimensions=\"" << rows;
  if (cols > 1) s << ' ' << cols;
  s << "\" NumberType=\"" << number_type << "\" Precision=\"" << precision << "\" Format=\"HDF\">"
    << h5 << ':' << path << "</DataItem>";
  return s.str();
}

/// A Uniform grid of `points` points and `triangles` triangles under group `g`; its topology
/// from `tri_path`.
std::string grid(const std::string& h5, const std::string& name, const std::string& g,
                 std::size_t points, std::size_t triangles, const std::string& tri_path,
                 const std::vector<PointField>& fields, const std::string& indent) {
  std::ostringstream s;
  s << indent << "<Grid Name=\"" << name << "\" GridType=\"Uniform\">\n";
  s << indent << "  <Topology TopologyType=\"Triangle\" NumberOfElements=\"" << triangles << "\">\n"
    << indent << "    " << item(h5, tri_path, triangles, 3, "Int", 4) << "\n"
    << indent << "  </Topology>\n"
    << indent << "  <Geometry GeometryType=\"XYZ\">\n"
    << indent << "    " << item(h5, g + "/points", points, 3, "Float", 4) << "\n"
    << indent << "  </Geometry>\n";
  for (const auto& f : fields) {
    const bool u8 = !f.u.empty() || (f.f.empty() && points == 0);
    s << indent << "  <Attribute Name=\"" << f.name << "\" AttributeType=\""
      << (f.components == 3 ? "Vector" : "Scalar") << "\" Center=\"Node\">\n"
      << indent << "    "
      << item(h5, g + "/" + f.name, points, f.components, u8 ? "UChar" : "Float", u8 ? 1 : 4)
      << "\n"
      << indent << "  </Attribute>\n";
  }
  s << indent << "</Grid>\n";
  return s.str();
}

void write_points(const h5::Group& g, const std::vector<Vec3f>& points) {
  std::vector<float> xyz;
  xyz.reserve(3 * points.size());
  for (const auto& p : points) xyz.insert(xyz.end(), {p.x(), p.y(), p.z()});
  h5::write_distributed(parallel::Comm::self(), g, "points", xyz, 3);
}

void write_triangles(const h5::Group& g, const std::vector<Face>& faces) {
  std::vector<std::int32_t> idx;
  idx.reserve(3 * faces.size());
  for (const auto& f : faces)
    for (const auto v : f) idx.push_back(static_cast<std::int32_t>(v));
  h5::write_distributed(parallel::Comm::self(), g, "triangles", idx, 3);
}

void write_fields(const h5::Group& g, const std::vector<PointField>& fields) {
  const auto self = parallel::Comm::self();
  for (const auto& f : fields) {
    const std::int64_t cols = f.components == 1 ? h5::one_dim : f.components;
    if (!f.u.empty() || f.f.empty())
      h5::write_distributed(self, g, f.name, f.u, cols);
    else
      h5::write_distributed(self, g, f.name, f.f, cols);
  }
}

/// "frame_KKKK": a time step's collection, and its group under the series.
std::string frame_name(std::size_t k) {
  char b[32];
  std::snprintf(b, sizeof b, "frame_%04zu", k);
  return b;
}

std::string frame_group(const std::string& series, std::size_t k) {
  return "/" + series + "/" + frame_name(k);
}

}  // namespace

void validate(const ViewerFiles& files) {
  std::set<std::string> names;
  for (const auto& m : files.meshes) {
    const std::string what = "viewer mesh \"" + m.name + "\"";
    if (!is_identifier(m.name) || !names.insert(m.name).second)
      throw Error(what + ": the name is not an identifier or repeated");
    check_triangles(m.mesh.faces, m.mesh.num_vertices(), what);
    check_fields(m.fields, m.mesh.num_vertices(), what);
  }
  for (const auto& s : files.series) {
    const std::string what = "viewer series \"" + s.name + "\"";
    if (s.times != files.series.front().times)
      throw Error(what + ": its times differ from series \"" + files.series.front().name + "\"'s");
    if (!is_identifier(s.name) || !names.insert(s.name).second)
      throw Error(what + ": the name is not an identifier or repeated");
    if (s.points.empty()) throw Error(what + ": no frames");
    if (s.times.size() != s.points.size())
      throw Error(what + ": " + std::to_string(s.times.size()) + " times for " +
                  std::to_string(s.points.size()) + " frames");
    if (!s.fields.empty() && s.fields.size() != s.points.size())
      throw Error(what + ": fields for " + std::to_string(s.fields.size()) + " of " +
                  std::to_string(s.points.size()) + " frames");
    const std::size_t n = s.points.front().size();
    check_triangles(s.triangles, n, what);
    for (std::size_t k = 0; k < s.points.size(); ++k) {
      const std::string wk = what + " frame " + std::to_string(k);
      if (s.points[k].size() != n)
        throw Error(wk + ": " + std::to_string(s.points[k].size()) + " points, frame 0 has " +
                    std::to_string(n));
      if (!std::isfinite(s.times[k]) || (k > 0 && !(s.times[k] > s.times[k - 1])))
        throw Error(wk + ": time " + std::to_string(s.times[k]) +
                    " is not finite or not after the previous frame's");
      if (!s.fields.empty()) {
        check_fields(s.fields[k], n, wk);
        const auto& f0 = s.fields.front();
        bool same = s.fields[k].size() == f0.size();
        for (std::size_t j = 0; same && j < f0.size(); ++j)
          same = s.fields[k][j].name == f0[j].name &&
                 s.fields[k][j].components == f0[j].components &&
                 s.fields[k][j].u.empty() == f0[j].u.empty();
        if (!same) throw Error(wk + ": its fields differ from frame 0's");
      }
    }
  }
}

std::string xdmf_document(const ViewerFiles& files, const std::string& h5_file) {
  std::string h5_name;  // XML-escaped
  for (const char c : h5_file) {
    if (c == '&')
      h5_name += "&amp;";
    else if (c == '<')
      h5_name += "&lt;";
    else if (c == '>')
      h5_name += "&gt;";
    else if (c == '"')
      h5_name += "&quot;";
    else
      h5_name += c;
  }
  std::ostringstream s;
  s << "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n"
    << "<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n"
    << "<!-- written by mogras (docs/pictures.md); the data are in the HDF5 file named below -->\n"
    << "<Xdmf Version=\"3.0\">\n"
    << "  <Domain>\n";
  // One Spatial collection of every mesh; with series, a Temporal collection of such
  // collections, one per time step (the layout both ParaView XDMF readers read as a time series
  // of multiblocks: a Temporal collection beside static grids would hide those from the XDMF 3
  // reader). Static meshes are referenced again at each step, not copied.
  const auto spatial = [&](const std::string& name, const std::size_t* frame,
                           const std::string& indent) {
    s << indent << "<Grid Name=\"" << name
      << "\" GridType=\"Collection\" CollectionType=\"Spatial\">\n";
    if (frame) {
      char t[64];
      std::snprintf(t, sizeof t, "%.17g", files.series.front().times[*frame]);
      s << indent << "  <Time Value=\"" << t << "\"/>\n";
    }
    for (const auto& m : files.meshes)
      s << grid(h5_name, m.name, "/" + m.name, m.mesh.num_vertices(), m.mesh.num_faces(),
                "/" + m.name + "/triangles", m.fields, indent + "  ");
    static const std::vector<PointField> none;
    if (frame)
      for (const auto& q : files.series)
        s << grid(h5_name, q.name, frame_group(q.name, *frame), q.points[*frame].size(),
                  q.triangles.size(), "/" + q.name + "/triangles",
                  q.fields.empty() ? none : q.fields[*frame], indent + "  ");
    s << indent << "</Grid>\n";
  };
  if (files.series.empty()) {
    spatial("sample", nullptr, "    ");
  } else {
    s << "    <Grid Name=\"sample\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
    for (std::size_t k = 0; k < files.series.front().points.size(); ++k)
      spatial(frame_name(k), &k, "      ");
    s << "    </Grid>\n";
  }
  s << "  </Domain>\n"
    << "</Xdmf>\n";
  return s.str();
}

void write_viewer_files(const fs::path& stem, const ViewerFiles& files) {
  validate(files);
  fs::path h5_path = stem, xmf_path = stem;
  h5_path += ".h5";
  xmf_path += ".xmf";
  fs::path tmp = h5_path;
  tmp += ".tmp";
  try {
    h5::File file = h5::File::create_serial(tmp);
    {
      const h5::Group& root = file.root();
      h5::write_attribute(root, "description",
                          "Viewer meshes written by mogras for " + xmf_path.filename().string() +
                              " (XDMF 3): per mesh /NAME/points (N x 3 float32, m), "
                              "/NAME/triangles (M x 3 int32); a series has /NAME/time and "
                              "/NAME/frame_KKKK/points per frame");
      for (const auto& m : files.meshes) {
        const h5::Group g = root.create_group(m.name);
        write_points(g, m.mesh.vertices);
        write_triangles(g, m.mesh.faces);
        write_fields(g, m.fields);
      }
      for (const auto& q : files.series) {
        const h5::Group g = root.create_group(q.name);
        write_triangles(g, q.triangles);
        h5::write_distributed(parallel::Comm::self(), g, "time", q.times, h5::one_dim);
        for (std::size_t k = 0; k < q.points.size(); ++k) {
          const h5::Group f = root.create_group(frame_group(q.name, k));
          write_points(f, q.points[k]);
          if (!q.fields.empty()) write_fields(f, q.fields[k]);
        }
      }
    }
    file.close();
  } catch (const std::exception& e) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw Error(h5_path.string() + ": cannot write the viewer meshes: " + e.what());
  }
  std::error_code ec;
  fs::rename(tmp, h5_path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw Error(h5_path.string() + ": cannot rename the temporary file: " + ec.message());
  }
  io::write_file_atomic(xmf_path, xdmf_document(files, h5_path.filename().string()));
}

}  // namespace mogras::viz

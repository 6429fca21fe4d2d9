#include "mogras/scene/scannet.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <unordered_set>

#include "mogras/core/error.hpp"
#include "mogras/core/file_read.hpp"
#include "mogras/core/option_check.hpp"
#include "mogras/io/ply.hpp"
#include "mogras/scene/centering.hpp"

namespace mogras::scene {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string scene_id_of(const fs::path& dir) {
  fs::path d = dir;
  if (d.filename().empty()) d = d.parent_path();
  return d.filename().string();
}

fs::path labels_ply(const fs::path& dir, const std::string& id) {
  return dir / (id + "_vh_clean_2.labels.ply");
}
fs::path color_ply(const fs::path& dir, const std::string& id) {
  return dir / (id + "_vh_clean_2.ply");
}
fs::path segs_json(const fs::path& dir, const std::string& id) {
  return dir / (id + "_vh_clean_2.0.010000.segs.json");
}
fs::path aggregation_json(const fs::path& dir, const std::string& id) {
  return dir / (id + ".aggregation.json");
}
fs::path meta_txt(const fs::path& dir, const std::string& id) {
  return dir / (id + ".txt");
}
fs::path floor_truth_json(const fs::path& dir, const std::string& id) {
  return dir / (id + ".floor_truth.json");
}

/// ScanNet side files (.txt, .json, .tsv) are small: the largest aggregation or segments file
/// of the release is a few MiB. A bound refuses a runaway file before it is read.
constexpr std::uint64_t kMaxSideFileBytes = 256ull << 20;

std::string read_text(const fs::path& p) {
  return read_text_file(p, kMaxSideFileBytes, "a ScanNet side file");
}

json parse_json(const fs::path& p) {
  const std::string text = read_text(p);
  try {
    return json::parse(text);
  } catch (const json::parse_error& e) {
    throw InputError(p.string(), "byte " + std::to_string(e.byte),
                     std::string("malformed JSON: ") + e.what());
  } catch (const json::exception& e) {  // e.g. out_of_range: a number such as 1e400 overflows
    throw InputError(p.string(), "", std::string("malformed JSON: ") + e.what());
  }
}

std::string trim(std::string_view s) {
  const auto b = s.find_first_not_of(" \t\r\n\v\f");
  if (b == std::string_view::npos) return {};
  const auto e = s.find_last_not_of(" \t\r\n\v\f");
  return std::string(s.substr(b, e - b + 1));
}

std::string quote(std::string_view s) {
  std::string q = "'";
  q.append(s.substr(0, 60));
  if (s.size() > 60) q += "...";
  return q + "'";
}

bool parse_int(std::string_view tok, long long& out) {
  const auto* b = tok.data();
  const auto* e = b + tok.size();
  const auto r = std::from_chars(b, e, out);
  return r.ec == std::errc() && r.ptr == e && !tok.empty();
}

bool parse_double(std::string_view tok, double& out) {
  if (!tok.empty() && tok.front() == '+') tok.remove_prefix(1);
  const auto* b = tok.data();
  const auto* e = b + tok.size();
  const auto r = std::from_chars(b, e, out);
  return r.ec == std::errc() && r.ptr == e && !tok.empty();
}

std::vector<std::string> split_tabs(const std::string& line) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (true) {
    const auto t = line.find('\t', start);
    out.push_back(
        trim(std::string_view(line).substr(start, t == std::string::npos ? t : t - start)));
    if (t == std::string::npos) break;
    start = t + 1;
  }
  return out;
}

/// The start of the compact JSON text of `v` (as v.dump()) in `out`, stopping after about
/// `max` characters: each level of nesting writes a bracket before it descends, so the
/// recursion is at most `max` deep whatever the value (dump() recurses through all of a
/// deeply nested value and can exhaust the stack).
void json_excerpt(const json& v, std::size_t max, std::string& out) {
  if (out.size() > max) return;
  if (v.is_array() || v.is_object()) {
    out += v.is_array() ? '[' : '{';
    bool first = true;
    for (auto it = v.begin(); it != v.end() && out.size() <= max; ++it) {
      if (!first) out += ',';
      first = false;
      if (v.is_object()) out += json(it.key()).dump() + ':';
      json_excerpt(*it, max, out);
    }
    out += v.is_array() ? ']' : '}';
  } else {
    out += v.dump();
  }
}

std::int64_t json_int(const json& v, const fs::path& file, const std::string& where) {
  if (!v.is_number_integer()) {
    std::string text;
    json_excerpt(v, 61, text);  // quote() shows 60 characters
    throw InputError(file.string(), where, "expected an integer, found " + quote(text));
  }
  return v.get<std::int64_t>();
}

/// axisAlignment from the scene's .txt (identity if the file or the line is absent).
Mat4d read_axis_alignment(const fs::path& txt) {
  Mat4d M = Mat4d::Identity();
  if (!fs::exists(txt)) return M;
  std::istringstream in(read_text(txt));
  std::string line;
  int line_no = 0;
  bool found = false;
  while (std::getline(in, line)) {
    ++line_no;
    const std::string t = trim(line);
    if (t.empty()) continue;
    const std::string where = "line " + std::to_string(line_no);
    const auto eq = t.find('=');
    if (eq == std::string::npos)
      throw InputError(txt.string(), where, "expected 'key = value', found " + quote(t));
    if (trim(std::string_view(t).substr(0, eq)) != "axisAlignment") continue;
    if (found) throw InputError(txt.string(), where, "second axisAlignment line");
    found = true;
    std::istringstream vs(t.substr(eq + 1));
    std::vector<double> v;
    std::string tok;
    while (vs >> tok) {
      double x;
      if (!parse_double(tok, x))
        throw InputError(txt.string(), where,
                         "axisAlignment value " + quote(tok) + " is not a number");
      if (!std::isfinite(x))
        throw InputError(txt.string(), where,
                         "axisAlignment value " + quote(tok) + " is not finite");
      v.push_back(x);
    }
    if (v.size() != 16)
      throw InputError(txt.string(), where,
                       "axisAlignment has " + std::to_string(v.size()) +
                           " numbers, expected 16 (a row-major 4x4 matrix)");
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) M(r, c) = v[static_cast<std::size_t>(4 * r + c)];
    const Eigen::RowVector4d last(0, 0, 0, 1);
    if ((M.row(3) - last).cwiseAbs().maxCoeff() > 1e-6)
      throw InputError(txt.string(), where,
                       "axisAlignment's last row must be 0 0 0 1 (an affine transform)");
  }
  return M;
}

Label majority_label(const std::array<std::size_t, nyu40::num_classes>& hist) {
  Label best = 0;
  std::size_t best_n = 0;
  for (int l = 1; l < nyu40::num_classes; ++l)
    if (hist[static_cast<std::size_t>(l)] > best_n) {
      best_n = hist[static_cast<std::size_t>(l)];
      best = static_cast<Label>(l);
    }
  return best;
}

void read_instances(Scene& s, const fs::path& dir, const ScanNetLabelMap* map) {
  const fs::path segs = segs_json(dir, s.id), agg = aggregation_json(dir, s.id);
  if (!fs::exists(agg)) return;
  if (!fs::exists(segs))
    throw InputError(agg.string(), "",
                     "needs the segment file " + segs.string() + ", which is missing");
  const std::size_t V = s.num_vertices();

  const json sj = parse_json(segs);
  if (!sj.is_object()) throw InputError(segs.string(), "top level", "expected a JSON object");
  const auto si = sj.find("segIndices");
  if (si == sj.end() || !si->is_array())
    throw InputError(segs.string(), "segIndices", "missing array 'segIndices'");
  if (si->size() != V)
    throw InputError(segs.string(), "segIndices",
                     "has " + std::to_string(si->size()) + " entries, expected " +
                         std::to_string(V) + " (one per vertex of the labels mesh)");
  std::vector<std::int64_t> seg(V);
  for (std::size_t i = 0; i < V; ++i)
    seg[i] = json_int((*si)[i], segs, "segIndices[" + std::to_string(i) + "]");

  const json aj = parse_json(agg);
  if (!aj.is_object()) throw InputError(agg.string(), "top level", "expected a JSON object");
  const auto groups = aj.find("segGroups");
  if (groups == aj.end() || !groups->is_array())
    throw InputError(agg.string(), "segGroups", "missing array 'segGroups'");
  std::vector<Instance> inst;
  // segment -> group; a segment claimed by two groups (a known quirk of a few released
  // annotations, which duplicate their objects) stays with the first.
  std::unordered_map<std::int64_t, int> seg_to_group;
  for (std::size_t g = 0; g < groups->size(); ++g) {
    const std::string where = "segGroups[" + std::to_string(g) + "]";
    const json& G = (*groups)[g];
    if (!G.is_object()) throw InputError(agg.string(), where, "expected an object");
    for (const char* key : {"id", "objectId", "segments", "label"})
      if (!G.contains(key))
        throw InputError(agg.string(), where, std::string("missing '") + key + "'");
    Instance in;
    in.id = static_cast<int>(json_int(G["id"], agg, where + ".id"));
    in.object_id = static_cast<int>(json_int(G["objectId"], agg, where + ".objectId"));
    if (!G["label"].is_string())
      throw InputError(agg.string(), where + ".label", "expected a string");
    in.raw_label = G["label"].get<std::string>();
    const json& segments = G["segments"];
    if (!segments.is_array())
      throw InputError(agg.string(), where + ".segments", "expected an array of segment ids");
    for (std::size_t k = 0; k < segments.size(); ++k)
      seg_to_group.try_emplace(
          json_int(segments[k], agg, where + ".segments[" + std::to_string(k) + "]"),
          static_cast<int>(g));
    inst.push_back(std::move(in));
  }

  std::vector<std::int32_t> vi(V, -1);
  std::vector<std::array<std::size_t, nyu40::num_classes>> hist(inst.size());
  for (auto& h : hist) h.fill(0);
  for (std::size_t i = 0; i < V; ++i) {
    const auto it = seg_to_group.find(seg[i]);
    if (it == seg_to_group.end()) continue;
    vi[i] = it->second;
    ++hist[static_cast<std::size_t>(it->second)][s.labels[i]];
  }
  // Drop groups without vertices; NYU40 class = majority label of the vertices.
  std::vector<std::int32_t> remap(inst.size(), -1);
  for (std::size_t g = 0; g < inst.size(); ++g) {
    std::size_t n = 0;
    for (auto c : hist[g]) n += c;
    if (n == 0) continue;
    Instance in = inst[g];
    in.nyu40 = majority_label(hist[g]);
    if (in.nyu40 == 0 && map) {
      const auto r = map->raw_to_nyu40.find(in.raw_label);
      if (r != map->raw_to_nyu40.end()) in.nyu40 = r->second;
    }
    remap[g] = static_cast<std::int32_t>(s.instances.size());
    s.instances.push_back(std::move(in));
  }
  for (auto& v : vi)
    if (v >= 0) v = remap[static_cast<std::size_t>(v)];
  s.instance = std::move(vi);
}

void apply_transform(geometry::TriMesh& m, const Mat4d& M) {
  const Mat3d A = M.topLeftCorner<3, 3>();
  const Vec3d t = M.topRightCorner<3, 1>();
  for (auto& v : m.vertices) v = (A * v.cast<double>() + t).cast<float>();
  if (!m.normals.empty()) {
    const Mat3d N = A.inverse().transpose();
    for (auto& n : m.normals) {
      const Vec3d q = N * n.cast<double>();
      n = (q.norm() > 0 ? Vec3d(q.normalized()) : q).cast<float>();
    }
  }
}

void write_text_atomic(const fs::path& path, const std::string& text) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw Error("cannot create " + tmp.string());
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
    out.close();
    if (!out) throw Error("cannot write " + tmp.string());
  }
  fs::rename(tmp, path);
}

void write_ply_atomic(const fs::path& path, const geometry::TriMesh& m,
                      std::span<const io::PlyVertexProperty> extra) {
  const fs::path tmp = path.string() + ".tmp";
  io::write_ply(tmp, m, extra);
  fs::rename(tmp, path);
}

std::string format_double(double v) {
  std::array<char, 32> buf;
  const auto r = std::to_chars(buf.data(), buf.data() + buf.size(), v);
  return std::string(buf.data(), r.ptr);
}

}  // namespace

ScanNetLabelMap read_scannet_label_map(const fs::path& tsv) {
  const std::string file = tsv.string();
  std::istringstream in(read_text(tsv));
  std::string line;
  if (!std::getline(in, line)) throw InputError(file, "line 1", "empty file, expected a header");
  const auto header = split_tabs(line);
  auto column = [&](const char* name) {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end())
      throw InputError(file, "line 1 (header)", std::string("no column '") + name + "'");
    return static_cast<std::size_t>(it - header.begin());
  };
  const std::size_t c_id = column("id"), c_raw = column("raw_category"), c_nyu = column("nyu40id");
  const std::size_t need = std::max({c_id, c_raw, c_nyu}) + 1;
  ScanNetLabelMap map;
  int line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (trim(line).empty()) continue;
    const std::string where = "line " + std::to_string(line_no);
    const auto f = split_tabs(line);
    if (f.size() < need)
      throw InputError(file, where,
                       "has " + std::to_string(f.size()) + " columns, expected at least " +
                           std::to_string(need));
    long long id = 0, nyu = 0;
    if (!parse_int(f[c_id], id) || id < 0 || id > 1000000)
      throw InputError(file, where,
                       "column 'id': expected a non-negative integer, found " + quote(f[c_id]));
    if (!parse_int(f[c_nyu], nyu) || nyu < 0 || nyu >= nyu40::num_classes)
      throw InputError(file, where,
                       "column 'nyu40id': expected an integer in 0..40, found " + quote(f[c_nyu]));
    const auto l = static_cast<Label>(nyu);
    const auto [it, fresh] = map.id_to_nyu40.try_emplace(static_cast<int>(id), l);
    if (!fresh && it->second != l)
      throw InputError(file, where,
                       "id " + std::to_string(id) + " mapped twice, to " +
                           std::to_string(it->second) + " and " + std::to_string(l));
    const auto [rt, rfresh] = map.raw_to_nyu40.try_emplace(f[c_raw], l);
    if (!rfresh && rt->second != l)
      throw InputError(file, where,
                       "raw_category " + quote(f[c_raw]) + " mapped twice, to " +
                           std::to_string(rt->second) + " and " + std::to_string(l));
  }
  if (map.id_to_nyu40.empty()) throw InputError(file, "", "no rows after the header");
  return map;
}

std::vector<fs::path> find_scannet_scenes(const fs::path& root, const fs::path& scene_list) {
  if (!fs::is_directory(root))
    throw InputError(root.string(), "", "not a directory (expected a folder of scene folders)");
  std::vector<std::pair<std::string, fs::path>> found;
  for (const auto& e : fs::directory_iterator(root)) {
    if (!e.is_directory()) continue;
    const std::string name = e.path().filename().string();
    if (fs::is_regular_file(labels_ply(e.path(), name))) found.emplace_back(name, e.path());
  }
  std::sort(found.begin(), found.end());
  if (found.empty()) {
    // A root one level too high or too low finds nothing: say so instead of "0 scenes".
    std::string hint;
    if (fs::is_regular_file(labels_ply(root, root.filename().string())))
      hint = "; it is itself a scene folder: use its parent " + root.parent_path().string();
    else
      // One level too high: a sub-folder that holds scene folders.
      for (const auto& d :
           fs::directory_iterator(root, fs::directory_options::skip_permission_denied)) {
        std::error_code ec;
        if (!d.is_directory(ec)) continue;
        int looked = 0;
        for (fs::directory_iterator it(d.path(), ec), end; !ec && it != end && looked < 64;
             it.increment(ec), ++looked)
          if (it->is_directory(ec) &&
              fs::is_regular_file(labels_ply(it->path(), it->path().filename().string()), ec)) {
            hint = "; did you mean " + d.path().string() + "?";
            break;
          }
        if (!hint.empty()) break;
      }
    throw InputError(root.string(), "",
                     "no ScanNet scenes found (expected sub-folders <id>/ holding "
                     "<id>_vh_clean_2.labels.ply)" +
                         hint);
  }
  std::vector<fs::path> out;
  if (scene_list.empty()) {
    for (auto& f : found) out.push_back(std::move(f.second));
    return out;
  }
  std::istringstream in(read_text(scene_list));
  std::string line;
  std::set<std::string> wanted;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    const std::string t = trim(std::string_view(line).substr(0, line.find('#')));
    if (t.empty()) continue;
    if (t.find_first_of(" \t/\\") != std::string::npos)
      throw InputError(scene_list.string(), "line " + std::to_string(line_no),
                       "expected one scene id per line, found " + quote(t));
    wanted.insert(t);
  }
  if (wanted.empty()) throw InputError(scene_list.string(), "", "lists no scene ids");
  std::string missing;
  std::size_t n_missing = 0;
  for (const auto& id : wanted) {
    const bool present =
        std::any_of(found.begin(), found.end(), [&](const auto& f) { return f.first == id; });
    if (!present) {
      if (n_missing < 20) missing += (missing.empty() ? "" : ", ") + id;
      ++n_missing;
    }
  }
  if (n_missing > 0)
    throw InputError(scene_list.string(), "",
                     std::to_string(n_missing) + " listed scene(s) not found under " +
                         root.string() + " (no <id>/<id>_vh_clean_2.labels.ply): " + missing +
                         (n_missing > 20 ? ", ..." : ""));
  for (auto& f : found)
    if (wanted.count(f.first)) out.push_back(std::move(f.second));
  return out;
}

std::size_t scannet_vertex_count(const fs::path& scene_dir) {
  const fs::path p = labels_ply(scene_dir, scene_id_of(scene_dir));
  const io::PlyData h = io::read_ply_header(p);
  const io::PlyElement* v = h.find("vertex");
  if (!v) throw InputError(p.string(), "header", "no 'vertex' element");
  return v->count;
}

void validate(const ScanNetOptions& opt) {
  const OptionCheck check("ScanNet scenes");
  const std::string& c = opt.label_convention;
  check.require(c == "nyu40" || (c.rfind("tsv:", 0) == 0 && c.size() > 4), "label_convention", c,
                "\"nyu40\" or \"tsv:<path to scannetv2-labels.combined.tsv>\"");
}

Scene read_scannet_scene(const fs::path& dir, const ScanNetOptions& opt) {
  validate(opt);
  std::optional<ScanNetLabelMap> map;
  if (opt.label_convention != "nyu40") map = read_scannet_label_map(opt.label_convention.substr(4));
  if (!fs::is_directory(dir)) throw InputError(dir.string(), "", "not a scene directory");
  Scene s;
  s.id = scene_id_of(dir);
  s.source = dir.string();
  const fs::path lp = labels_ply(dir, s.id);
  if (!fs::exists(lp)) throw InputError(lp.string(), "", "labels mesh not found");
  // Only the header first: a clear message for a labels file without labels, then the fast
  // binary decode of mesh and label column in one pass.
  {
    const io::PlyData h = io::read_ply_header(lp);
    const io::PlyElement* ve = h.find("vertex");
    const int lc = ve ? ve->find("label") : -1;
    if (lc < 0 || ve->properties[static_cast<std::size_t>(lc)].is_list)
      throw InputError(lp.string(), "element 'vertex'", "no scalar 'label' property");
  }
  const std::string label_name = "label";
  io::PlyMesh pm = io::read_ply_mesh(lp, std::span<const std::string>(&label_name, 1));
  s.mesh = std::move(pm.mesh);
  s.mesh.validate(lp.string());
  const std::size_t V = s.num_vertices();
  if (V == 0) throw InputError(lp.string(), "element 'vertex'", "no vertices");

  const fs::path cp = color_ply(dir, s.id);
  if (fs::exists(cp)) {
    const io::PlyData ch = io::read_ply_header(cp);
    const io::PlyElement* cv = ch.find("vertex");
    const std::size_t cn = cv ? cv->count : 0;
    if (cn != V)
      throw InputError(lp.string(), "element 'vertex'",
                       "has " + std::to_string(V) + " vertices but the colour mesh " + cp.string() +
                           " has " + std::to_string(cn));
  }

  // Labels: NYU40 directly, or ScanNet ids through the tsv map; out of range -> unlabeled.
  const auto& col = pm.vertex_columns[0];
  s.labels.resize(V);
  for (std::size_t i = 0; i < V; ++i) {
    const double x = col[i];
    if (!std::isfinite(x) || x != std::floor(x))
      throw InputError(lp.string(), "vertex " + std::to_string(i),
                       "label " + format_double(x) + " is not an integer");
    Label l = 0;
    bool ok = true;
    if (map) {
      if (x != 0) {
        const auto it = std::fabs(x) < 1e9 ? map->id_to_nyu40.find(static_cast<int>(x))
                                           : map->id_to_nyu40.end();
        ok = it != map->id_to_nyu40.end();
        if (ok) l = it->second;
      }
    } else {
      ok = x >= 0 && x < nyu40::num_classes;
      if (ok) l = static_cast<Label>(x);
    }
    if (!ok) ++s.invalid_label_count;
    s.labels[i] = l;
  }

  if (opt.load_instances) read_instances(s, dir, map ? &*map : nullptr);

  const fs::path txt = meta_txt(dir, s.id);
  s.axis_alignment = read_axis_alignment(txt);
  const fs::path ft = floor_truth_json(dir, s.id);
  if (fs::exists(ft)) s.floor_truth = FloorWarp::from_json(read_text(ft), ft.string());

  if (opt.apply_axis_alignment) {
    // ScanNet's axisAlignment is a rotation about +Z and a translation. A singular or
    // non-rigid linear part would collapse or distort the scene (a scene squashed to a point
    // is still "processed"), so anything far from a rotation is this scene's input error.
    const Eigen::Matrix3d R = s.axis_alignment.topLeftCorner<3, 3>();
    const double det = R.determinant();
    const double ortho = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
    if (!(std::fabs(det - 1) < 1e-3 && ortho < 1e-3))
      throw InputError(txt.string(), "axisAlignment",
                       "the upper-left 3x3 block is not a rotation (determinant " +
                           format_double(det) + ", max |R^T R - I| " + format_double(ortho) +
                           "); expected a rigid transform (ScanNet's are a rotation about +Z "
                           "and a translation)");
    apply_transform(s.mesh, s.axis_alignment);
    s.axis_alignment_applied = true;
    if (s.floor_truth) {
      auto w = transform_floor_warp(*s.floor_truth, s.axis_alignment);
      if (!w)
        throw InputError(txt.string(), "axisAlignment",
                         "is not a rotation about +Z plus a translation, so the floor truth " +
                             ft.string() + " cannot be carried along");
      s.floor_truth = std::move(w);
    }
  }
  if (opt.center_on_floor) center_on_floor(s);
  // Both transforms can overflow on extreme values: an axisAlignment translation of 1e39
  // sends every vertex to infinity (as float), centring a mesh that spans float's range does
  // too, and a steep floor truth moved far gets an infinite offset. Such a scene is refused
  // instead of carrying infinities into the collision fields and the floor statistics.
  const std::string moved = s.axis_alignment_applied ? txt.string() : lp.string();
  for (std::size_t i = 0; i < V; ++i)
    if (!s.mesh.vertices[i].allFinite())
      throw InputError(moved, "vertex " + std::to_string(i),
                       "is not finite after the axis alignment and centring (coordinates "
                       "beyond float's range)");
  if (s.floor_truth && !s.floor_truth->is_finite())
    throw InputError(ft.string(), "",
                     "the floor truth is not finite after the axis alignment and centring");
  return s;
}

void write_scannet_scene(const Scene& s, const fs::path& root) {
  const std::size_t V = s.num_vertices();
  MOGRAS_CHECK(!s.id.empty() && s.id.find_first_of("/\\") == std::string::npos,
               "scene id '" << s.id << "' is not a folder name");
  MOGRAS_CHECK(s.labels.size() == V,
               "scene " << s.id << ": " << s.labels.size() << " labels for " << V << " vertices");
  MOGRAS_CHECK(s.instance.empty() || s.instance.size() == V,
               "scene " << s.id << ": instance array size differs from the vertex count");
  const auto ni = static_cast<std::int64_t>(s.instances.size());
  for (auto v : s.instance)
    MOGRAS_CHECK(v >= -1 && v < ni,
                 "scene " << s.id << ": instance index " << v << " out of range");
  s.mesh.validate(s.id);

  const fs::path dir = root / s.id;
  fs::create_directories(dir);
  geometry::TriMesh m;
  m.vertices = s.mesh.vertices;
  m.faces = s.mesh.faces;
  m.colors = s.mesh.colors;
  if (m.colors.empty()) m.colors.assign(V, {200, 200, 200, 255});
  write_ply_atomic(color_ply(dir, s.id), m, {});
  const std::vector<double> labels(s.labels.begin(), s.labels.end());
  const io::PlyVertexProperty lp{"label", io::PlyType::uint16, labels};
  write_ply_atomic(labels_ply(dir, s.id), m, std::span(&lp, 1));

  // Segments: one per instance (id = instance index), then one per label of the rest.
  std::vector<std::int64_t> seg(V);
  for (std::size_t i = 0; i < V; ++i) {
    const std::int32_t in = s.instance.empty() ? -1 : s.instance[i];
    seg[i] = in >= 0 ? in : ni + s.labels[i];
  }
  json sj;
  sj["sceneId"] = s.id;
  sj["segIndices"] = seg;
  write_text_atomic(segs_json(dir, s.id), sj.dump() + "\n");

  json aj;
  aj["sceneId"] = s.id;
  aj["appId"] = "mogras";
  aj["segGroups"] = json::array();
  for (std::int64_t g = 0; g < ni; ++g) {
    const Instance& in = s.instances[static_cast<std::size_t>(g)];
    aj["segGroups"].push_back({{"id", in.id >= 0 ? in.id : g},
                               {"objectId", in.object_id >= 0 ? in.object_id : g},
                               {"segments", json::array({g})},
                               {"label", in.raw_label}});
  }
  write_text_atomic(aggregation_json(dir, s.id), aj.dump(1) + "\n");

  const Mat4d M = s.axis_alignment_applied ? Mat4d::Identity() : s.axis_alignment;
  std::string txt = "axisAlignment =";
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) {
      txt += ' ';
      txt += format_double(M(r, c));
    }
  txt += "\n";
  write_text_atomic(meta_txt(dir, s.id), txt);
  if (s.floor_truth) write_text_atomic(floor_truth_json(dir, s.id), s.floor_truth->to_json());
}

std::optional<FloorWarp> transform_floor_warp(const FloorWarp& w, const Mat4d& M) {
  constexpr double tol = 1e-6;
  if (!M.allFinite()) return std::nullopt;
  const Eigen::RowVector4d last(0, 0, 0, 1);
  if ((M.row(3) - last).cwiseAbs().maxCoeff() > tol) return std::nullopt;
  if (std::fabs(M(0, 2)) > tol || std::fabs(M(1, 2)) > tol || std::fabs(M(2, 0)) > tol ||
      std::fabs(M(2, 1)) > tol || std::fabs(M(2, 2) - 1) > tol)
    return std::nullopt;
  const Eigen::Matrix2d Q = M.topLeftCorner<2, 2>();
  if ((Q.transpose() * Q - Eigen::Matrix2d::Identity()).cwiseAbs().maxCoeff() > tol)
    return std::nullopt;
  const Vec2d t(M(0, 3), M(1, 3));
  const double tz = M(2, 3);
  // h'(p') = h(Q^T (p' - t)) + tz, term by term.
  FloorWarp o = w;
  const Vec2d s = Q * Vec2d(w.slope_x, w.slope_y);
  o.slope_x = s.x();
  o.slope_y = s.y();
  o.offset = w.offset + tz - s.dot(t);
  for (auto& wave : o.waves) {
    const Vec2d k = Q * Vec2d(wave.kx, wave.ky);
    wave.kx = k.x();
    wave.ky = k.y();
    wave.phase -= k.dot(t);
  }
  for (auto& st : o.steps) {
    const Vec2d n = Q * Vec2d(st.nx, st.ny);
    st.nx = n.x();
    st.ny = n.y();
    st.d += n.dot(t);
  }
  return o;
}

}  // namespace mogras::scene

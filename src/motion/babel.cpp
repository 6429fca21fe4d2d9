#include "mogras/motion/babel.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "mogras/core/error.hpp"
#include "mogras/core/file_read.hpp"

// The rules in full (moved here from mogras/motion/babel.hpp; docs/ has the
// user-facing description).
//
// BABEL action labels -> walk segments of AMASS clips.
//
// Input: a JSON object keyed by sequence id; each value has `babel_sid`, `feat_p` (the AMASS
// path), `dur` (s) and either `seq_ann` / `frame_ann` objects (the main train/val files; each
// may be null) or `seq_anns` / `frame_anns` lists of such objects (the extra files, one per
// annotator). An annotation object has `labels`: a list of {raw_label, proc_label, act_cat:
// [..], seg_id, start_t, end_t} (sequence labels have no times).
//
// Rules:
// - A label is a walk when one of its `act_cat` strings contains the word "walk" (whole words
//   of letters, case-insensitive: "walk", "Walk", "walk backwards", "walking", "walks",
//   "walked" count; "sidewalk" does not).
// - Frame labels (every frame annotation of the sequence) give [start_t, end_t]. Only when the
//   sequence has no frame label at all (frame_ann null/absent/empty) do its sequence labels
//   count, each as the whole sequence [0, dur].
// - Walk intervals of one sequence are clamped to [0, dur] (when dur is given), sorted and
//   merged when they overlap or touch (start <= end of the previous one).
// - Intervals longer than max_duration are cut into consecutive pieces of exactly
//   max_duration seconds from the start (the remainder is the last piece); pieces shorter
//   than min_duration are dropped. Pieces are numbered 0, 1, ... per sequence, in time order.
// - An entry that is not an object, lacks feat_p, has a `dur` above kMaxBabelSeconds (an
//   hour), a babel_sid that is a list or an object, or a label with a malformed act_cat,
//   start_t or end_t (not a number, negative, or above kMaxBabelSeconds) is reported as a
//   failure (file, sequence key, reason) and skipped; the other entries continue. A file that
//   is not valid JSON (also a number that overflows a double, such as 1e400) or not an object
//   throws InputError.
//
// Loading (load_babel_walks): feat_p is resolved under amass_root, first as given, then with
// its first path component removed (BABEL's feat_p usually starts with the dataset folder,
// e.g. "CMU/CMU/86/86_05_poses.npz" while the AMASS download holds "CMU/86/86_05_poses.npz");
// an absolute feat_p is tried as is. Each file is loaded once (load_amass_clip, resampled to
// target_fps). A piece [s, e] becomes the frames f whose time f / fps lies in [s, e] (to
// 1e-6 s): first = ceil(s fps - 1e-6), last = min(floor(e fps + 1e-6), N - 1). A piece that
// is shorter than min_duration after this (e.g. the clip ends before the label) is reported
// as a failure. Missing or broken clips are reported (file + reason) and skipped.

namespace mogras::motion {

namespace {

using nlohmann::json;

/// True if `s` contains the word walk / walks / walked / walking (letters only, any case).
bool has_walk_word(const std::string& s) {
  std::string word;
  auto is_walk = [](const std::string& w) {
    return w == "walk" || w == "walks" || w == "walked" || w == "walking";
  };
  for (char ch : s) {
    const unsigned char c = static_cast<unsigned char>(ch);
    if (std::isalpha(c)) {
      word += static_cast<char>(std::tolower(c));
    } else {
      if (is_walk(word)) return true;
      word.clear();
    }
  }
  return is_walk(word);
}

/// The longest time a label or a sequence may state, s: AMASS sequences last seconds to a few
/// minutes. Larger times are refused, so one number cannot ask for billions of pieces (a label
/// [0, 1e300] used to make the parser run out of memory cutting it).
constexpr double kMaxBabelSeconds = 3600.0;

struct EntryError {
  std::string what;
};

/// The start of the compact JSON text of `j` (as j.dump()) in `out`, stopping after about
/// `max` characters: each level of nesting writes a bracket before it descends, so the
/// recursion is at most `max` deep whatever the value (dump() recurses through all of a
/// deeply nested value and can exhaust the stack).
void excerpt(const json& j, std::size_t max, std::string& out) {
  if (out.size() > max) return;
  if (j.is_array() || j.is_object()) {
    out += j.is_array() ? '[' : '{';
    bool first = true;
    for (auto it = j.begin(); it != j.end() && out.size() <= max; ++it) {
      if (!first) out += ',';
      first = false;
      if (j.is_object()) out += json(it.key()).dump() + ':';
      excerpt(*it, max, out);
    }
    out += j.is_array() ? ']' : '}';
  } else {
    out += j.dump();
  }
}

std::string describe(const json& j) {
  std::string s;
  excerpt(j, 40, s);
  if (s.size() > 40) s = s.substr(0, 37) + "...";
  return s;
}

/// Walk intervals of one annotation object's labels; `with_times` for frame labels.
void collect(const json& ann, bool with_times, double dur, std::vector<std::array<double, 2>>& out,
             int& labels_seen) {
  if (ann.is_null()) return;
  if (!ann.is_object())
    throw EntryError{std::string("annotation is not an object: ") + describe(ann)};
  if (!ann.contains("labels") || ann["labels"].is_null()) return;
  const json& labels = ann["labels"];
  if (!labels.is_array()) throw EntryError{"'labels' is not a list"};
  for (std::size_t i = 0; i < labels.size(); ++i) {
    const json& l = labels[i];
    const std::string where = std::string("label ") + std::to_string(i);
    if (!l.is_object()) throw EntryError{where + " is not an object"};
    ++labels_seen;
    bool walk = false;
    if (l.contains("act_cat") && !l["act_cat"].is_null()) {
      const json& cats = l["act_cat"];
      if (!cats.is_array()) throw EntryError{where + ": act_cat is not a list: " + describe(cats)};
      for (const json& c : cats) {
        if (!c.is_string())
          throw EntryError{where + ": act_cat entry is not a string: " + describe(c)};
        walk = walk || has_walk_word(c.get<std::string>());
      }
    }
    if (!walk) continue;
    if (!with_times) {
      if (!(dur > 0)) throw EntryError{where + ": sequence label without a positive 'dur'"};
      out.push_back({0.0, dur});
      continue;
    }
    auto time = [&](const char* key) {
      if (!l.contains(key) || !l[key].is_number())
        throw EntryError{where + ": '" + key + "' is not a number" +
                         (l.contains(key) ? std::string(": ") + describe(l[key]) : std::string())};
      const double t = l[key].get<double>();
      if (!std::isfinite(t) || t < 0) throw EntryError{where + ": '" + key + "' is negative"};
      if (t > kMaxBabelSeconds)
        throw EntryError{where + ": '" + key + "' = " + describe(l[key]) +
                         " s is longer than any AMASS sequence (at most " +
                         std::to_string(static_cast<int>(kMaxBabelSeconds)) + " s)"};
      return t;
    };
    const double s = time("start_t"), e = time("end_t");
    if (e < s) throw EntryError{where + ": end_t < start_t"};
    out.push_back({s, e});
  }
}

std::vector<std::array<double, 2>> annotations(const json& entry, const char* single,
                                               const char* list, bool with_times, double dur,
                                               int& labels_seen) {
  std::vector<std::array<double, 2>> out;
  if (entry.contains(single)) collect(entry[single], with_times, dur, out, labels_seen);
  if (entry.contains(list) && !entry[list].is_null()) {
    const json& l = entry[list];
    if (!l.is_array()) throw EntryError{std::string("'") + list + "' is not a list"};
    for (const json& a : l) collect(a, with_times, dur, out, labels_seen);
  }
  return out;
}

}  // namespace

BabelWalks parse_babel_walks_text(const std::string& text, const std::string& name,
                                  const BabelOptions& o) {
  if (!(o.min_duration >= 0) || !(o.max_duration > 0) || o.max_duration < o.min_duration)
    throw ConfigError("BABEL options: need 0 <= min_duration <= max_duration, max_duration > 0");
  json root;
  try {
    root = json::parse(text);
  } catch (const json::parse_error& e) {
    throw InputError(name, std::string("byte ") + std::to_string(e.byte),
                     std::string("invalid JSON: ") + e.what());
  } catch (const json::exception& e) {  // e.g. out_of_range: a number such as 1e400 overflows
    throw InputError(name, "", std::string("invalid JSON: ") + e.what());
  }
  if (!root.is_object())
    throw InputError(name, "top level", "expected an object keyed by sequence id");
  BabelWalks out;
  for (auto it = root.begin(); it != root.end(); ++it) {  // nlohmann::json objects: key order
    const std::string key = it.key();
    const json& e = it.value();
    try {
      if (!e.is_object()) throw EntryError{"the entry is not an object"};
      if (!e.contains("feat_p") || !e["feat_p"].is_string())
        throw EntryError{"'feat_p' (the AMASS path) is missing or not a string"};
      double dur = -1;
      if (e.contains("dur") && !e["dur"].is_null()) {
        if (!e["dur"].is_number()) throw EntryError{"'dur' is not a number"};
        dur = e["dur"].get<double>();
        if (!(dur <= kMaxBabelSeconds))
          throw EntryError{"'dur' = " + describe(e["dur"]) +
                           " s is longer than any AMASS sequence (at most " +
                           std::to_string(static_cast<int>(kMaxBabelSeconds)) + " s)"};
      }
      std::string sid = key;
      if (e.contains("babel_sid") && !e["babel_sid"].is_null()) {
        const json& s = e["babel_sid"];
        if (s.is_structured())
          throw EntryError{"'babel_sid' is not a number or a string: " + describe(s)};
        sid = s.is_string() ? s.get<std::string>() : s.dump();
      }
      int frame_labels = 0, seq_labels = 0;
      auto iv = annotations(e, "frame_ann", "frame_anns", true, dur, frame_labels);
      if (frame_labels == 0) iv = annotations(e, "seq_ann", "seq_anns", false, dur, seq_labels);
      for (auto& x : iv) {
        if (dur > 0) {
          x[0] = std::min(x[0], dur);
          x[1] = std::min(x[1], dur);
        }
      }
      std::sort(iv.begin(), iv.end());
      std::vector<std::array<double, 2>> merged;
      for (const auto& x : iv) {
        if (!merged.empty() && x[0] <= merged.back()[1])
          merged.back()[1] = std::max(merged.back()[1], x[1]);
        else
          merged.push_back(x);
      }
      int piece = 0;
      for (const auto& m : merged) {
        for (double s = m[0]; s < m[1] - 1e-9; s += o.max_duration) {
          const double end = std::min(m[1], s + o.max_duration);
          if (end - s < o.min_duration - 1e-9) continue;
          BabelSegment seg;
          seg.sequence = key;
          seg.babel_sid = sid;
          seg.feat_p = e["feat_p"].get<std::string>();
          seg.piece = piece++;
          seg.start_t = s;
          seg.end_t = end;
          out.segments.push_back(seg);
        }
      }
    } catch (const EntryError& err) {
      out.failures.push_back({name, std::string("sequence ") + key + ": " + err.what});
    } catch (const json::exception& err) {
      out.failures.push_back({name, std::string("sequence ") + key + ": " + err.what()});
    }
  }
  return out;
}

BabelWalks parse_babel_walks(const std::filesystem::path& json_path, const BabelOptions& o) {
  // The BABEL release's largest split (train.json) is about 40 MiB.
  constexpr std::uint64_t kMaxBabelBytes = 1ull << 30;
  return parse_babel_walks_text(read_text_file(json_path, kMaxBabelBytes, "a BABEL JSON file"),
                                json_path.string(), o);
}

namespace {

/// feat_p under the root: as given, then without its first component.
std::optional<std::filesystem::path> resolve(const std::filesystem::path& root,
                                             const std::string& feat_p) {
  const std::filesystem::path p(feat_p);
  if (p.is_absolute()) {
    if (std::filesystem::is_regular_file(p)) return p;
    return std::nullopt;
  }
  const std::filesystem::path direct = root / p;
  if (std::filesystem::is_regular_file(direct)) return direct;
  auto it = p.begin();
  if (it != p.end()) {
    std::filesystem::path rest;
    for (++it; it != p.end(); ++it) rest /= *it;
    if (!rest.empty() && std::filesystem::is_regular_file(root / rest)) return root / rest;
  }
  return std::nullopt;
}

}  // namespace

BabelClips load_babel_walks(const std::filesystem::path& json_path,
                            const std::filesystem::path& amass_root, const BabelOptions& o) {
  const BabelWalks walks = parse_babel_walks(json_path, o);
  BabelClips out;
  out.failures = walks.failures;
  struct Loaded {
    std::optional<Clip> clip;
    std::string file, reason;
  };
  std::map<std::string, Loaded> cache;  // by feat_p
  for (const BabelSegment& seg : walks.segments) {
    auto it = cache.find(seg.feat_p);
    if (it == cache.end()) {
      Loaded l;
      const auto path = resolve(amass_root, seg.feat_p);
      if (!path) {
        l.file = (amass_root / seg.feat_p).string();
        l.reason = std::string("AMASS clip not found under ") + amass_root.string() +
                   " (tried feat_p '" + seg.feat_p + "' as given and without its first folder)";
      } else {
        l.file = path->string();
        try {
          l.clip = load_amass_clip(*path, o.amass);
        } catch (const Error& e) {
          l.reason = e.what();
        }
      }
      it = cache.emplace(seg.feat_p, std::move(l)).first;
      if (!it->second.clip)
        out.failures.push_back({it->second.file, std::string("BABEL ") + json_path.string() +
                                                     " sequence " + seg.sequence + ": " +
                                                     it->second.reason});
    }
    if (!it->second.clip) continue;
    const Clip& full = *it->second.clip;
    const double fps = full.fps;
    const int first = static_cast<int>(std::ceil(seg.start_t * fps - 1e-6));
    const int last =
        std::min(static_cast<int>(std::floor(seg.end_t * fps + 1e-6)), full.num_frames() - 1);
    const std::string id = std::string("babel/") + seg.babel_sid + "/" + std::to_string(seg.piece);
    if (last < first || (last - first) / fps < o.min_duration - 1e-9) {
      std::ostringstream os;
      os << "BABEL " << json_path.string() << " sequence " << seg.sequence << " piece " << seg.piece
         << " [" << seg.start_t << ", " << seg.end_t << "] s: only frames " << first << ".." << last
         << " exist in the clip (" << full.num_frames() << " frames at " << fps
         << " fps), shorter than min_duration " << o.min_duration << " s";
      out.failures.push_back({it->second.file, os.str()});
      continue;
    }
    Clip c = sub_clip(full, first, last);
    c.id = id;
    out.clips.push_back(std::move(c));
  }
  return out;
}

}  // namespace mogras::motion

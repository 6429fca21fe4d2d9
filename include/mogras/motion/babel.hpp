#pragma once
// BABEL action labels (FORMATS.md) -> walk segments of AMASS clips.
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
// - An entry that is not an object, lacks feat_p, or has a label with a malformed act_cat,
//   start_t or end_t is reported as a failure (file, sequence key, reason) and skipped; the
//   other entries continue. A file that is not valid JSON or not an object throws InputError.
//
// Loading (load_babel_walks): feat_p is resolved under amass_root, first as given, then with
// its first path component removed (BABEL's feat_p usually starts with the dataset folder,
// e.g. "CMU/CMU/86/86_05_poses.npz" while the AMASS download holds "CMU/86/86_05_poses.npz");
// an absolute feat_p is tried as is. Each file is loaded once (load_amass_clip, resampled to
// target_fps). A piece [s, e] becomes the frames f whose time f / fps lies in [s, e] (to
// 1e-6 s): first = ceil(s fps - 1e-6), last = min(floor(e fps + 1e-6), N - 1). A piece that
// is shorter than min_duration after this (e.g. the clip ends before the label) is reported
// as a failure. Missing or broken clips are reported (file + reason) and skipped.
#include <filesystem>
#include <string>
#include <vector>

#include "mogras/motion/amass.hpp"
#include "mogras/motion/clip.hpp"

namespace mogras::motion {

struct BabelOptions {
  double min_duration = 1.0;  ///< s
  double max_duration = 4.0;  ///< s
  AmassOptions amass;         ///< how the AMASS clips are read (target_fps 30)
};

struct BabelSegment {
  std::string sequence;   ///< the JSON key
  std::string babel_sid;  ///< babel_sid as text (the key if absent)
  std::string feat_p;
  int piece = 0;                  ///< number within the sequence
  double start_t = 0, end_t = 0;  ///< s
};

/// A source that could not be used; the run goes on without it.
struct ClipFailure {
  std::string file;
  std::string reason;
};

struct BabelWalks {
  std::vector<BabelSegment> segments;  ///< in key order, then time order
  std::vector<ClipFailure> failures;
};

/// Parses one BABEL JSON file. Throws InputError for unreadable / invalid JSON.
BabelWalks parse_babel_walks(const std::filesystem::path& json_path,
                             const BabelOptions& options = {});
/// The same from JSON text; `name` appears in failures and errors.
BabelWalks parse_babel_walks_text(const std::string& text, const std::string& name,
                                  const BabelOptions& options = {});

struct BabelClips {
  std::vector<Clip> clips;  ///< id "babel/<babel_sid>/<piece>", source "amass"
  std::vector<ClipFailure> failures;
};

/// Walk segments of a BABEL file cut out of the AMASS clips under amass_root.
BabelClips load_babel_walks(const std::filesystem::path& json_path,
                            const std::filesystem::path& amass_root,
                            const BabelOptions& options = {});

}  // namespace mogras::motion

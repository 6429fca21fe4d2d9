#pragma once
// BABEL action labels -> walk segments of AMASS clips: the annotation JSON is read, its walk
// labels are merged into segments and cut from the AMASS clips they refer to.
// Details: docs/motion.md; the rules in full at the top of motion/babel.cpp.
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

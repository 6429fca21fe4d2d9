#include "mogras/motion/clip_library.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <sstream>

#include "mogras/core/error.hpp"
#include "mogras/core/option_check.hpp"

// The rules in full (moved here from mogras/motion/clip_library.hpp; docs/ has the
// user-facing description).
//
// The run's walking clips from every source, with stable ids and a deterministic choice.
//
// Sources and ids:
// - procedural walks i = 0 .. procedural_count - 1: "procedural/%04d"; speed, step length,
//   arm swing, turning rate, duration and phase drawn (uniform, in that order) from
//   Rng({seed, hash_string("walk"), i}) within the ranges below; other gait options from
//   `gait` (its betas are the walker's shape; fps = target_fps).
// - AMASS files: "amass/<file stem>" (load_amass_clip at target_fps).
// - BABEL files: "babel/<babel_sid>/<piece>" (load_babel_walks under amass_root).
// - BVH files: "bvh/<file stem>" (load_bvh_clip onto the body model at target_fps).
// A second clip with an id already taken gets "~2", "~3", ... appended (in input order).
//
// Durations: a clip longer than max_duration is cut to its last max_duration seconds
// (last_seconds: the end of the walk is what alignment places at the receptacle); a clip
// shorter than min_duration is not used and recorded in `failures`. Betas: AMASS/BABEL betas
// beyond the body model's shape space are dropped (the model cannot use them).
//
// Failures: a source that cannot be read (missing file, bad data, BVH retarget error, a
// BABEL entry) is recorded as (file, reason) and the library is built from the rest.
// Clips are sorted by id (byte order), so the library is the same for the same inputs
// whatever order the files are listed in (except the "~n" suffixes).

namespace mogras::motion {

namespace {

void check_range(const OptionCheck& check, const std::array<double, 2>& r, const char* key,
                 double lo, double hi) {
  if (std::isfinite(r[0]) && std::isfinite(r[1]) && r[0] <= r[1] && r[0] >= lo && r[1] <= hi)
    return;
  std::ostringstream shown, expected;
  shown.precision(17);
  shown << "[" << r[0] << ", " << r[1] << "]";
  expected << "lo <= hi within [" << lo << ", " << hi << "]";
  check.fail(key, shown.str(), expected.str());
}

std::string stem(const std::string& path) {
  return std::filesystem::path(path).stem().string();
}

}  // namespace

void validate(const ClipLibraryOptions& o) {
  const OptionCheck check("clip library");
  check.in_closed("procedural_count", o.procedural_count, 0, 100000);
  check.positive("target_fps", o.target_fps, "frames/s");
  check.positive("min_duration", o.min_duration, "s");
  check.require(std::isfinite(o.max_duration) && o.max_duration >= o.min_duration, "max_duration",
                o.max_duration, ">= min_duration");
  check_range(check, o.speed, "speed", 0.05, 3.0);
  check_range(check, o.step_length, "step_length", 0.1, 1.5);
  check_range(check, o.arm_swing, "arm_swing", -1.2, 1.2);
  check_range(check, o.turn_rate, "turn_rate", -2.0, 2.0);
  check_range(check, o.duration, "duration", o.min_duration, o.max_duration);
  check.require(o.babel_files.empty() || !o.amass_root.empty(), "amass_root", o.amass_root,
                "the folder of the AMASS files when BABEL files are given");
  BvhClipOptions bvh = o.bvh;
  bvh.target_fps = o.target_fps;  // replaced by the library's (build_clip_library)
  validate(bvh);
}

int ClipLibrary::find(const std::string& id) const {
  const auto it = std::lower_bound(clips.begin(), clips.end(), id,
                                   [](const Clip& c, const std::string& x) { return c.id < x; });
  return it != clips.end() && it->id == id ? static_cast<int>(it - clips.begin()) : -1;
}

ClipLibrary build_clip_library(const body::BodyModel& model, const ClipLibraryOptions& o) {
  validate(o);
  ClipLibrary lib;
  std::vector<Clip> clips;
  const std::size_t model_betas = static_cast<std::size_t>(std::max(0, model.num_betas()));

  // Procedural walks.
  for (int i = 0; i < o.procedural_count; ++i) {
    Rng rng({o.seed, hash_string("walk"), static_cast<std::uint64_t>(i)});
    GaitOptions g = o.gait;
    g.speed = rng.uniform(o.speed[0], o.speed[1]);
    g.step_length = rng.uniform(o.step_length[0], o.step_length[1]);
    g.cadence = 0;
    g.arm_swing = rng.uniform(o.arm_swing[0], o.arm_swing[1]);
    g.turn_rate = rng.uniform(o.turn_rate[0], o.turn_rate[1]);
    g.duration = rng.uniform(o.duration[0], o.duration[1]);
    g.phase = rng.uniform();
    g.fps = o.target_fps;
    char id[32];
    std::snprintf(id, sizeof(id), "procedural/%04d", i);
    try {
      Clip c = make_walk(model, g);
      c.id = id;
      clips.push_back(std::move(c));
    } catch (const ConfigError& e) {
      lib.failures.push_back({id, e.what()});
    }
  }

  auto trim_betas = [&](Clip& c) {
    if (c.betas.size() > model_betas) c.betas.resize(model_betas);
  };

  // AMASS files.
  AmassOptions ao;
  ao.target_fps = o.target_fps;
  for (const std::string& f : o.amass_files) {
    try {
      Clip c = load_amass_clip(f, ao);
      trim_betas(c);
      clips.push_back(std::move(c));
    } catch (const Error& e) {
      lib.failures.push_back({f, e.what()});
    } catch (const std::exception& e) {
      lib.failures.push_back({f, f + ": " + describe_exception(e)});
    }
  }

  // BABEL segments.
  BabelOptions bo;
  bo.min_duration = o.min_duration;
  bo.max_duration = o.max_duration;
  bo.amass = ao;
  for (const std::string& f : o.babel_files) {
    try {
      BabelClips b = load_babel_walks(f, o.amass_root, bo);
      for (Clip& c : b.clips) {
        trim_betas(c);
        clips.push_back(std::move(c));
      }
      lib.failures.insert(lib.failures.end(), b.failures.begin(), b.failures.end());
    } catch (const ConfigError&) {
      throw;
    } catch (const Error& e) {
      lib.failures.push_back({f, e.what()});
    } catch (const std::exception& e) {
      lib.failures.push_back({f, f + ": " + describe_exception(e)});
    }
  }

  // BVH files.
  BvhClipOptions vo = o.bvh;
  vo.target_fps = o.target_fps;
  for (const std::string& f : o.bvh_files) {
    try {
      Clip c = load_bvh_clip(f, model, vo);
      c.id = std::string("bvh/") + stem(f);
      c.source = "bvh";
      c.file = f;
      clips.push_back(std::move(c));
    } catch (const ConfigError&) {
      throw;  // a bad option fails every file alike: the run's configuration is wrong
    } catch (const Error& e) {
      lib.failures.push_back({f, e.what()});
    } catch (const std::exception& e) {
      // Not a mogras error (std::bad_alloc, std::length_error from a library): this file's
      // failure, recorded with its name; the other clips are still used.
      lib.failures.push_back({f, f + ": " + describe_exception(e)});
    }
  }

  // Unique ids (input order), duration limits, sort.
  std::map<std::string, int> seen;
  for (Clip& c : clips) {
    const int n = ++seen[c.id];
    if (n > 1) c.id += "~" + std::to_string(n);
  }
  for (Clip& c : clips) {
    if (c.duration() > o.max_duration + 1e-9) c = last_seconds(c, o.max_duration);
    if (c.duration() < o.min_duration - 1e-9) {
      std::ostringstream os;
      os << "clip " << c.id << " is " << c.duration() << " s long, shorter than min_duration "
         << o.min_duration << " s";
      lib.failures.push_back({c.file.empty() ? c.id : c.file, os.str()});
      continue;
    }
    lib.clips.push_back(std::move(c));
  }
  std::sort(lib.clips.begin(), lib.clips.end(),
            [](const Clip& a, const Clip& b) { return a.id < b.id; });
  return lib;
}

int pick_clip_index(const ClipLibrary& library, Rng& rng) {
  if (library.clips.empty()) throw Error("pick_clip: the clip library is empty");
  return static_cast<int>(rng.uniform_int(0, static_cast<std::int64_t>(library.clips.size()) - 1));
}

const Clip& pick_clip(const ClipLibrary& library, Rng& rng) {
  return library.clips[static_cast<std::size_t>(pick_clip_index(library, rng))];
}

}  // namespace mogras::motion

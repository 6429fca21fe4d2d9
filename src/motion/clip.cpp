#include "mogras/motion/clip.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "mogras/body/reposing.hpp"
#include "mogras/core/error.hpp"
#include "mogras/geometry/rotation.hpp"

namespace mogras::motion {

double Clip::duration() const {
  return frames.size() < 2 ? 0.0 : static_cast<double>(frames.size() - 1) / fps;
}

body::FullPose frame_full_pose(const ClipFrame& frame) {
  body::FullPose pose;
  pose.transl = frame.transl;
  pose.rotations.assign(body::kNumJoints, Vec3d::Zero());
  pose.rotations[0] = frame.global_orient;
  for (int j = 0; j < body::kNumBodyJoints; ++j) pose.rotations[1 + j] = frame.body[j];
  return pose;
}

body::BodyPose frame_pose(const Clip& clip, int f) {
  MOGRAS_CHECK(f >= 0 && f < clip.num_frames(), "frame index out of range");
  const ClipFrame& frame = clip.frames[static_cast<std::size_t>(f)];
  body::BodyPose pose;
  pose.transl = frame.transl;
  pose.global_orient = frame.global_orient;
  pose.body = frame.body;
  pose.betas = clip.betas;
  return pose;
}

Vec2d forward_direction(const ClipFrame& frame) {
  const Vec3d fwd = geometry::rodrigues(frame.global_orient) * Vec3d::UnitZ();
  const Vec2d d(fwd.x(), fwd.y());
  const double n = d.norm();
  if (n < 1e-9) return Vec2d::UnitX();
  return d / n;
}

Clip moved_rigidly(const Clip& clip, const Vec3d& rest_pelvis, const Mat3d& R, const Vec3d& t) {
  Clip out = clip;
  for (ClipFrame& f : out.frames) body::move_rigidly(rest_pelvis, R, t, f.transl, f.global_orient);
  return out;
}

Clip sub_clip(const Clip& clip, int first, int last) {
  if (first < 0 || last < first || last >= clip.num_frames())
    throw Error("clip " + clip.id + ": frames " + std::to_string(first) + ".." +
                std::to_string(last) + " are not inside 0.." +
                std::to_string(clip.num_frames() - 1));
  Clip out = clip;
  out.frames.assign(clip.frames.begin() + first, clip.frames.begin() + last + 1);
  return out;
}

Clip last_seconds(const Clip& clip, double seconds) {
  MOGRAS_CHECK(seconds >= 0 && std::isfinite(seconds), "last_seconds: bad span " << seconds);
  const int n = clip.num_frames();
  const long m = static_cast<long>(std::floor(seconds * clip.fps + 1e-9));
  if (n == 0 || m + 1 >= n) return clip;
  return sub_clip(clip, n - 1 - static_cast<int>(m), n - 1);
}

Clip resample_by_stride(const Clip& clip, double target_fps) {
  if (!(clip.fps > 0) || !(target_fps > 0) || !std::isfinite(clip.fps) ||
      !std::isfinite(target_fps))
    throw Error("clip " + clip.id + ": cannot resample from " + std::to_string(clip.fps) +
                " fps to " + std::to_string(target_fps) + " fps (rates must be positive)");
  const int stride = std::max(1, static_cast<int>(clip.fps / target_fps));
  Clip out = clip;
  out.frames.clear();
  for (std::size_t f = 0; f < clip.frames.size(); f += static_cast<std::size_t>(stride))
    out.frames.push_back(clip.frames[f]);
  out.fps = clip.fps / stride;
  return out;
}

namespace {
bool finite(const Vec3d& v) {
  return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z());
}
}  // namespace

void validate(const Clip& clip) {
  const std::string& name = clip.file.empty() ? clip.id : clip.file;
  if (clip.frames.empty()) throw InputError(name, "frames", "the clip has no frames");
  if (!(clip.fps > 0) || !std::isfinite(clip.fps))
    throw InputError(name, "fps",
                     "expected a positive frame rate, got " + std::to_string(clip.fps));
  for (std::size_t f = 0; f < clip.frames.size(); ++f) {
    const ClipFrame& fr = clip.frames[f];
    bool ok = finite(fr.transl) && finite(fr.global_orient);
    for (const Vec3d& b : fr.body) ok = ok && finite(b);
    if (!ok) throw InputError(name, "frame " + std::to_string(f), "non-finite pose parameters");
  }
  for (double b : clip.betas)
    if (!std::isfinite(b)) throw InputError(name, "betas", "non-finite shape coefficient");
}

}  // namespace mogras::motion

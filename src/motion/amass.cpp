#include "mogras/motion/amass.hpp"

#include <cmath>
#include <string>
#include <vector>

#include "mogras/core/error.hpp"
#include "mogras/io/npz.hpp"

// The rules in full (moved here from mogras/motion/amass.hpp; docs/ has the
// user-facing description).
//
// AMASS clips as motion::Clip, read through io::NpzReader.
//
// Layout, detected from the keys:
// - SMPL-X (`*_stageii.npz`): `root_orient` (N, 3), `pose_body` (N, 63), `trans` (N, 3),
//   `betas` (B), rate `mocap_frame_rate`; `poses`, `pose_hand`, `pose_jaw`, `pose_eye` ... are
//   ignored. Chosen when `root_orient` or `pose_body` is present.
// - SMPL+H (`*_poses.npz`): `poses` (N, 156) = root 3 + body 63 + hands 90 (only the first 66
//   columns are read; any width >= 66 is accepted), `trans` (N, 3), `betas` (B), rate
//   `mocap_framerate`. Chosen otherwise.
// - Either: the rate may use either spelling (the layout's own first); `gender` (optional) is
//   a 0-d or one-element str or bytes array, stored in Clip::gender.
// The first 22 joints (root + 21 body joints) are SMPL-X's body joints: global_orient = the
// root's 3 values, body = the next 63. AMASS's world is kept (Z-up, metres). The clip is
// resampled to target_fps by stride (resample_by_stride: stride = max(1, int(fps / target))),
// so frame f of the result is frame f * stride of the file.
//
// Errors (mogras::InputError naming the file and the key): a missing key (listing what the
// layout needs), a wrong shape, N = 0, a non-float dtype for a pose/trans/betas array, a
// non-numeric rate, non-finite values (naming the frame), a non-positive rate, `gender` that is
// not a string.

namespace mogras::motion {

namespace {

struct Reader {
  const io::NpzReader& npz;
  std::string file;

  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw InputError(file, std::string("key '") + key + "'", what);
  }

  io::NpyArray get(const std::string& key) const {
    if (!npz.has(key)) {
      std::string have;
      for (const auto& k : npz.keys()) have += (have.empty() ? "" : ", ") + k;
      fail(key, std::string("missing (the archive has: ") + have + ")");
    }
    return npz.get(key);
  }

  /// A float array of shape (rows, cols) (cols >= min_cols), as row-major doubles.
  std::vector<double> matrix(const std::string& key, std::int64_t rows, std::int64_t min_cols,
                             std::int64_t* cols_out, std::int64_t* rows_out) const {
    const io::NpyArray a = get(key);
    if (a.kind != io::NpyKind::floating)
      fail(key, std::string("unsupported dtype ") + a.descr() + " (expected float32 or float64)");
    if (a.ndim() != 2 || a.shape[1] < min_cols || (rows >= 0 && a.shape[0] != rows))
      fail(key, std::string("expected shape (") + (rows >= 0 ? std::to_string(rows) : "N") + ", " +
                    std::to_string(min_cols) + (cols_out ? "+" : "") + "), got " +
                    a.shape_string());
    if (!cols_out && a.shape[1] != min_cols)
      fail(key, std::string("expected shape (N, ") + std::to_string(min_cols) + "), got " +
                    a.shape_string());
    if (a.shape[0] == 0) fail(key, "the clip has no frames (N = 0)");
    std::vector<double> v = a.as_double();
    const std::int64_t cols = a.shape[1];
    for (std::size_t i = 0; i < v.size(); ++i)
      if (!std::isfinite(v[i]))
        fail(key, std::string("non-finite value at frame ") +
                      std::to_string(static_cast<std::int64_t>(i) / cols));
    if (cols_out) *cols_out = cols;
    if (rows_out) *rows_out = a.shape[0];
    return v;
  }
};

}  // namespace

Clip load_amass_clip(const std::filesystem::path& path, const AmassOptions& options) {
  const io::NpzReader npz(path);
  const Reader r{npz, path.string()};
  const bool smplx = npz.has("root_orient") || npz.has("pose_body");

  std::int64_t n = 0, width = 0;
  std::vector<double> root, body;  // (N, 3), (N, 63) or the poses matrix
  if (smplx) {
    root = r.matrix("root_orient", -1, 3, nullptr, &n);
    body = r.matrix("pose_body", n, 63, nullptr, nullptr);
  } else {
    if (!npz.has("poses"))
      r.fail("poses",
             "missing: neither an SMPL+H clip (poses, trans, betas, mocap_framerate) "
             "nor an SMPL-X clip (root_orient, pose_body, trans, betas, "
             "mocap_frame_rate)");
    body = r.matrix("poses", -1, 66, &width, &n);
  }
  const std::vector<double> trans = r.matrix("trans", n, 3, nullptr, nullptr);

  // Rate.
  const char* first = smplx ? "mocap_frame_rate" : "mocap_framerate";
  const char* second = smplx ? "mocap_framerate" : "mocap_frame_rate";
  const std::string rate_key = npz.has(first) || !npz.has(second) ? first : second;
  const io::NpyArray rate = r.get(rate_key);
  if (!rate.is_numeric() || rate.size() != 1)
    r.fail(rate_key, std::string("expected a numeric scalar, got dtype ") + rate.descr() +
                         " shape " + rate.shape_string());
  const double fps = rate.scalar_double();
  if (!(fps > 0) || !std::isfinite(fps))
    r.fail(rate_key, std::string("expected a positive frame rate, got ") + std::to_string(fps));

  // Betas.
  const io::NpyArray betas = r.get("betas");
  if (betas.kind != io::NpyKind::floating)
    r.fail("betas",
           std::string("unsupported dtype ") + betas.descr() + " (expected float32 or float64)");
  if (betas.ndim() > 2 || (betas.ndim() == 2 && betas.shape[0] != 1))
    r.fail("betas", std::string("expected shape (B,) or (1, B), got ") + betas.shape_string());
  std::vector<double> b = betas.as_double();
  for (double x : b)
    if (!std::isfinite(x)) r.fail("betas", "non-finite shape coefficient");
  if (options.num_betas >= 0 && static_cast<std::size_t>(options.num_betas) < b.size())
    b.resize(static_cast<std::size_t>(options.num_betas));

  Clip clip;
  clip.id = std::string("amass/") + path.stem().string();
  clip.source = "amass";
  clip.file = path.string();
  clip.fps = fps;
  clip.betas = std::move(b);
  if (npz.has("gender")) {
    const io::NpyArray g = npz.get("gender");
    if (g.is_numeric() || g.size() != 1)
      r.fail("gender", std::string("expected a string (str or bytes), got dtype ") + g.descr() +
                           " shape " + g.shape_string());
    clip.gender = g.as_string();
  }
  clip.frames.resize(static_cast<std::size_t>(n));
  for (std::int64_t f = 0; f < n; ++f) {
    ClipFrame& fr = clip.frames[static_cast<std::size_t>(f)];
    const double* t = &trans[static_cast<std::size_t>(3 * f)];
    fr.transl = Vec3d(t[0], t[1], t[2]);
    const double* ro =
        smplx ? &root[static_cast<std::size_t>(3 * f)] : &body[static_cast<std::size_t>(width * f)];
    fr.global_orient = Vec3d(ro[0], ro[1], ro[2]);
    const double* bp = smplx ? &body[static_cast<std::size_t>(63 * f)] : ro + 3;
    for (int j = 0; j < 21; ++j)
      fr.body[static_cast<std::size_t>(j)] = Vec3d(bp[3 * j], bp[3 * j + 1], bp[3 * j + 2]);
  }
  if (options.target_fps > 0) clip = resample_by_stride(clip, options.target_fps);
  validate(clip);
  return clip;
}

}  // namespace mogras::motion

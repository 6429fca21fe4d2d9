// libFuzzer target: the BVH reader (io/bvh.hpp), in memory (parse_bvh). An accepted file must
// hold a consistent hierarchy (parents first, channel columns in order, one value per channel
// and frame, finite numbers), forward kinematics must run on its rest pose and frames, and
// format_bvh must give text that parses back to the same hierarchy and values (a promise of
// bvh.hpp). docs/robustness.md, "Fuzzing".
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "fuzz_support.hpp"
#include "mogras/io/bvh.hpp"

namespace {

using mogras::fuzz::accepts;
using namespace mogras;

void check_bvh(const io::Bvh& b) {
  int columns = 0;
  for (std::size_t i = 0; i < b.joints.size(); ++i) {
    const io::BvhJoint& j = b.joints[i];
    FUZZ_CHECK(j.parent >= -1 && j.parent < static_cast<int>(i));
    FUZZ_CHECK(j.first_channel == columns);
    FUZZ_CHECK(j.offset.allFinite());
    columns += static_cast<int>(j.channels.size());
  }
  FUZZ_CHECK(!b.joints.empty() && b.joints[0].parent == -1);
  FUZZ_CHECK(columns == b.num_channels);
  for (const auto& e : b.end_sites) {
    FUZZ_CHECK(e.parent >= 0 && e.parent < static_cast<int>(b.joints.size()));
    FUZZ_CHECK(e.offset.allFinite());
  }
  FUZZ_CHECK(b.num_frames >= 0);
  FUZZ_CHECK(b.values.size() ==
             static_cast<std::size_t>(b.num_frames) * static_cast<std::size_t>(b.num_channels));
  for (double v : b.values) FUZZ_CHECK(std::isfinite(v));
  FUZZ_CHECK(std::isfinite(b.frame_time) && b.frame_time > 0);
}

bool same_bvh(const io::Bvh& a, const io::Bvh& b) {
  if (a.joints.size() != b.joints.size() || a.end_sites.size() != b.end_sites.size() ||
      a.num_channels != b.num_channels || a.num_frames != b.num_frames ||
      a.frame_time != b.frame_time || a.values != b.values)
    return false;
  for (std::size_t i = 0; i < a.joints.size(); ++i) {
    const auto &x = a.joints[i], &y = b.joints[i];
    if (x.name != y.name || x.parent != y.parent || x.offset != y.offset ||
        x.channels != y.channels || x.first_channel != y.first_channel)
      return false;
  }
  for (std::size_t e = 0; e < a.end_sites.size(); ++e)
    if (a.end_sites[e].parent != b.end_sites[e].parent ||
        a.end_sites[e].offset != b.end_sites[e].offset)
      return false;
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  io::Bvh bvh;
  if (!accepts([&] { bvh = io::parse_bvh(text, "fuzz.bvh"); })) return 0;
  check_bvh(bvh);

  const io::BvhPose rest = io::bvh_rest_pose(bvh);
  FUZZ_CHECK(rest.positions.size() == bvh.joints.size() &&
             rest.end_sites.size() == bvh.end_sites.size());
  if (bvh.num_frames > 0) {
    io::bvh_frame_pose(bvh, 0);
    io::bvh_frame_pose(bvh, bvh.num_frames - 1);
  }

  const std::string again_text = io::format_bvh(bvh);
  io::Bvh again;
  FUZZ_CHECK(accepts([&] { again = io::parse_bvh(again_text, "fuzz.bvh"); }));
  FUZZ_CHECK(same_bvh(again, bvh));
  return 0;
}

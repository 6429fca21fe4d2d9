#include "mogras/dataset/placement_stage.hpp"

#include <algorithm>

#include "mogras/core/rng.hpp"

namespace mogras::dataset {

std::vector<int> objects_to_try(std::uint64_t seed, std::uint64_t scene_key,
                                std::uint64_t receptacle, std::uint64_t k, int num_objects,
                                std::uint64_t slot, std::span<const int> exclude) {
  if (num_objects <= 0) return {};
  Rng choose = slot == 0 ? Rng({seed, scene_key, hash_string("object"), receptacle, k})
                         : Rng({seed, scene_key, hash_string("object"), receptacle, k, slot});
  const int first = static_cast<int>(choose.uniform_int(0, num_objects - 1));
  std::vector<int> order;
  for (int i = 0; i < num_objects && static_cast<int>(order.size()) < kObjectsTried; ++i) {
    const int oi = (first + i) % num_objects;
    if (std::find(exclude.begin(), exclude.end(), oi) == exclude.end()) order.push_back(oi);
  }
  return order;
}

std::vector<int> objects_to_try(std::uint64_t seed, std::uint64_t scene_key,
                                std::uint64_t receptacle, std::uint64_t k,
                                std::span<const int> candidates, std::uint64_t slot,
                                std::span<const int> exclude) {
  // Positions in `candidates` of the excluded objects, then the draw over positions.
  std::vector<int> excluded;
  for (std::size_t i = 0; i < candidates.size(); ++i)
    if (std::find(exclude.begin(), exclude.end(), candidates[i]) != exclude.end())
      excluded.push_back(static_cast<int>(i));
  auto order = objects_to_try(seed, scene_key, receptacle, k, static_cast<int>(candidates.size()),
                              slot, excluded);
  for (int& oi : order) oi = candidates[static_cast<std::size_t>(oi)];
  return order;
}

void place_approach_object(const object::PlacementScene& scene, const scene::Receptacle& rc,
                           std::uint64_t receptacle, std::uint64_t k, const Vec2d& end_pelvis,
                           const std::vector<object::Object>& objects,
                           const object::PlacementOptions& options, std::uint64_t seed,
                           std::uint64_t scene_key, ApproachRow& row, AlignmentCounts& counts,
                           std::uint64_t slot, std::span<const int> exclude,
                           const std::vector<int>* candidates) {
  const auto order = candidates ? objects_to_try(seed, scene_key, receptacle, k,
                                                 std::span<const int>(*candidates), slot, exclude)
                                : objects_to_try(seed, scene_key, receptacle, k,
                                                 static_cast<int>(objects.size()), slot, exclude);
  for (std::size_t attempt = 0; attempt < order.size(); ++attempt) {
    const int oi = order[attempt];
    Rng place = slot == 0
                    ? Rng({seed, scene_key, hash_string("place"), receptacle, k, attempt})
                    : Rng({seed, scene_key, hash_string("place"), receptacle, k, attempt, slot});
    const auto p = object::place_object(scene, rc, objects[static_cast<std::size_t>(oi)],
                                        end_pelvis, place, options);
    if (!p.placed) continue;
    row.object = oi;
    row.object_position = {p.translation.x(), p.translation.y(), p.translation.z()};
    row.object_yaw = p.yaw;
    row.object_gap = p.gap;
    row.object_penetration = p.penetration;
    break;
  }
  if (row.object >= 0)
    ++counts.objects_placed;
  else
    ++counts.placement_failures;
}

}  // namespace mogras::dataset

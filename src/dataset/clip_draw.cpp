#include "mogras/dataset/clip_draw.hpp"

#include <algorithm>
#include <numeric>

#include "mogras/core/rng.hpp"

namespace mogras::dataset {

std::vector<int> draw_clips(std::uint64_t seed, std::uint64_t scene_key, std::uint64_t receptacle,
                            int nclips, std::int64_t count) {
  const int n = static_cast<int>(std::min<std::int64_t>(nclips, count));
  if (n <= 0) return {};
  Rng pick({seed, scene_key, hash_string("clips"), receptacle});
  std::vector<int> order(static_cast<std::size_t>(nclips));
  std::iota(order.begin(), order.end(), 0);
  for (int i = 0; i < n; ++i)
    std::swap(order[static_cast<std::size_t>(i)],
              order[static_cast<std::size_t>(pick.uniform_int(i, nclips - 1))]);
  order.resize(static_cast<std::size_t>(n));
  return order;
}

}  // namespace mogras::dataset

#include "mogras/parallel/partition.hpp"

#include <algorithm>
#include <numeric>

#include "mogras/core/error.hpp"

namespace mogras::parallel {

std::vector<int> partition_longest_first(const std::vector<double>& costs, int nranks) {
  MOGRAS_CHECK(nranks > 0, "partition needs at least one rank");
  std::vector<std::size_t> order(costs.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return costs[a] > costs[b]; });
  std::vector<double> load(static_cast<std::size_t>(nranks), 0.0);
  std::vector<int> owner(costs.size(), 0);
  for (std::size_t i : order) {
    const auto r = static_cast<int>(std::min_element(load.begin(), load.end()) - load.begin());
    owner[i] = r;
    load[static_cast<std::size_t>(r)] += std::max(costs[i], 0.0);
  }
  return owner;
}

std::vector<std::size_t> owned_items(const std::vector<int>& owner, int rank) {
  std::vector<std::size_t> mine;
  for (std::size_t i = 0; i < owner.size(); ++i)
    if (owner[i] == rank) mine.push_back(i);
  return mine;
}

}  // namespace mogras::parallel

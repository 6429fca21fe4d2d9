#pragma once
// Static work partitioning across ranks.
// Its use in a run (longest first by estimated cost): docs/architecture.md, step 3.
#include <cstdint>
#include <vector>

namespace mogras::parallel {

/// Longest-processing-time-first assignment: items sorted by decreasing cost (ties by index),
/// each given to the currently least-loaded rank (ties to the lowest rank). Returns the owner
/// rank of every item. Deterministic; independent of the caller's rank.
std::vector<int> partition_longest_first(const std::vector<double>& costs, int nranks);

/// Items owned by `rank`, in increasing index order.
std::vector<std::size_t> owned_items(const std::vector<int>& owner, int rank);

}  // namespace mogras::parallel

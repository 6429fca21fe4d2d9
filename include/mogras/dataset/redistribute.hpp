#pragma once
// Moves results from the rank that computed them to the rank that writes them: rank r of P
// writes catalogue indices [N r / P, N (r+1) / P). The file's row order therefore depends only
// on the catalogue, not on which rank computed what or when (static partitioning today,
// dynamic load balancing or restart from a checkpoint later; docs/architecture.md).
#include <vector>

#include "mogras/dataset/scene_record.hpp"
#include "mogras/parallel/comm.hpp"

namespace mogras::dataset {

/// First catalogue index of rank r's output block.
std::size_t block_begin(std::size_t n, int nranks, int r);

/// Collective. Returns this rank's output block sorted by catalogue index. Every index in
/// [0, n) must be computed by exactly one rank (checked).
std::vector<SceneResult> redistribute_to_blocks(const parallel::Comm& comm,
                                                std::vector<SceneResult> computed, std::size_t n);

}  // namespace mogras::dataset

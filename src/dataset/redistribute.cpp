#include "mogras/dataset/redistribute.hpp"

#include <algorithm>

#include "mogras/core/error.hpp"

namespace mogras::dataset {

std::size_t block_begin(std::size_t n, int nranks, int r) {
  return n * static_cast<std::size_t>(r) / static_cast<std::size_t>(nranks);
}

std::vector<SceneResult> redistribute_to_blocks(const parallel::Comm& comm,
                                                std::vector<SceneResult> computed, std::size_t n) {
  const int p = comm.size();
  std::vector<std::vector<std::uint8_t>> send(static_cast<std::size_t>(p));
  for (const auto& r : computed) {
    MOGRAS_CHECK(r.index >= 0 && static_cast<std::size_t>(r.index) < n,
                 "result index " << r.index << " outside the catalogue of " << n);
    // Owner: the last rank whose block starts at or before the index.
    int owner = p - 1;
    while (owner > 0 && block_begin(n, p, owner) > static_cast<std::size_t>(r.index)) --owner;
    serialize(r, send[static_cast<std::size_t>(owner)]);
  }
  computed.clear();
  const auto received = comm.alltoallv_bytes(send);
  std::vector<SceneResult> mine;
  for (const auto& block : received)
    for (auto& r : deserialize_results(block)) mine.push_back(std::move(r));
  std::sort(mine.begin(), mine.end(),
            [](const SceneResult& a, const SceneResult& b) { return a.index < b.index; });
  const std::size_t lo = block_begin(n, p, comm.rank()), hi = block_begin(n, p, comm.rank() + 1);
  MOGRAS_CHECK(mine.size() == hi - lo, "rank " << comm.rank() << " expected " << hi - lo
                                               << " results for its block, got " << mine.size());
  for (std::size_t i = 0; i < mine.size(); ++i)
    MOGRAS_CHECK(static_cast<std::size_t>(mine[i].index) == lo + i,
                 "result for catalogue index " << lo + i << " missing or duplicated");
  return mine;
}

}  // namespace mogras::dataset

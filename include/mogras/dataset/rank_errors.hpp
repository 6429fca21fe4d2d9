#pragma once
// The tools that share work over ranks (export, evaluate, baseline) catch an error on the rank
// where it happens and raise it on every rank together, so that no rank waits in a collective
// for one that failed: rank 0 reports the lowest failing rank's message.
#include <cstdint>
#include <string>
#include <vector>

#include "mogras/parallel/comm.hpp"

namespace mogras::dataset {

/// Collective. When `error` is non-empty on any rank, throws E on every rank: on rank 0 with the
/// message of the lowest failing rank, on the others with `elsewhere`. Returns otherwise.
template <class E>
void throw_if_any_rank_failed(const parallel::Comm& comm, const std::string& error,
                              const std::string& elsewhere) {
  if (comm.allreduce(static_cast<std::int64_t>(error.empty() ? 0 : 1), parallel::Op::max) == 0)
    return;
  const std::vector<std::uint8_t> mine(error.begin(), error.end());
  const auto all = comm.gatherv_bytes(mine);
  std::string first;
  for (const auto& b : all)
    if (!b.empty()) {
      first.assign(b.begin(), b.end());
      break;
    }
  throw E(comm.is_root() ? first : elsewhere);
}

}  // namespace mogras::dataset

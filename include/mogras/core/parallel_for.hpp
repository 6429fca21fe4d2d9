#pragma once
/// A loop over independent items on OpenMP threads that is safe to throw from.
///
/// Items run with a dynamic schedule, one at a time (they usually differ in cost: solver
/// problems, grasps). An exception thrown by an item is captured; after the loop the first
/// one in item order is rethrown, so which error surfaces does not depend on the thread
/// count or the schedule. Include from a target compiled with OpenMP (without it the loop
/// runs serially).
// See docs/architecture.md, "Determinism".
#include <exception>
#include <vector>
#ifdef _OPENMP
#include <omp.h>
#endif

namespace mogras {

/// The threads a loop gets: `threads` if positive, else the OpenMP default.
inline int loop_threads(int threads) {
#ifdef _OPENMP
  return threads > 0 ? threads : omp_get_max_threads();
#else
  (void)threads;
  return 1;
#endif
}

/// Calls f(i, state) for i in [0, count), each thread with its own default-constructed
/// State (a per-thread workspace reused across its items).
template <class State, class F>
void parallel_for_with(int count, int threads, F&& f) {
  std::vector<std::exception_ptr> errors(count > 0 ? static_cast<std::size_t>(count) : 0);
  [[maybe_unused]] const int n = loop_threads(threads);
#pragma omp parallel num_threads(n)
  {
    State state;
#pragma omp for schedule(dynamic, 1)
    for (int i = 0; i < count; ++i) {
      try {
        f(i, state);
      } catch (...) {
        errors[static_cast<std::size_t>(i)] = std::current_exception();
      }
    }
  }
  for (const std::exception_ptr& e : errors)
    if (e) std::rethrow_exception(e);
}

/// Calls f(i) for i in [0, count).
template <class F>
void parallel_for(int count, int threads, F&& f) {
  struct None {};
  parallel_for_with<None>(count, threads, [&](int i, None&) { f(i); });
}

}  // namespace mogras

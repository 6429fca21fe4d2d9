// The LM iteration loop and the grasp problem's evaluation do not allocate once warm: this
// binary counts calls to malloc (glibc: the executable's malloc interposes the C library's
// and forwards to __libc_malloc; Eigen and operator new both end in malloc). Skipped under
// AddressSanitizer, which owns malloc.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>

#include "grasp_fixture.hpp"
#include "mogras/grasp/grasp_problem.hpp"

#if defined(__SANITIZE_ADDRESS__)
#define MOGRAS_COUNT_MALLOC 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define MOGRAS_COUNT_MALLOC 0
#endif
#endif
#ifndef MOGRAS_COUNT_MALLOC
#if defined(__GLIBC__)
#define MOGRAS_COUNT_MALLOC 1
#else
#define MOGRAS_COUNT_MALLOC 0
#endif
#endif

namespace {
std::atomic<long> g_mallocs{0};
std::atomic<bool> g_counting{false};
}  // namespace

#if MOGRAS_COUNT_MALLOC
extern "C" void* __libc_malloc(std::size_t);
extern "C" void* malloc(std::size_t n) {
  if (g_counting.load(std::memory_order_relaxed)) g_mallocs.fetch_add(1);
  return __libc_malloc(n);
}
#endif

using namespace mogras;
using namespace mogras::grasp;
using namespace mogras::grasp::testing;

namespace {

template <typename F>
long count_mallocs(F&& f) {
  g_mallocs = 0;
  g_counting = true;
  f();
  g_counting = false;
  return g_mallocs.load();
}

TEST(GraspAllocation, WarmEvaluationAndLmIterationsDoNotAllocate) {
  if (!MOGRAS_COUNT_MALLOC) GTEST_SKIP() << "malloc counting needs glibc without ASan";
  const BodyFixture& f = body_fixture();
  const body::FullPose start = standing_pose();
  const auto field = object_field([](const Vec3d& p) { return sphere_sdf(p, 0.04); }, 0.04);
  const GraspObject obj = make_grasp_object(box_corners(Vec3d::Constant(0.04)), field,
                                            Mat3d::Identity(), Vec3d(-0.25, -0.35, 1.0));
  GraspProblem problem(f.grasp_body, default_grasp_inputs(f.grasp_body, start, obj), {});
  const Eigen::VectorXd x = problem.initial_point();
  Eigen::VectorXd r;
  JacobianRows J;
  problem.evaluate(x, r, &J);
  EXPECT_EQ(count_mallocs([&] { problem.evaluate(x, r, &J); }), 0);
  EXPECT_EQ(count_mallocs([&] { problem.evaluate(x, r, nullptr); }), 0);

  // A counting probe: this must allocate, or the counter is not wired.
  double sum = 0.0;
  EXPECT_GT(count_mallocs([&] {
              Eigen::VectorXd v = Eigen::VectorXd::Ones(1000 + r.size() % 7);
              sum = v.sum();
            }),
            0);
  EXPECT_GE(sum, 1000.0);

  LmWorkspace ws;
  LmOptions options;
  options.max_iterations = 20;
  options.record_history = false;
  const LmResult warm = solve_lm(problem, x, options, ws);  // warms the workspaces
  LmResult again;
  // The same 20 iterations again: only the result's own vector is allocated.
  const long mallocs = count_mallocs([&] { again = solve_lm(problem, x, options, ws); });
  EXPECT_EQ(again.iterations, 20);
  EXPECT_TRUE(again.x == warm.x);
  EXPECT_LE(mallocs, 2);
}

}  // namespace

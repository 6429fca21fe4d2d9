#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <string>

#include "expect_error.hpp"
#include "mogras/core/angles.hpp"
#include "mogras/core/error.hpp"
#include "mogras/core/option_check.hpp"
#include "mogras/core/rng.hpp"

using namespace mogras;

TEST(Angles, ConversionsAreTheLeftToRightProducts) {
  // The call sites that were replaced wrote x * pi / 180 and x * 180 / pi; the helpers must
  // give the same bits, or results would change.
  for (double x : {0.0, 1.0, 5.0, 30.0, 45.0, 89.999, -123.4, 1e-9, 720.0}) {
    EXPECT_EQ(radians(x), x * std::numbers::pi / 180.0) << x;
    EXPECT_EQ(degrees(x), x * 180.0 / std::numbers::pi) << x;
  }
  EXPECT_EQ(radians(30.0), 0.5235987755982988);
  EXPECT_EQ(radians(180.0), kPi);
  EXPECT_NEAR(degrees(radians(37.5)), 37.5, 1e-13);
}

TEST(Angles, WrapIsIntoMinusPiPi) {
  EXPECT_DOUBLE_EQ(wrap_angle(0.5), 0.5);
  EXPECT_DOUBLE_EQ(wrap_angle(2 * kPi + 0.5), 0.5);
  EXPECT_NEAR(wrap_angle(-2 * kPi - 0.5), -0.5, 1e-15);
  EXPECT_DOUBLE_EQ(wrap_angle(kPi), kPi);   // (-pi, pi]: pi stays
  EXPECT_DOUBLE_EQ(wrap_angle(-kPi), kPi);  // and -pi becomes pi
  for (double a = -20; a <= 20; a += 0.37) {
    const double w = wrap_angle(a);
    EXPECT_GT(w, -kPi) << a;
    EXPECT_LE(w, kPi) << a;
    EXPECT_NEAR(std::remainder(w - a, 2 * kPi), 0.0, 1e-12) << a;
  }
}

TEST(OptionCheck, MessagesNameStageKeyValueAndExpectation) {
  const OptionCheck check("floor refinement");
  EXPECT_EQ(test::config_error_message([&] { check.in_left_open("max_tilt", 1.5, 0, 1.4, "rad"); }),
            "floor refinement option max_tilt = 1.5: expected (0, 1.4] rad");
  EXPECT_EQ(test::config_error_message([&] { check.in_right_open("phase", 1.0, 0, 1); }),
            "floor refinement option phase = 1: expected [0, 1)");
  EXPECT_EQ(test::config_error_message([&] { check.in_closed("x", 0.2 + 0.1, 0, 0.25); }),
            "floor refinement option x = 0.30000000000000004: expected [0, 0.25]");
  EXPECT_EQ(test::config_error_message(
                [&] { check.require(false, "blend", std::string_view("twist"), "a or b"); }),
            "floor refinement option blend = \"twist\": expected a or b");
  EXPECT_EQ(test::config_error_message([&] { check.at_least("max_iterations", 0, 1); }),
            "floor refinement option max_iterations = 0: expected >= 1");
}

TEST(OptionCheck, BoundsAndNonFiniteValues) {
  const OptionCheck c("s");
  const double nan = std::nan(""), inf = std::numeric_limits<double>::infinity();
  EXPECT_NO_THROW(c.in_closed("k", 0, 0, 1));
  EXPECT_NO_THROW(c.in_closed("k", 1, 0, 1));
  EXPECT_THROW(c.in_closed("k", nan, 0, 1), ConfigError);
  EXPECT_NO_THROW(c.in_left_open("k", 1, 0, 1));
  EXPECT_THROW(c.in_left_open("k", 0, 0, 1), ConfigError);
  EXPECT_NO_THROW(c.in_right_open("k", 0, 0, 1));
  EXPECT_THROW(c.in_right_open("k", 1, 0, 1), ConfigError);
  EXPECT_NO_THROW(c.positive("k", 1e-300));
  EXPECT_THROW(c.positive("k", 0), ConfigError);
  EXPECT_THROW(c.positive("k", inf), ConfigError);
  EXPECT_NO_THROW(c.non_negative("k", 0));
  EXPECT_THROW(c.non_negative("k", -1e-300), ConfigError);
  EXPECT_THROW(c.non_negative("k", nan), ConfigError);
  EXPECT_THROW(c.finite("k", -inf), ConfigError);
  EXPECT_NO_THROW(c.finite("k", -1e300));
}

TEST(Splitmix64, KnownSequence) {
  // The reference sequence of splitmix64 from state 0 (Vigna's published generator).
  std::uint64_t state = 0;
  EXPECT_EQ(splitmix64(state), 0xe220a8397b1dcdafULL);
  EXPECT_EQ(splitmix64(state), 0x6e789e6aa1b965f4ULL);
  EXPECT_EQ(splitmix64(state), 0x06c45d188009454fULL);
  EXPECT_EQ(state, 3 * 0x9e3779b97f4a7c15ULL);
}

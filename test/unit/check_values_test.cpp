// Tests of the one check for values from outside: "" for right ones, else a message naming what,
// the size or the first bad index.
#include "e2dc/util/check_values.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

namespace e2dc {
namespace {

TEST(CheckValues, RightValuesPass) {
  const float v[3] = {0.f, -1e30f, 2.5f};
  EXPECT_EQ(checkValues("obs", v, 3, 3), "");
  EXPECT_EQ(checkValues("obs", nullptr, 0, 0), "");
  EXPECT_EQ(checkFinite("reward", -1e300), "");
}

TEST(CheckValues, TheSizeIsCheckedFirst) {
  const float v[2] = {NAN, 1.f};
  EXPECT_EQ(checkValues("action", v, 2, 3), "action has 2 values, expected 3");
}

TEST(CheckValues, TheFirstBadIndexIsNamed) {
  const float inf = std::numeric_limits<float>::infinity();
  const float v[4] = {1.f, 2.f, -inf, NAN};
  EXPECT_EQ(checkValues("next_obs", v, 4, 4), "next_obs[2] is -inf (not finite)");
  const float n[1] = {NAN};
  EXPECT_EQ(checkValues("obs", n, 1, 1), "obs[0] is nan (not finite)");
  EXPECT_EQ(checkFinite("reward", std::numeric_limits<double>::infinity()),
            "reward is inf (not finite)");
}

}  // namespace
}  // namespace e2dc

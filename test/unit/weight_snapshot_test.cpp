// Tests of the agent's weights as one snapshot: the parameter sets' tensors under their prefixes
// with offsets into one data vector, double parameters narrowed to float, and checkSnapshot
// naming the first difference from the layout a network expects.
#include "e2dc/rl/weight_snapshot.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

namespace e2dc {
namespace rl {
namespace {

// A parameter set of a (2 x 3) weight and a (1 x 2) bias, values 0.5, 1.5, ...
template <class T>
void fill(nn::ParamSet<T>* p, const std::string& first) {
  p->add(first, 2, 3);
  p->add("bias", 1, 2);
  p->finalize();
  for (size_t i = 0; i < p->size(); ++i) p->value()[i] = static_cast<T>(i + 0.5);
}

// The policy ("mu", "bias") and the twin critics ("head", "bias") as an agent's snapshot.
WeightSnapshot agentSnapshot(uint64_t version) {
  nn::ParamSet<float> policy, z1, z2;
  fill(&policy, "mu");
  fill(&z1, "head");
  fill(&z2, "head");
  return makeSnapshot(policy, z1, z2, version);
}

TEST(WeightSnapshot, TensorsUnderTheirPrefixesInOneVector) {
  const WeightSnapshot s = agentSnapshot(12);
  EXPECT_EQ(s.version, 12u);
  ASSERT_EQ(s.layout.size(), 6u);
  EXPECT_EQ(s.layout[0].name, "policy/mu");
  EXPECT_EQ(s.layout[1].name, "policy/bias");
  EXPECT_EQ(s.layout[2].name, "z1/head");
  EXPECT_EQ(s.layout[5].name, "z2/bias");
  EXPECT_EQ(s.layout[2].offset, 8u);  // after the policy's 6 + 2 values
  EXPECT_EQ(s.layout[5].offset, 22u);
  ASSERT_EQ(s.data.size(), 24u);
  EXPECT_EQ(s.data[8], 0.5f);  // z1's first value
  EXPECT_EQ(s.data[23], 7.5f);
  std::string error;
  EXPECT_TRUE(checkSnapshot(s, s.layout, &error)) << error;
}

TEST(WeightSnapshot, DoubleParametersAreNarrowedToFloat) {
  nn::ParamSet<double> p;
  p.add("w", 1, 2);
  p.finalize();
  p.value()[0] = 1.0 / 3.0;
  p.value()[1] = -2.0;
  WeightSnapshot s;
  appendToSnapshot("policy/", p, &s);
  ASSERT_EQ(s.data.size(), 2u);
  EXPECT_EQ(s.data[0], static_cast<float>(1.0 / 3.0));
  EXPECT_EQ(s.data[1], -2.0f);
}

TEST(WeightSnapshot, CheckNamesTheFirstDifference) {
  const WeightSnapshot good = agentSnapshot(1);
  const std::vector<nn::TensorInfo> expected = good.layout;
  std::string error;
  auto refused = [&](const WeightSnapshot& s) {
    EXPECT_FALSE(checkSnapshot(s, expected, &error));
    return error;
  };
  WeightSnapshot fewer = good;
  fewer.layout.pop_back();
  EXPECT_EQ(refused(fewer), "weights have 5 tensors, expected 6");
  WeightSnapshot renamed = good;
  renamed.layout[2].name = "z1/tail";
  EXPECT_EQ(refused(renamed), "tensor 2 is 'z1/tail', expected 'z1/head'");
  WeightSnapshot reshaped = good;
  reshaped.layout[0].rows = 3;
  reshaped.layout[0].cols = 2;
  EXPECT_NE(refused(reshaped).find("tensor 'policy/mu' is 3x2, expected 2x3"), std::string::npos)
      << error;
  WeightSnapshot moved = good;
  moved.layout[1].offset = 7;
  EXPECT_NE(refused(moved).find("tensor 'policy/bias' starts at 7, expected 6"), std::string::npos)
      << error;
  WeightSnapshot shorter = good;
  shorter.data.pop_back();
  EXPECT_EQ(refused(shorter), "weights have 23 values, layout needs 24");
  WeightSnapshot nan = good;
  nan.data[9] = NAN;
  EXPECT_EQ(refused(nan), "weight 9 (in 'z1/head') is not finite");
}

}  // namespace
}  // namespace rl
}  // namespace e2dc

// Tests of Adam against steps computed by hand with PyTorch's formula:
//   m = b1 m + (1-b1) g;  v = b2 v + (1-b2) g^2;  p -= lr/(1-b1^t) * m / (sqrt(v)/sqrt(1-b2^t) +
//   eps)
#include "e2dc/nn/adam.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace e2dc {
namespace nn {
namespace {

AdamConfig config(double lr) {
  AdamConfig c;
  c.lr = lr;
  c.beta1 = 0.9;
  c.beta2 = 0.999;
  c.eps = 1e-8;
  return c;
}

TEST(Adam, TwoStepsByHand) {
  Adam<double> adam(3, config(0.1));
  std::vector<double> p = {1.0, -2.0, 0.5};
  const double g1[3] = {0.5, -1.0, 0.0};
  const double g2[3] = {-0.2, -3.0, 4.0};

  // Step 1 (t = 1): m = 0.1 g, v = 0.001 g^2, 1 - b1 = 0.1, 1 - b2 = 0.001, so
  // mhat = g and vhat = g^2: p -= 0.1 * g / (|g| + 1e-8).
  adam.step(p.data(), g1);
  EXPECT_EQ(adam.steps(), 1);
  EXPECT_NEAR(p[0], 1.0 - 0.1 * 0.5 / (0.5 + 1e-8), 1e-14);    // ~ 0.9
  EXPECT_NEAR(p[1], -2.0 - 0.1 * -1.0 / (1.0 + 1e-8), 1e-14);  // ~ -1.9
  EXPECT_DOUBLE_EQ(p[2], 0.5);                                 // g = 0: no move
  EXPECT_NEAR(adam.m()[0], 0.05, 1e-15);
  EXPECT_NEAR(adam.m()[1], -0.1, 1e-15);
  EXPECT_NEAR(adam.v()[0], 0.00025, 1e-15);
  EXPECT_NEAR(adam.v()[1], 0.001, 1e-15);
  EXPECT_EQ(adam.m()[2], 0.0);

  // Step 2 (t = 2): 1 - b1^2 = 0.19, 1 - b2^2 = 0.001999.
  //   param 0: m = 0.9*0.05 + 0.1*(-0.2) = 0.025;  v = 0.999*0.00025 + 0.001*0.04 = 0.00028975
  //   param 1: m = 0.9*(-0.1) + 0.1*(-3) = -0.39;  v = 0.999*0.001 + 0.001*9 = 0.009999
  //   param 2: m = 0 + 0.1*4 = 0.4;                v = 0 + 0.001*16 = 0.016
  const double p0 = 1.0 - 0.1 * 0.5 / (0.5 + 1e-8);
  const double p1 = -2.0 + 0.1 * 1.0 / (1.0 + 1e-8);
  adam.step(p.data(), g2);
  EXPECT_EQ(adam.steps(), 2);
  EXPECT_NEAR(adam.m()[0], 0.025, 1e-15);
  EXPECT_NEAR(adam.v()[0], 0.00028975, 1e-15);
  EXPECT_NEAR(adam.m()[1], -0.39, 1e-15);
  EXPECT_NEAR(adam.v()[1], 0.009999, 1e-15);
  EXPECT_NEAR(adam.m()[2], 0.4, 1e-15);
  EXPECT_NEAR(adam.v()[2], 0.016, 1e-15);
  const double s = std::sqrt(0.001999);
  EXPECT_NEAR(p[0], p0 - 0.1 / 0.19 * 0.025 / (std::sqrt(0.00028975) / s + 1e-8), 1e-12);
  EXPECT_NEAR(p[1], p1 - 0.1 / 0.19 * -0.39 / (std::sqrt(0.009999) / s + 1e-8), 1e-12);
  EXPECT_NEAR(p[2], 0.5 - 0.1 / 0.19 * 0.4 / (std::sqrt(0.016) / s + 1e-8), 1e-12);
  // The same numbers written out: param 0 moves by 0.1/0.19 * 0.025 / (0.0170220...
  // / 0.0447102...) = 0.0345606..., i.e. from 0.9 to ~0.8654394.
  EXPECT_NEAR(p[0], 0.8654394, 1e-6);
}

// Adam's first step moves each parameter by lr * sign(g), whatever |g| (for |g| >> eps).
TEST(Adam, FirstStepIsLrTimesSign) {
  const double lr = 3e-4;
  const std::vector<float> g = {1e-3f, -1e-3f, 50.f, -7.f, 0.25f};
  std::vector<float> p = {0.f, 1.f, -1.f, 2.f, 3.f};
  const std::vector<float> p0 = p;
  Adam<float> adam(p.size(), config(lr));
  adam.step(p.data(), g.data());
  for (size_t i = 0; i < p.size(); ++i) {
    const double sign = g[i] > 0 ? 1.0 : -1.0;
    EXPECT_NEAR(p[i] - p0[i], -lr * sign, 1e-6 * lr + 1e-7) << i;
  }
}

// The learning rate can be changed between steps and the step counter restored (checkpoints).
TEST(Adam, SetLearningRateAndSteps) {
  Adam<double> adam(1, config(0.1));
  double p = 0;
  const double g = 2.0;
  adam.setLearningRate(0.01);
  EXPECT_DOUBLE_EQ(adam.config().lr, 0.01);
  adam.step(&p, &g);
  EXPECT_NEAR(p, -0.01, 1e-9);
  EXPECT_EQ(adam.size(), 1u);

  // Restoring t = 1 with the moments after one step of g = 2 (m = 0.2, v = 0.004) and stepping
  // with g = 2 again: m = 0.38, v = 0.007996; p -= 0.01/0.19 * 0.38 /
  // (sqrt(0.007996)/sqrt(0.001999)
  // + 1e-8) = 0.01 * 2 / 2 = 0.01 (up to eps).
  Adam<double> restored(1, config(0.01));
  restored.m()[0] = 0.2;
  restored.v()[0] = 0.004;
  restored.setSteps(1);
  double q = p;  // ~ -0.01
  restored.step(&q, &g);
  EXPECT_EQ(restored.steps(), 2);
  EXPECT_NEAR(q, -0.02, 1e-9);
  adam.step(&p, &g);
  EXPECT_DOUBLE_EQ(p, q);
}

}  // namespace
}  // namespace nn
}  // namespace e2dc

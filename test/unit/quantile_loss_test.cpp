// Tests of the critic losses (quantile Huber and weighted squared error) against values worked out
// by hand, term by term, with literal numbers.
#include "e2dc/rl/quantile_loss.h"

#include <gtest/gtest.h>

#include <vector>

namespace e2dc {
namespace rl {
namespace {

TEST(Huber, KappaOne) {
  // |u| < 1: 0.5 u^2;  |u| >= 1: |u| - 0.5.
  EXPECT_DOUBLE_EQ(huber(0.0, 1.0), 0.0);
  EXPECT_DOUBLE_EQ(huber(0.3, 1.0), 0.045);    // 0.5 * 0.09
  EXPECT_DOUBLE_EQ(huber(-0.8, 1.0), 0.32);    // 0.5 * 0.64
  EXPECT_DOUBLE_EQ(huber(1.8, 1.0), 1.3);      // 1.8 - 0.5
  EXPECT_DOUBLE_EQ(huber(-3.0, 1.0), 2.5);     // 3 - 0.5
  EXPECT_DOUBLE_EQ(huber(1.0, 1.0), 0.5);      // both branches agree at the threshold
  EXPECT_DOUBLE_EQ(huberGrad(0.7, 1.0), 0.7);  // u / kappa inside
  EXPECT_DOUBLE_EQ(huberGrad(-0.7, 1.0), -0.7);
  EXPECT_DOUBLE_EQ(huberGrad(2.0, 1.0), 1.0);  // sign(u) outside
  EXPECT_DOUBLE_EQ(huberGrad(-2.0, 1.0), -1.0);
}

TEST(Huber, KappaTwo) {
  // |u| < 2: 0.5 u^2 / 2;  |u| >= 2: |u| - 1.
  EXPECT_DOUBLE_EQ(huber(1.5, 2.0), 0.5625);  // 0.5 * 2.25 / 2
  EXPECT_DOUBLE_EQ(huber(-1.0, 2.0), 0.25);   // 0.5 * 1 / 2
  EXPECT_DOUBLE_EQ(huber(-3.0, 2.0), 2.0);    // 3 - 1
  EXPECT_DOUBLE_EQ(huber(5.0, 2.0), 4.0);     // 5 - 1
  EXPECT_DOUBLE_EQ(huber(2.0, 2.0), 1.0);     // continuous at the threshold: 0.5*4/2 = 2-1
  EXPECT_DOUBLE_EQ(huberGrad(1.5, 2.0), 0.75);
  EXPECT_DOUBLE_EQ(huberGrad(-1.0, 2.0), -0.5);
  EXPECT_DOUBLE_EQ(huberGrad(-3.0, 2.0), -1.0);
  EXPECT_DOUBLE_EQ(huberGrad(5.0, 2.0), 1.0);
  // kappa = 0.5: 0.5 * 0.16 / 0.5 = 0.16 inside, 1 - 0.25 = 0.75 outside.
  EXPECT_FLOAT_EQ(huber(0.4f, 0.5f), 0.16f);
  EXPECT_FLOAT_EQ(huber(-1.0f, 0.5f), 0.75f);
}

// One row, n = 2 fractions, a = 3 atoms with unequal weights.
//   Z = [0.5, 2.0], tau = [0.25, 0.75], y = [1.2, -1.0, 2.3], w = [0.5, 0.3, 0.2]
// Fraction 0 (Z = 0.5, tau = 0.25):
//   j0: u = 0.7  (|u|<1) huber 0.245, y<Z no  -> |0.25-0| = 0.25: 0.5*0.25*0.245 = 0.030625
//       d/dZ = -w|k| huber'(u) = -0.5*0.25*0.7 = -0.0875
//   j1: u = -1.5 (|u|>1) huber 1.0,   y<Z yes -> |0.25-1| = 0.75: 0.3*0.75*1.0 = 0.225
//       d/dZ = -0.3*0.75*(-1) = +0.225
//   j2: u = 1.8  (|u|>1) huber 1.3,   y<Z no  -> 0.25:          0.2*0.25*1.3 = 0.065
//       d/dZ = -0.2*0.25*1 = -0.05
//   sum 0.320625, d 0.0875
// Fraction 1 (Z = 2.0, tau = 0.75):
//   j0: u = -0.8 (|u|<1) huber 0.32,  y<Z yes -> |0.75-1| = 0.25: 0.5*0.25*0.32 = 0.04
//       d/dZ = -0.5*0.25*(-0.8) = +0.1
//   j1: u = -3.0 (|u|>1) huber 2.5,   y<Z yes -> 0.25:           0.3*0.25*2.5 = 0.1875
//       d/dZ = -0.3*0.25*(-1) = +0.075
//   j2: u = 0.3  (|u|<1) huber 0.045, y<Z no  -> 0.75:           0.2*0.75*0.045 = 0.00675
//       d/dZ = -0.2*0.75*0.3 = -0.045
//   sum 0.23425, d 0.13
// L = (0.320625 + 0.23425) / (1 row * 2 fractions) = 0.2774375; dPred = [0.04375, 0.065].
const double kPred[2] = {0.5, 2.0};
const double kTau[2] = {0.25, 0.75};
const double kAtoms[3] = {1.2, -1.0, 2.3};
const double kWeights[3] = {0.5, 0.3, 0.2};
const double kLoss = 0.2774375;
const double kGrad[2] = {0.04375, 0.065};

TEST(QuantileHuberLoss, HandWorkedOneRowDouble) {
  double dPred[2] = {-99, -99};
  const double loss = quantileHuberLoss(kPred, kTau, 1, 2, kAtoms, kWeights, 3, 1.0, dPred);
  EXPECT_NEAR(loss, kLoss, 1e-12);
  EXPECT_NEAR(dPred[0], kGrad[0], 1e-12);
  EXPECT_NEAR(dPred[1], kGrad[1], 1e-12);
  // Without a gradient buffer the loss is the same.
  EXPECT_NEAR(
      quantileHuberLoss(kPred, kTau, 1, 2, kAtoms, kWeights, 3, 1.0, static_cast<double*>(nullptr)),
      kLoss, 1e-12);
}

TEST(QuantileHuberLoss, HandWorkedOneRowFloat) {
  const float pred[2] = {0.5f, 2.0f}, tau[2] = {0.25f, 0.75f};
  const float atoms[3] = {1.2f, -1.0f, 2.3f}, w[3] = {0.5f, 0.3f, 0.2f};
  float dPred[2] = {-99, -99};
  const double loss = quantileHuberLoss(pred, tau, 1, 2, atoms, w, 3, 1.0f, dPred);
  EXPECT_NEAR(loss, kLoss, 1e-6);
  EXPECT_NEAR(dPred[0], kGrad[0], 1e-6);
  EXPECT_NEAR(dPred[1], kGrad[1], 1e-6);
}

// Two rows, one fraction and one atom each: the loss is the mean over rows.
//   row 0: Z = 0, tau = 0.5, y = 0.4, w = 1: u = 0.4 huber 0.08, y<Z no -> 0.5: 0.04;
//          d/dZ = -0.5*0.4 = -0.2
//   row 1: Z = 1, tau = 0.1, y = -1,  w = 1: u = -2 huber 1.5, y<Z yes -> 0.9: 1.35;
//          d/dZ = -0.9*(-1) = 0.9
//   L = (0.04 + 1.35) / 2 = 0.695; dPred = [-0.1, 0.45].
TEST(QuantileHuberLoss, MeanOverRows) {
  const double pred[2] = {0.0, 1.0}, tau[2] = {0.5, 0.1}, atoms[2] = {0.4, -1.0}, w[2] = {1.0, 1.0};
  double dPred[2];
  EXPECT_NEAR(quantileHuberLoss(pred, tau, 2, 1, atoms, w, 1, 1.0, dPred), 0.695, 1e-12);
  EXPECT_NEAR(dPred[0], -0.1, 1e-12);
  EXPECT_NEAR(dPred[1], 0.45, 1e-12);
}

// kappa = 2, one row, one fraction, two atoms.
//   Z = 0, tau = 0.3, y = [1.5, -3], w = [0.6, 0.4]
//   j0: u = 1.5 (<2) huber 0.5*2.25/2 = 0.5625, y<Z no -> 0.3: 0.6*0.3*0.5625 = 0.10125
//       d/dZ = -0.6*0.3*(1.5/2) = -0.135
//   j1: u = -3 (>2) huber 3-1 = 2, y<Z yes -> 0.7: 0.4*0.7*2 = 0.56;  d/dZ = -0.4*0.7*(-1) = 0.28
//   L = 0.66125, dPred = 0.145.
TEST(QuantileHuberLoss, KappaTwo) {
  const double pred[1] = {0.0}, tau[1] = {0.3}, atoms[2] = {1.5, -3.0}, w[2] = {0.6, 0.4};
  double dPred[1];
  EXPECT_NEAR(quantileHuberLoss(pred, tau, 1, 1, atoms, w, 2, 2.0, dPred), 0.66125, 1e-12);
  EXPECT_NEAR(dPred[0], 0.145, 1e-12);
}

// 100 copies of the hand-worked row (this also takes the OpenMP path, rows >= 64): the loss is
// unchanged, each gradient is scaled by 1/(100 rows * 2 fractions) instead of 1/2.
TEST(QuantileHuberLoss, ManyRowsSameAsOne) {
  const int rows = 100;
  std::vector<double> pred, tau, atoms, w;
  for (int r = 0; r < rows; ++r) {
    pred.insert(pred.end(), kPred, kPred + 2);
    tau.insert(tau.end(), kTau, kTau + 2);
    atoms.insert(atoms.end(), kAtoms, kAtoms + 3);
    w.insert(w.end(), kWeights, kWeights + 3);
  }
  std::vector<double> dPred(rows * 2);
  const double loss = quantileHuberLoss(pred.data(), tau.data(), rows, 2, atoms.data(), w.data(), 3,
                                        1.0, dPred.data());
  EXPECT_NEAR(loss, kLoss, 1e-12);
  for (int r = 0; r < rows; ++r) {
    EXPECT_NEAR(dPred[2 * r], 0.0875 / 200, 1e-14);
    EXPECT_NEAR(dPred[2 * r + 1], 0.13 / 200, 1e-14);
  }
}

// The analytic gradient agrees with a central difference (away from the kinks).
TEST(QuantileHuberLoss, GradientMatchesFiniteDifference) {
  double dPred[2];
  quantileHuberLoss(kPred, kTau, 1, 2, kAtoms, kWeights, 3, 1.0, dPred);
  const double h = 1e-6;
  for (int i = 0; i < 2; ++i) {
    double p[2] = {kPred[0], kPred[1]};
    p[i] += h;
    const double up =
        quantileHuberLoss(p, kTau, 1, 2, kAtoms, kWeights, 3, 1.0, static_cast<double*>(nullptr));
    p[i] -= 2 * h;
    const double down =
        quantileHuberLoss(p, kTau, 1, 2, kAtoms, kWeights, 3, 1.0, static_cast<double*>(nullptr));
    EXPECT_NEAR((up - down) / (2 * h), dPred[i], 1e-7) << "fraction " << i;
  }
}

// Two rows, two atoms each.
//   row 0: Q = 1,  y = [0.5, 2], w = [0.25, 0.75]: 0.25*0.25 + 0.75*1 = 0.8125;
//          dQ = 2*(0.25*0.5 + 0.75*(-1)) = -1.25
//   row 1: Q = -1, y = [-1, 1],  w = [0.5, 0.5]:   0.5*0 + 0.5*4 = 2;  dQ = 2*(0 + 0.5*(-2)) = -2
//   L = (0.8125 + 2) / 2 = 1.40625; dPred = [-0.625, -1].
TEST(WeightedSquaredLoss, HandWorked) {
  const double pred[2] = {1.0, -1.0}, atoms[4] = {0.5, 2.0, -1.0, 1.0},
               w[4] = {0.25, 0.75, 0.5, 0.5};
  double dPred[2] = {-99, -99};
  EXPECT_NEAR(weightedSquaredLoss(pred, 2, atoms, w, 2, dPred), 1.40625, 1e-12);
  EXPECT_NEAR(dPred[0], -0.625, 1e-12);
  EXPECT_NEAR(dPred[1], -1.0, 1e-12);

  const float pf[2] = {1.0f, -1.0f}, af[4] = {0.5f, 2.0f, -1.0f, 1.0f},
              wf[4] = {0.25f, 0.75f, 0.5f, 0.5f};
  float df[2];
  EXPECT_NEAR(weightedSquaredLoss(pf, 2, af, wf, 2, df), 1.40625, 1e-6);
  EXPECT_NEAR(df[0], -0.625f, 1e-6);
  EXPECT_NEAR(df[1], -1.0f, 1e-6);
  EXPECT_NEAR(weightedSquaredLoss(pf, 2, af, wf, 2, static_cast<float*>(nullptr)), 1.40625, 1e-6);
}

}  // namespace
}  // namespace rl
}  // namespace e2dc

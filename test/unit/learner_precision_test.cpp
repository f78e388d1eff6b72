// The fast float path against the double-precision reference path. The float learner's speed-ups
// (vectorised LayerNorm and exp, the cosine recurrence, split products) reassociate float sums, so
// its bits differ from a double run; what must hold is that it tracks the reference: after several
// updates from one seed and one batch, its weights agree to a stated tolerance. Two threads against
// one likewise. In bfloat16 the large products take bf16 operands (8-bit mantissas) with f32
// accumulation, everything else staying f32: its deviation from the reference is measured and
// bounded here too, and each precision is bit-identical run to run for a seed and a thread count.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "e2dc/rl/learner.h"
#include "e2dc/util/threads.h"

namespace e2dc {
namespace rl {
namespace {

LearnerConfig config(Variant v) {
  LearnerConfig c;
  applyVariant(v, &c, nullptr);
  c.obsDim = 5;
  c.actDim = 2;
  c.hidden = 64;  // large enough that two threads split the products (nn::Linear)
  c.embedDim = 16;
  c.batchSize = 64;
  c.numQuantiles = 16;
  if (isDistributional(v)) {
    c.targetQuantiles = 4;
    c.targetActions = 4;
  }
  c.seed = 11;
  // Held at the temperature these bounds were measured at. From the references' alpha = 1 the
  // distributional variants drift apart faster (1.75e-5 after 10 updates, measured when the default
  // changed; 3.6e-7 here), which this test does not hide: it pins the float path at one setting.
  c.initialAlpha = 0.2;
  return c;
}

template <class T>
struct BatchData {
  std::vector<T> obs, act, rew, next, term;
  Batch<T> view;
  explicit BatchData(const LearnerConfig& c) {
    Rng rng(99);
    const int B = c.batchSize;
    for (int i = 0; i < B * c.obsDim; ++i) obs.push_back(static_cast<T>(rng.normal()));
    for (int i = 0; i < B * c.actDim; ++i) act.push_back(static_cast<T>(rng.uniform(-1, 1)));
    for (int i = 0; i < B; ++i) rew.push_back(static_cast<T>(rng.normal()));
    for (int i = 0; i < B * c.obsDim; ++i) next.push_back(static_cast<T>(rng.normal()));
    for (int i = 0; i < B; ++i) term.push_back(i % 7 == 0 ? T(1) : T(0));
    view = {B, obs.data(), act.data(), rew.data(), next.data(), term.data()};
  }
};

// Largest difference relative to the largest magnitude (at least `floor`), over the policy and
// both critics.
template <class A, class B>
double relativeDifference(const A& a, const B& b, double floor = 1e-12) {
  double diff = 0, scale = floor;
  for (size_t i = 0; i < a.data.size(); ++i) {
    diff = std::max(diff, std::fabs(double(a.data[i]) - double(b.data[i])));
    scale = std::max(scale, std::fabs(double(b.data[i])));
  }
  return diff / scale;
}

class Precision : public ::testing::TestWithParam<Variant> {};

// Rows per critic tile that split this file's 1024-row passes into four tiles.
constexpr int kQuarterTiles = 256;

// Ten updates of the float learner in precision p and of the double reference, from one seed and
// one batch: their relative weight difference (printed) and *alphaDiff, the temperatures'.
// tileRows >= 0 sets both learners' critic tiles.
double deviationFromDouble(Variant v, nn::Precision p, double* alphaDiff, double floor = 1e-12,
                           int tileRows = -1) {
  LearnerConfig c = config(v);
  c.precision = p;
  Learner<float> f(c);
  Learner<double> d(c);
  if (tileRows >= 0) {
    f.setCriticTileRows(tileRows);
    d.setCriticTileRows(tileRows);
  }
  BatchData<float> bf(c);
  BatchData<double> bd(c);
  for (int i = 0; i < 10; ++i) {
    f.update(bf.view);
    d.update(bd.view);
  }
  const double rel = relativeDifference(f.snapshot(), d.snapshot(), floor);
  *alphaDiff = std::fabs(f.alpha() - d.alpha());
  std::printf("%s vs double, %s: %.2e\n", precisionName(p).c_str(), variantName(v).c_str(), rel);
  return rel;
}

TEST_P(Precision, FloatPathTracksTheDoubleReference) {
  double alphaDiff = 0;
  const double rel = deviationFromDouble(GetParam(), nn::Precision::kFloat, &alphaDiff);
  RecordProperty("relative_difference", std::to_string(rel));
  // Measured ~5e-7. Ten Adam steps of 3e-4 move weights by ~3e-3 relative, so a changed result
  // (not just rounding) shows far above this bound.
  EXPECT_LT(rel, 1e-5) << variantName(GetParam());
  EXPECT_LT(alphaDiff, 1e-6);
}

TEST_P(Precision, TiledFloatAndBfloatPathsTrackTheDoubleReference) {
  double alphaDiff = 0;
  // The bounds of the untiled tests above and below.
  EXPECT_LT(
      deviationFromDouble(GetParam(), nn::Precision::kFloat, &alphaDiff, 1e-12, kQuarterTiles),
      1e-5);
  EXPECT_LT(alphaDiff, 1e-6);
  EXPECT_LT(
      deviationFromDouble(GetParam(), nn::Precision::kBfloat16, &alphaDiff, 1.0, kQuarterTiles),
      1e-2);
  EXPECT_LT(alphaDiff, 1e-4);
}

TEST_P(Precision, TwoThreadsTrackOne) {
  const LearnerConfig c = config(GetParam());
  Learner<float> one(c), two(c);
  BatchData<float> b(c);
  for (int i = 0; i < 10; ++i) {
    setThreads(1);
    one.update(b.view);
    setThreads(2);
    two.update(b.view);
  }
  setThreads(1);
  const double rel = relativeDifference(two.snapshot(), one.snapshot());
  std::printf("two threads vs one, %s: %.2e\n", variantName(GetParam()).c_str(), rel);
  // Measured 0 with the twin pipelines at the test's sizes, ~1.5e-8 one after the other.
  EXPECT_LT(rel, 1e-6) << variantName(GetParam());
}

// Two threads: the twin critics side by side (one-thread products each) against one after the
// other (two-thread products); both paths must update both critics the same way.
TEST_P(Precision, TwinPipelinesTrackTwinsInOrder) {
  const LearnerConfig c = config(GetParam());
  setThreads(2);
  Learner<float> sideBySide(c), inOrder(c);
  inOrder.setTwinPipelines(false);
  EXPECT_TRUE(sideBySide.twinPipelines());
  BatchData<float> b(c);
  for (int i = 0; i < 10; ++i) {
    sideBySide.update(b.view);
    inOrder.update(b.view);
  }
  setThreads(1);
  const double rel = relativeDifference(sideBySide.snapshot(), inOrder.snapshot());
  std::printf("twin pipelines vs in order, %s: %.2e\n", variantName(GetParam()).c_str(), rel);
  EXPECT_LT(rel, 1e-6) << variantName(GetParam());
}

TEST_P(Precision, BfloatPathTracksTheDoubleReference) {
  double alphaDiff = 0;
  // Relative to the largest weight but at least 1 (an absolute bound below 1): the bf16 drift is
  // of the size of Adam's steps (~1e-3 here), whatever the weights' scale, and rlkit's init makes
  // sac's largest weight 0.1 (PyTorch's default made it 0.38), which would otherwise inflate it.
  const double rel =
      deviationFromDouble(GetParam(), nn::Precision::kBfloat16, &alphaDiff, /*floor=*/1.0);
  RecordProperty("relative_difference", std::to_string(rel));
  // Measured 1.1e-3 (iqn, e2dc; their LayerNorm gains make the largest weight >= 1) and 2.1e-3
  // (sac; 1.67e-2 relative to its largest weight, 0.1). bf16 operands round to 2^-9
  // relative, about the size of ten Adam steps' movement, so this bounds the drift rather than
  // checking the step.
  EXPECT_LT(rel, 1e-2) << variantName(GetParam());
  EXPECT_LT(alphaDiff, 1e-4);
}

TEST_P(Precision, EachPrecisionIsBitIdenticalForASeedAndThreads) {
  for (nn::Precision p : {nn::Precision::kFloat, nn::Precision::kBfloat16}) {
    for (int t : {1, 2}) {
      setThreads(t);
      LearnerConfig c = config(GetParam());
      c.precision = p;
      Learner<float> a(c), b(c);
      a.setCriticTileRows(kQuarterTiles);
      b.setCriticTileRows(kQuarterTiles);
      BatchData<float> batch(c);
      for (int i = 0; i < 3; ++i) {
        a.update(batch.view);
        b.update(batch.view);
      }
      const auto sa = a.snapshot(), sb = b.snapshot();
      ASSERT_EQ(sa.data.size(), sb.data.size());
      for (size_t i = 0; i < sa.data.size(); ++i)
        ASSERT_EQ(sa.data[i], sb.data[i]) << precisionName(p) << " threads " << t << " at " << i;
    }
  }
  setThreads(1);
}

INSTANTIATE_TEST_SUITE_P(Variants, Precision,
                         ::testing::Values(Variant::kSac, Variant::kIqn, Variant::kE2dc),
                         [](const ::testing::TestParamInfo<Variant>& i) {
                           return variantName(i.param);
                         });

}  // namespace
}  // namespace rl
}  // namespace e2dc

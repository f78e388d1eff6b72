// Tests of candidate selection (candidate_selector.h): each rule's score against hand-computed
// values, the argmax and its ties, and the cvar rule's quantile count.
#include "e2dc/rl/candidate_selector.h"

#include <gtest/gtest.h>

#include <cmath>

namespace e2dc {
namespace rl {
namespace {

// Three candidates of four quantiles each:
//   c0 = [3, 3, 3, 3]: mean 3,   std 0
//   c1 = [0, 4, 0, 4]: mean 2,   std sqrt((4+4+4+4)/4) = 2 (the sample std would be 2.309)
//   c2 = [1, 2, 3, 4]: mean 2.5, std sqrt((2.25+0.25+0.25+2.25)/4) = sqrt(1.25) = 1.1180340
// With lambda = 1 the scores are 3, 4, 3.618: c1 wins although c0 has the highest mean.
const double kQ[12] = {3, 3, 3, 3, 0, 4, 0, 4, 1, 2, 3, 4};

TEST(SelectUcb, MeanStdAndArgmaxOfScore) {
  double mean[3], sd[3], score[3];
  const int chosen = selectUcb(kQ, 3, 4, 1.0, mean, sd, score);
  EXPECT_EQ(chosen, 1);
  EXPECT_DOUBLE_EQ(mean[0], 3.0);
  EXPECT_DOUBLE_EQ(mean[1], 2.0);
  EXPECT_DOUBLE_EQ(mean[2], 2.5);
  EXPECT_DOUBLE_EQ(sd[0], 0.0);
  EXPECT_DOUBLE_EQ(sd[1], 2.0);
  EXPECT_NEAR(sd[2], 1.1180339887498949, 1e-14);
  EXPECT_DOUBLE_EQ(score[0], 3.0);
  EXPECT_DOUBLE_EQ(score[1], 4.0);
  EXPECT_NEAR(score[2], 3.6180339887498949, 1e-14);
}

TEST(SelectUcb, LambdaZeroPicksHighestMean) {
  double mean[3], sd[3], score[3];
  EXPECT_EQ(selectUcb(kQ, 3, 4, 0.0, mean, sd, score), 0);
  for (int l = 0; l < 3; ++l) EXPECT_DOUBLE_EQ(score[l], mean[l]);
  // A small lambda still favours the mean (0.4: 3, 2.8, 2.947), a larger one the spread.
  EXPECT_EQ(selectUcb(kQ, 3, 4, 0.4, mean, sd, score), 0);
  EXPECT_EQ(selectUcb(kQ, 3, 4, 50.0, mean, sd, score), 1);
  // Negative lambda (risk averse) prefers the certain candidate.
  EXPECT_EQ(selectUcb(kQ, 3, 4, -1.0, mean, sd, score), 0);
}

TEST(SelectUcb, FloatAndSingleCandidate) {
  const float q[5] = {-1.f, 0.f, 1.f, 2.f, 3.f};  // mean 1, std sqrt(2)
  float mean, sd, score;
  EXPECT_EQ(selectUcb(q, 1, 5, 2.0, &mean, &sd, &score), 0);
  EXPECT_FLOAT_EQ(mean, 1.f);
  EXPECT_FLOAT_EQ(sd, std::sqrt(2.f));
  EXPECT_FLOAT_EQ(score, 1.f + 2.f * std::sqrt(2.f));
}

TEST(SelectUcb, TiesGoToTheFirst) {
  // c0 mean 1; c1 and c2 both mean 3, std 0: tie between 1 and 2 -> 1.
  const double q[6] = {1, 1, 3, 3, 3, 3};
  double mean[3], sd[3], score[3];
  EXPECT_EQ(selectUcb(q, 3, 2, 5.0, mean, sd, score), 1);
  // c0 = [2, 4] (mean 3, std 1) and c1 = [1, 5] (mean 3, std 2) tie at lambda 0 -> 0.
  const double r[4] = {2, 4, 1, 5};
  EXPECT_EQ(selectUcb(r, 2, 2, 0.0, mean, sd, score), 0);
  EXPECT_EQ(selectUcb(r, 2, 2, 0.1, mean, sd, score), 1);
  // All equal -> 0.
  const double s[6] = {7, 7, 7, 7, 7, 7};
  EXPECT_EQ(selectUcb(s, 3, 2, 1.0, mean, sd, score), 0);
}

// Three candidates of four ascending quantiles each:
//   c0 = [-10, 10, 10, 10]: mean 5, std sqrt(75) = 8.660, lowest quarter -10, lowest half 0
//   c1 = [2, 2, 2, 2]:      mean 2, std 0,                lowest quarter 2,   lowest half 2
//   c2 = [0, 4, 4, 4]:      mean 3, std sqrt(3) = 1.732,  lowest quarter 0,   lowest half 2
const double kRisky[12] = {-10, 10, 10, 10, 2, 2, 2, 2, 0, 4, 4, 4};

int choose(Selection rule, double lambda, double level, double* score) {
  double mean[3], sd[3];
  return selectCandidate(rule, kRisky, 3, 4, lambda, level, mean, sd, score);
}

TEST(SelectCandidate, EachRuleAgainstHandComputedChoices) {
  double score[3];
  EXPECT_EQ(choose(Selection::kMean, 0, 0, score), 0);
  EXPECT_DOUBLE_EQ(score[2], 3.0);
  EXPECT_EQ(choose(Selection::kUcb, 1.0, 0, score), 0);
  EXPECT_NEAR(score[0], 5 + std::sqrt(75.0), 1e-12);
  EXPECT_EQ(choose(Selection::kUcb, -1.0, 0, score), 1);  // a pessimistic lambda: 5 - 8.66 < 2
  // The risk-averse robot avoids c0's bad tail.
  EXPECT_EQ(choose(Selection::kCvar, 0, 0.25, score), 1);
  EXPECT_DOUBLE_EQ(score[0], -10.0);
  EXPECT_DOUBLE_EQ(score[1], 2.0);
  EXPECT_DOUBLE_EQ(score[2], 0.0);
  EXPECT_EQ(choose(Selection::kCvar, 0, 0.5, score), 1);  // c1 and c2 tie at 2: the first
  EXPECT_DOUBLE_EQ(score[0], 0.0);
  EXPECT_DOUBLE_EQ(score[2], 2.0);
  EXPECT_EQ(choose(Selection::kCvar, 0, 1.0, score), 0);  // level 1 is the mean
  EXPECT_DOUBLE_EQ(score[0], 5.0);
}

TEST(SelectCandidate, CvarCountRoundsUp) {
  EXPECT_EQ(cvarCount(0.25, 4), 1);
  EXPECT_EQ(cvarCount(0.3, 4), 2);
  EXPECT_EQ(cvarCount(1e-6, 64), 1);
  EXPECT_EQ(cvarCount(1.0, 64), 64);
  EXPECT_EQ(cvarCount(0.1, 10), 1);  // 0.1 * 10 is 1 up to rounding, not 2
}

// One sample has nothing to choose between: its score is the mean, as the mean rule's.
TEST(SelectCandidate, SampleScoresByTheMean) {
  double score[3], mean[3], sd[3];
  EXPECT_EQ(selectCandidate(Selection::kSample, kRisky, 3, 4, 50.0, 0.1, mean, sd, score), 0);
  for (int l = 0; l < 3; ++l) EXPECT_DOUBLE_EQ(score[l], mean[l]);
  EXPECT_NEAR(sd[0], std::sqrt(75.0), 1e-12);
}

}  // namespace
}  // namespace rl
}  // namespace e2dc

// Tests of the learner's schedule on bare counters: updates due by the update-to-data ratio after
// learning_starts, the allowance and what its slack buys, pushes, and checkpoints by count and by
// time.
#include "e2dc/train/learner_schedule.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace e2dc {
namespace train {
namespace {

LoopSettings loop(double ratio, int64_t slack = 3) {
  LoopSettings l;
  l.warmupSteps = 10;
  l.updatesPerStep = ratio;
  l.utdSlack = slack;
  l.pushEvery = 5;
  l.checkpointEveryUpdates = 0;
  l.checkpointPeriod = 0;
  return l;
}

TEST(LearnerSchedule, LearningStartsIsMaxOfWarmupAndBatchUnlessSet) {
  EXPECT_EQ(LearnerSchedule(loop(1), 4).learningStarts(), 10);
  EXPECT_EQ(LearnerSchedule(loop(1), 64).learningStarts(), 64);
  LoopSettings l = loop(1);
  l.learningStarts = 3;
  EXPECT_EQ(LearnerSchedule(l, 64).learningStarts(), 3);
}

TEST(LearnerSchedule, UpdatesAreDueByTheRatioAfterLearningStarts) {
  for (double ratio : {0.25, 0.5, 1.0, 3.0}) {
    SCOPED_TRACE(ratio);
    const LearnerSchedule s(loop(ratio), 4);
    int64_t u = 0;
    for (int64_t t = 1; t <= 200; ++t) {
      while (s.updateDue(t, t, u)) ++u;
      const int64_t want = t < 10 ? 0 : static_cast<int64_t>(std::ceil(ratio * (t - 9) - 1e-9));
      ASSERT_EQ(u, want) << "after " << t << " transitions";
    }
    EXPECT_NEAR(s.updateToData(u, 200), ratio, 0.01 * ratio + 1e-9);
  }
  const LearnerSchedule s(loop(1), 16);  // learning_starts 16: a batch must be in the buffer
  EXPECT_FALSE(s.updateDue(20, 15, 0));
  EXPECT_TRUE(s.updateDue(20, 16, 0));
  EXPECT_EQ(s.updateToData(5, 10), 0.0) << "before learning_starts";
}

TEST(LearnerSchedule, AllowanceIsLearningStartsPlusUpdatesOverRatioPlusSlack) {
  const LearnerSchedule s(loop(0.5), 4);
  EXPECT_EQ(s.allowedTransitions(0), 13u);
  EXPECT_EQ(s.allowedTransitions(7), 10u + 14u + 3u);
  EXPECT_EQ(LearnerSchedule(loop(0), 4).allowedTransitions(1000),
            std::numeric_limits<uint64_t>::max());
}

// Agents that stop at the allowance while the learner is behind hold exactly utd_slack
// transitions more than the updates done cover, whatever the ratio; the learner then owes the
// updates those transitions are due, and once it has made them the agents may go on.
TEST(LearnerSchedule, TheSlackIsHowFarTheAgentsRunAheadOfTheLearner) {
  for (double ratio : {0.5, 1.0, 2.0}) {
    for (int64_t slack : {1, 3, 8}) {
      SCOPED_TRACE(testing::Message() << "ratio " << ratio << ", slack " << slack);
      const LearnerSchedule s(loop(ratio, slack), 4);
      int64_t t = 0, u = 0;
      // A learner that updates only every third arrival falls behind; the agents stop at the
      // allowance.
      for (int round = 0; round < 300; ++round) {
        if (static_cast<uint64_t>(t) < s.allowedTransitions(u)) ++t;
        if (round % 3 == 0 && s.updateDue(t, t, u)) ++u;
      }
      ASSERT_EQ(static_cast<uint64_t>(t), s.allowedTransitions(u)) << "the agents were held";
      const int64_t covered = s.learningStarts() + static_cast<int64_t>(std::floor(u / ratio));
      EXPECT_EQ(t - covered, slack) << "transitions beyond what the updates cover";
      // The learner is then short of its ratio by the slack's worth of updates, no more.
      int64_t owed = 0;
      while (s.updateDue(t, t, u + owed)) ++owed;
      EXPECT_GE(owed, static_cast<int64_t>(std::floor(ratio * slack)));
      EXPECT_LE(owed, static_cast<int64_t>(std::ceil(ratio * (slack + 1))));
      EXPECT_GT(s.allowedTransitions(u + owed), static_cast<uint64_t>(t)) << "caught up: go on";
    }
  }
}

TEST(LearnerSchedule, PushesEveryPushEveryUpdatesAndAtOnceAfterAResume) {
  LearnerSchedule s(loop(1), 4);
  EXPECT_FALSE(s.pushDue(4));
  EXPECT_TRUE(s.pushDue(5));
  s.markPushed(5);
  EXPECT_EQ(s.lastPushUpdates(), 5);
  EXPECT_FALSE(s.pushDue(9));
  EXPECT_TRUE(s.pushDue(10));
  s.resumedAt(400);
  EXPECT_EQ(s.lastPushUpdates(), -1);
  EXPECT_TRUE(s.pushDue(400));
  s.markPushed(400);
  EXPECT_FALSE(s.pushDue(401));
}

TEST(LearnerSchedule, CheckpointsByCount) {
  LoopSettings l = loop(1);
  l.checkpointEveryUpdates = 7;
  LearnerSchedule s(l, 4);
  EXPECT_FALSE(s.checkpointDue(0, 1e9)) << "nothing to save";
  EXPECT_FALSE(s.checkpointDue(6, 0));
  EXPECT_TRUE(s.checkpointDue(7, 0));
  s.markCheckpoint(7, 0);
  EXPECT_FALSE(s.checkpointDue(13, 0));
  EXPECT_TRUE(s.checkpointDue(14, 0));
}

TEST(LearnerSchedule, CheckpointsByTimeFromTheClockAndAfterEachAttempt) {
  LoopSettings l = loop(1);
  l.checkpointPeriod = 100;
  l.checkpointFirst = 0;  // every wait a full period
  LearnerSchedule s(l, 4);
  EXPECT_FALSE(s.checkpointDue(50, 1e9)) << "the clock has not started";
  s.startClock(10);
  EXPECT_FALSE(s.checkpointDue(50, 109));
  EXPECT_TRUE(s.checkpointDue(50, 110));
  EXPECT_FALSE(s.checkpointDue(0, 110)) << "no update to save";
  s.markCheckpoint(50, 110);  // written or failed: the next one 100 s on
  EXPECT_FALSE(s.checkpointDue(60, 209));
  EXPECT_TRUE(s.checkpointDue(60, 210));
  EXPECT_FALSE(s.checkpointDue(50, 500)) << "no update since the last one";
  l.checkpointPeriod = 0;
  LearnerSchedule off(l, 4);
  off.startClock(0);
  EXPECT_FALSE(off.checkpointDue(50, 1e9));
}

TEST(LearnerSchedule, TheFirstCheckpointByTimeComesCheckpointFirstAfterTheClock) {
  LoopSettings l = loop(1);
  l.checkpointPeriod = 100;
  l.checkpointFirst = 10;
  LearnerSchedule s(l, 4);
  s.startClock(5);
  EXPECT_FALSE(s.checkpointDue(50, 14.9));
  EXPECT_TRUE(s.checkpointDue(50, 15));
  EXPECT_FALSE(s.checkpointDue(0, 15)) << "no update to save";
  s.markCheckpoint(50, 15);  // after the first attempt, a full period
  EXPECT_FALSE(s.checkpointDue(60, 25));
  EXPECT_FALSE(s.checkpointDue(60, 114.9));
  EXPECT_TRUE(s.checkpointDue(60, 115));
  l.checkpointFirst = 500;  // longer than the period: the period
  LearnerSchedule late(l, 4);
  late.startClock(0);
  EXPECT_FALSE(late.checkpointDue(50, 99));
  EXPECT_TRUE(late.checkpointDue(50, 100));
}

TEST(LearnerSchedule, AResumeCountsAsTheLastCheckpoint) {
  LoopSettings l = loop(1);
  l.checkpointEveryUpdates = 10;
  LearnerSchedule s(l, 4);
  s.resumedAt(400);
  EXPECT_FALSE(s.checkpointDue(405, 0));
  EXPECT_TRUE(s.checkpointDue(410, 0));
}

}  // namespace
}  // namespace train
}  // namespace e2dc

// Tests of the nodes' health without ROS: each OK / WARN / ERROR threshold of train/health.h, the
// trackers as time passes (a stalled learner goes WARN, then ERROR; a learner that only waited for
// data is not stalled), and the documented keys of every report.
#include "e2dc/train/health.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace e2dc {
namespace train {
namespace {

// A learner that has started: 1000 transitions after learning_starts 100, ratio 1, on schedule.
LoopStats training() {
  LoopStats s;
  s.learningStarts = 100;
  s.transitions = 1100;
  s.updates = 1001;
  s.updateToDataTarget = 1.0;
  s.updateToData = 1.0;
  s.replaySize = 1100;
  s.replayCapacity = 10000;
  return s;
}

LearnerHealthInput learner(const LoopStats& s = training()) {
  LearnerHealthInput in;
  in.stats = s;
  in.agents = 1;
  in.utdSlack = 10;
  in.period = 1.0;
  in.updateRate = 500;
  return in;
}

bool mentions(const Health& h, const std::string& text) {
  return h.message.find(text) != std::string::npos;
}

std::vector<std::string> keysOf(const Health& h) {
  std::vector<std::string> keys;
  for (const auto& kv : h.values) keys.push_back(kv.first);
  return keys;
}

TEST(LearnerHealth, OkWhileTrainingOnSchedule) {
  const Health h = learnerHealth(learner(), HealthSettings());
  EXPECT_EQ(h.level, HealthLevel::kOk) << h.message;
  EXPECT_TRUE(mentions(h, "training")) << h.message;
  EXPECT_EQ(h.value("replay_fill"), "0.1100");
  EXPECT_EQ(h.value("updates"), "1001");
}

TEST(LearnerHealth, StallThresholds) {
  HealthSettings t;  // WARN at 10 s, ERROR at 60 s
  LearnerHealthInput in = learner();
  in.updateDue = true;
  in.stalledFor = 9.9;
  EXPECT_EQ(learnerHealth(in, t).level, HealthLevel::kOk);
  in.stalledFor = 10;
  Health h = learnerHealth(in, t);
  EXPECT_EQ(h.level, HealthLevel::kWarn);
  EXPECT_TRUE(mentions(h, "stalled: no update for 10.0 s while updates are due")) << h.message;
  in.stalledFor = 60;
  h = learnerHealth(in, t);
  EXPECT_EQ(h.level, HealthLevel::kError);
  EXPECT_TRUE(mentions(h, "stalled")) << h.message;
  t.stallError = 0;  // off: stays WARN
  EXPECT_EQ(learnerHealth(in, t).level, HealthLevel::kWarn);
  t.stallWarn = 0;
  EXPECT_EQ(learnerHealth(in, t).level, HealthLevel::kOk);
}

TEST(LearnerHealth, UpdateToDataBelowTargetBeyondTheSlack) {
  const HealthSettings t;  // 10%
  LoopStats s = training();
  s.updates = 880;  // 0.879 of 1.0, 121 updates behind (the throttle explains 12)
  s.updateToData = 880.0 / 1001;
  Health h = learnerHealth(learner(s), t);
  EXPECT_EQ(h.level, HealthLevel::kWarn);
  EXPECT_TRUE(mentions(h, "update-to-data 0.879 is more than 10% below its target 1 (121 updates"))
      << h.message;
  s.updates = 911;  // 0.91: within 10%
  s.updateToData = 911.0 / 1001;
  EXPECT_EQ(learnerHealth(learner(s), t).level, HealthLevel::kOk);
  // Right after learning starts the throttle's slack is most of the ratio: no warning.
  s.transitions = 105;
  s.updates = 1;
  s.updateToData = 1.0 / 6;
  EXPECT_EQ(learnerHealth(learner(s), t).level, HealthLevel::kOk);
  // The throttle's bound: utd_slack per agent, the transition that made an update due, and the
  // update under way.
  s.transitions = 111;
  s.updates = 0;
  s.updateToData = 0;
  EXPECT_EQ(learnerHealth(learner(s), t).level, HealthLevel::kOk) << "12 behind";
  s.transitions = 112;
  EXPECT_EQ(learnerHealth(learner(s), t).level, HealthLevel::kWarn) << "13 behind";
  // ... and ten agents' worth of slack is only tolerated with ten agents.
  s.transitions = 200;
  s.updates = 20;
  s.updateToData = 20.0 / 101;
  LearnerHealthInput in = learner(s);
  EXPECT_EQ(learnerHealth(in, t).level, HealthLevel::kWarn);
  in.agents = 10;
  EXPECT_EQ(learnerHealth(in, t).level, HealthLevel::kOk);
  // Before learning starts there is no ratio to hold.
  s.learningStarts = 1000;
  s.transitions = 500;
  s.updates = 0;
  s.updateToData = 0;
  h = learnerHealth(learner(s), t);
  EXPECT_EQ(h.level, HealthLevel::kOk);
  EXPECT_TRUE(mentions(h, "filling the replay buffer: 500 of 1000")) << h.message;
}

TEST(LearnerHealth, RefusalsInTheLastPeriodWarn) {
  LearnerHealthInput in = learner();
  in.stats.refused = 5;  // old refusals are history
  EXPECT_EQ(learnerHealth(in, HealthSettings()).level, HealthLevel::kOk);
  in.refusedInPeriod = 2;
  const Health h = learnerHealth(in, HealthSettings());
  EXPECT_EQ(h.level, HealthLevel::kWarn);
  EXPECT_TRUE(mentions(h, "2 transition(s) refused in the last 1.0 s")) << h.message;
}

TEST(LearnerHealth, SeveralProblemsKeepTheWorstLevelAndEveryReason) {
  LearnerHealthInput in = learner();
  in.updateDue = true;
  in.stalledFor = 61;
  in.refusedInPeriod = 1;
  const Health h = learnerHealth(in, HealthSettings());
  EXPECT_EQ(h.level, HealthLevel::kError);
  EXPECT_TRUE(mentions(h, "stalled")) << h.message;
  EXPECT_TRUE(mentions(h, "; 1 transition(s) refused")) << h.message;
}

TEST(LearnerHealth, ReportsTheDocumentedKeys) {
  const std::vector<std::string> keys = {
      "updates",           "update_rate",      "transitions",
      "transition_rate",   "update_to_data",   "update_to_data_target",
      "learning_starts",   "replay_size",      "replay_capacity",
      "replay_fill",       "refused",          "refused_last_period",
      "update_due",        "stalled_for",      "since_update",
      "since_weight_push", "since_checkpoint", "agents"};
  const Health h = learnerHealth(learner(), HealthSettings());
  EXPECT_EQ(keysOf(h), keys);
  EXPECT_EQ(h.value("since_checkpoint"), "off (no checkpoint)");
  EXPECT_EQ(h.value("since_update"), "never");
}

// The tracker as time passes: updates due, none done.
TEST(LearnerHealthTracker, AStalledLearnerGoesWarnThenError) {
  const HealthSettings t;
  LearnerHealthTracker tr;
  LoopStats s = training();
  tr.observe(s, true, 0, 1, 10, false, 100.0);
  s.updates += 1;
  tr.observe(s, true, 0, 1, 10, false, 100.5);  // an update at 100.5, then the loop hangs
  LearnerHealthInput in = tr.report(105.0);
  EXPECT_NEAR(in.stalledFor, 4.5, 1e-9);
  EXPECT_NEAR(in.sinceUpdate, 4.5, 1e-9);
  EXPECT_EQ(learnerHealth(in, t).level, HealthLevel::kOk);
  in = tr.report(111.0);
  EXPECT_EQ(learnerHealth(in, t).level, HealthLevel::kWarn) << learnerHealth(in, t).message;
  EXPECT_EQ(learnerHealth(tr.report(150.0), t).level, HealthLevel::kWarn);
  in = tr.report(161.0);
  EXPECT_EQ(learnerHealth(in, t).level, HealthLevel::kError);
  EXPECT_EQ(in.updateRate, 0.0);
  // The loop comes back and updates: OK again.
  s.updates += 1;
  tr.observe(s, true, 0, 1, 10, false, 161.5);
  in = tr.report(162.0);
  EXPECT_EQ(learnerHealth(in, t).level, HealthLevel::kOk);
  EXPECT_NEAR(in.stalledFor, 0.5, 1e-9);
  EXPECT_NEAR(in.updateRate, 1.0, 1e-9);
}

// Waiting for transitions is not a stall, and the stall clock starts when updates become due.
TEST(LearnerHealthTracker, TheStallClockStartsWhenUpdatesBecomeDue) {
  const HealthSettings t;
  LearnerHealthTracker tr;
  LoopStats s = training();
  tr.observe(s, false, 0, 1, 10, false, 0.0);
  EXPECT_EQ(learnerHealth(tr.report(3600.0), t).level, HealthLevel::kOk) << "an idle hour";
  s.transitions += 1;
  tr.observe(s, true, 0, 1, 10, false, 3600.0);  // a transition makes an update due
  LearnerHealthInput in = tr.report(3605.0);
  EXPECT_NEAR(in.stalledFor, 5.0, 1e-9);
  EXPECT_EQ(learnerHealth(in, t).level, HealthLevel::kOk);
  EXPECT_EQ(learnerHealth(tr.report(3611.0), t).level, HealthLevel::kWarn);
  tr.observe(s, false, 0, 1, 10, false, 3612.0);
  in = tr.report(3613.0);
  EXPECT_EQ(in.stalledFor, 0.0);
  EXPECT_FALSE(in.updateDue);
}

TEST(LearnerHealthTracker, RatesRefusalsPushesAndCheckpointsPerPeriod) {
  LearnerHealthTracker tr;
  LoopStats s = training();
  s.refused = 3;  // before this run's first look: not news
  s.checkpointUpdates = 1000;
  tr.observe(s, false, 1000, 2, 10, true, 10.0);
  LearnerHealthInput in = tr.report(11.0);
  EXPECT_EQ(in.refusedInPeriod, 0);
  EXPECT_LT(in.sincePush, 0);
  EXPECT_LT(in.sinceCheckpoint, 0);
  EXPECT_EQ(learnerHealth(in, HealthSettings()).value("since_checkpoint"), "never");
  s.updates += 200;
  s.transitions += 100;
  s.refused += 2;
  s.checkpointUpdates = s.updates;
  tr.observe(s, false, 1100, 2, 10, true, 11.5);
  in = tr.report(13.0);
  EXPECT_NEAR(in.period, 2.0, 1e-9);
  EXPECT_NEAR(in.updateRate, 100.0, 1e-9);
  EXPECT_NEAR(in.transitionRate, 50.0, 1e-9);
  EXPECT_EQ(in.refusedInPeriod, 2);
  EXPECT_NEAR(in.sincePush, 1.5, 1e-9);
  EXPECT_NEAR(in.sinceCheckpoint, 1.5, 1e-9);
  EXPECT_EQ(in.agents, 2);
  EXPECT_EQ(learnerHealth(in, HealthSettings()).level, HealthLevel::kWarn);
  in = tr.report(14.0);
  EXPECT_EQ(in.refusedInPeriod, 0) << "refusals count once, in their period";
  EXPECT_EQ(learnerHealth(in, HealthSettings()).level, HealthLevel::kOk);
}

// ---- the agent

AgentState acting() {
  AgentState s;
  s.throttled = true;
  s.rule = "ucb";
  s.policyVersion = 7;
  return s;
}

TEST(AgentHealth, HeldByTheThrottleLongerThanTheThresholdWarns) {
  const HealthSettings t;  // 10 s
  AgentHealthTracker tr;
  tr.start(7, 0.0);
  tr.onTry(true, 0.002, false, 0.5);
  tr.onObservation(1.0);
  tr.onTry(false, 0, true, 1.0);  // held from 1.0
  tr.onTry(false, 0, true, 1.1);
  AgentHealthInput in = tr.report(acting(), 5.0);
  EXPECT_TRUE(in.held);
  EXPECT_NEAR(in.heldFor, 4.0, 1e-9);
  Health h = agentHealth(in, t);
  EXPECT_EQ(h.level, HealthLevel::kOk);
  EXPECT_EQ(h.value("throttle"), "held");
  h = agentHealth(tr.report(acting(), 11.0), t);
  EXPECT_EQ(h.level, HealthLevel::kWarn);
  EXPECT_TRUE(mentions(h, "held by the throttle for 10.0 s")) << h.message;
  tr.onObservation(11.5);
  tr.onTry(true, 0.002, false, 11.5);  // released
  h = agentHealth(tr.report(acting(), 12.0), t);
  EXPECT_EQ(h.level, HealthLevel::kOk);
  EXPECT_EQ(h.value("throttle"), "acting");
  EXPECT_EQ(h.value("held_for"), "0.0");
  // Waiting for the simulator (nothing pending) is not being held.
  tr.onTry(false, 0, false, 12.5);
  EXPECT_FALSE(tr.report(acting(), 30.0).held);
}

TEST(AgentHealth, OldPolicyWarnsInTrainModeAfterWarmupOnly) {
  HealthSettings t;
  t.policyAgeWarn = 60;
  t.observationWarn = 0;  // the simulator's silence is another test's
  AgentHealthTracker tr;
  tr.start(7, 0.0);
  AgentState s = acting();
  EXPECT_EQ(agentHealth(tr.report(s, 59.0), t).level, HealthLevel::kOk);
  Health h = agentHealth(tr.report(s, 61.0), t);
  EXPECT_EQ(h.level, HealthLevel::kWarn);
  EXPECT_TRUE(mentions(h, "policy version 7 unchanged for 61 s")) << h.message;
  s.warmup = true;
  EXPECT_EQ(agentHealth(tr.report(s, 62.0), t).level, HealthLevel::kOk) << "warm-up";
  s.warmup = false;
  s.eval = true;
  EXPECT_EQ(agentHealth(tr.report(s, 63.0), t).level, HealthLevel::kOk) << "eval";
  s.eval = false;
  s.policyVersion = 8;  // new weights: the age restarts
  AgentHealthInput in = tr.report(s, 64.0);
  EXPECT_EQ(in.policyAge, 0.0);
  EXPECT_EQ(agentHealth(in, t).level, HealthLevel::kOk);
  // A push seen between reports (onSetWeights) dates the age from then.
  tr.noteVersion(9, 70.0);
  s.policyVersion = 9;
  EXPECT_NEAR(tr.report(s, 75.0).policyAge, 5.0, 1e-9);
}

TEST(AgentHealth, DecisionRateAndLatencyPerPeriodAndTheDocumentedKeys) {
  AgentHealthTracker tr;
  tr.start(0, 0.0);
  tr.onTry(true, 0.001, false, 0.2);
  tr.onTry(true, 0.003, false, 0.4);
  AgentHealthInput in = tr.report(acting(), 2.0);
  EXPECT_NEAR(in.decisionRate, 1.0, 1e-9);
  EXPECT_NEAR(in.latencyMean, 0.002, 1e-12);
  EXPECT_NEAR(in.latencyMax, 0.003, 1e-12);
  const Health h = agentHealth(in, HealthSettings());
  const std::vector<std::string> keys = {"mode",
                                         "rule",
                                         "warmup",
                                         "decisions",
                                         "decision_rate",
                                         "decision_latency_ms",
                                         "decision_latency_max_ms",
                                         "policy_version",
                                         "policy_age",
                                         "throttle",
                                         "held_for",
                                         "transitions_published",
                                         "since_observation"};
  EXPECT_EQ(keysOf(h), keys);
  EXPECT_EQ(h.value("decision_latency_ms"), "2.000");
  in = tr.report(acting(), 3.0);
  EXPECT_LT(in.latencyMean, 0) << "no decision in this period";
  EXPECT_EQ(agentHealth(in, HealthSettings()).value("decision_latency_ms"), "none");
}

TEST(AgentHealth, NoObservationForLongWarnsCountedFromTheStartOfARestartedAgent) {
  HealthSettings t;
  t.observationWarn = 10;
  t.policyAgeWarn = 0;
  AgentHealthTracker tr;
  tr.start(7, 100.0);  // a restarted agent: weights pulled, its simulator gone
  Health h = agentHealth(tr.report(acting(), 109.0), t);
  EXPECT_EQ(h.level, HealthLevel::kOk) << h.message;
  EXPECT_EQ(h.value("since_observation"), "9.0");
  h = agentHealth(tr.report(acting(), 110.5), t);
  EXPECT_EQ(h.level, HealthLevel::kWarn);
  EXPECT_NE(h.message.find("no observation for 10.5 s (is the simulator running?)"),
            std::string::npos)
      << h.message;
  tr.onObservation(111.0);  // the simulator is back
  h = agentHealth(tr.report(acting(), 112.0), t);
  EXPECT_EQ(h.level, HealthLevel::kOk) << h.message;
  EXPECT_EQ(h.value("since_observation"), "1.0");
  h = agentHealth(tr.report(acting(), 125.0), t);
  EXPECT_EQ(h.level, HealthLevel::kWarn) << "gone again";
  t.observationWarn = 0;
  EXPECT_EQ(agentHealth(tr.report(acting(), 200.0), t).level, HealthLevel::kOk) << "off";
}

// ---- the simulator

TEST(SimHealth, ADivergenceInTheLastPeriodWarns) {
  SimHealthTracker tr;
  tr.start(0.0);
  for (int i = 0; i < 10; ++i) tr.onStep(false, "", false, 0.1 * i);
  Health h = simHealth(tr.report(true, 1.0));
  EXPECT_EQ(h.level, HealthLevel::kOk);
  EXPECT_EQ(h.value("step_rate"), "10.0");
  tr.onStep(true, "qacc is NaN", true, 1.5);
  h = simHealth(tr.report(true, 2.0));
  EXPECT_EQ(h.level, HealthLevel::kWarn);
  EXPECT_TRUE(mentions(h, "1 divergence(s) in the last 1.0 s: qacc is NaN")) << h.message;
  EXPECT_EQ(h.value("episodes"), "1");
  h = simHealth(tr.report(true, 3.0));
  EXPECT_EQ(h.level, HealthLevel::kOk) << "only the last period counts";
  EXPECT_EQ(h.value("divergences"), "1");
  EXPECT_EQ(h.value("last_divergence"), "qacc is NaN");
  EXPECT_TRUE(mentions(h, "waiting for an action")) << h.message;
  const std::vector<std::string> keys = {"mode",
                                         "steps",
                                         "step_rate",
                                         "episodes",
                                         "divergences",
                                         "divergences_last_period",
                                         "last_divergence",
                                         "since_step"};
  EXPECT_EQ(keysOf(h), keys);
}

}  // namespace
}  // namespace train
}  // namespace e2dc

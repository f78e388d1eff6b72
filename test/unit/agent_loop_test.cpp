// Tests of the acting side without ROS: warm-up (with and without publishing, and not redone
// once the learner has started), the throttle, transitions from consecutive observations, resent
// observations, what a decision says about how it chose, and switching train / eval acting.
#include "e2dc/train/agent_loop.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "e2dc/rl/checkpoint.h"
#include "e2dc/rl/weights_file.h"
#include "e2dc/train/agent_registry.h"

namespace e2dc {
namespace train {
namespace {

Settings small(const std::vector<std::pair<std::string, std::string>>& extra = {}) {
  std::vector<std::pair<std::string, std::string>> kv = {
      {"variant", "e2dc"},   {"task", "cartpole"},       {"hidden", "8"},
      {"embed_dim", "4"},    {"summary_quantiles", "4"}, {"ucb_candidates", "3"},
      {"warmup_steps", "5"}, {"ucb_lambda", "1"}};
  kv.insert(kv.end(), extra.begin(), extra.end());
  Settings s;
  std::string error;
  EXPECT_TRUE(settingsFrom(kv, kAgentNode, &s, &error)) << error;
  return s;
}

struct Sim {
  uint64_t episode = 0;
  uint32_t step = 0;
  std::vector<float> obs{0.f, 0.1f, 0.f, -0.1f}, applied;
  ObservationView next(double reward = 1.0, bool terminal = false) {
    ObservationView o;
    o.episode = episode;
    o.step = step++;
    obs[0] += 0.01f;
    o.obs = obs.data();
    o.obsSize = obs.size();
    o.applied = applied.data();
    o.appliedSize = applied.size();
    o.reward = reward;
    o.terminal = terminal;
    return o;
  }
};

// Steps the agent through n observations, acting whenever it may; returns the actions' random
// flags.
std::vector<bool> run(AgentLoop* a, Sim* sim, int n, bool listening = true) {
  std::vector<bool> random;
  for (int i = 0; i < n; ++i) {
    std::string error;
    const ObservationResult r = a->onObservation(sim->next(), &error);
    EXPECT_FALSE(r.refused) << error;
    if (const ActionRecord* act = a->act(listening)) random.push_back(act->random);
  }
  return random;
}

// Warm-up counts decisions, not published transitions: an agent with publish_transitions: false
// in train mode leaves it too.
TEST(AgentLoop, WarmupEndsWithoutPublishing) {
  AgentLoop a(small({{"publish_transitions", "false"}, {"throttle", "false"}}));
  Sim sim;
  const std::vector<bool> r = run(&a, &sim, 9);
  ASSERT_EQ(r.size(), 9u);
  for (int i = 0; i < 9; ++i) EXPECT_EQ(r[i], i < 5) << i;
  EXPECT_EQ(a.published(), 0);
}

TEST(AgentLoop, NoWarmupOnceTheLearnerHasStarted) {
  AgentLoop a(small({{"throttle", "false"}}));
  LearnerProgress p;
  p.updates = 1000;  // a restarted agent joining a running learner
  a.onProgress(p);
  EXPECT_FALSE(a.inWarmup());
  Sim sim;
  const std::vector<bool> r = run(&a, &sim, 3);
  ASSERT_EQ(r.size(), 3u) << "the agent did not act on every observation";
  for (size_t i = 0; i < r.size(); ++i) EXPECT_FALSE(r[i]) << "decision " << i << " was random";
  EXPECT_EQ(a.decisions(), 3);
  // The same agent before the learner has started does its warm-up: the flag is the learner's.
  AgentLoop fresh(small({{"throttle", "false"}}));
  Sim other;
  const std::vector<bool> w = run(&fresh, &other, 3);
  ASSERT_EQ(w.size(), 3u);
  for (size_t i = 0; i < w.size(); ++i) EXPECT_TRUE(w[i]) << "decision " << i;
}

TEST(AgentLoop, EvalModeHasNoWarmupAndActsDeterministically) {
  AgentLoop a(small({{"agent_mode", "eval"}}));
  EXPECT_FALSE(a.throttled());
  EXPECT_FALSE(a.publishesTransitions());
  Sim sim;
  a.onObservation(sim.next(), nullptr);
  const ActionRecord* act = a.act(false);
  ASSERT_TRUE(act);
  EXPECT_FALSE(act->random);
  EXPECT_EQ(act->decision->rule, rl::Rule::kDeterministic);
  EXPECT_EQ(act->decision->candidates, 1);
}

TEST(AgentLoop, EvalCandidatesPickByTheSelectionRule) {
  AgentLoop a(small({{"agent_mode", "eval"},
                     {"eval_candidates", "true"},
                     {"selection", "cvar"},
                     {"risk_level", "0.5"}}));
  Sim sim;
  a.onObservation(sim.next(), nullptr);
  const ActionRecord* act = a.act(false);
  ASSERT_TRUE(act);
  EXPECT_EQ(act->decision->rule, rl::Rule::kCvar);
  EXPECT_EQ(act->decision->candidates, 3);
  EXPECT_EQ(act->decision->riskLevel, 0.5);
  EXPECT_EQ(act->decision->lambda, 0.0);
}

// A one-sample decision scores nothing: its summary says lambda 0, whatever ucb_lambda is set to.
TEST(AgentLoop, OneSampleDecisionsSayLambdaZero) {
  AgentLoop a(small({{"selection", "sample"}, {"throttle", "false"}, {"warmup_steps", "0"}}));
  Sim sim;
  a.onObservation(sim.next(), nullptr);
  const ActionRecord* act = a.act(true);
  ASSERT_TRUE(act);
  EXPECT_EQ(act->decision->rule, rl::Rule::kSample);
  EXPECT_EQ(act->decision->lambda, 0.0);
  EXPECT_EQ(act->decision->candidates, 1);
}

TEST(AgentLoop, ThrottleHoldsUntilTheLearnerAllows) {
  AgentLoop a(small());
  Sim sim;
  a.onObservation(sim.next(), nullptr);
  EXPECT_FALSE(a.act(true)) << "no word from the learner yet";
  LearnerProgress p;
  p.transitions = 0;
  p.allowed = 2;
  a.onProgress(p);
  EXPECT_FALSE(a.act(false)) << "the learner's subscription is not connected";
  ASSERT_TRUE(a.act(true));
  // Two transitions in flight (published, not yet acknowledged) use up the allowance of 2.
  a.onObservation(sim.next(), nullptr);
  ASSERT_TRUE(a.act(true));
  a.onObservation(sim.next(), nullptr);
  p.listed = true;
  p.lastSeq = 0;
  a.onProgress(p);
  EXPECT_FALSE(a.act(true));
  p.lastSeq = 2;
  p.transitions = 2;
  p.allowed = 3;
  a.onProgress(p);
  EXPECT_TRUE(a.act(true));
}

// A learner that has seen higher seqs of this agent's name (a replayed bag of an earlier run, or
// this agent before a restart) acknowledges none of the agent's transitions until their seq passes
// its record. The agent therefore counts on from that record, so that its transitions in flight
// count and the throttle holds it while the learner is busy.
TEST(AgentLoop, CountsOnFromTheLearnersRecordOfItsName) {
  AgentLoop a(small());
  Sim sim;
  a.onObservation(sim.next(), nullptr);
  LearnerProgress p;
  p.listed = true;
  p.lastSeq = 1000;
  p.transitions = 1000;
  p.allowed = 1002;
  a.onProgress(p);
  ASSERT_TRUE(a.act(true));
  ASSERT_TRUE(a.onObservation(sim.next(), nullptr).transition);
  EXPECT_EQ(a.transition().seq, 1001u);
  ASSERT_TRUE(a.act(true)) << "one in flight: 1000 + 1 < 1002";
  ASSERT_TRUE(a.onObservation(sim.next(), nullptr).transition);
  EXPECT_EQ(a.transition().seq, 1002u);
  EXPECT_FALSE(a.act(true)) << "two in flight use up the allowance";
  // Old seqs of our name (a bag of this run replayed) change nothing.
  p.lastSeq = 1001;
  p.transitions = 1500;
  p.allowed = 1502;
  a.onProgress(p);
  EXPECT_EQ(a.published(), 1002);
  EXPECT_TRUE(a.act(true)) << "1500 + 1 in flight < 1502";
  ASSERT_TRUE(a.onObservation(sim.next(), nullptr).transition);
  EXPECT_EQ(a.transition().seq, 1003u);
  EXPECT_FALSE(a.act(true)) << "1500 + 2 in flight";
}

TEST(AgentLoop, TransitionsPairConsecutiveObservations) {
  AgentLoop a(small({{"throttle", "false"}}));
  Sim sim;
  const ObservationResult first = a.onObservation(sim.next(), nullptr);
  EXPECT_FALSE(first.transition);
  const std::vector<float> s0 = sim.obs;
  const ActionRecord* act = a.act(true);
  ASSERT_TRUE(act);
  const std::vector<float> a0 = act->action;
  const ObservationResult second = a.onObservation(sim.next(2.5), nullptr);
  ASSERT_TRUE(second.transition);
  const TransitionRecord& t = a.transition();
  EXPECT_EQ(t.seq, 1u);
  EXPECT_EQ(t.obs, s0);
  EXPECT_EQ(t.nextObs, sim.obs);
  EXPECT_EQ(t.action, a0);
  EXPECT_EQ(t.reward, 2.5f);
  EXPECT_EQ(t.step, 1u);
  // The simulator's applied action wins over ours (realtime mode).
  a.act(true);
  sim.applied = {0.25f};
  const ObservationResult third = a.onObservation(sim.next(1.0, /*terminal=*/true), nullptr);
  ASSERT_TRUE(third.transition);
  EXPECT_EQ(a.transition().action, std::vector<float>({0.25f}));
  EXPECT_TRUE(third.episodeEnded);
  EXPECT_DOUBLE_EQ(third.episodeReturn, 3.5);
  EXPECT_FALSE(a.act(true)) << "the episode's last observation needs no action";
}

TEST(AgentLoop, ResentObservationsAreRecognisedAndBadOnesRefused) {
  AgentLoop a(small({{"throttle", "false"}}));
  Sim sim;
  ObservationView o = sim.next();
  a.onObservation(o, nullptr);
  EXPECT_EQ(a.lastAction(), nullptr);
  ASSERT_TRUE(a.act(true));
  EXPECT_TRUE(a.onObservation(o, nullptr).resent);
  EXPECT_NE(a.lastAction(), nullptr);
  std::string error;
  ObservationView bad = sim.next();
  bad.obsSize = 3;
  EXPECT_TRUE(a.onObservation(bad, &error).refused);
  EXPECT_NE(error.find("observation"), std::string::npos) << error;
  ObservationView nan = sim.next(std::nan(""));
  EXPECT_TRUE(a.onObservation(nan, &error).refused);
  EXPECT_NE(error.find("reward"), std::string::npos) << error;
}

// dynamic_reconfigure's agent_mode: eval between two decisions drops the throttle and the
// transitions and acts deterministically; train brings back what the settings say.
TEST(AgentLoop, SetModeSwitchesActingThrottleAndTransitions) {
  AgentLoop a(small({{"warmup_steps", "0"}}));
  ASSERT_TRUE(a.throttled());
  ASSERT_TRUE(a.publishesTransitions());
  Sim sim;
  a.onObservation(sim.next(), nullptr);
  EXPECT_FALSE(a.act(true)) << "train: held until the learner speaks";
  EXPECT_TRUE(a.pending());
  a.setMode(AgentMode::kEval);
  EXPECT_EQ(a.mode(), AgentMode::kEval);
  EXPECT_FALSE(a.throttled());
  EXPECT_FALSE(a.publishesTransitions());
  const ActionRecord* act = a.act(false);
  ASSERT_TRUE(act) << "eval is not throttled: the held observation is answered";
  EXPECT_FALSE(a.pending());
  EXPECT_EQ(act->decision->rule, rl::Rule::kDeterministic);
  EXPECT_EQ(a.nextRule(), rl::Rule::kDeterministic);
  EXPECT_FALSE(a.onObservation(sim.next(), nullptr).transition) << "eval publishes nothing";
  ASSERT_TRUE(a.act(false));

  a.setMode(AgentMode::kTrain);
  EXPECT_TRUE(a.throttled());
  EXPECT_TRUE(a.publishesTransitions());
  LearnerProgress p;
  p.allowed = 100;
  a.onProgress(p);
  // The episode goes on: the eval action's step becomes a transition again.
  const ObservationResult r = a.onObservation(sim.next(), nullptr);
  EXPECT_TRUE(r.transition);
  EXPECT_EQ(a.transition().seq, 1u);
  act = a.act(true);
  ASSERT_TRUE(act);
  EXPECT_EQ(act->decision->rule, rl::Rule::kUcb);
  EXPECT_EQ(a.nextRule(), rl::Rule::kUcb);
  EXPECT_EQ(act->decision->candidates, 3);
  // The acting knobs dynamic_reconfigure turns, between two decisions.
  std::string error;
  ASSERT_TRUE(a.actor().setSelection(rl::Selection::kCvar, 1.0, 0.3, &error)) << error;
  EXPECT_EQ(a.nextRule(), rl::Rule::kCvar);
  a.onObservation(sim.next(), nullptr);
  act = a.act(true);
  ASSERT_TRUE(act);
  EXPECT_EQ(act->decision->rule, rl::Rule::kCvar);
  EXPECT_DOUBLE_EQ(act->decision->riskLevel, 0.3);
  ASSERT_TRUE(a.actor().setSelection(rl::Selection::kSample, 1.0, 0.3, &error)) << error;
  EXPECT_EQ(a.nextRule(), rl::Rule::kSample);
}

TEST(AgentLoop, SetModeKeepsExplicitTrainSettingsAndEvalCandidates) {
  AgentLoop a(small({{"throttle", "false"},
                     {"publish_transitions", "false"},
                     {"eval_candidates", "true"},
                     {"selection", "mean"}}));
  a.setMode(AgentMode::kEval);
  Sim sim;
  a.onObservation(sim.next(), nullptr);
  const ActionRecord* act = a.act(false);
  ASSERT_TRUE(act);
  EXPECT_EQ(act->decision->rule, rl::Rule::kMean) << "eval_candidates picks by the selection";
  EXPECT_EQ(a.nextRule(), rl::Rule::kMean);
  a.setMode(AgentMode::kTrain);
  EXPECT_FALSE(a.throttled()) << "throttle: false stays false in train mode";
  EXPECT_FALSE(a.publishesTransitions());
  // An agent started in eval comes to train with the settings' train values (auto: on).
  AgentLoop b(small({{"agent_mode", "eval"}}));
  b.setMode(AgentMode::kTrain);
  EXPECT_TRUE(b.throttled());
  EXPECT_TRUE(b.publishesTransitions());
  EXPECT_TRUE(b.inWarmup()) << "train mode's warm-up applies from here";
}

TEST(AgentLoop, RefusesSettingsItCannotActOn) {
  EXPECT_THROW(AgentLoop(small({{"variant", "sac"}, {"selection", "ucb"}})), std::invalid_argument);
}

}  // namespace
}  // namespace train
}  // namespace e2dc

namespace e2dc {
namespace train {
namespace {

// With fair_share the learner names each listed agent's own limit, on top of the global one.
TEST(AgentLoop, AListedAgentActsWithinItsShare) {
  AgentLoop a(small());
  Sim sim;
  LearnerProgress p;
  p.transitions = 0;
  p.allowed = 100;
  p.listed = true;
  p.lastSeq = 0;
  p.agentAllowed = 2;
  a.onProgress(p);
  a.onObservation(sim.next(), nullptr);
  ASSERT_TRUE(a.act(true));
  a.onObservation(sim.next(), nullptr);  // publishes seq 1
  ASSERT_TRUE(a.act(true));
  a.onObservation(sim.next(), nullptr);  // publishes seq 2: its share is used
  EXPECT_FALSE(a.act(true));
  p.agentAllowed = 3;
  a.onProgress(p);
  EXPECT_TRUE(a.act(true));
}

// An agent the learner does not list yet (its first Progress came before its transitions got
// there) publishes no more than a newcomer may send, counts them all in flight, and acts on once
// it is listed.
TEST(AgentLoop, AnUnlistedAgentPublishesAtMostTheNewcomerAllowance) {
  AgentLoop a(small());
  Sim sim;
  LearnerProgress p;
  p.allowed = 100;
  p.newcomerAllowed = 2;
  a.onProgress(p);
  a.onObservation(sim.next(), nullptr);
  ASSERT_TRUE(a.act(true));
  a.onObservation(sim.next(), nullptr);  // seq 1
  ASSERT_TRUE(a.act(true));
  a.onObservation(sim.next(), nullptr);  // seq 2: the newcomer's allowance is used
  EXPECT_FALSE(a.act(true));
  p.received = 1.0;  // more Progress without our name, within kUnlistedWait
  a.onProgress(p);
  EXPECT_FALSE(a.act(true));
  p.listed = true;
  p.lastSeq = 2;
  p.transitions = 2;
  p.agentAllowed = 4;
  a.onProgress(p);
  EXPECT_TRUE(a.act(true)) << "listed with both acknowledged";
  EXPECT_EQ(a.lostBursts(), 0);
}

// Transitions never listed for kUnlistedWait seconds of Progress (dropped on the way, or refused)
// are taken as lost, so the agent is not held forever.
TEST(AgentLoop, AnUnlistedBurstIsTakenAsLostAfterTheWait) {
  AgentLoop a(small());
  Sim sim;
  LearnerProgress p;
  p.allowed = 100;
  p.newcomerAllowed = 1;
  a.onProgress(p);
  a.onObservation(sim.next(), nullptr);
  ASSERT_TRUE(a.act(true));
  a.onObservation(sim.next(), nullptr);  // seq 1, lost
  EXPECT_FALSE(a.act(true));
  p.received = 10.0;
  a.onProgress(p);  // the wait starts
  p.received = 10.0 + AgentLoop::kUnlistedWait * 0.9;
  a.onProgress(p);
  EXPECT_FALSE(a.act(true));
  p.received = 10.0 + AgentLoop::kUnlistedWait;
  a.onProgress(p);
  EXPECT_EQ(a.lostBursts(), 1);
  EXPECT_TRUE(a.act(true));
}

// The start-up race on the learner's side: agent /b starts while /a has been running, and every
// Progress /b gets before its transitions arrive says nothing of it. Whatever /b publishes in that
// time, the learner's fair_share admits all of it.
TEST(AgentLoop, ANewcomerWhoseListingArrivesLateIsNeverRefused) {
  Settings learner;
  std::string error;
  ASSERT_TRUE(settingsFrom(
      {{"variant", "e2dc"}, {"task", "cartpole"}, {"share_slack", "5"}, {"fair_share", "true"}},
      kLearnerNode, &learner, &error))
      << error;
  AgentRegistry registry(learner.loop);
  double now = 1.0;
  for (uint64_t seq = 1; seq <= 50; ++seq) {  // /a has sent 50 and is live
    registry.tick(now);
    const Admission ad = registry.admit("/a");
    ASSERT_TRUE(ad.refusal.empty()) << ad.refusal;
    registry.record("/a", ad, seq, now);
  }
  AgentLoop b(small());
  Sim sim;
  LearnerProgress p;
  p.transitions = 50;
  p.allowed = 1000;  // the global allowance alone would let /b send 950
  p.newcomerAllowed = registry.newcomerAllowance();
  p.received = now;
  std::vector<uint64_t> inFlight;
  for (int i = 0; i < 100; ++i) {
    const ObservationResult r = b.onObservation(sim.next(), nullptr);
    if (r.transition) inFlight.push_back(b.transition().seq);
    b.onProgress(p);  // Progress keeps coming, none listing /b yet
    b.act(true);
  }
  ASSERT_FALSE(inFlight.empty());
  EXPECT_LE(inFlight.size(), 5u);
  // Its transitions reach the learner only now, while /a is still live.
  for (uint64_t seq : inFlight) {
    registry.tick(now);
    const Admission ad = registry.admit("/b");
    EXPECT_TRUE(ad.refusal.empty()) << "seq " << seq << ": " << ad.refusal;
    registry.record("/b", ad, seq, now);
  }
}

// The weights an agent starts from: weights_file, else <checkpoint>.weights, else the copy at the
// checkpoint's front; none without either; version 0 taken as 1; a missing file named.
TEST(AgentLoop, InitialWeightsFromTheWeightsFileOrTheCheckpoint) {
  const std::string dir = ::testing::TempDir();
  const Settings s = small();
  rl::Learner<float> learner(s.learner);
  rl::WeightSnapshot snap = learner.snapshot();
  std::string error, from;
  snap.version = 7;
  const std::string weights = dir + "/e2dc_agent_loop_test.weights";
  ASSERT_TRUE(rl::saveWeightsFile(weights, snap, &error)) << error;

  AgentLoop none(s);
  ASSERT_TRUE(none.loadInitialWeights(&from, &error)) << error;
  EXPECT_EQ(from, "");
  EXPECT_EQ(none.actor().version(), 0u);

  AgentLoop file(small({{"weights_file", weights}}));
  ASSERT_TRUE(file.loadInitialWeights(&from, &error)) << error;
  EXPECT_EQ(from, weights);
  EXPECT_EQ(file.actor().version(), 7u);

  // <checkpoint>.weights beside the checkpoint, when weights_file is not set.
  const std::string ckpt = dir + "/e2dc_agent_loop_test";
  AgentLoop beside(small({{"checkpoint", ckpt}}));
  ASSERT_TRUE(beside.loadInitialWeights(&from, &error)) << error;
  EXPECT_EQ(from, weights);

  // A checkpoint without one beside it: the weights at its front; version 0 is taken as 1.
  const std::string lone = dir + "/e2dc_agent_loop_test_lone.ckpt";
  std::remove((lone + ".weights").c_str());
  rl::ReplayBuffer replay(s.learner.obsDim, s.learner.actDim, 10);
  ASSERT_TRUE(rl::saveCheckpoint(lone, learner, replay, {}, &error)) << error;
  AgentLoop front(small({{"checkpoint", lone}}));
  ASSERT_TRUE(front.loadInitialWeights(&from, &error)) << error;
  EXPECT_EQ(from, lone);
  EXPECT_EQ(front.actor().version(), 1u);

  AgentLoop missing(small({{"weights_file", dir + "/no_such.weights"}}));
  EXPECT_FALSE(missing.loadInitialWeights(&from, &error));
  EXPECT_EQ(error, "weights file '" + dir + "/no_such.weights' does not exist");
  AgentLoop broken(small({{"checkpoint", dir + "/no_such.ckpt"}}));
  EXPECT_FALSE(broken.loadInitialWeights(&from, &error));
  EXPECT_NE(error.find("no_such.ckpt"), std::string::npos) << error;

  // Weights of another network are refused, naming the file.
  rl::LearnerConfig wide = s.learner;
  wide.hidden = 16;
  rl::WeightSnapshot other = rl::Learner<float>(wide).snapshot();
  ASSERT_TRUE(rl::saveWeightsFile(weights, other, &error)) << error;
  AgentLoop wrong(small({{"weights_file", weights}}));
  EXPECT_FALSE(wrong.loadInitialWeights(&from, &error));
  EXPECT_EQ(error.rfind(weights + ": ", 0), 0u) << error;
}

}  // namespace
}  // namespace train
}  // namespace e2dc

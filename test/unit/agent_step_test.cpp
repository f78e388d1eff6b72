// The one agent step (agent_step.h): the single-process trainer and an AgentLoop fed the same
// observations, weights and random draws make the same decisions and the same transitions, in
// warm-up (uniform-random, the actor not called) and after it; and the warm-up rule.
#include "e2dc/train/agent_step.h"

#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "e2dc/train/agent_loop.h"
#include "e2dc/train/trainer.h"

namespace e2dc {
namespace train {
namespace {

TrainerConfig trainerConfig() {
  TrainerConfig c;
  std::string error;
  EXPECT_TRUE(settingsFrom({{"variant", "e2dc"}, {"task", "cartpole"}}, kTrainer, &c, &error))
      << error;
  c.learner.hidden = 16;
  c.learner.embedDim = 8;
  c.learner.batchSize = 8;
  c.learner.numQuantiles = 4;
  c.learner.targetQuantiles = 2;
  c.learner.targetActions = 2;
  c.actor.candidates = 4;
  c.learner.seed = 5;
  c.loop.warmupSteps = 30;
  c.run.evalEvery = 0;
  c.run.logEvery = 0;
  c.loop.replayCapacity = 1000;
  return c;
}

TEST(AgentStep, WarmupLastsWhileNothingHasBeenLearned) {
  EXPECT_TRUE(inWarmup(0, 10, 0, 0));
  EXPECT_TRUE(inWarmup(9, 10, 0, 0));
  EXPECT_FALSE(inWarmup(10, 10, 0, 0)) << "warmup_steps decisions taken";
  EXPECT_FALSE(inWarmup(0, 10, 3, 0)) << "weights of a learner that has updated";
  EXPECT_FALSE(inWarmup(0, 10, 0, 1)) << "the learner has updated";
  EXPECT_FALSE(inWarmup(0, 0, 0, 0)) << "no warm-up";
}

TEST(AgentStep, AWarmupActionIsUniformAndCallsNoActor) {
  const TrainerConfig c = trainerConfig();
  rl::LearnerConfig lc = c.learner;
  lc.obsDim = 4;
  lc.actDim = 3;
  AgentStep step(lc, c.actor);
  const std::vector<float> obs(4, 0.5f);
  Rng rng(11), expected(11);
  const std::vector<float>& a = step.decide(obs.data(), /*warmup=*/true, Acting::kExplore, rng);
  ASSERT_EQ(a.size(), 3u);
  for (float x : a) EXPECT_EQ(x, static_cast<float>(expected.uniform(-1.0, 1.0)));
  EXPECT_EQ(step.decision(), nullptr);
  EXPECT_EQ(rng.state(), expected.state()) << "the warm-up drew more than its action";
  step.decide(obs.data(), /*warmup=*/false, Acting::kExplore, rng);
  ASSERT_NE(step.decision(), nullptr);
  EXPECT_EQ(step.decision()->candidates, 4);
}

// The trainer's observations go to an AgentLoop (throttle off), which acts with the trainer's
// weights and generator state; both must agree on every action, decision and transition.
TEST(AgentStep, TheTrainerAndAnAgentLoopDecideAndTransitionAlike) {
  std::string error;
  std::unique_ptr<Trainer> trainer = Trainer::create(trainerConfig(), &error);
  ASSERT_TRUE(trainer) << error;
  Settings agentSettings = trainer->config();
  agentSettings.agent.throttle = Tristate::kOff;
  AgentLoop agent(agentSettings);

  auto observe = [&](const float* obs, uint64_t episode, uint32_t step, double reward,
                     bool terminal, bool truncated) {
    ObservationView o;
    o.episode = episode;
    o.step = step;
    o.obs = obs;
    o.obsSize = trainer->observation().size();
    o.reward = reward;
    o.terminal = terminal;
    o.truncated = truncated;
    std::string why;
    const ObservationResult r = agent.onObservation(o, &why);
    EXPECT_FALSE(r.refused) << why;
    return r;
  };
  auto current = [&] {
    return std::vector<float>(trainer->observation().begin(), trainer->observation().end());
  };
  uint64_t episode = 0;
  uint32_t step = 0;
  std::vector<float> obs = current();
  observe(obs.data(), episode, step, 0, false, false);
  int warmup = 0, decided = 0, episodes = 0;
  for (int i = 0; i < 80; ++i) {
    agent.actor().syncFrom(trainer->learner());
    LearnerProgress p;
    p.updates = static_cast<uint64_t>(trainer->learner().updates());
    agent.onProgress(p);
    agent.rng().setState(trainer->rng().state());
    const ActionRecord* a = agent.act(true);
    ASSERT_TRUE(a) << "step " << i;
    ASSERT_TRUE(trainer->step(&error)) << error;

    EXPECT_EQ(a->action, trainer->lastAction()) << "step " << i;
    ASSERT_EQ(a->random, trainer->lastDecision() == nullptr) << "step " << i;
    if (a->random) {
      ++warmup;
      EXPECT_EQ(a->decision, nullptr);
    } else {
      ++decided;
      ASSERT_NE(a->decision, nullptr);
      const rl::Decision& mine = *a->decision;
      const rl::Decision& its = *trainer->lastDecision();
      EXPECT_EQ(mine.chosen, its.chosen) << "step " << i;
      EXPECT_EQ(mine.actions, its.actions) << "step " << i;
      EXPECT_EQ(mine.score, its.score) << "step " << i;
    }

    const TransitionRecord& made = trainer->lastTransition();
    const ObservationResult r =
        observe(made.nextObs.data(), episode, ++step, made.reward, made.terminal, made.truncated);
    ASSERT_TRUE(r.transition) << "step " << i;
    const TransitionRecord& t = agent.transition();
    EXPECT_EQ(t.obs, made.obs) << "step " << i;
    EXPECT_EQ(t.obs, obs) << "step " << i;
    EXPECT_EQ(t.action, made.action) << "step " << i;
    EXPECT_EQ(t.reward, made.reward) << "step " << i;
    EXPECT_EQ(t.nextObs, made.nextObs) << "step " << i;
    EXPECT_EQ(t.terminal, made.terminal) << "step " << i;
    EXPECT_EQ(t.truncated, made.truncated) << "step " << i;
    EXPECT_EQ(t.policyVersion, made.policyVersion) << "step " << i;
    EXPECT_EQ(t.seq, made.seq) << "step " << i;

    obs = current();
    if (made.terminal || made.truncated) {  // the trainer has reset its task
      ++episodes;
      step = 0;
      observe(obs.data(), ++episode, step, 0, false, false);
    } else {
      EXPECT_EQ(obs, made.nextObs);
    }
  }
  EXPECT_EQ(warmup, 30) << "warmup_steps uniform-random actions";
  EXPECT_EQ(decided, 50);
  EXPECT_GT(trainer->learner().updates(), 0) << "the actor's weights never changed";
  EXPECT_GT(episodes, 0) << "no episode ended: the reset was not exercised";
}

}  // namespace
}  // namespace train
}  // namespace e2dc

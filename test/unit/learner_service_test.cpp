// The learner node's work without ROS (train/learner_service.h): intake (oversized transitions
// dropped and counted, the rest taken with the ledger counting what a restart lost), forgetting
// silent agents in the ledger too, the checkpoint lifecycle (started when due, booked when
// written, the final one), pruning the older runs once after the first save, and what the log says
// about the checkpoint.
#include "e2dc/train/learner_service.h"

#include <gtest/gtest.h>
#include <stdlib.h>
#include <sys/stat.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "e2dc/train/checkpoint_set.h"

namespace e2dc {
namespace train {
namespace {

constexpr std::time_t kStart = 1700000000;  // 2023-11-14 22:13:20 UTC

class LearnerServiceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/e2dc_learner_service_test_XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
    std::string error;
    ASSERT_TRUE(settingsFrom({{"variant", "e2dc"},
                              {"task", "cartpole"},
                              {"seed", "3"},
                              {"hidden", "8"},
                              {"embed_dim", "4"},
                              {"batch_size", "4"},
                              {"num_quantiles", "4"},
                              {"target_quantiles", "2"},
                              {"target_actions", "2"},
                              {"threads", "1"},
                              {"warmup_steps", "4"},
                              {"replay_capacity", "100"},
                              {"checkpoint_period", "0"},
                              {"checkpoint_every_updates", "0"}},
                             kLearnerNode, &s_, &error))
        << error;
  }
  void TearDown() override { std::system(("rm -rf '" + dir_ + "'").c_str()); }

  static bool exists(const std::string& p) {
    struct stat st;
    return ::lstat(p.c_str(), &st) == 0;
  }
  // A service writing `checkpoint` (a path, or auto: a run in dir_), resuming it with `resume`.
  std::unique_ptr<LearnerService> make(const std::string& checkpoint, bool resume = false,
                                       std::time_t now = kStart) {
    Settings s = s_;
    s.loop.checkpoint = checkpoint;
    s.loop.resume = resume;
    CheckpointPlan plan;
    std::string error;
    EXPECT_TRUE(planCheckpointIn(dir_, now, &s, &plan, &error)) << error;
    std::unique_ptr<LearnerService> service = LearnerService::create(s, plan, &error);
    EXPECT_TRUE(service) << error;
    return service;
  }
  // One transition of `agent` numbered seq, taken at time now.
  Intake take(LearnerService* service, const std::string& agent, uint64_t seq, double reward = 1.0,
              double now = 0) {
    TransitionView t;
    t.agent = &agent;
    t.seq = seq;
    t.step = static_cast<uint32_t>(seq);
    t.setArrays(obs_, act_, next_);
    t.reward = reward;
    t.now = now;
    return service->take(t);
  }
  // Transitions and updates until the learner has made `updates`.
  void train(LearnerService* service, int64_t updates) {
    for (uint64_t seq = 1; service->loop().learner().updates() < updates; ++seq) {
      EXPECT_TRUE(take(service, "/a", seq).accepted);
      while (service->loop().updateDue()) service->loop().update();
    }
  }

  // Polls a checkpoint begun until it is booked (at most 5 s).
  static CheckpointPoll booked(LearnerService* service, double now) {
    CheckpointPoll poll;
    for (int i = 0; i < 500; ++i) {
      poll = service->pollCheckpoint(now);
      if (poll.event == CheckpointPoll::Event::kWritten ||
          poll.event == CheckpointPoll::Event::kWriteFailed)
        break;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return poll;
  }

  std::string dir_;
  Settings s_;
  std::vector<float> obs_{0.1f, 0.2f, 0.3f, 0.4f}, act_{0.5f}, next_{0.2f, 0.3f, 0.4f, 0.5f};
};

TEST_F(LearnerServiceTest, OversizedTransitionsAreDroppedBeforeTheyQueueAndCounted) {
  auto service = make("");
  TransitionSizes fits;
  fits.obs = fits.nextObs = 4;
  fits.action = 1;
  fits.agent = 8;
  EXPECT_TRUE(service->screen(fits));
  TransitionSizes slightlyWrong = fits;
  slightlyWrong.obs = 5;  // the loop refuses it, with its reason
  EXPECT_TRUE(service->screen(slightlyWrong));
  TransitionSizes huge = fits;
  huge.obs = 1000;
  EXPECT_FALSE(service->screen(huge));
  TransitionSizes longName = fits;
  longName.agent = 5000;
  EXPECT_FALSE(service->screen(longName));
  EXPECT_EQ(service->oversizedDropped(), 2u);
}

TEST_F(LearnerServiceTest, TakesTransitionsAndSaysWhyItRefusesOne) {
  auto service = make("");
  EXPECT_TRUE(take(service.get(), "/a", 1).accepted);
  const Intake bad = take(service.get(), "/a", 2, std::nan(""));
  EXPECT_FALSE(bad.accepted);
  EXPECT_NE(bad.refusal.find("reward"), std::string::npos) << bad.refusal;
  EXPECT_EQ(service->loop().stats().refused, 1);
  EXPECT_EQ(service->ledger().agents(), 1u) << "a refused transition is not booked";
}

// A restarted learner counts, from each agent's first transition after the resume, the seqs its
// checkpoint lacks; the ledger survives in the checkpoint.
TEST_F(LearnerServiceTest, AResumedLearnerCountsWhatTheRestartLost) {
  const std::string path = dir_ + "/run.ckpt";
  {
    auto first = make(path);
    train(first.get(), 2);
    EXPECT_TRUE(take(first.get(), "/b", 5).accepted);
    std::string error;
    ASSERT_TRUE(first->saveFinal(1.0, &error)) << error;
  }
  auto second = make(path, /*resume=*/true);
  ASSERT_TRUE(second);
  EXPECT_TRUE(second->ledger().counted());
  EXPECT_EQ(second->ledger().awaited(), 2u);
  const Intake back = take(second.get(), "/b", 9);
  ASSERT_TRUE(back.accepted) << back.refusal;
  EXPECT_EQ(back.lost, 3) << "seqs 6, 7 and 8";
  EXPECT_EQ(take(second.get(), "/b", 10).lost, 0) << "counted once per agent and resume";
  EXPECT_EQ(second->ledger().lost(), 3);
}

TEST_F(LearnerServiceTest, ForgettingASilentAgentForgetsItInTheLedgerToo) {
  s_.loop.agentTimeout = 5;
  auto service = make("");
  EXPECT_TRUE(take(service.get(), "/a", 1, 1.0, 0).accepted);
  EXPECT_TRUE(take(service.get(), "/b", 1, 1.0, 4).accepted);
  EXPECT_EQ(service->forgetSilent(6), std::vector<std::string>{"/a"});
  EXPECT_EQ(service->ledger().agents(), 1u);
}

// A checkpoint is started when due, booked once its writer is done, and the final one written
// at shutdown; each keeps the ledger.
TEST_F(LearnerServiceTest, TheCheckpointLifecycle) {
  s_.loop.checkpointEveryUpdates = 2;
  const std::string path = dir_ + "/run.ckpt";
  auto service = make(path);
  EXPECT_EQ(service->pollCheckpoint(0).event, CheckpointPoll::Event::kNone) << "no updates yet";
  train(service.get(), 2);
  EXPECT_EQ(service->pollCheckpoint(1).event, CheckpointPoll::Event::kStarted);
  const CheckpointPoll poll = booked(service.get(), 1);
  ASSERT_EQ(poll.event, CheckpointPoll::Event::kWritten) << poll.error;
  EXPECT_TRUE(exists(path));
  EXPECT_EQ(service->loop().stats().checkpointUpdates, 2);
  EXPECT_EQ(service->pollCheckpoint(1).event, CheckpointPoll::Event::kNone) << "not due again";
  train(service.get(), 3);
  std::string error;
  EXPECT_TRUE(service->finishPending(&error)) << "none pending: " << error;
  ASSERT_TRUE(service->saveFinal(2, &error)) << error;
  EXPECT_EQ(service->loop().stats().checkpointUpdates, 3);
  auto resumed = make(path, /*resume=*/true);
  ASSERT_TRUE(resumed);
  EXPECT_EQ(resumed->loop().learner().updates(), 3);
  EXPECT_TRUE(resumed->ledger().counted()) << "the final checkpoint holds the ledger";
}

TEST_F(LearnerServiceTest, AFailedWriteIsReported) {
  s_.loop.checkpointEveryUpdates = 1;
  const std::string folder = dir_ + "/gone";
  ASSERT_EQ(::mkdir(folder.c_str(), 0700), 0);
  auto service = make(folder + "/run.ckpt");
  train(service.get(), 1);
  std::system(("rm -rf '" + folder + "'").c_str());
  EXPECT_EQ(service->pollCheckpoint(1).event, CheckpointPoll::Event::kStarted);
  const CheckpointPoll poll = booked(service.get(), 1);
  ASSERT_EQ(poll.event, CheckpointPoll::Event::kWriteFailed);
  EXPECT_NE(poll.error.find(folder), std::string::npos) << poll.error;
}

// Pruning: a run in the default folder removes the older runs beyond checkpoint_keep after its
// first save, once; a checkpoint at a given path prunes nothing.
TEST_F(LearnerServiceTest, TheOlderRunsArePrunedOnceAfterTheFirstSave) {
  s_.loop.checkpointKeep = 1;
  auto older = [&](const std::string& when) {
    const std::string p = dir_ + "/cartpole-e2dc-seed3-" + when + ".ckpt";
    std::ofstream(p) << "ckpt";
    std::ofstream(p + ".weights") << "w";
    CheckpointSummary s;
    s.updates = 10;
    std::ofstream(p + ".yaml") << checkpointYaml(p, s);
    return p;
  };
  const std::string a = older("20200101-000000"), b = older("20200201-000000");
  auto given = make(dir_ + "/given.ckpt");
  std::vector<std::string> removed;
  std::string error;
  ASSERT_TRUE(given->pruneOlderRuns(&removed, &error)) << error;
  EXPECT_TRUE(removed.empty()) << "a given path prunes nothing";

  auto service = make(kAutoCheckpoint);
  train(service.get(), 1);
  ASSERT_TRUE(service->saveFinal(1, &error)) << error;
  ASSERT_TRUE(service->pruneOlderRuns(&removed, &error)) << error;
  EXPECT_EQ(removed.size(), 6u) << "both older runs' sets: checkpoint_keep 1 keeps this run's";
  EXPECT_FALSE(exists(a));
  EXPECT_FALSE(exists(b));
  EXPECT_TRUE(exists(service->loop().settings().loop.checkpoint));
  const std::string c = older("20200301-000000");
  removed.clear();
  ASSERT_TRUE(service->pruneOlderRuns(&removed, &error)) << error;
  EXPECT_TRUE(removed.empty()) << "only after the first save";
  EXPECT_TRUE(exists(c));
}

TEST_F(LearnerServiceTest, TheLogSaysWhereTheCheckpointGoesAndHowToContinue) {
  auto none = make("");
  std::vector<Note> notes = none->describeCheckpoint();
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_EQ(notes[0].level, Note::Level::kWarn);
  EXPECT_NE(notes[0].text.find("no checkpoint"), std::string::npos);

  s_.loop.checkpointPeriod = 60;
  s_.loop.checkpointFirst = 10;
  s_.loop.checkpointEveryUpdates = 500;
  const std::string path = dir_ + "/run.ckpt";
  notes = make(path)->describeCheckpoint();
  ASSERT_EQ(notes.size(), 2u);
  EXPECT_EQ(notes[0].text, "checkpoint " + path +
                               ": the first save 10 s after the start, then every 60 s and every "
                               "500 updates, and at shutdown");
  EXPECT_NE(notes[1].text.find("resume:=true checkpoint:=" + path), std::string::npos)
      << notes[1].text;
  notes = make(kAutoCheckpoint)->describeCheckpoint();
  ASSERT_EQ(notes.size(), 2u);
  EXPECT_NE(notes[1].text.find("resume:=latest task:=cartpole variant:=e2dc seed:=3"),
            std::string::npos)
      << notes[1].text;
}

}  // namespace
}  // namespace train
}  // namespace e2dc

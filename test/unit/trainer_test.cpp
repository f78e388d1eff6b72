#include "e2dc/train/trainer.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <climits>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "e2dc/sim/task_registry.h"
#include "e2dc/train/settings.h"
#include "run_command.h"

namespace e2dc {
namespace train {
namespace {

TrainerConfig smallConfig(const std::string& variant) {
  TrainerConfig c;
  std::string error;
  EXPECT_TRUE(settingsFrom({{"variant", variant}}, kTrainer, &c, &error)) << error;
  c.task.task = "cartpole";
  c.learner.hidden = 16;
  c.learner.embedDim = 8;
  c.learner.batchSize = 16;
  c.learner.numQuantiles = 4;
  if (variant != "sac") {
    c.learner.targetQuantiles = 2;
    c.learner.targetActions = variant == "e2dc" ? 2 : 1;
  }
  c.actor.candidates = 4;
  c.learner.seed = 3;
  c.loop.warmupSteps = 60;
  c.run.steps = 200;
  c.run.evalEvery = 0;
  c.run.logEvery = 0;
  c.loop.replayCapacity = 150;  // smaller than the run, so the ring wraps before the checkpoint too
  return c;
}

// smallConfig's run of `steps` steps, with an evaluation of `episodes` every `every` steps.
TrainerConfig evaluatingConfig(const std::string& variant, int64_t steps, int64_t every,
                               int64_t episodes) {
  TrainerConfig c = smallConfig(variant);
  c.run.steps = steps;
  c.run.evalEvery = every;
  c.run.evalEpisodes = episodes;
  return c;
}

std::string tempPath(const std::string& name) {
  return ::testing::TempDir() + "/e2dc_trainer_test_" + name;
}

using VariantTask = std::tuple<std::string, std::string>;
class TrainerResume : public ::testing::TestWithParam<VariantTask> {};

// Save at step 120, resume in a new trainer, run to 200: bit-identical to an uninterrupted run. The
// double integrator (a task library's, 200-step episodes) is saved in the middle of an episode.
TEST_P(TrainerResume, ContinuesBitIdentically) {
  const std::string variant = std::get<0>(GetParam()), task = std::get<1>(GetParam());
  auto config = [&]() {
    TrainerConfig c = smallConfig(variant);
    c.task.task = task;
    // The downstream example's task comes from its library, as with --task_library.
    if (task == "double_integrator") c.task.library = E2DC_DOWNSTREAM_TASKS;
    return c;
  };
  std::string error;
  TrainerConfig full = config();
  auto a = Trainer::create(full, &error);
  ASSERT_TRUE(a) << error;
  ASSERT_TRUE(a->run(nullptr, &error)) << error;

  const std::string path = tempPath(variant + "_" + task + ".ckpt");
  TrainerConfig first = config();
  first.run.steps = 120;
  first.loop.checkpoint = path;
  first.loop.overwrite = true;  // a previous run's, if it stopped early
  auto b = Trainer::create(first, &error);
  ASSERT_TRUE(b) << error;
  ASSERT_TRUE(b->run(nullptr, &error)) << error;

  TrainerConfig second = config();
  second.loop.checkpoint = path;
  second.loop.resume = true;
  auto c = Trainer::create(second, &error);
  ASSERT_TRUE(c) << error;
  EXPECT_EQ(c->progress().steps, 120);
  EXPECT_EQ(c->learner().updates(), b->learner().updates());
  ASSERT_EQ(c->replay().size(), b->replay().size());
  for (int64_t i = 0; i < b->replay().size(); ++i)
    for (int k = 0; k < b->replay().obsDim(); ++k)
      ASSERT_EQ(b->replay().obsAt(i)[k], c->replay().obsAt(i)[k]) << "loaded replay " << i;
  ASSERT_TRUE(c->run(nullptr, &error)) << error;

  EXPECT_EQ(c->progress().steps, a->progress().steps);
  EXPECT_EQ(c->progress().episodes, a->progress().episodes);
  EXPECT_EQ(c->learner().updates(), a->learner().updates());
  EXPECT_EQ(c->replay().size(), a->replay().size());
  int64_t firstDiff = -1;
  for (int64_t i = 0; i < a->replay().size() && firstDiff < 0; ++i) {
    for (int k = 0; k < a->replay().obsDim(); ++k)
      if (a->replay().obsAt(i)[k] != c->replay().obsAt(i)[k]) firstDiff = i;
    for (int k = 0; k < a->replay().actDim(); ++k)
      if (a->replay().actionAt(i)[k] != c->replay().actionAt(i)[k]) firstDiff = i;
  }
  EXPECT_EQ(firstDiff, -1) << "first transition that differs";
  const auto sa = a->learner().snapshot(), sc = c->learner().snapshot();
  ASSERT_EQ(sa.data.size(), sc.data.size());
  size_t differ = 0;
  for (size_t i = 0; i < sa.data.size(); ++i) differ += sa.data[i] != sc.data[i];
  EXPECT_EQ(differ, 0u) << "of " << sa.data.size() << " weights";
  EXPECT_EQ(a->learner().logAlpha(), c->learner().logAlpha());
  std::remove(path.c_str());
}

INSTANTIATE_TEST_SUITE_P(Variants, TrainerResume,
                         ::testing::Values(VariantTask{"e2dc", "cartpole"},
                                           VariantTask{"sac", "cartpole"},
                                           VariantTask{"e2dc", "hopper"}, VariantTask{"iqn", "ant"},
                                           VariantTask{"e2dc", "humanoid"},
                                           VariantTask{"e2dc", "bipedal_walker_hardcore"},
                                           VariantTask{"e2dc", "double_integrator"}),
                         [](const ::testing::TestParamInfo<VariantTask>& i) {
                           return std::get<0>(i.param) + "_" + std::get<1>(i.param);
                         });

TEST(Trainer, RefusesBadSettingsNamingThem) {
  TrainerConfig c = smallConfig("e2dc");
  std::string error;
  EXPECT_FALSE(settingsFrom({{"stepz", "10"}}, kTrainer, &c, &error));
  EXPECT_NE(error.find("stepz"), std::string::npos) << error;
  EXPECT_FALSE(settingsFrom({{"steps", "ten"}}, kTrainer, &c, &error));
  EXPECT_NE(error.find("steps"), std::string::npos) << error;
  c.task.task = "no_such_task";
  EXPECT_FALSE(Trainer::create(c, &error));
  EXPECT_NE(error.find("no_such_task"), std::string::npos) << error;
  TrainerConfig s = smallConfig("sac");
  s.actor.selection = rl::Selection::kUcb;
  EXPECT_FALSE(Trainer::create(s, &error));
  EXPECT_NE(error.find("selection ucb needs a quantile critic"), std::string::npos) << error;
  TrainerConfig r = smallConfig("e2dc");
  r.loop.resume = true;
  r.loop.checkpoint = tempPath("missing.ckpt");
  EXPECT_FALSE(Trainer::create(r, &error));
  EXPECT_NE(error.find("cannot open"), std::string::npos) << error;
}

TEST(Trainer, RefusesACheckpointOfAnotherConfiguration) {
  std::string error;
  const std::string path = tempPath("other.ckpt");
  TrainerConfig c = smallConfig("e2dc");
  c.run.steps = 80;
  c.loop.checkpoint = path;
  c.loop.overwrite = true;
  auto t = Trainer::create(c, &error);
  ASSERT_TRUE(t) << error;
  ASSERT_TRUE(t->run(nullptr, &error)) << error;
  TrainerConfig other = smallConfig("e2dc");
  other.learner.hidden = 24;
  other.loop.checkpoint = path;
  other.loop.resume = true;
  EXPECT_FALSE(Trainer::create(other, &error));
  EXPECT_NE(error.find("hidden"), std::string::npos) << error;
  std::remove(path.c_str());
}

// A stop request (e2dc_train's SIGTERM) ends the run after the step in progress with its
// checkpoint written; the resumed run ends where an uninterrupted one does, bit for bit.
TEST(Trainer, AStopRequestSavesAndTheResumeContinuesBitIdentically) {
  std::string error;
  auto a = Trainer::create(smallConfig("e2dc"), &error);
  ASSERT_TRUE(a) << error;
  ASSERT_TRUE(a->run(nullptr, &error)) << error;
  EXPECT_FALSE(a->stopped());

  const std::string path = tempPath("stopped.ckpt");
  TrainerConfig first = smallConfig("e2dc");
  first.loop.checkpoint = path;
  first.loop.overwrite = true;
  first.run.logEvery = 1;
  std::atomic<bool> stop{false};
  auto b = Trainer::create(first, &error);
  ASSERT_TRUE(b) << error;
  // Requested while step 117 is reported: the steps already begun finish, none after.
  ASSERT_TRUE(b->run([&](const Progress& p) { stop = stop || p.steps == 117; }, &error, &stop))
      << error;
  EXPECT_TRUE(b->stopped());
  EXPECT_EQ(b->progress().steps, 117);

  TrainerConfig second = smallConfig("e2dc");
  second.loop.checkpoint = path;
  second.loop.resume = true;
  auto c = Trainer::create(second, &error);
  ASSERT_TRUE(c) << error;
  EXPECT_EQ(c->progress().steps, 117);
  EXPECT_EQ(c->learner().updates(), b->learner().updates());
  ASSERT_TRUE(c->run(nullptr, &error)) << error;
  EXPECT_FALSE(c->stopped());
  EXPECT_EQ(c->progress().steps, a->progress().steps);
  EXPECT_EQ(c->learner().updates(), a->learner().updates());
  // The breakdown is the process's: the resumed one counts its own steps and updates only.
  EXPECT_EQ(c->progress().breakdown.steps, a->progress().steps - 117);
  EXPECT_EQ(c->progress().breakdown.updates, c->learner().updates() - b->learner().updates());
  const auto sa = a->learner().snapshot(), sc = c->learner().snapshot();
  ASSERT_EQ(sa.data.size(), sc.data.size());
  size_t differ = 0;
  for (size_t i = 0; i < sa.data.size(); ++i) differ += sa.data[i] != sc.data[i];
  EXPECT_EQ(differ, 0u) << "of " << sa.data.size() << " weights";
  std::remove(path.c_str());
}

using testing::binDir;

// e2dc_train itself: SIGTERM while it trains ends it with status 3 and a checkpoint that resumes.
TEST(TrainerProgram, SigtermSavesItsCheckpointAndExitsWithStatus3) {
  const std::string ckpt = tempPath("sigterm.ckpt"), log = tempPath("sigterm.log");
  const std::string train = binDir() + "/e2dc_train --config " + std::string(E2DC_SOURCE_DIR) +
                            "/config/presets/smoke.yaml --stop_return 100000 --log_every 100"
                            " --checkpoint " +
                            ckpt;
  // Signalled once it reports progress (its handler is in place by then), never before.
  const auto r = e2dc::testing::runCommand(
      train + " --steps 1000000 --overwrite true > " + log + " 2>&1 & pid=$!; " +
      "for i in $(seq 600); do grep -q '^steps' " + log + " && break; sleep 0.1; done; " +
      "kill -TERM $pid; wait $pid; echo status=$?; cat " + log);
  EXPECT_TRUE(e2dc::testing::contains(r.output, "status=3")) << r.output;
  EXPECT_TRUE(e2dc::testing::contains(r.output, "stopped by signal 15 at ")) << r.output;
  EXPECT_TRUE(e2dc::testing::contains(r.output, "checkpoint '" + ckpt + "' written")) << r.output;
  const auto again = e2dc::testing::runCommand(train + " --steps 2000 --resume true");
  EXPECT_EQ(again.status, 0) << again.output;
  for (const char* companion : {"", ".weights", ".yaml"}) std::remove((ckpt + companion).c_str());
  std::remove(log.c_str());
}

double secondsSince(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

// Every phase of a run is booked: with evaluations, progress lines, a CSV and checkpoints, the
// phases add up to the wall time of run() as measured around it, and the reports' intervals add up
// to the breakdown at the last report.
TEST(TrainerBreakdown, ThePhasesAddUpToTheRunsWallTime) {
  std::string error;
  TrainerConfig c = evaluatingConfig("e2dc", 300, 100, 2);
  c.run.logEvery = 50;
  c.run.csv = tempPath("breakdown.csv");
  c.loop.checkpoint = tempPath("breakdown.ckpt");
  c.loop.overwrite = true;
  c.loop.checkpointEveryUpdates = 100;
  auto t = Trainer::create(c, &error);
  ASSERT_TRUE(t) << error;
  std::vector<StepBreakdown> intervals;
  StepBreakdown atLastReport;
  const auto start = std::chrono::steady_clock::now();
  ASSERT_TRUE(t->run(
      [&](const Progress& p) {
        intervals.push_back(p.intervalBreakdown);
        atLastReport = p.breakdown;
      },
      &error))
      << error;
  const double wall = secondsSince(start);
  const StepBreakdown& b = t->progress().breakdown;
  EXPECT_NEAR(b.seconds(), wall, 0.02 * wall + 0.005);
  EXPECT_EQ(b.steps, 300);
  EXPECT_EQ(b.updates, t->learner().updates());
  for (const StepPhase& phase : stepPhases()) {
    SCOPED_TRACE(phase.name);
    EXPECT_GT(b.*phase.seconds, 0.0);  // each of them happened in this run
  }
  ASSERT_EQ(intervals.size(), 6u);
  StepBreakdown sum;
  for (const StepBreakdown& i : intervals) {
    EXPECT_EQ(i.steps, 50);
    for (const StepPhase& phase : stepPhases()) sum.*phase.seconds += i.*phase.seconds;
    sum.updates += i.updates;
  }
  EXPECT_EQ(sum.updates, atLastReport.updates);
  EXPECT_NEAR(sum.seconds(), atLastReport.seconds(), 1e-9);
  EXPECT_GT(intervals[1].eval, 0.0);  // the report at 100 steps follows an evaluation
  EXPECT_EQ(intervals[2].eval, 0.0);  // the one at 150 steps does not
  for (const char* companion : {"", ".weights", ".yaml"})
    std::remove((c.loop.checkpoint + companion).c_str());
  std::remove(c.run.csv.c_str());
}

// A run without evaluations, progress lines, CSV or checkpoint books none of their time; step()
// outside run() books its own.
TEST(TrainerBreakdown, ARunWithoutEvaluationsBooksNoEvaluationTime) {
  std::string error;
  auto t = Trainer::create(smallConfig("sac"), &error);
  ASSERT_TRUE(t) << error;
  ASSERT_TRUE(t->run(nullptr, &error)) << error;
  const StepBreakdown& b = t->progress().breakdown;
  EXPECT_EQ(b.eval, 0.0);
  EXPECT_EQ(b.log, 0.0);
  EXPECT_EQ(b.checkpoint, 0.0);
  EXPECT_GT(b.act, 0.0);
  EXPECT_GT(b.update, 0.0);
  EXPECT_EQ(b.steps, 200);

  auto e = Trainer::create(evaluatingConfig("sac", 200, 100, 1), &error);
  ASSERT_TRUE(e) << error;
  ASSERT_TRUE(e->run(nullptr, &error)) << error;
  EXPECT_GT(e->progress().breakdown.eval, 0.0);
}

// e2dc_train with --log_breakdown true prints each interval's breakdown and changes no number:
// the evaluations in the CSV (all but their wall time) and the final weights are those of a run
// with it off, bit for bit.
TEST(TrainerProgram, LogBreakdownChangesNoNumber) {
  struct Run {
    std::string output, csv, weights;
  };
  auto read = [](const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  };
  auto trainRun = [&](bool breakdown) {
    const std::string base = tempPath(breakdown ? "breakdown_on" : "breakdown_off");
    const auto r = e2dc::testing::runCommand(
        binDir() + "/e2dc_train --config " + std::string(E2DC_SOURCE_DIR) +
        "/config/presets/smoke.yaml --stop_return off --steps 2500 --eval_every 1000 "
        "--log_every 500 --overwrite true --csv " +
        base + ".csv --checkpoint " + base + ".ckpt --log_breakdown " +
        (breakdown ? "true" : "false"));
    EXPECT_EQ(r.status, 0) << r.output;
    Run run{r.output, "", read(base + ".ckpt.weights")};
    std::istringstream csv(read(base + ".csv"));
    for (std::string row; std::getline(csv, row);)
      run.csv += row.substr(0, row.rfind(',')) + "\n";  // without wall_s
    for (const char* companion : {".csv", ".ckpt", ".ckpt.weights", ".ckpt.yaml"})
      std::remove((base + companion).c_str());
    return run;
  };
  const Run on = trainRun(true), off = trainRun(false);
  const std::string line = "time by phase since the previous line: act ";
  size_t lines = 0;
  for (size_t at = on.output.find(line); at != std::string::npos; at = on.output.find(line, at + 1))
    ++lines;
  EXPECT_EQ(lines, 5u) << on.output;
  EXPECT_FALSE(e2dc::testing::contains(off.output, line)) << off.output;
  for (const Run* r : {&on, &off})
    EXPECT_TRUE(e2dc::testing::contains(r->output, "e2dc_train: time by phase: act ")) << r->output;
  EXPECT_EQ(std::count(on.csv.begin(), on.csv.end(), '\n'), 3) << on.csv;  // header, 2 rows
  EXPECT_EQ(on.csv, off.csv);
  EXPECT_FALSE(on.weights.empty());
  EXPECT_TRUE(on.weights == off.weights) << "the final weights differ";
}

TEST(Trainer, WritesEvaluationsToCsv) {
  std::string error;
  TrainerConfig c = evaluatingConfig("iqn", 100, 50, 2);
  c.run.csv = tempPath("evals.csv");
  auto t = Trainer::create(c, &error);
  ASSERT_TRUE(t) << error;
  ASSERT_TRUE(t->run(nullptr, &error)) << error;
  ASSERT_EQ(t->evaluations().size(), 2u);
  std::ifstream in(c.run.csv);
  std::string header, row1, row2;
  std::getline(in, header);
  std::getline(in, row1);
  std::getline(in, row2);
  EXPECT_EQ(header.rfind("steps,updates,eval_mean", 0), 0u) << header;
  EXPECT_EQ(row1.rfind("50,", 0), 0u) << row1;
  EXPECT_EQ(row2.rfind("100,", 0), 0u) << row2;
  // Every cart-pole step pays 1, so each return is its episode's length; with two episodes the
  // mean is halfway between the extremes and the (population) std half their distance. The CSV
  // row holds the same numbers.
  for (size_t i = 0; i < t->evaluations().size(); ++i) {
    const Evaluation& e = t->evaluations()[i];
    SCOPED_TRACE(i);
    EXPECT_EQ(e.steps, 50 * static_cast<int64_t>(i + 1));
    EXPECT_EQ(e.mean, e.meanLength);
    EXPECT_EQ(e.minReturn, std::floor(e.minReturn));
    EXPECT_EQ(e.maxReturn, std::floor(e.maxReturn));
    EXPECT_GE(e.minReturn, 1.0);
    EXPECT_LE(e.maxReturn, 1000.0);  // the time limit
    EXPECT_DOUBLE_EQ(e.mean, (e.minReturn + e.maxReturn) / 2);
    EXPECT_NEAR(e.stdDev, (e.maxReturn - e.minReturn) / 2, 1e-9);
    std::istringstream row(i == 0 ? row1 : row2);
    std::string cell;
    std::vector<double> cells;
    while (std::getline(row, cell, ',')) cells.push_back(std::stod(cell));
    ASSERT_GE(cells.size(), 7u);
    EXPECT_EQ(cells[0], static_cast<double>(e.steps));
    EXPECT_NEAR(cells[2], e.mean, 1e-4 * e.mean);
    EXPECT_NEAR(cells[4], e.minReturn, 1e-9);
    EXPECT_NEAR(cells[5], e.maxReturn, 1e-9);
    EXPECT_NEAR(cells[6], e.meanLength, 1e-4 * e.meanLength);
  }
  std::remove(c.run.csv.c_str());
}

// The cart-pole, but the copy the trainer evaluates on (the second one made) refuses its third
// step: the evaluation's error ends the run, naming where it happened and why.
class BreaksInEvaluation : public sim::Task {
 public:
  BreaksInEvaluation(std::unique_ptr<sim::Task> inner, bool breaks)
      : inner_(std::move(inner)), spec_(inner_->spec()), breaks_(breaks) {
    spec_.name = kName;
  }
  static constexpr const char* kName = "trainer_test_breaks_in_evaluation";
  const sim::TaskSpec& spec() const override { return spec_; }
  void reset(Rng& rng, double* obs) override { inner_->reset(rng, obs); }
  bool step(const double* action, int actDim, double* obs, sim::StepResult* result,
            std::string* error) override {
    if (breaks_ && inner_->episodeStep() == 2) {
      *error = "the test's simulator lost its connection";
      return false;
    }
    return inner_->step(action, actDim, obs, result, error);
  }
  void observe(double* obs) const override { inner_->observe(obs); }
  int episodeStep() const override { return inner_->episodeStep(); }
  std::vector<double> getState() const override { return inner_->getState(); }
  bool setState(const std::vector<double>& state, std::string* error) override {
    return inner_->setState(state, error);
  }

 private:
  std::unique_ptr<sim::Task> inner_;
  sim::TaskSpec spec_;  // the cart-pole's under this task's name
  bool breaks_;
};

TEST(Trainer, AFailedEvaluationStepEndsTheRunWithItsError) {
  std::string error;
  sim::TaskInfo cartpole;
  ASSERT_TRUE(sim::findTask("cartpole", &cartpole));
  auto made = std::make_shared<int>(0);
  ASSERT_TRUE(sim::registerTask(
      {"trainer_test_breaks_in_evaluation", cartpole.obsDim, cartpole.actDim, "",
       "the cart-pole, breaking in evaluation"},
      [made](const std::string&, std::string* why) {
        auto inner = sim::makeTask("cartpole", "", why);
        if (!inner) return std::unique_ptr<sim::Task>();
        auto spec = inner->spec();
        return std::unique_ptr<sim::Task>(new BreaksInEvaluation(std::move(inner), ++*made == 2));
      },
      &error))
      << error;
  TrainerConfig c = evaluatingConfig("sac", 100, 50, 2);
  c.task.task = BreaksInEvaluation::kName;
  auto t = Trainer::create(c, &error);
  ASSERT_TRUE(t) << error;
  EXPECT_FALSE(t->run(nullptr, &error));
  EXPECT_EQ(error,
            "evaluation at 50 steps, episode 1, step 3: the test's simulator lost its connection");
  EXPECT_TRUE(t->evaluations().empty());
}

}  // namespace
}  // namespace train
}  // namespace e2dc

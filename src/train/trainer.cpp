#include "e2dc/train/trainer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>

#include "e2dc/rl/checkpoint.h"
#include "e2dc/util/binary_io.h"
#include "e2dc/util/flat_yaml.h"
#include "e2dc/util/threads.h"

namespace e2dc {
namespace train {

namespace {

double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

constexpr uint32_t kTrainerStateTag = 0x54524e31;  // "TRN1"

}  // namespace

std::unique_ptr<Trainer> Trainer::create(const TrainerConfig& config, std::string* error) {
  auto fail = [&](const std::string& s) -> std::unique_ptr<Trainer> {
    if (error) *error = s;
    return nullptr;
  };
  std::unique_ptr<Trainer> t(new Trainer());
  t->config_ = config;
  std::string why;
  t->task_ = makeTask(config.task, &why);
  if (!t->task_) return fail(why);
  t->evalTask_ = makeTask(config.task, &why);
  const sim::TaskSpec& spec = t->task_->spec();
  rl::LearnerConfig& lc = t->config_.learner;
  lc.obsDim = spec.obsDim;
  lc.actDim = spec.actDim;
  if (!validate(t->config_, kTrainer, &why)) return fail(why);
  std::vector<char> extra;
  t->loop_ = LearnerLoop::create(t->config_, &extra, &why);
  if (!t->loop_) return fail(why);
  t->step_ = std::make_unique<AgentStep>(lc, t->config_.actor);
  t->rng_.reseed(lc.seed * 0x9e3779b97f4a7c15ULL + 1);
  t->evalRng_.reseed(lc.seed * 0x9e3779b97f4a7c15ULL + 2);
  t->obs_.resize(spec.obsDim);
  t->nextObs_.resize(spec.obsDim);
  t->actD_.resize(spec.actDim);
  t->obsF_.resize(spec.obsDim);
  t->nextObsF_.resize(spec.obsDim);
  t->actF_.resize(spec.actDim);
  t->task_->reset(t->rng_, t->obs_.data());
  if (config.loop.resume && !t->loadState(extra, &why))
    return fail("checkpoint '" + config.loop.checkpoint + "': " + why);
  t->step_->actor().syncFrom(t->learner());
  const std::string& csvPath = config.run.csv;
  if (!csvPath.empty()) {
    std::ifstream exists(csvPath);
    if (!config.loop.resume || !exists) {
      std::ofstream csv(csvPath, std::ios::trunc);
      if (!csv) return fail("cannot write CSV '" + csvPath + "'");
      csv << "steps,updates,eval_mean,eval_std,eval_min,eval_max,eval_length,wall_s\n";
    }
  }
  t->startTime_ = t->intervalStart_ = now();
  t->loop_->startClock(t->startTime_);
  t->startSteps_ = t->intervalSteps_ = t->progress_.steps;
  t->startUpdates_ = t->intervalUpdates_ = t->learner().updates();
  return t;
}

bool Trainer::step(std::string* error) {
  clock_.start();
  return stepTimed(error);
}

bool Trainer::stepTimed(std::string* error) {
  StepBreakdown& b = clock_.breakdown();
  const sim::TaskSpec& spec = task_->spec();
  const int A = spec.actDim;
  for (int i = 0; i < spec.obsDim; ++i) obsF_[i] = static_cast<float>(obs_[i]);
  const uint64_t version = step_->actor().version();
  const bool warmup = inWarmup(progress_.steps, config_.loop.warmupSteps, version,
                               static_cast<uint64_t>(learner().updates()));
  actF_ = step_->decide(obsF_.data(), warmup, Acting::kExplore, rng_);
  clock_.lap(&StepBreakdown::act);
  for (int i = 0; i < A; ++i) actD_[i] = actF_[i];
  sim::StepResult r;
  if (!task_->step(actD_.data(), A, nextObs_.data(), &r, error)) return false;
  clock_.lap(&StepBreakdown::env);
  for (int i = 0; i < spec.obsDim; ++i) nextObsF_[i] = static_cast<float>(nextObs_[i]);
  StepOutcome outcome;
  outcome.nextObs = nextObsF_.data();
  outcome.reward = r.reward;
  outcome.terminal = r.terminated;
  outcome.truncated = r.truncated;
  // The trainer numbers neither episodes nor steps in its transitions.
  step_->makeTransition(static_cast<uint64_t>(progress_.steps + 1), 0, 0, obsF_.data(),
                        actF_.data(), outcome, version, &transition_);
  if (!loop_->add(viewOf(transition_, &agentName_), error)) return false;
  episodeReturn_ += r.reward;
  ++progress_.steps;
  ++b.steps;
  if (r.diverged) {
    ++progress_.diverged;
    progress_.lastWarning = r.warning;
  }
  const bool ended = r.terminated || r.truncated;
  if (ended) {
    progress_.lastEpisodeReturn = episodeReturn_;
    ++progress_.episodes;
    episodeReturn_ = 0;
  } else {
    obs_.swap(nextObs_);
  }
  clock_.lap(&StepBreakdown::store);
  if (ended) {
    task_->reset(rng_, obs_.data());
    clock_.lap(&StepBreakdown::env);
  }
  bool updated = false;
  while (loop_->updateDue()) {
    loop_->sampleBatch();
    clock_.lap(&StepBreakdown::sample);
    progress_.stats = loop_->updateOnBatch();
    clock_.lap(&StepBreakdown::update);
    ++b.updates;
    updated = true;
  }
  if (updated) {
    step_->actor().syncFrom(learner());
    clock_.lap(&StepBreakdown::sync);
  }
  progress_.updates = learner().updates();
  return true;
}

bool Trainer::evaluate(int episodes, Evaluation* out, std::string* error) {
  const sim::TaskSpec& spec = evalTask_->spec();
  std::vector<double> returns, lengths;
  std::vector<double> obs(spec.obsDim), act(spec.actDim);
  std::vector<float> obsF(spec.obsDim);
  for (int ep = 0; ep < episodes; ++ep) {
    evalTask_->reset(evalRng_, obs.data());
    double ret = 0;
    int len = 0;
    for (;;) {
      for (int i = 0; i < spec.obsDim; ++i) obsF[i] = static_cast<float>(obs[i]);
      const std::vector<float>& a =
          step_->decide(obsF.data(), /*warmup=*/false, Acting::kDeterministic, evalRng_);
      for (int i = 0; i < spec.actDim; ++i) act[i] = a[i];
      sim::StepResult r;
      std::string why;
      if (!evalTask_->step(act.data(), spec.actDim, obs.data(), &r, &why)) {
        if (error)
          *error = "evaluation at " + std::to_string(progress_.steps) + " steps, episode " +
                   std::to_string(ep + 1) + ", step " + std::to_string(len + 1) + ": " + why;
        return false;
      }
      ret += r.reward;
      ++len;
      if (r.terminated || r.truncated) break;
    }
    returns.push_back(ret);
    lengths.push_back(len);
  }
  Evaluation e;
  e.steps = progress_.steps;
  double s = 0, s2 = 0, l = 0;
  for (double v : returns) s += v, s2 += v * v;
  for (double v : lengths) l += v;
  e.mean = s / episodes;
  e.stdDev = std::sqrt(std::max(0.0, s2 / episodes - e.mean * e.mean));
  e.minReturn = *std::min_element(returns.begin(), returns.end());
  e.maxReturn = *std::max_element(returns.begin(), returns.end());
  e.meanLength = l / episodes;
  *out = e;
  return true;
}

void Trainer::writeCsvRow(const Evaluation& e) const {
  if (config_.run.csv.empty()) return;
  std::ofstream csv(config_.run.csv, std::ios::app);
  csv << e.steps << ',' << loop_->learner().updates() << ',' << e.mean << ',' << e.stdDev << ','
      << e.minReturn << ',' << e.maxReturn << ',' << e.meanLength << ',' << (now() - startTime_)
      << '\n';
}

bool Trainer::run(const std::function<void(const Progress&)>& onProgress, std::string* error,
                  const std::atomic<bool>* stop) {
  const RunSettings& run = config_.run;
  stopped_ = false;
  clock_.start();
  while (progress_.steps < run.steps) {
    if (stop && stop->load(std::memory_order_relaxed)) {
      stopped_ = true;
      break;
    }
    clock_.lap(&StepBreakdown::other);
    if (!stepTimed(error)) return false;
    const double t = clock_.lastLapSeconds();
    const double elapsed = std::max(1e-9, t - startTime_);
    progress_.stepsPerSec = (progress_.steps - startSteps_) / elapsed;
    progress_.updatesPerSec = (learner().updates() - startUpdates_) / elapsed;
    const double interval = std::max(1e-9, t - intervalStart_);
    progress_.intervalStepsPerSec = (progress_.steps - intervalSteps_) / interval;
    progress_.intervalUpdatesPerSec = (learner().updates() - intervalUpdates_) / interval;
    bool report = run.logEvery > 0 && progress_.steps % run.logEvery == 0;
    bool stop = false;
    if (run.evalEvery > 0 && progress_.steps % run.evalEvery == 0) {
      clock_.lap(&StepBreakdown::other);
      if (!evaluate(static_cast<int>(run.evalEpisodes), &progress_.lastEval, error)) return false;
      clock_.lap(&StepBreakdown::eval);
      progress_.haveEval = true;
      evals_.push_back(progress_.lastEval);
      writeCsvRow(progress_.lastEval);
      clock_.lap(&StepBreakdown::log);
      report = true;
      stop = !std::isnan(run.stopReturn) && progress_.lastEval.mean >= run.stopReturn;
    }
    if (report) {
      clock_.lap(&StepBreakdown::other);
      takeBreakdown(/*report=*/true);
      if (onProgress) onProgress(progress_);
      clock_.lap(&StepBreakdown::log);
      intervalStart_ = clock_.lastLapSeconds();
      intervalSteps_ = progress_.steps;
      intervalUpdates_ = learner().updates();
    }
    if (loop_->checkpointDue(t)) {
      clock_.lap(&StepBreakdown::other);
      if (!saveCheckpoint(config_.loop.checkpoint, error)) return false;
      clock_.lap(&StepBreakdown::checkpoint);
    }
    if (stop) break;
  }
  clock_.lap(&StepBreakdown::other);
  if (!config_.loop.checkpoint.empty()) {
    if (!saveCheckpoint(config_.loop.checkpoint, error)) return false;
    clock_.lap(&StepBreakdown::checkpoint);
  }
  takeBreakdown(/*report=*/false);
  return true;
}

void Trainer::takeBreakdown(bool report) {
  progress_.breakdown = clock_.breakdown();
  if (!report) return;
  progress_.intervalBreakdown = progress_.breakdown - reported_;
  reported_ = progress_.breakdown;
}

std::vector<char> Trainer::saveState() const {
  ByteWriter w;
  w.put<uint32_t>(kTrainerStateTag);
  w.putString(config_.task.task);
  w.put<int64_t>(progress_.steps);
  w.put<int64_t>(progress_.episodes);
  w.put<double>(progress_.lastEpisodeReturn);
  w.put<double>(episodeReturn_);
  w.putVector(task_->getState());
  w.putVector(obs_);
  for (uint64_t s : rng_.state()) w.put<uint64_t>(s);
  for (uint64_t s : evalRng_.state()) w.put<uint64_t>(s);
  return w.bytes();
}

bool Trainer::loadState(const std::vector<char>& bytes, std::string* error) {
  ByteReader r(bytes.data(), bytes.size());
  uint32_t tag = 0;
  std::string task;
  int64_t steps = 0, episodes = 0;
  double lastRet = 0, epRet = 0;
  std::vector<double> taskState, obs;
  std::array<uint64_t, Rng::kStateWords> rs, es;
  if (!r.get(&tag) || tag != kTrainerStateTag) {
    if (error) *error = "no trainer section (was it written by a learner node?)";
    return false;
  }
  bool ok = r.getString(&task, 256) && r.get(&steps) && r.get(&episodes) && r.get(&lastRet) &&
            r.get(&epRet) && r.getVector(&taskState, 1 << 20) &&
            r.getVector(&obs, static_cast<size_t>(task_->spec().obsDim));
  for (auto& s : rs) ok = ok && r.get(&s);
  for (auto& s : es) ok = ok && r.get(&s);
  if (!ok || obs.size() != static_cast<size_t>(task_->spec().obsDim)) {
    if (error) *error = "trainer section is truncated or of the wrong size";
    return false;
  }
  if (task != config_.task.task) {
    if (error) *error = "checkpoint is of task '" + task + "', not '" + config_.task.task + "'";
    return false;
  }
  if (!task_->setState(taskState, error)) return false;
  progress_.steps = steps;
  progress_.episodes = episodes;
  progress_.lastEpisodeReturn = lastRet;
  episodeReturn_ = epRet;
  obs_ = obs;
  rng_.setState(rs);
  evalRng_.setState(es);
  return true;
}

bool Trainer::saveCheckpoint(const std::string& path, std::string* error) {
  if (path != config_.loop.checkpoint) {
    if (error)
      *error = "the trainer writes its checkpoint to '" + config_.loop.checkpoint + "' only";
    return false;
  }
  return loop_->saveCheckpoint(saveState(), now(), error);
}

}  // namespace train
}  // namespace e2dc

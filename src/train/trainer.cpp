#include "e2dc/train/trainer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>

#include "e2dc/rl/checkpoint.h"
#include "e2dc/rl/options.h"
#include "e2dc/util/binary_io.h"
#include "e2dc/util/flat_yaml.h"
#include "e2dc/util/threads.h"

namespace e2dc {
namespace train {

namespace {

double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

bool setI64(const std::string& k, const std::string& v, int64_t* out, std::string* e) {
  long long x;
  if (!parseInt(k, v, &x, e)) return false;
  *out = x;
  return true;
}

constexpr uint32_t kTrainerStateTag = 0x54524e31;  // "TRN1"

}  // namespace

bool setTrainerOption(const std::string& key, const std::string& value, TrainerConfig* c,
                      std::string* error) {
  long long ll;
  if (key == "task") return c->task = value, true;
  if (key == "model") return c->model = value, true;
  if (key == "csv") return c->csvPath = value, true;
  if (key == "checkpoint") return c->checkpointPath = value, true;
  if (key == "steps") return setI64(key, value, &c->steps, error);
  if (key == "warmup_steps") return setI64(key, value, &c->warmupSteps, error);
  if (key == "eval_every") return setI64(key, value, &c->evalEvery, error);
  if (key == "replay_capacity") return setI64(key, value, &c->replayCapacity, error);
  if (key == "log_every") return setI64(key, value, &c->logEvery, error);
  if (key == "checkpoint_every") return setI64(key, value, &c->checkpointEvery, error);
  if (key == "updates_per_step" || key == "eval_episodes") {
    if (!parseInt(key, value, &ll, error)) return false;
    (key == "updates_per_step" ? c->updatesPerStep : c->evalEpisodes) = static_cast<int>(ll);
    return true;
  }
  if (key == "resume") return parseBool(key, value, &c->resume, error);
  if (key == "stop_return") return parseDouble(key, value, &c->stopReturn, error);
  return rl::setOption(key, value, &c->learner, &c->actor, error);
}

bool loadTrainerConfigFile(const std::string& path, TrainerConfig* config, std::string* error) {
  std::vector<KeyValue> kvs;
  if (!readFlatYaml(path, &kvs, error)) return false;
  std::stable_partition(kvs.begin(), kvs.end(),
                        [](const KeyValue& kv) { return kv.key == "variant"; });
  for (const auto& kv : kvs) {
    std::string why;
    if (!setTrainerOption(kv.key, kv.value, config, &why)) {
      if (error) *error = path + ":" + std::to_string(kv.line) + ": " + why;
      return false;
    }
  }
  return true;
}

std::unique_ptr<Trainer> Trainer::create(const TrainerConfig& config, std::string* error) {
  auto fail = [&](const std::string& s) -> std::unique_ptr<Trainer> {
    if (error) *error = s;
    return nullptr;
  };
  if (config.steps < 0) return fail("steps must be >= 0");
  if (config.warmupSteps < 0) return fail("warmup_steps must be >= 0");
  if (config.updatesPerStep < 0) return fail("updates_per_step must be >= 0");
  if (config.evalEpisodes < 1) return fail("eval_episodes must be >= 1");
  if (config.replayCapacity < 1) return fail("replay_capacity must be >= 1");
  if (config.resume && config.checkpointPath.empty()) return fail("resume needs a checkpoint path");

  std::unique_ptr<Trainer> t(new Trainer());
  t->config_ = config;
  std::string why;
  t->task_ = sim::makeTask(config.task, config.model, &why);
  if (!t->task_) return fail(why);
  t->evalTask_ = sim::makeTask(config.task, config.model, &why);
  const sim::TaskSpec& spec = t->task_->spec();
  rl::LearnerConfig& lc = t->config_.learner;
  lc.obsDim = spec.obsDim;
  lc.actDim = spec.actDim;
  if (!rl::validate(lc, &why) || !rl::validate(t->config_.actor, &why)) return fail(why);
  if (t->config_.actor.ucb && !rl::isDistributional(lc.variant))
    return fail("ucb needs a quantile critic; variant " + rl::variantName(lc.variant) +
                " has none");
  setThreads(lc.threads);
  t->learner_ = std::make_unique<rl::Learner<float>>(lc);
  t->actor_ = std::make_unique<rl::Actor>(lc, t->config_.actor);
  t->replay_ = std::make_unique<rl::ReplayBuffer>(spec.obsDim, spec.actDim, config.replayCapacity);
  t->replay_->reserveBatch(lc.batchSize);
  t->rng_.reseed(lc.seed * 0x9e3779b97f4a7c15ULL + 1);
  t->evalRng_.reseed(lc.seed * 0x9e3779b97f4a7c15ULL + 2);
  t->obs_.resize(spec.obsDim);
  t->nextObs_.resize(spec.obsDim);
  t->actD_.resize(spec.actDim);
  t->obsF_.resize(spec.obsDim);
  t->nextObsF_.resize(spec.obsDim);
  t->actF_.resize(spec.actDim);
  t->task_->reset(t->rng_, t->obs_.data());
  if (config.resume) {
    std::vector<char> extra;
    if (!rl::loadCheckpoint(config.checkpointPath, t->learner_.get(), t->replay_.get(), &extra,
                            &why))
      return fail(why);
    if (!t->loadState(extra, &why))
      return fail("checkpoint '" + config.checkpointPath + "': " + why);
  }
  t->actor_->syncFrom(*t->learner_);
  if (!config.csvPath.empty()) {
    std::ifstream exists(config.csvPath);
    if (!config.resume || !exists) {
      std::ofstream csv(config.csvPath, std::ios::trunc);
      if (!csv) return fail("cannot write CSV '" + config.csvPath + "'");
      csv << "steps,updates,eval_mean,eval_std,eval_min,eval_max,eval_length,wall_s\n";
    }
  }
  t->startTime_ = now();
  t->startSteps_ = t->progress_.steps;
  t->startUpdates_ = t->learner_->updates();
  return t;
}

bool Trainer::step(std::string* error) {
  const sim::TaskSpec& spec = task_->spec();
  const int A = spec.actDim;
  for (int i = 0; i < spec.obsDim; ++i) obsF_[i] = static_cast<float>(obs_[i]);
  if (progress_.steps < config_.warmupSteps) {
    for (int i = 0; i < A; ++i) actF_[i] = static_cast<float>(rng_.uniform(-1.0, 1.0));
  } else {
    const rl::Decision& d = actor_->act(obsF_.data(), rng_);
    std::copy(d.action(), d.action() + A, actF_.begin());
  }
  for (int i = 0; i < A; ++i) actD_[i] = actF_[i];
  sim::StepResult r;
  if (!task_->step(actD_.data(), A, nextObs_.data(), &r, error)) return false;
  for (int i = 0; i < spec.obsDim; ++i) nextObsF_[i] = static_cast<float>(nextObs_[i]);
  if (!replay_->add(obsF_.data(), spec.obsDim, actF_.data(), A, static_cast<float>(r.reward),
                    nextObsF_.data(), spec.obsDim, r.terminated, error))
    return false;
  episodeReturn_ += r.reward;
  ++progress_.steps;
  if (r.diverged) {
    ++progress_.diverged;
    progress_.lastWarning = r.warning;
  }
  if (r.terminated || r.truncated) {
    progress_.lastEpisodeReturn = episodeReturn_;
    ++progress_.episodes;
    episodeReturn_ = 0;
    task_->reset(rng_, obs_.data());
  } else {
    obs_.swap(nextObs_);
  }
  if (progress_.steps >= config_.warmupSteps && config_.updatesPerStep > 0) {
    for (int u = 0; u < config_.updatesPerStep; ++u) {
      replay_->sample(config_.learner.batchSize, rng_, &batch_);
      progress_.stats = learner_->update(batch_);
    }
    actor_->syncFrom(*learner_);
  }
  progress_.updates = learner_->updates();
  return true;
}

Evaluation Trainer::evaluate(int episodes) {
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
      const rl::Decision& d = actor_->actDeterministic(obsF.data());
      for (int i = 0; i < spec.actDim; ++i) act[i] = d.action()[i];
      sim::StepResult r;
      std::string why;
      if (!evalTask_->step(act.data(), spec.actDim, obs.data(), &r, &why)) break;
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
  return e;
}

void Trainer::writeCsvRow(const Evaluation& e) const {
  if (config_.csvPath.empty()) return;
  std::ofstream csv(config_.csvPath, std::ios::app);
  csv << e.steps << ',' << learner_->updates() << ',' << e.mean << ',' << e.stdDev << ','
      << e.minReturn << ',' << e.maxReturn << ',' << e.meanLength << ',' << (now() - startTime_)
      << '\n';
}

bool Trainer::run(const std::function<void(const Progress&)>& onProgress, std::string* error) {
  while (progress_.steps < config_.steps) {
    if (!step(error)) return false;
    const double elapsed = std::max(1e-9, now() - startTime_);
    progress_.stepsPerSec = (progress_.steps - startSteps_) / elapsed;
    progress_.updatesPerSec = (learner_->updates() - startUpdates_) / elapsed;
    bool report = config_.logEvery > 0 && progress_.steps % config_.logEvery == 0;
    bool stop = false;
    if (config_.evalEvery > 0 && progress_.steps % config_.evalEvery == 0) {
      progress_.lastEval = evaluate(config_.evalEpisodes);
      progress_.haveEval = true;
      evals_.push_back(progress_.lastEval);
      writeCsvRow(progress_.lastEval);
      report = true;
      stop = !std::isnan(config_.stopReturn) && progress_.lastEval.mean >= config_.stopReturn;
    }
    if (report && onProgress) onProgress(progress_);
    if (!config_.checkpointPath.empty() && config_.checkpointEvery > 0 &&
        progress_.steps % config_.checkpointEvery == 0 &&
        !saveCheckpoint(config_.checkpointPath, error))
      return false;
    if (stop) break;
  }
  if (!config_.checkpointPath.empty() && !saveCheckpoint(config_.checkpointPath, error))
    return false;
  return true;
}

std::vector<char> Trainer::saveState() const {
  ByteWriter w;
  w.put<uint32_t>(kTrainerStateTag);
  w.putString(config_.task);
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
  if (task != config_.task) {
    if (error) *error = "checkpoint is of task '" + task + "', not '" + config_.task + "'";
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

bool Trainer::saveCheckpoint(const std::string& path, std::string* error) const {
  return rl::saveCheckpoint(path, *learner_, *replay_, saveState(), error);
}

}  // namespace train
}  // namespace e2dc

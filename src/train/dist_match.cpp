#include "e2dc/train/dist_match.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <mutex>
#include <thread>

#include "e2dc/rl/gaussian_policy.h"
#include "e2dc/rl/quantile_critic.h"
#include "e2dc/rl/wasserstein.h"
#include "e2dc/sim/task.h"

namespace e2dc {
namespace train {

namespace {

uint64_t mix64(uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

void copyParams(const nn::ParamSet<float>& from, nn::ParamSet<float>* to) {
  std::copy(from.value(), from.value() + from.size(), to->value());
}

// One thread's own task and policy, so rollouts share nothing but the read-only inputs.
struct Worker {
  std::unique_ptr<sim::Task> task;
  std::unique_ptr<rl::GaussianPolicy<float>> policy;
  std::vector<double> obs, act;
  std::vector<float> obsF, actF, eps;
  float logProb = 0;
};

}  // namespace

uint64_t rolloutSeed(uint64_t seed, int64_t r) {
  return mix64(mix64(seed) ^ static_cast<uint64_t>(r));
}

void summarizeMatch(DistMatchResult* m) {
  const int R = static_cast<int>(m->returns.size()), N = static_cast<int>(m->quantiles.size());
  m->w1 = rl::wasserstein1(m->returns, m->quantiles);
  m->rolloutMean = rl::atomMean(m->returns.data(), R);
  m->rolloutStd = rl::atomStdDev(m->returns.data(), R);
  m->criticMean = rl::atomMean(m->quantiles.data(), N);
  m->criticStd = rl::atomStdDev(m->quantiles.data(), N);
}

std::unique_ptr<Trainer> loadTrainedCheckpoint(TrainerConfig config, const std::string& path,
                                               std::string* error) {
  config.loop.checkpoint = path;
  config.loop.resume = true;
  config.run.csv.clear();  // create() would otherwise start that CSV afresh
  config.run.logEvery = 0;
  // The replay buffer is loaded only to check the file: size it by the most transitions the file
  // can hold (each is 2 obs + act + reward + terminal floats), not by replay_capacity, so that a
  // large task's checkpoint does not allocate a buffer of a million transitions.
  std::string why;
  auto task = makeTask(config.task, &why);
  std::ifstream file(path, std::ios::binary | std::ios::ate);
  if (task && file) {
    const sim::TaskSpec& spec = task->spec();
    const int64_t perTransition = 4 * (2 * spec.obsDim + spec.actDim + 2);
    const int64_t fits = static_cast<int64_t>(file.tellg()) / perTransition + 1;
    config.loop.replayCapacity = std::min(config.loop.replayCapacity, fits);
  }
  auto trainer = Trainer::create(config, error);
  if (trainer && !rl::isDistributional(trainer->config().learner.variant)) {
    if (error) *error = "variant sac has a scalar critic: there are no quantiles to compare";
    return nullptr;
  }
  return trainer;
}

bool matchDistribution(const TrainerConfig& config, const rl::Learner<float>& learner,
                       const DistMatchOptions& opt, const std::function<void(int, int)>& progress,
                       DistMatchResult* out, std::string* error) {
  auto fail = [&](const std::string& s) {
    if (error) *error = s;
    return false;
  };
  const rl::LearnerConfig& lc = learner.config();
  if (!learner.critic(0).isQuantile()) return fail("the critic is scalar: no quantiles to compare");
  if (opt.rollouts < 1) return fail("rollouts must be >= 1");
  const int nq = opt.criticQuantiles > 0 ? opt.criticQuantiles : lc.numQuantiles;
  const int R = opt.rollouts;
  int nThreads = opt.threads > 0
                     ? opt.threads
                     : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  nThreads = std::min(nThreads, R);

  std::vector<Worker> workers(nThreads);
  std::string why;
  for (auto& w : workers) {
    w.task = makeTask(config.task, &why);
    if (!w.task) return fail(why);
    const sim::TaskSpec& spec = w.task->spec();
    if (spec.obsDim != lc.obsDim || spec.actDim != lc.actDim) {
      return fail("task " + config.task.task + " has obs " + std::to_string(spec.obsDim) +
                  " / act " + std::to_string(spec.actDim) + ", the learner obs " +
                  std::to_string(lc.obsDim) + " / act " + std::to_string(lc.actDim));
    }
    w.policy = std::make_unique<rl::GaussianPolicy<float>>(lc.obsDim, lc.actDim, lc.hidden, 1);
    copyParams(learner.policy().params(), &w.policy->params());
    w.obs.resize(lc.obsDim);
    w.obsF.resize(lc.obsDim);
    w.act.resize(lc.actDim);
    w.actF.resize(lc.actDim);
    w.eps.resize(lc.actDim);
  }

  DistMatchResult m;
  m.gamma = lc.gamma;
  m.alpha = learner.alpha();
  m.threads = nThreads;
  // The start state and the first action, shared by every rollout and the critic.
  Worker& w0 = workers[0];
  {
    Rng resetRng(opt.startSeed);
    w0.task->reset(resetRng, w0.obs.data());
    m.startObs = w0.obs;
    for (int i = 0; i < lc.obsDim; ++i) w0.obsF[i] = static_cast<float>(w0.obs[i]);
    if (opt.sampleFirstAction) {
      Rng rng(rolloutSeed(opt.seed, -1));
      for (auto& e : w0.eps) e = static_cast<float>(rng.normal());
      w0.policy->sample(w0.obsF.data(), w0.eps.data(), 1, w0.actF.data(), &w0.logProb);
    } else {
      w0.policy->deterministic(w0.obsF.data(), 1, w0.actF.data());
    }
    m.firstAction.assign(w0.actF.begin(), w0.actF.end());
  }

  // The critic: min(Z1, Z2) at n midpoint fractions, sorted (the monotone rearrangement, as the
  // actor's summaries do).
  {
    std::vector<float> sa(w0.obsF), tau(nq), z[2];
    sa.insert(sa.end(), w0.actF.begin(), w0.actF.end());
    for (int i = 0; i < nq; ++i) tau[i] = (i + 0.5f) / nq;
    for (int c = 0; c < 2; ++c) {
      rl::QuantileCritic<float> q(lc.obsDim, lc.actDim, lc.hidden, lc.embedDim, 1, nq);
      if (!q.params().sameLayout(learner.critic(c).params()))
        return fail("the learner's critic has another layout than its configuration");
      copyParams(learner.critic(c).params(), &q.params());
      z[c].resize(nq);
      q.forward(sa.data(), tau.data(), 1, nq, z[c].data());
    }
    m.fractions.resize(nq);
    m.quantiles.resize(nq);
    for (int i = 0; i < nq; ++i) {
      m.fractions[i] = (i + 0.5) / nq;
      m.quantiles[i] = std::min(z[0][i], z[1][i]);
    }
    std::sort(m.quantiles.begin(), m.quantiles.end());
  }

  m.returns.assign(R, 0.0);
  m.lengths.assign(R, 0);
  std::vector<char> term(R, 0), div(R, 0);
  std::atomic<int> next{0};
  std::mutex mu;
  int done = 0;
  std::string stepError;
  auto run = [&](Worker& w) {
    for (int r = next++; r < R; r = next++) {
      Rng rng(rolloutSeed(opt.seed, r));
      Rng resetRng(opt.startSeed);
      w.task->reset(resetRng, w.obs.data());
      double ret = 0, discount = 1;
      int len = 0;
      for (int i = 0; i < lc.actDim; ++i) w.act[i] = m.firstAction[i];
      for (;;) {
        sim::StepResult res;
        std::string e;
        if (!w.task->step(w.act.data(), lc.actDim, w.obs.data(), &res, &e)) {
          std::lock_guard<std::mutex> lock(mu);
          if (stepError.empty()) stepError = "rollout " + std::to_string(r) + ": " + e;
          break;
        }
        ret += discount * res.reward;
        ++len;
        if (res.terminated || res.truncated) {
          term[r] = res.terminated;
          div[r] = res.diverged;
          break;
        }
        discount *= lc.gamma;
        for (int i = 0; i < lc.obsDim; ++i) w.obsF[i] = static_cast<float>(w.obs[i]);
        for (auto& x : w.eps) x = static_cast<float>(rng.normal());
        w.policy->sample(w.obsF.data(), w.eps.data(), 1, w.actF.data(), &w.logProb);
        if (opt.soft) ret -= discount * m.alpha * w.logProb;
        for (int i = 0; i < lc.actDim; ++i) w.act[i] = w.actF[i];
      }
      m.returns[r] = ret;
      m.lengths[r] = len;
      std::lock_guard<std::mutex> lock(mu);
      ++done;
      if (progress && (done * 10 / R != (done - 1) * 10 / R)) progress(done, R);
    }
  };
  std::vector<std::thread> threads;
  for (int t = 1; t < nThreads; ++t) threads.emplace_back(run, std::ref(workers[t]));
  run(workers[0]);
  for (auto& t : threads) t.join();
  if (!stepError.empty()) return fail(stepError);
  for (int r = 0; r < R; ++r) {
    m.terminated += term[r];
    m.diverged += div[r];
  }
  summarizeMatch(&m);
  *out = std::move(m);
  return true;
}

bool writeMatchCsv(const std::string& path, const DistMatchResult& m,
                   const std::string& description, std::string* error) {
  std::ofstream f(path, std::ios::trunc);
  if (!f) {
    if (error) *error = "cannot write CSV '" + path + "'";
    return false;
  }
  f << std::setprecision(10);
  f << "# " << description << "\n";
  f << "# w1=" << m.w1 << " rollout_mean=" << m.rolloutMean << " rollout_std=" << m.rolloutStd
    << " critic_mean=" << m.criticMean << " critic_std=" << m.criticStd
    << " rollouts=" << m.returns.size() << " quantiles=" << m.quantiles.size()
    << " gamma=" << m.gamma << " alpha=" << m.alpha << "\n";
  f << "kind,index,fraction,value,length\n";
  for (size_t r = 0; r < m.returns.size(); ++r)
    f << "rollout," << r << ",," << m.returns[r] << ',' << m.lengths[r] << '\n';
  for (size_t i = 0; i < m.quantiles.size(); ++i)
    f << "critic," << i << ',' << m.fractions[i] << ',' << m.quantiles[i] << ",\n";
  if (!f.good()) {
    if (error) *error = "writing CSV '" + path + "' failed";
    return false;
  }
  return true;
}

}  // namespace train
}  // namespace e2dc

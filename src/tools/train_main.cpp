// e2dc_train: the single-process trainer. Every setting is a flag `--key value` (the keys of
// config/*.yaml); `--config FILE` applies a YAML file first, in the order given.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>

#include "e2dc/rl/options.h"
#include "e2dc/train/trainer.h"
#include "e2dc/util/threads.h"

using e2dc::train::Progress;

static void usage() {
  std::printf(
      "usage: e2dc_train [--config FILE]... [--KEY VALUE]...\n"
      "  trainer keys: task model steps warmup_steps updates_per_step eval_every eval_episodes\n"
      "                replay_capacity log_every csv checkpoint checkpoint_every resume "
      "stop_return\n"
      "  learner/actor keys (defaults shown for variant e2dc):\n");
  e2dc::train::TrainerConfig c;
  for (const auto& kv : e2dc::rl::listOptions(c.learner, c.actor))
    std::printf("    %-18s %s\n", kv.first.c_str(), kv.second.c_str());
}

int main(int argc, char** argv) {
  e2dc::train::TrainerConfig config;
  std::string error;
  // Apply --variant before everything else so that explicit flags override its defaults.
  for (int i = 1; i + 1 < argc; ++i) {
    if (std::strcmp(argv[i], "--variant") == 0 &&
        !e2dc::train::setTrainerOption("variant", argv[i + 1], &config, &error)) {
      std::fprintf(stderr, "e2dc_train: %s\n", error.c_str());
      return 2;
    }
  }
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "-h" || a == "--help") {
      usage();
      return 0;
    }
    if (a.rfind("--", 0) != 0 || i + 1 >= argc) {
      std::fprintf(stderr, "e2dc_train: expected '--key value', got '%s' (see --help)\n", argv[i]);
      return 2;
    }
    const std::string key = a.substr(2), value = argv[++i];
    bool ok = key == "config" ? e2dc::train::loadTrainerConfigFile(value, &config, &error)
                              : e2dc::train::setTrainerOption(key, value, &config, &error);
    if (!ok) {
      std::fprintf(stderr, "e2dc_train: %s\n", error.c_str());
      return 2;
    }
  }
  auto trainer = e2dc::train::Trainer::create(config, &error);
  if (!trainer) {
    std::fprintf(stderr, "e2dc_train: %s\n", error.c_str());
    return 2;
  }
  const auto& c = trainer->config();
  std::printf(
      "e2dc_train: task %s, variant %s, seed %llu, %lld steps (warm-up %lld), batch %d, "
      "hidden %d, N %d, M %d x K %d, ucb %s (L %d, lambda %g), threads %d\n",
      c.task.c_str(), e2dc::rl::variantName(c.learner.variant).c_str(),
      static_cast<unsigned long long>(c.learner.seed), static_cast<long long>(c.steps),
      static_cast<long long>(c.warmupSteps), c.learner.batchSize, c.learner.hidden,
      c.learner.numQuantiles, c.learner.targetQuantiles, c.learner.targetActions,
      c.actor.ucb ? "on" : "off", c.actor.candidates, c.actor.lambda,
      c.learner.threads > 0 ? c.learner.threads : e2dc::hardwareThreads());
  std::fflush(stdout);
  const bool ok = trainer->run(
      [](const Progress& p) {
        char eval[64] = "   -";
        if (p.haveEval) std::snprintf(eval, sizeof(eval), "%8.1f", p.lastEval.mean);
        std::printf(
            "steps %8lld | %7.1f steps/s | %7.1f updates/s | episodes %6lld | eval %s | "
            "critic %.4f %.4f | policy %.4f | alpha %.4f | z_std %.3f\n",
            static_cast<long long>(p.steps), p.stepsPerSec, p.updatesPerSec,
            static_cast<long long>(p.episodes), eval, p.stats.criticLoss[0], p.stats.criticLoss[1],
            p.stats.policyLoss, p.stats.alpha, p.stats.zStd);
        std::fflush(stdout);
      },
      &error);
  if (!ok) {
    std::fprintf(stderr, "e2dc_train: %s\n", error.c_str());
    return 1;
  }
  const auto& evals = trainer->evaluations();
  if (!evals.empty())
    std::printf("final evaluation at %lld steps: %.1f +- %.1f over %d episodes\n",
                static_cast<long long>(evals.back().steps), evals.back().mean, evals.back().stdDev,
                c.evalEpisodes);
  return 0;
}

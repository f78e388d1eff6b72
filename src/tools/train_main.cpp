// e2dc_train: the single-process trainer. Every setting is a flag `--key value` (the keys of
// config/*.yaml and of train/settings.h's table); `--config FILE` applies a YAML file, in order.
// `--settings-markdown` prints the table of every program's settings (docs/parameters.md's);
// `--build-info` what this program was built from; `--print-settings` (anywhere among the flags)
// prints every resolved setting as flat YAML instead of training. SIGTERM or SIGINT ends a run
// after the step in progress with its checkpoint written (exit status 3, resumable with
// `--resume true`); a second SIGINT ends it at once. At its end it prints where its wall time went
// by phase (trainer.h's Progress::breakdown); `--log_breakdown true` adds that of each interval
// after each progress line.
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "build_info.h"
#include "e2dc/train/settings.h"
#include "e2dc/train/trainer.h"
#include "e2dc/util/threads.h"

using e2dc::train::Progress;

namespace {

std::atomic<bool> stopRequested{false};
volatile std::sig_atomic_t stopSignal = 0;

// Batch schedulers ask a job to end with SIGTERM before they kill it (SLURM's --signal, scancel,
// preemption), sometimes to every process of the job and through a wrapper too: the run saves
// and ends, and a repeated SIGTERM changes nothing. A second SIGINT (Ctrl-C twice) ends it at
// once, without waiting for the save.
extern "C" void onStopSignal(int sig) {
  if (sig == SIGINT && stopRequested.load()) _exit(128 + sig);
  if (!stopRequested.load()) stopSignal = sig;
  stopRequested.store(true);
}

}  // namespace

static void usage() {
  std::printf(
      "usage: e2dc_train [--config FILE]... [--KEY VALUE]... [--print-settings]\n"
      "       e2dc_train --build-info | --settings-markdown\n"
      "  Files and flags apply in order, except that the variant's defaults come first whatever\n"
      "  its position. --print-settings prints every resolved setting (KEY: VALUE) and exits;\n"
      "  --build-info prints the commit and build this program was made from. The settings\n"
      "  e2dc_train reads (docs/parameters.md lists every program's):\n\n");
  for (const auto& i : e2dc::train::settingsTable()) {
    if (!(i.programs & e2dc::train::kTrainer)) continue;
    std::string kind = i.type + (i.unit.empty() ? "" : ", " + i.unit);
    if (!i.range.empty()) kind += ", " + i.range;
    std::printf("  --%-24s %s\n  %-26s (%s; default %s)\n", i.key.c_str(), i.doc.c_str(), "",
                kind.c_str(), i.defaultValue.empty() ? "''" : i.defaultValue.c_str());
  }
}

int main(int argc, char** argv) {
  std::string error;
  bool help = false;
  if (argc == 2 && std::strcmp(argv[1], "--settings-markdown") == 0) {
    std::printf("%s", e2dc::train::settingsMarkdown().c_str());
    return 0;
  }
  if (argc == 2 && std::strcmp(argv[1], "--build-info") == 0) {
    std::printf("%s", e2dc::buildInfo());
    return 0;
  }
  std::vector<const char*> args;
  bool printSettings = false;
  for (int i = 0; i < argc; ++i) {
    if (i > 0 && std::strcmp(argv[i], "--print-settings") == 0)
      printSettings = true;
    else
      args.push_back(argv[i]);
  }
  e2dc::train::SettingsBuilder builder(e2dc::train::kTrainer);
  if (!builder.addFlags(static_cast<int>(args.size()), args.data(), &help, &error)) {
    std::fprintf(stderr, "e2dc_train: %s\n", error.c_str());
    return 2;
  }
  if (help) {
    usage();
    return 0;
  }
  const e2dc::train::TrainerConfig config = builder.build();
  if (printSettings) {
    if (!e2dc::train::validate(config, e2dc::train::kTrainer, &error)) {
      std::fprintf(stderr, "e2dc_train: %s\n", error.c_str());
      return 2;
    }
    for (const auto& i : e2dc::train::settingsTable())
      if (i.programs & e2dc::train::kTrainer)
        std::printf("%s: %s\n", i.key.c_str(), e2dc::train::settingText(config, i.key).c_str());
    return 0;
  }
  auto trainer = e2dc::train::Trainer::create(config, &error);
  if (!trainer) {
    std::fprintf(stderr, "e2dc_train: %s\n", error.c_str());
    return 2;
  }
  for (const std::string& note : trainer->loop().startNotes())
    std::fprintf(stderr, "e2dc_train: %s\n", note.c_str());
  const auto& c = trainer->config();
  std::printf(
      "e2dc_train: task %s, variant %s, seed %llu, %lld steps (warm-up %lld), batch %d, "
      "hidden %d, N %d, M %d x K %d, selection %s (L %d, lambda %g), threads %d\n",
      c.task.task.c_str(), e2dc::rl::variantName(c.learner.variant).c_str(),
      static_cast<unsigned long long>(c.learner.seed), static_cast<long long>(c.run.steps),
      static_cast<long long>(c.loop.warmupSteps), c.learner.batchSize, c.learner.hidden,
      c.learner.numQuantiles, c.learner.targetQuantiles, c.learner.targetActions,
      e2dc::rl::selectionName(c.actor.selection).c_str(), c.actor.candidates, c.actor.lambda,
      c.learner.threads > 0 ? c.learner.threads : e2dc::hardwareThreads());
  std::fflush(stdout);
  std::signal(SIGTERM, onStopSignal);
  std::signal(SIGINT, onStopSignal);
  const bool logBreakdown = c.run.logBreakdown;
  const bool ok = trainer->run(
      [logBreakdown](const Progress& p) {
        char eval[64] = "   -";
        if (p.haveEval) std::snprintf(eval, sizeof(eval), "%8.1f", p.lastEval.mean);
        std::printf(
            "steps %8lld | %7.1f steps/s %7.1f updates/s | since start %7.1f steps/s %7.1f "
            "updates/s | episodes %6lld | eval %s | critic %.4f %.4f | policy %.4f | alpha %.4f | "
            "z_std %.3f\n",
            static_cast<long long>(p.steps), p.intervalStepsPerSec, p.intervalUpdatesPerSec,
            p.stepsPerSec, p.updatesPerSec, static_cast<long long>(p.episodes), eval,
            p.stats.criticLoss[0], p.stats.criticLoss[1], p.stats.policyLoss, p.stats.alpha,
            p.stats.zStd);
        if (logBreakdown)
          std::printf("  time by phase since the previous line: %s\n",
                      e2dc::train::describe(p.intervalBreakdown).c_str());
        std::fflush(stdout);
      },
      &error, &stopRequested);
  if (!ok) {
    std::fprintf(stderr, "e2dc_train: %s\n", error.c_str());
    return 1;
  }
  std::printf("e2dc_train: time by phase: %s\n",
              e2dc::train::describe(trainer->progress().breakdown).c_str());
  if (trainer->stopped()) {
    const auto& p = trainer->progress();
    if (c.loop.checkpoint.empty())
      std::printf(
          "e2dc_train: stopped by signal %d at %lld steps, %lld updates; no checkpoint "
          "was asked for\n",
          static_cast<int>(stopSignal), static_cast<long long>(p.steps),
          static_cast<long long>(trainer->learner().updates()));
    else
      std::printf(
          "e2dc_train: stopped by signal %d at %lld steps, %lld updates; checkpoint '%s' "
          "written (continue with --resume true)\n",
          static_cast<int>(stopSignal), static_cast<long long>(p.steps),
          static_cast<long long>(trainer->learner().updates()), c.loop.checkpoint.c_str());
    return 3;
  }
  const auto& evals = trainer->evaluations();
  if (!evals.empty())
    std::printf("final evaluation at %lld steps: %.1f +- %.1f over %d episodes\n",
                static_cast<long long>(evals.back().steps), evals.back().mean, evals.back().stdDev,
                static_cast<int>(c.run.evalEpisodes));
  return 0;
}

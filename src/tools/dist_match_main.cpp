// e2dc_dist_match: the paper's distribution matching (Table 2, Figure 2) for a checkpoint written
// by e2dc_train. Takes e2dc_train's --config files and flags (to know the task and the sizes) and
// its own flags; prints the 1-Wasserstein distance between R Monte-Carlo returns from one fixed
// state-action and the critic's quantiles there, their means and stds.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

#include "e2dc/train/dist_match.h"
#include "e2dc/train/settings.h"
#include "e2dc/util/flat_yaml.h"

namespace {

const char* kUsage =
    "usage: e2dc_dist_match --checkpoint PATH [--config FILE]... [--KEY VALUE]...\n"
    "  Give the --config files and flags the checkpoint was trained with (e2dc_train's keys:\n"
    "  task, model, variant, hidden, embed_dim, num_quantiles, gamma, ...). A checkpoint of\n"
    "  another task, variant, size or gamma is refused with the mismatch, so the returns are\n"
    "  discounted by the gamma the checkpoint was trained with.\n"
    "  --checkpoint PATH       the e2dc_train checkpoint (required)\n"
    "  --start_seed S          start state: the task's reset with Rng(S) (default 0)\n"
    "  --first_action MODE     deterministic: tanh(mu) at the start state (default);\n"
    "                          sample: one policy sample (drawn from --rollout_seed)\n"
    "  --rollouts R            Monte-Carlo rollouts of the stochastic policy (default 500)\n"
    "  --critic_quantiles N    critic fractions (i + 0.5)/N (default: num_quantiles)\n"
    "  --rollout_seed S        rollout r samples from a generator seeded by (S, r) (default 0)\n"
    "  --rollout_threads T     threads for the rollouts (default 0: all cores); the results\n"
    "                          do not depend on T\n"
    "  --soft BOOL             add the soft targets' entropy terms -alpha gamma^t log "
    "pi(a_t|s_t),\n"
    "                          t >= 1, to each return (default false: plain discounted reward)\n"
    "  --csv PATH              write the returns and the critic quantiles as CSV\n"
    "  --png PATH              draw both distributions (runs scripts/plot_dist_match.py)\n"
    "  --plot_script PATH      the plotting script (default: the installed one beside this\n"
    "                          program, else the source tree's)\n"
    "  --python PATH           the interpreter for it (default /usr/bin/python3)\n"
    "The last line is: W1 x | rollouts mean x std x (R n) | critic mean x std x (N n)\n";

std::string quoted(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

int fail(const std::string& s, int status) {
  std::fprintf(stderr, "e2dc_dist_match: %s\n", s.c_str());
  return status;
}

}  // namespace

int main(int argc, char** argv) {
  using e2dc::train::ProgramFlag;
  e2dc::train::TrainerConfig config;
  e2dc::train::DistMatchOptions opt;
  std::string checkpoint, csv, png, firstAction = "deterministic";
  std::string script = std::string(E2DC_MODEL_DIR) + "/../scripts/plot_dist_match.py";
  {  // the install space has the script beside this program, in lib/e2dc/
    char self[4096];
    const ssize_t n = readlink("/proc/self/exe", self, sizeof(self) - 1);
    std::string beside = n > 0 ? std::string(self, n) : "";
    beside = beside.substr(0, beside.rfind('/') + 1) + "plot_dist_match.py";
    if (n > 0 && access(beside.c_str(), R_OK) == 0) script = beside;
  }
  std::string python = "/usr/bin/python3";
  std::string error;
  bool help = false;
  const long long kSeedMax = std::numeric_limits<long long>::max(), kCountMax = 100000000;
  const std::vector<ProgramFlag> own = {
      ProgramFlag::text("checkpoint", &checkpoint),
      ProgramFlag::text("csv", &csv),
      ProgramFlag::text("png", &png),
      ProgramFlag::text("plot_script", &script),
      ProgramFlag::text("python", &python),
      {"first_action", true,
       [&](const std::string& value, std::string* why) {
         firstAction = value;
         if (value == "deterministic" || value == "sample") return true;
         *why = "first_action = " + value + " is invalid: deterministic or sample";
         return false;
       }},
      ProgramFlag::boolean("soft", &opt.soft),
      ProgramFlag::integer("start_seed", 0, kSeedMax, &opt.startSeed),
      ProgramFlag::integer("rollout_seed", 0, kSeedMax, &opt.seed),
      ProgramFlag::integer("rollouts", 1, kCountMax, &opt.rollouts),
      ProgramFlag::integer("critic_quantiles", 0, kCountMax, &opt.criticQuantiles),
      ProgramFlag::integer("rollout_threads", 0, kCountMax, &opt.threads),
  };
  // The tool's own flags first; every other one goes to the settings table (variant first).
  e2dc::train::SettingsBuilder settings(e2dc::train::kTrainer);
  if (!settings.addFlags(argc, argv, &help, &error, own)) return fail(error, 2);
  if (help) {
    std::printf("%s", kUsage);
    return 0;
  }
  if (checkpoint.empty()) return fail("--checkpoint PATH is required (see --help)", 2);
  config = settings.build();
  opt.sampleFirstAction = firstAction == "sample";

  auto trainer = e2dc::train::loadTrainedCheckpoint(config, checkpoint, &error);
  if (!trainer) return fail(error, 1);
  const auto& c = trainer->config();
  std::printf(
      "e2dc_dist_match: task %s, variant %s, checkpoint %s (%lld updates), gamma %g, start_seed "
      "%llu, first action %s, %d rollouts\n",
      c.task.task.c_str(), e2dc::rl::variantName(c.learner.variant).c_str(), checkpoint.c_str(),
      static_cast<long long>(trainer->learner().updates()), c.learner.gamma,
      static_cast<unsigned long long>(opt.startSeed), firstAction.c_str(), opt.rollouts);
  std::fflush(stdout);

  e2dc::train::DistMatchResult m;
  const auto t0 = std::chrono::steady_clock::now();
  const bool ok = e2dc::train::matchDistribution(
      c, trainer->learner(), opt,
      [](int done, int total) {
        std::fprintf(stderr, "e2dc_dist_match: %d / %d rollouts\n", done, total);
      },
      &m, &error);
  if (!ok) return fail(error, 1);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  std::string action;
  for (double v : m.firstAction) action += (action.empty() ? "" : " ") + std::to_string(v);
  std::printf("first action [%s], alpha %.4f, %s returns; %lld of %d rollouts terminated",
              action.c_str(), m.alpha, opt.soft ? "soft" : "plain",
              static_cast<long long>(m.terminated), opt.rollouts);
  if (m.diverged > 0) std::printf(" (%lld diverged)", static_cast<long long>(m.diverged));
  std::printf(" before the time limit; %.2f s on %d thread(s)\n", seconds, m.threads);

  char desc[512];
  std::snprintf(desc, sizeof(desc),
                "task=%s variant=%s checkpoint=%s start_seed=%llu first_action=%s "
                "rollout_seed=%llu soft=%d",
                c.task.task.c_str(), e2dc::rl::variantName(c.learner.variant).c_str(),
                checkpoint.c_str(), static_cast<unsigned long long>(opt.startSeed),
                firstAction.c_str(), static_cast<unsigned long long>(opt.seed), opt.soft ? 1 : 0);
  std::string csvPath = csv;
  if (csvPath.empty() && !png.empty()) {
    char tmp[] = "/tmp/e2dc_dist_match_XXXXXX";
    const int fd = mkstemp(tmp);
    if (fd < 0) return fail("cannot create a temporary CSV for the plot", 1);
    close(fd);
    csvPath = tmp;
  }
  if (!csvPath.empty() && !e2dc::train::writeMatchCsv(csvPath, m, desc, &error))
    return fail(error, 1);
  if (!csv.empty()) std::printf("wrote %s\n", csv.c_str());
  std::string plotError;
  if (!png.empty()) {
    const std::string cmd =
        quoted(python) + " " + quoted(script) + " " + quoted(csvPath) + " " + quoted(png);
    std::fflush(stdout);
    if (std::system(cmd.c_str()) != 0)
      plotError = "the plot failed: " + cmd;
    else
      std::printf("wrote %s\n", png.c_str());
    if (csv.empty()) std::remove(csvPath.c_str());
  }
  // The summary is the last line on stdout even when the plot failed.
  std::printf("W1 %.3f | rollouts mean %.3f std %.3f (R %d) | critic mean %.3f std %.3f (N %d)\n",
              m.w1, m.rolloutMean, m.rolloutStd, static_cast<int>(m.returns.size()), m.criticMean,
              m.criticStd, static_cast<int>(m.quantiles.size()));
  std::fflush(stdout);
  return plotError.empty() ? 0 : fail(plotError, 1);
}

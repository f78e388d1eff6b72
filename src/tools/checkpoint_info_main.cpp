// e2dc_checkpoint_info: what a learner checkpoint holds, and the runs' checkpoints in the default
// folder (train/run_checkpoints.h). Reads only: nothing is written, renamed or removed.
// Exit status: 0 on success, 1 when the checkpoint does not load or no run is found, 2 on a bad
// command line.
#include <cstdio>
#include <string>
#include <vector>

#include "e2dc/rl/checkpoint.h"
#include "e2dc/rl/replay_audit.h"
#include "e2dc/train/checkpoint_set.h"
#include "e2dc/train/run_checkpoints.h"
#include "e2dc/train/settings.h"

namespace {

const char* kUsage =
    "usage: e2dc_checkpoint_info --checkpoint PATH [--config FILE]... [--KEY VALUE]...\n"
    "       e2dc_checkpoint_info --runs [--latest] [--folder DIR] [--task T] [--variant V] "
    "[--seed S]\n"
    "  --checkpoint PATH  load the checkpoint, given the --config files and flags it was trained\n"
    "                     with (task, variant, sizes, replay_capacity), and print one 'key value'\n"
    "                     line each: checkpoint, updates, transitions (ever), replay_size,\n"
    "                     duplicates (transitions held more than once), summary_updates and\n"
    "                     launch_id (from PATH.yaml; -1 and '' without one)\n"
    "  --runs             the checkpoints of the runs of task/variant/seed (default cartpole,\n"
    "                     e2dc, 0) in the default folder ($ROS_HOME/e2dc/checkpoints, else\n"
    "                     ~/.ros/...), newest first: path, updates, launch id\n"
    "  --latest           with --runs: only the newest one's path\n"
    "  --folder DIR       with --runs: this folder instead\n";

int fail(const std::string& s, int status) {
  std::fprintf(stderr, "e2dc_checkpoint_info: %s\n", s.c_str());
  return status;
}

int listRuns(const e2dc::train::Settings& s, const std::string& folderFlag, bool latest) {
  std::string folder = folderFlag, error;
  if (folder.empty() && !e2dc::train::defaultCheckpointFolder(&folder, &error))
    return fail(error, 1);
  const std::string stem =
      e2dc::train::runStem(s.task.task, e2dc::rl::variantName(s.learner.variant), s.learner.seed);
  const auto runs = e2dc::train::listRuns(folder, stem);
  if (runs.empty()) return fail("no checkpoint of " + stem + " in '" + folder + "'", 1);
  for (const auto& r : runs) {
    if (latest) {
      std::printf("%s\n", r.path.c_str());
      break;
    }
    e2dc::train::CheckpointSummary summary;
    const bool have = e2dc::train::readCheckpointSummary(r.path + ".yaml", &summary, &error);
    std::printf("%s updates %lld launch %s\n", r.path.c_str(),
                have ? static_cast<long long>(summary.updates) : -1LL,
                have && !summary.launchId.empty() ? summary.launchId.c_str() : "-");
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  using e2dc::train::ProgramFlag;
  std::string checkpoint, folder, error;
  bool runs = false, latest = false, help = false;
  // The tool's own flags; every other one goes to the settings table (variant first).
  e2dc::train::SettingsBuilder settings(e2dc::train::kTrainer);
  if (!settings.addFlags(
          argc, argv, &help, &error,
          {ProgramFlag::text("checkpoint", &checkpoint), ProgramFlag::text("folder", &folder),
           ProgramFlag::toggle("runs", &runs), ProgramFlag::toggle("latest", &latest)}))
    return fail(error, 2);
  if (help) {
    std::printf("%s", kUsage);
    return 0;
  }
  const e2dc::train::Settings s = settings.build();
  if (runs == !checkpoint.empty())
    return fail("give either --checkpoint PATH or --runs (see --help)", 2);
  if (latest && !runs) return fail("--latest goes with --runs", 2);
  if (runs) return listRuns(s, folder, latest);

  if (!e2dc::rl::validate(s.learner, &error)) return fail(error, 2);
  e2dc::rl::Learner<float> learner(s.learner);
  e2dc::rl::ReplayBuffer replay(s.learner.obsDim, s.learner.actDim, s.loop.replayCapacity);
  std::vector<char> block;
  if (!e2dc::rl::loadCheckpoint(checkpoint, &learner, &replay, &block, &error))
    return fail(error, 1);
  e2dc::train::CheckpointSummary summary;
  summary.updates = -1;
  std::string why;
  e2dc::train::readCheckpointSummary(checkpoint + ".yaml", &summary, &why);
  std::printf("checkpoint %s\n", checkpoint.c_str());
  std::printf("updates %lld\n", static_cast<long long>(learner.updates()));
  std::printf("transitions %lld\n", static_cast<long long>(replay.added()));
  std::printf("replay_size %lld\n", static_cast<long long>(replay.size()));
  std::printf("duplicates %lld\n", static_cast<long long>(e2dc::rl::duplicateTransitions(replay)));
  std::printf("summary_updates %lld\n", static_cast<long long>(summary.updates));
  std::printf("launch_id %s\n", summary.launchId.c_str());
  return 0;
}

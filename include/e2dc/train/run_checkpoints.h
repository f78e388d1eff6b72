// Where learner_node keeps a run's checkpoint when none is named (checkpoint: auto, the default
// of launch/train.launch), and how a learner that starts again finds it. A run's checkpoint is
//   <ROS home>/e2dc/checkpoints/<task>-<variant>-seed<seed>-<YYYYmmdd-HHMMSS>[-N].ckpt
// (util/ros_home.h; the UTC time the run started; -N when that second is taken), its two
// companions beside it (checkpoint_set.h).
//
// At a learner's start, planCheckpoint decides what it writes and whether it resumes:
//   - a learner started again by its own launch (the same launch_id: roslaunch respawned it after
//     a crash) resumes the newest complete checkpoint of that launch: the one whose summary names
//     the launch, among the runs of its task/variant/seed (checkpoint: auto), or at the path it was
//     given. Before that launch's first save there is none, and it starts afresh;
//   - else checkpoint: auto with resume takes the newest run of the task/variant/seed (`resume:=
//     latest` in the launch file), and without resume makes a new path from the start time;
//   - a path given is used as it is (checkpoint_set.h refuses to replace another run's).
// After a run's first complete save, pruneRuns removes the sets of all but the newest
// checkpoint_keep runs of the same task/variant/seed from the default folder, never the current
// run's, and never a file outside that folder or not named like a run.
#pragma once

#include <cstdint>
#include <ctime>
#include <string>
#include <vector>

#include "e2dc/train/settings.h"

namespace e2dc {
namespace train {

// The word for "a path per run in the default folder" in the checkpoint setting.
constexpr const char* kAutoCheckpoint = "auto";

// <ROS home>/e2dc/checkpoints, created (mode 0700) when missing.
bool defaultCheckpointFolder(std::string* dir, std::string* error);

// "<task>-<variant>-seed<seed>", every character but letters, digits, '_' and '.' as '_'.
std::string runStem(const std::string& task, const std::string& variant, uint64_t seed);

struct RunCheckpoint {
  std::string path;     // <dir>/<stem>-<started>[-serial].ckpt
  std::string started;  // YYYYmmdd-HHMMSS, UTC
  int serial = 1;       // 1 without a suffix
};

// The runs of `stem` in dir, newest first (by start time, then serial). complete: only those whose
// checkpoint file exists; else every run any file of whose set (or its temporaries) exists.
std::vector<RunCheckpoint> listRuns(const std::string& dir, const std::string& stem,
                                    bool complete = true);

// A path for a run of `stem` starting at `start` that no file of another set has.
std::string newRunPath(const std::string& dir, const std::string& stem, std::time_t start);

struct CheckpointPlan {
  std::string path;        // the checkpoint this learner writes ('' : none)
  bool resume = false;     // ... and resumes from
  bool respawn = false;    // resuming its own launch's checkpoint (a respawned learner)
  bool automatic = false;  // a run in the default folder: older runs are pruned after a save
  std::string folder, stem;
  std::vector<std::string> notes;  // what was decided, for the log
};

// Applies the rules above to s->loop.checkpoint and s->loop.resume (both are replaced by the
// plan's), with `folder` as the default folder (only read for checkpoint: auto or a respawn) and
// `now` the start time. False with *error for resume with auto when the folder has no run of the
// task/variant/seed.
bool planCheckpointIn(const std::string& folder, std::time_t now, Settings* s, CheckpointPlan* plan,
                      std::string* error);
// The same with defaultCheckpointFolder() (made only when needed) and the current time.
bool planCheckpoint(Settings* s, CheckpointPlan* plan, std::string* error);

// Removes every file of the sets of the runs of `stem` in dir but the newest `keep` (0: keeps
// all) and `current`'s, each removed path in *removed. False with *error naming a file that
// could not be removed (the others are still tried).
bool pruneRuns(const std::string& dir, const std::string& stem, int64_t keep,
               const std::string& current, std::vector<std::string>* removed, std::string* error);

}  // namespace train
}  // namespace e2dc

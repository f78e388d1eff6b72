#include "e2dc/train/run_checkpoints.h"

#include <dirent.h>
#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>

#include "e2dc/train/checkpoint_set.h"
#include "e2dc/util/container_file.h"
#include "e2dc/util/ros_home.h"

namespace e2dc {
namespace train {

namespace {

constexpr const char* kExtension = ".ckpt";
// Every file a checkpoint set may leave: the set (checkpoint_set.h) and its temporaries.
const char* const kSetSuffixes[] = {"", ".weights", ".yaml"};

bool exists(const std::string& path) {
  struct stat st;
  return ::lstat(path.c_str(), &st) == 0;
}

bool allDigits(const std::string& s, size_t from, size_t count) {
  if (from + count > s.size()) return false;
  for (size_t i = from; i < from + count; ++i)
    if (s[i] < '0' || s[i] > '9') return false;
  return true;
}

// The run's checkpoint name in a file name of its set: "<stem>-<started>[-N].ckpt" followed by
// a set suffix and optionally ".tmp"; false for any other name.
bool parseRunFile(const std::string& name, const std::string& stem, RunCheckpoint* run,
                  std::string* checkpointName) {
  const std::string prefix = stem + "-";
  if (name.compare(0, prefix.size(), prefix) != 0) return false;
  size_t p = prefix.size();
  // YYYYmmdd-HHMMSS
  if (!allDigits(name, p, 8) || name.size() < p + 15 || name[p + 8] != '-' ||
      !allDigits(name, p + 9, 6))
    return false;
  run->started = name.substr(p, 15);
  p += 15;
  run->serial = 1;
  if (p < name.size() && name[p] == '-') {
    size_t q = p + 1;
    while (q < name.size() && name[q] >= '0' && name[q] <= '9') ++q;
    if (q == p + 1 || q - p > 7) return false;
    run->serial = std::atoi(name.substr(p + 1, q - p - 1).c_str());
    if (run->serial < 2) return false;
    p = q;
  }
  if (name.compare(p, std::strlen(kExtension), kExtension) != 0) return false;
  p += std::strlen(kExtension);
  std::string rest = name.substr(p);
  if (rest.size() >= 4 && rest.compare(rest.size() - 4, 4, ".tmp") == 0)
    rest.resize(rest.size() - 4);
  bool known = false;
  for (const char* suffix : kSetSuffixes) known = known || rest == suffix;
  if (!known) return false;
  *checkpointName = name.substr(0, p);
  return true;
}

std::vector<std::string> setFiles(const std::string& path) {
  std::vector<std::string> files;
  for (const char* suffix : kSetSuffixes) {
    files.push_back(path + suffix);
    files.push_back(temporaryPath(path + suffix));
  }
  files.push_back(temporaryPath(path + ".probe"));
  return files;
}

std::string timestamp(std::time_t t) {
  std::tm tm{};
  gmtime_r(&t, &tm);
  char text[32];
  std::strftime(text, sizeof text, "%Y%m%d-%H%M%S", &tm);
  return text;
}

// The summary of the checkpoint at path says that launchId wrote it.
bool writtenBy(const std::string& path, const std::string& launchId) {
  CheckpointSummary s;
  std::string why;
  return !launchId.empty() && exists(path) && readCheckpointSummary(path + ".yaml", &s, &why) &&
         s.launchId == launchId;
}

}  // namespace

bool defaultCheckpointFolder(std::string* dir, std::string* error) {
  return rosHomeFolder("e2dc/checkpoints", dir, error);
}

std::string runStem(const std::string& task, const std::string& variant, uint64_t seed) {
  auto plain = [](std::string part) {
    for (char& c : part)
      if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
            c == '_' || c == '.'))
        c = '_';
    return part;
  };
  return plain(task) + "-" + plain(variant) + "-seed" + std::to_string(seed);
}

std::vector<RunCheckpoint> listRuns(const std::string& dir, const std::string& stem,
                                    bool complete) {
  std::vector<RunCheckpoint> runs;
  DIR* d = ::opendir(dir.c_str());
  if (!d) return runs;
  while (const dirent* e = ::readdir(d)) {
    RunCheckpoint run;
    std::string name;
    if (!parseRunFile(e->d_name, stem, &run, &name)) continue;
    run.path = dir + "/" + name;
    if (complete && name != e->d_name) continue;  // only the checkpoint itself counts
    bool seen = false;
    for (const RunCheckpoint& r : runs) seen = seen || r.path == run.path;
    if (!seen) runs.push_back(run);
  }
  ::closedir(d);
  std::sort(runs.begin(), runs.end(), [](const RunCheckpoint& a, const RunCheckpoint& b) {
    return a.started != b.started ? a.started > b.started : a.serial > b.serial;
  });
  return runs;
}

std::string newRunPath(const std::string& dir, const std::string& stem, std::time_t start) {
  const std::string base = dir + "/" + stem + "-" + timestamp(start);
  for (int serial = 1;; ++serial) {
    const std::string path = base + (serial > 1 ? "-" + std::to_string(serial) : "") + kExtension;
    bool taken = false;
    for (const std::string& f : setFiles(path)) taken = taken || exists(f);
    if (!taken) return path;
  }
}

bool planCheckpointIn(const std::string& folder, std::time_t now, Settings* s, CheckpointPlan* plan,
                      std::string* error) {
  LoopSettings& loop = s->loop;
  CheckpointPlan p;
  p.folder = folder;
  p.stem = runStem(s->task.task, rl::variantName(s->learner.variant), s->learner.seed);
  p.resume = loop.resume;
  const std::string& launch = loop.launchId;
  if (loop.checkpoint != kAutoCheckpoint) {
    p.path = loop.checkpoint;
    if (!p.path.empty() && writtenBy(p.path, launch)) {
      p.resume = p.respawn = true;
      p.notes.push_back("'" + p.path + "' was written by this launch (" + launch +
                        "): resuming it (the learner was started again)");
    }
  } else {
    p.automatic = true;
    const std::vector<RunCheckpoint> runs = listRuns(folder, p.stem);
    for (const RunCheckpoint& r : runs) {
      if (!writtenBy(r.path, launch)) continue;
      p.path = r.path;
      p.resume = p.respawn = true;
      p.notes.push_back("'" + p.path + "' is this launch's (" + launch +
                        "): resuming it (the learner was started again)");
      break;
    }
    if (!p.respawn && p.resume) {
      if (runs.empty()) {
        if (error)
          *error = "resume: no checkpoint of " + p.stem + " in '" + folder + "' (" + p.stem +
                   "-*.ckpt) to resume; start without resume, or name one with checkpoint";
        return false;
      }
      p.path = runs.front().path;
      p.notes.push_back("resuming the newest run of " + p.stem + ": '" + p.path + "'");
    } else if (!p.respawn) {
      p.path = newRunPath(folder, p.stem, now);
    }
  }
  loop.checkpoint = p.path;
  loop.resume = p.resume;
  *plan = p;
  return true;
}

bool planCheckpoint(Settings* s, CheckpointPlan* plan, std::string* error) {
  std::string folder;
  if (s->loop.checkpoint == kAutoCheckpoint && !defaultCheckpointFolder(&folder, error))
    return false;
  return planCheckpointIn(folder, std::time(nullptr), s, plan, error);
}

bool pruneRuns(const std::string& dir, const std::string& stem, int64_t keep,
               const std::string& current, std::vector<std::string>* removed, std::string* error) {
  if (keep <= 0) return true;
  bool ok = true;
  int64_t kept = 0;
  for (const RunCheckpoint& run : listRuns(dir, stem, /*complete=*/false)) {
    if (kept < keep) {
      ++kept;
      continue;
    }
    if (run.path == current) continue;
    for (const std::string& f : setFiles(run.path)) {
      if (!exists(f)) continue;
      if (std::remove(f.c_str()) != 0) {
        if (error && ok) *error = "cannot remove '" + f + "': " + std::strerror(errno);
        ok = false;
      } else if (removed) {
        removed->push_back(f);
      }
    }
  }
  return ok;
}

}  // namespace train
}  // namespace e2dc

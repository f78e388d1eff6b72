#include "e2dc/train/checkpoint_set.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <sstream>

#include "e2dc/rl/weights_file.h"
#include "e2dc/util/container_file.h"
#include "e2dc/util/flat_yaml.h"

namespace e2dc {
namespace train {

namespace {

const char* const kCompanions[] = {".weights", ".yaml"};

std::string probePath(const std::string& path) {
  return temporaryPath(path + ".probe");
}

// The `updates:` of a summary file; -1 if it has none.
long long summaryUpdates(const std::string& yamlPath) {
  CheckpointSummary s;
  std::string why;
  return readCheckpointSummary(yamlPath, &s, &why) ? s.updates : -1;
}

void removeTemporaries(const std::string& path) {
  std::remove(temporaryPath(path).c_str());
  for (const char* ext : kCompanions) std::remove(temporaryPath(path + ext).c_str());
}

}  // namespace

std::string checkpointYaml(const std::string& path, const CheckpointSummary& s) {
  std::ostringstream info;
  info << "# e2dc learner checkpoint " << path << " (" << path << ".weights and this file carry "
       << "the checkpoint's update count)\n"
       << "variant: " << s.variant << "\n"
       << "updates: " << s.updates << "\n"
       << "transitions: " << s.transitions << "\n"
       << "replay_size: " << s.replaySize << "\n"
       << "refused: " << s.refused << "\n";
  if (!s.launchId.empty()) info << "launch_id: " << s.launchId << "\n";
  return info.str();
}

bool readCheckpointSummary(const std::string& yamlPath, CheckpointSummary* out,
                           std::string* error) {
  std::vector<KeyValue> kv;
  if (!readFlatYaml(yamlPath, &kv, error)) return false;
  CheckpointSummary s;
  bool haveUpdates = false;
  for (const KeyValue& e : kv) {
    long long n = 0;
    int64_t* field = e.key == "updates"       ? &s.updates
                     : e.key == "transitions" ? &s.transitions
                     : e.key == "replay_size" ? &s.replaySize
                     : e.key == "refused"     ? &s.refused
                                              : nullptr;
    if (field) {
      if (!parseInt(yamlPath + ": " + e.key, e.value, &n, error)) return false;
      *field = n;
      haveUpdates = haveUpdates || field == &s.updates;
    } else if (e.key == "variant") {
      s.variant = e.value;
    } else if (e.key == "launch_id") {
      s.launchId = e.value;
    }
  }
  if (!haveUpdates) {
    if (error) *error = "checkpoint summary '" + yamlPath + "' has no updates line";
    return false;
  }
  *out = s;
  return true;
}

bool prepareCheckpointPath(const std::string& path, bool resume, bool overwrite,
                           std::vector<std::string>* notes, std::string* error) {
  auto fail = [&](const std::string& why) {
    if (error) *error = why;
    return false;
  };
  std::vector<std::string> stale = {temporaryPath(path), probePath(path)};
  for (const char* ext : kCompanions) stale.push_back(temporaryPath(path + ext));
  for (const std::string& tmp : stale) {
    struct stat st;
    if (::lstat(tmp.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) continue;
    if (std::remove(tmp.c_str()) != 0)
      return fail("cannot remove '" + tmp +
                  "', a temporary of an interrupted save: " + std::strerror(errno));
    if (notes)
      notes->push_back("removed '" + tmp + "' (" + std::to_string(st.st_size) +
                       " bytes), a temporary of an interrupted save");
  }
  struct stat st;
  if (!resume && !overwrite && ::stat(path.c_str(), &st) == 0) {
    const long long updates = summaryUpdates(path + ".yaml");
    const std::string what =
        updates >= 0 ? "of " + std::to_string(updates) + " updates, by " + path + ".yaml"
                     : std::to_string(st.st_size) + " bytes";
    return fail("checkpoint '" + path + "' already exists (" + what +
                ") and resume is false: resume: true continues it, overwrite: true replaces it "
                "at the first save, or name another checkpoint");
  }
  // A run that cannot save should not start: create and remove a file where the set will go.
  const std::string probe = probePath(path);
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0)
    return fail("checkpoint directory '" + directoryOf(path) +
                "' is not writable: cannot create '" + probe + "': " + std::strerror(errno));
  ::close(fd);
  std::remove(probe.c_str());
  return true;
}

bool writeCheckpointSet(const std::string& path, const rl::CheckpointParts& parts,
                        const rl::ReplayBuffer& replay, const CheckpointSummary& summary,
                        std::string* error) {
  auto fail = [&](const std::string& why) {
    removeTemporaries(path);
    if (error) *error = why;
    return false;
  };
  std::string why;
  // Every temporary, flushed, before anything is renamed.
  if (!rl::writeCheckpointTemporary(path, parts, replay, nullptr, &why)) return fail(why);
  const std::string text = checkpointYaml(path, summary);
  if (!writeTemporary(path + ".weights", parts.weights, &why) ||
      !writeTemporary(path + ".yaml", std::vector<char>(text.begin(), text.end()), &why))
    return fail("checkpoint '" + path + "': " + why);
  // The companions first, the checkpoint last: a cut-off leaves the old checkpoint whole.
  for (const char* ext : kCompanions)
    if (!commitTemporary(path + ext, &why)) return fail("checkpoint '" + path + "': " + why);
  if (!commitTemporary(path, &why) || !syncDirectoryOf(path, &why))
    return fail("checkpoint '" + path + "': " + why);
  return true;
}

void reconcileCompanions(const std::string& path, const std::vector<char>& weights,
                         const CheckpointSummary& summary, std::vector<std::string>* notes) {
  auto note = [&](const std::string& s) {
    if (notes) notes->push_back(s);
  };
  const std::string updates = std::to_string(summary.updates);
  rl::WeightSnapshot snap;
  std::string why;
  if (!rl::loadWeightsFile(path + ".weights", &snap, &why) ||
      snap.version != static_cast<uint64_t>(summary.updates)) {
    const std::string was = why.empty() ? "of " + std::to_string(snap.version) + " updates" : why;
    if (writeFileAtomically(path + ".weights", weights, &why))
      note("rewrote '" + path + ".weights' from the checkpoint (" + updates + " updates); it was " +
           was);
    else
      note("'" + path + ".weights' does not match the checkpoint and cannot be rewritten: " + why);
  }
  const long long said = summaryUpdates(path + ".yaml");
  if (said != summary.updates) {
    const std::string text = checkpointYaml(path, summary);
    const std::string was =
        said < 0 ? "missing or unreadable" : "of " + std::to_string(said) + " updates";
    if (writeFileAtomically(path + ".yaml", std::vector<char>(text.begin(), text.end()), &why))
      note("rewrote '" + path + ".yaml' from the checkpoint (" + updates + " updates); it was " +
           was);
    else
      note("'" + path + ".yaml' does not match the checkpoint and cannot be rewritten: " + why);
  }
}

}  // namespace train
}  // namespace e2dc

// The learner's checkpoint and its two companions, replaced as one set:
//   <path>          the checkpoint (rl/checkpoint.h): what a resume reads
//   <path>.weights  the agent's weights, the same bytes as the checkpoint's first section
//   <path>.yaml     a summary to read (updates, transitions, replay size, refused, and the
//                   launch that wrote it: how a respawned learner knows its own run)
// All three carry the learner's update count (the checkpoint's learner section, the weights'
// version, the summary's `updates`), so a set that does not belong together is detectable.
//
// Writing: every temporary (<file>.tmp) is written and flushed first; then the companions are
// renamed into place and the checkpoint LAST, then the directory is flushed. What a crash leaves:
//   - before the renames: the old set whole, plus temporaries (removed at the next start);
//   - between them: the old checkpoint with newer companions (the agent's .weights may then be a
//     few thousand updates ahead of what a resume continues from): reconcileCompanions rewrites
//     them from the checkpoint when the learner resumes;
//   - after the checkpoint's rename: the new set whole (the directory's fsync makes it durable
//     across a power cut too).
// No step protects against a full disk or a failing one beyond reporting it, nor against two
// learners given the same path at once.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "e2dc/rl/checkpoint.h"
#include "e2dc/rl/replay_buffer.h"

namespace e2dc {
namespace train {

// What the summary file says.
struct CheckpointSummary {
  std::string variant;
  int64_t updates = 0, transitions = 0, replaySize = 0, refused = 0;
  std::string launchId;  // the launch_id setting of the run that wrote it ('' : none)
};
std::string checkpointYaml(const std::string& path, const CheckpointSummary& s);
// Reads a summary file (<path>.yaml); false with *error when it is missing or unreadable. A
// file without an `updates` line is refused; other missing keys keep their defaults.
bool readCheckpointSummary(const std::string& yamlPath, CheckpointSummary* out, std::string* error);

// The checks before a run starts, so that a run that cannot save does not train for hours and a
// new run does not silently replace an old one at its first save:
//   - temporaries of an interrupted save (<path>.tmp, <path>.weights.tmp, <path>.yaml.tmp and the
//     probe below) are removed, each named in *notes;
//   - with resume false, an existing <path> is refused unless overwrite;
//   - the directory must take a new file: <path>.probe.tmp is created and removed.
// *error names the path or the directory.
bool prepareCheckpointPath(const std::string& path, bool resume, bool overwrite,
                           std::vector<std::string>* notes, std::string* error);

// Writes the set as above; the checkpoint is streamed from `replay`, which must not change
// meanwhile. On failure no temporary is left and *error names the file and the reason.
bool writeCheckpointSet(const std::string& path, const rl::CheckpointParts& parts,
                        const rl::ReplayBuffer& replay, const CheckpointSummary& summary,
                        std::string* error);

// After a resume from <path> (of summary.updates updates): a companion that is missing, unreadable
// or of another update count is rewritten from the checkpoint, each named in *notes.
void reconcileCompanions(const std::string& path, const std::vector<char>& weights,
                         const CheckpointSummary& summary, std::vector<std::string>* notes);

}  // namespace train
}  // namespace e2dc

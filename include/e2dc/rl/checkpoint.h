// Checkpoints of a whole learner: networks, targets, Adam moments, temperature, counters, generator
// state and the replay buffer, plus an opaque block for the caller (the trainer's episode state).
// The container is util/container_file.h's ("E2DCCKPT"); payload = the agent's weights as a whole
// weights file (rl/weights_file.h, so loadCheckpointWeights reads only the front of the file) |
// learner | replay | caller block. A file that is truncated, corrupted, of another format version
// or of other sizes is refused with a message saying which, and nothing is changed. Saving writes
// a temporary file, flushes it and renames it.
#pragma once

#include <string>
#include <vector>

#include "e2dc/rl/learner.h"
#include "e2dc/rl/replay_buffer.h"

namespace e2dc {
class ByteReader;
class ByteWriter;

namespace rl {

// The learner's section: everything that determines its future updates (networks, targets, Adam
// moments, temperature, update count and generator), with its variant and sizes.
void saveLearnerState(const Learner<float>& learner, ByteWriter& w);
// Refuses a section of another variant, sizes or gamma, or one truncated or holding NaN/Inf,
// leaving the learner untouched; with validateOnly, checks everything and changes nothing.
bool loadLearnerState(ByteReader& r, Learner<float>* learner, std::string* error,
                      bool validateOnly = false);

// 2: the learner section holds gamma; 3: the shared container, weights first.
constexpr uint32_t kCheckpointFormatVersion = 3;

// The sections around the replay buffer's, as bytes.
struct CheckpointParts {
  std::vector<char> weights;  // the agent's weights file (rl/weights_file.h), also `<path>.weights`
  std::vector<char> head;     // payload before the replay section: weights section, learner
  std::vector<char> tail;     // payload after it: the caller's block
  int64_t updates = 0;        // the learner's, when captured
};
CheckpointParts captureCheckpoint(const Learner<float>& learner, const std::vector<char>& extra);

// Streams parts and replay to `path.tmp` and flushes it, without renaming it (commitTemporary in
// util/container_file.h does); *checksum gets the payload's FNV-1a. replay must not change
// meanwhile.
bool writeCheckpointTemporary(const std::string& path, const CheckpointParts& parts,
                              const ReplayBuffer& replay, uint64_t* checksum, std::string* error);

std::vector<char> encodeCheckpoint(const Learner<float>& learner, const ReplayBuffer& replay,
                                   const std::vector<char>& extra);
bool decodeCheckpoint(const char* data, size_t size, Learner<float>* learner, ReplayBuffer* replay,
                      std::vector<char>* extra, std::string* error);

bool saveCheckpoint(const std::string& path, const Learner<float>& learner,
                    const ReplayBuffer& replay, const std::vector<char>& extra, std::string* error);

bool loadCheckpoint(const std::string& path, Learner<float>* learner, ReplayBuffer* replay,
                    std::vector<char>* extra, std::string* error);

// The weights an agent acts with, read from the front of a checkpoint: no Learner, no replay.
bool loadCheckpointWeights(const std::string& path, WeightSnapshot* snap, std::string* error);

}  // namespace rl
}  // namespace e2dc

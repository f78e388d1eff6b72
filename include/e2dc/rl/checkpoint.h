// Checkpoints of a whole learner: networks, targets, Adam moments, temperature, counters, generator
// state and the replay buffer, plus an opaque block for the caller (the trainer's episode state).
// File layout (little-endian):
//   "E2DCCKPT" | u32 format version | u32 0 | u64 payload bytes | u64 FNV-1a of payload | payload
// A file that is truncated, corrupted, of another format version or of other sizes is refused with
// a message saying which, and nothing is changed. Saving writes a temporary file and renames it.
#pragma once

#include <string>
#include <vector>

#include "e2dc/rl/learner.h"
#include "e2dc/rl/replay_buffer.h"

namespace e2dc {
namespace rl {

constexpr uint32_t kCheckpointFormatVersion = 2;  // 2: the learner section holds gamma

bool saveCheckpoint(const std::string& path, const Learner<float>& learner,
                    const ReplayBuffer& replay, const std::vector<char>& extra, std::string* error);

bool loadCheckpoint(const std::string& path, Learner<float>* learner, ReplayBuffer* replay,
                    std::vector<char>* extra, std::string* error);

}  // namespace rl
}  // namespace e2dc

// What the fuzzers and the seed generator share: one small learner and replay buffer whose sizes
// the seeds are made for, its weights layout, and a container's header made consistent with its
// payload.
#pragma once

#include <cstdint>
#include <cstring>
#include <vector>

#include "e2dc/rl/learner.h"
#include "e2dc/util/binary_io.h"
#include "e2dc/util/container_file.h"

namespace e2dc {
namespace fuzz {

constexpr int64_t kReplayCapacity = 8;

inline rl::LearnerConfig learnerConfig() {
  rl::LearnerConfig c;
  c.obsDim = 3;
  c.actDim = 1;
  c.hidden = 8;
  c.embedDim = 4;
  c.batchSize = 4;
  c.numQuantiles = 4;
  rl::applyVariant(rl::Variant::kE2dc, &c, nullptr);
  c.targetQuantiles = 2;
  c.targetActions = 2;
  c.threads = 1;
  c.seed = 1;
  return c;
}

// The weights layout of a learner of learnerConfig(): what an agent of it checks snapshots against.
inline const std::vector<nn::TensorInfo>& learnerLayout() {
  static const std::vector<nn::TensorInfo>* layout = [] {
    rl::Learner<float> learner(learnerConfig());
    return new std::vector<nn::TensorInfo>(learner.snapshot().layout);  // kept to the end
  }();
  return *layout;
}

// A copy of a container (util/container_file.h) with the reserved word zeroed and the payload
// size and checksum rewritten to match what follows the header, so that mutations reach the
// payload's reader instead of stopping at the checksum. False if shorter than a header.
inline bool withConsistentHeader(const uint8_t* data, size_t size, std::vector<char>* out) {
  if (size < kContainerHeaderBytes) return false;
  out->assign(reinterpret_cast<const char*>(data), reinterpret_cast<const char*>(data) + size);
  const uint32_t reserved = 0;
  const uint64_t bytes = size - kContainerHeaderBytes;
  const uint64_t sum = fnv1a64(out->data() + kContainerHeaderBytes, bytes);
  std::memcpy(out->data() + 12, &reserved, sizeof reserved);
  std::memcpy(out->data() + 16, &bytes, sizeof bytes);
  std::memcpy(out->data() + 24, &sum, sizeof sum);
  return true;
}

}  // namespace fuzz
}  // namespace e2dc

// A file holding one weight snapshot (the policy and both online critics), written beside each
// learner checkpoint so an evaluation agent can load the policy without the replay buffer.
// Layout (little-endian): "E2DCWGHT" | u32 format 1 | u64 payload bytes | u64 FNV-1a | payload,
// payload = u64 version | u64 tensors | per tensor (string name, i32 rows, i32 cols, u64 offset) |
// float data[]. Written to a temporary file and renamed.
#pragma once

#include <string>

#include "e2dc/rl/weight_snapshot.h"

namespace e2dc {
namespace nodes {

bool saveWeightsFile(const std::string& path, const rl::WeightSnapshot& snap, std::string* error);
bool loadWeightsFile(const std::string& path, rl::WeightSnapshot* snap, std::string* error);

}  // namespace nodes
}  // namespace e2dc

// A file holding one weight snapshot (the policy and both online critics), written beside each
// learner checkpoint and embedded at the front of it, so an agent reads the policy without a
// Learner or a replay buffer. The container is util/container_file.h's ("E2DCWGHT", format 2);
// payload = u64 version | u64 tensors | per tensor (string name, i32 rows, i32 cols, u64 offset) |
// float data[].
#pragma once

#include <string>
#include <vector>

#include "e2dc/rl/weight_snapshot.h"

namespace e2dc {
namespace rl {

constexpr uint32_t kWeightsFormatVersion = 2;  // 2: the shared container (with a reserved word)

// The whole file's bytes, and their inverse (which checks the container and the payload's shape;
// the layout against a network is checkSnapshot's job).
std::vector<char> encodeWeights(const WeightSnapshot& snap);
bool decodeWeights(const char* data, size_t size, WeightSnapshot* snap, std::string* error);

bool saveWeightsFile(const std::string& path, const WeightSnapshot& snap, std::string* error);
bool loadWeightsFile(const std::string& path, WeightSnapshot* snap, std::string* error);

}  // namespace rl
}  // namespace e2dc

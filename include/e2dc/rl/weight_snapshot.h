// The weights the learner pushes to agents: a flat float vector plus a layout naming each tensor
// ("policy/...", "z1/...", "z2/...") with its shape and offset, and a version (the learner's update
// count). Agents check the layout, sizes, finiteness and version before taking a snapshot.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "e2dc/nn/param_set.h"

namespace e2dc {
namespace rl {

struct WeightSnapshot {
  uint64_t version = 0;
  std::vector<nn::TensorInfo> layout;
  std::vector<float> data;
};

// Appends a parameter set's tensors under `prefix` to a snapshot.
template <class T>
void appendToSnapshot(const std::string& prefix, const nn::ParamSet<T>& params,
                      WeightSnapshot* snap);

// The agent's weights: the policy's tensors under "policy/", the critics' under "z1/" and "z2/".
template <class T>
WeightSnapshot makeSnapshot(const nn::ParamSet<T>& policy, const nn::ParamSet<T>& z1,
                            const nn::ParamSet<T>& z2, uint64_t version) {
  WeightSnapshot s;
  s.version = version;
  appendToSnapshot("policy/", policy, &s);
  appendToSnapshot("z1/", z1, &s);
  appendToSnapshot("z2/", z2, &s);
  return s;
}

// Checks that snap has exactly the expected layout and a finite data vector of the right size.
bool checkSnapshot(const WeightSnapshot& snap, const std::vector<nn::TensorInfo>& expected,
                   std::string* error);

}  // namespace rl
}  // namespace e2dc

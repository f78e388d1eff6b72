// Learner and actor settings by name: one table shared by config/*.yaml, the trainer's flags and
// the nodes' ROS parameters, so a key means the same everywhere.
#pragma once

#include <string>
#include <vector>

#include "e2dc/rl/config.h"

namespace e2dc {
namespace rl {

// Sets one setting. "variant" applies the variant's defaults (applyVariant) first; other keys
// override single fields. Returns false with *error naming the key or value for an unknown key
// or a bad value. `known` reports whether the key is one of this table's at all.
bool setOption(const std::string& key, const std::string& value, LearnerConfig* learner,
               ActorConfig* actor, std::string* error, bool* known = nullptr);

// Every key, with its current value in the given configs, for printing and documentation.
std::vector<std::pair<std::string, std::string>> listOptions(const LearnerConfig& learner,
                                                             const ActorConfig& actor);

}  // namespace rl
}  // namespace e2dc

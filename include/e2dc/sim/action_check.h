// The check every task makes of an action before it touches its simulation.
#pragma once

#include <string>

#include "e2dc/sim/task.h"

namespace e2dc {
namespace sim {

// True when the action has spec.actDim values (actDim says how many it has), all finite. Else
// false and *error says what is wrong, naming the task or the value: "action has 3 values, task
// 'hopper' takes 4", "action[2] is nan (not finite)".
bool checkAction(const TaskSpec& spec, const double* action, int actDim, std::string* error);

}  // namespace sim
}  // namespace e2dc

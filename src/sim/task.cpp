#include "e2dc/sim/task.h"

#include <cmath>
#include <sstream>

namespace e2dc {
namespace sim {

bool checkAction(const TaskSpec& spec, const double* action, int actDim, std::string* error) {
  if (actDim != spec.actDim) {
    if (error) {
      *error = "action has " + std::to_string(actDim) + " values, task '" + spec.name + "' takes " +
               std::to_string(spec.actDim);
    }
    return false;
  }
  for (int i = 0; i < actDim; ++i) {
    if (!std::isfinite(action[i])) {
      if (error) {
        std::ostringstream s;
        s << "action[" << i << "] is " << action[i] << " (not finite)";
        *error = s.str();
      }
      return false;
    }
  }
  return true;
}

int rewardTermIndex(const TaskSpec& spec, const std::string& name) {
  for (size_t i = 0; i < spec.rewardTerms.size(); ++i)
    if (spec.rewardTerms[i] == name) return static_cast<int>(i);
  return -1;
}

}  // namespace sim
}  // namespace e2dc

#include "e2dc/sim/action_check.h"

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

}  // namespace sim
}  // namespace e2dc

#include "e2dc/util/check_values.h"

#include <cmath>
#include <sstream>

namespace e2dc {

std::string checkValues(const char* what, const float* v, size_t n, size_t expected) {
  std::ostringstream s;
  if (n != expected) {
    s << what << " has " << n << " values, expected " << expected;
    return s.str();
  }
  for (size_t i = 0; i < n; ++i) {
    if (!std::isfinite(v[i])) {
      s << what << "[" << i << "] is " << v[i] << " (not finite)";
      return s.str();
    }
  }
  return "";
}

std::string checkFinite(const char* what, double x) {
  if (std::isfinite(x)) return "";
  std::ostringstream s;
  s << what << " is " << x << " (not finite)";
  return s.str();
}

}  // namespace e2dc

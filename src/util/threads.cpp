#include "e2dc/util/threads.h"

#include <omp.h>

#include <Eigen/Core>
#include <algorithm>

namespace e2dc {

void setThreads(int n) {
  n = std::max(1, n);
  omp_set_num_threads(n);
  Eigen::setNbThreads(n);
}

int threads() {
  return Eigen::nbThreads();
}

}  // namespace e2dc

#include "e2dc/util/threads.h"

#include <omp.h>

#include <Eigen/Core>
#include <algorithm>

namespace e2dc {

namespace {
int gThreads = 1;
}

void setThreads(int n) {
  gThreads = std::max(1, n);
  omp_set_num_threads(gThreads);
  // The core splits its products across threads itself (nn::Linear); Eigen stays serial, so its
  // parallel GEMM never allocates packing buffers on the heap.
  Eigen::setNbThreads(1);
}

int threads() {
  return gThreads;
}

}  // namespace e2dc

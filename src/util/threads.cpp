#include "e2dc/util/threads.h"

#include <omp.h>

#include <Eigen/Core>
#include <algorithm>

namespace e2dc {

namespace {
int gThreads = 1;
thread_local int tScoped = 0;  // 0: no ScopedThreads on this thread
}  // namespace

int hardwareThreads() {
  return std::max(1, omp_get_num_procs());
}

void setThreads(int n) {
  gThreads = n <= 0 ? hardwareThreads() : n;
  omp_set_num_threads(gThreads);
  // The core splits its products across threads itself (nn::Linear); Eigen stays serial, so its
  // parallel GEMM never allocates packing buffers on the heap.
  Eigen::setNbThreads(1);
}

int threads() {
  return tScoped > 0 ? tScoped : gThreads;
}

ScopedThreads::ScopedThreads(int n) : outer_(tScoped), outerOmp_(omp_get_max_threads()) {
  tScoped = std::max(1, n);
  omp_set_num_threads(tScoped);
}

ScopedThreads::~ScopedThreads() {
  tScoped = outer_;
  omp_set_num_threads(outerOmp_);
}

}  // namespace e2dc

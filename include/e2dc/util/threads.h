// One switch for the number of threads the core uses: Eigen's matrix products and the row loops.
#pragma once

namespace e2dc {

// n <= 0 (the `threads: auto` setting) means the machine's cores.
void setThreads(int n);
// The core's thread count, or inside a ScopedThreads on this thread, that one's.
int threads();
int hardwareThreads();

// For its lifetime, the calling thread's work runs on n threads (threads() and this thread's
// OpenMP count say n): the learner's twin pipelines, each on its share of the core's threads.
class ScopedThreads {
 public:
  explicit ScopedThreads(int n);
  ~ScopedThreads();
  ScopedThreads(const ScopedThreads&) = delete;
  ScopedThreads& operator=(const ScopedThreads&) = delete;

 private:
  int outer_ = 0, outerOmp_ = 1;
};

}  // namespace e2dc

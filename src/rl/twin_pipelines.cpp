#include "e2dc/rl/twin_pipelines.h"

#include <omp.h>

#include <exception>

#include "e2dc/util/threads.h"
#include "e2dc/util/time_split.h"

namespace e2dc {
namespace rl {

void runTwins(bool sideBySide, void (*body)(void* context, int twin), void* context) {
#ifdef _OPENMP
  sideBySide = sideBySide && threads() == 2 && !omp_in_parallel();
#else
  sideBySide = false;  // without OpenMP the region below would run once
#endif
  if (!sideBySide) {
    body(context, 0);
    body(context, 1);
    return;
  }
  TimeSplit& outer = timeSplit();
  const bool timed = outer.enabled;
  const int stage = outer.stage;
  const double before = outer.productSeconds[stage];
  double second = 0;
  long secondCalls = 0;
  std::exception_ptr error[2];
#pragma omp parallel num_threads(2)
  {
    // A team of one (a thread limit) runs both critics.
    const int t = omp_get_thread_num(), n = omp_get_num_threads();
    ScopedThreads one(1);
    TimeSplit& mine = timeSplit();
    const bool timeHere = timed && t == 1;
    if (timeHere) {
      mine.reset();
      mine.enabled = true;
      mine.stage = stage;
    }
    for (int c = t; c < 2; c += n) {
      try {
        body(context, c);
      } catch (...) {
        error[c] = std::current_exception();
      }
    }
    if (timeHere) {
      second = mine.productSeconds[stage];
      secondCalls = mine.productCalls[stage];
      mine.enabled = false;
    }
  }
  if (timed && secondCalls > 0) {
    outer.productSeconds[stage] = before + (outer.productSeconds[stage] - before + second) / 2;
    outer.productCalls[stage] += secondCalls;
  }
  for (auto& e : error)
    if (e) std::rethrow_exception(e);
}

}  // namespace rl
}  // namespace e2dc

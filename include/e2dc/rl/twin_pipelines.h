// The learner's twin critics side by side: their independent work (the targets, the losses and
// gradients, the policy loss's passes), given as f(0) and f(1), on two threads with one critic and
// one-thread products each, instead of one after the other with all threads on each product.
// Side by side only when asked, with exactly two threads (util/threads.h) and outside a parallel
// region; else f(0) then f(1). The timers are per thread (util/time_split.h): the second thread's
// products are timed there and merged into the caller's current stage as the mean of the two
// pipelines' product time, with both pipelines' calls. An exception thrown by f propagates: in
// order at once, side by side once both twins have run.
#pragma once

#include <type_traits>

namespace e2dc {
namespace rl {

// body(context, 0) and body(context, 1), as above.
void runTwins(bool sideBySide, void (*body)(void* context, int twin), void* context);

// f(0) and f(1), as above; f is called by reference (no copy, no allocation).
template <class F>
void forTwins(bool sideBySide, F&& f) {
  using Body = std::remove_reference_t<F>;
  runTwins(
      sideBySide, [](void* context, int twin) { (*static_cast<Body*>(context))(twin); },
      const_cast<void*>(static_cast<const void*>(&f)));
}

}  // namespace rl
}  // namespace e2dc

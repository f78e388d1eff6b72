#include "e2dc/util/time_split.h"

namespace e2dc {

void TimeSplit::reset() {
  for (int i = 0; i < kMaxStages; ++i) {
    stageSeconds[i] = productSeconds[i] = 0;
    productCalls[i] = 0;
  }
}

TimeSplit& timeSplit() {
  thread_local TimeSplit split;
  return split;
}

namespace {
double secondsSince(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}
}  // namespace

StageTimer::StageTimer(int stage) : split_(timeSplit()) {
  if (!split_.enabled) return;
  stage_ = stage;
  outer_ = split_.stage;
  split_.stage = stage;
  start_ = std::chrono::steady_clock::now();
}

StageTimer::~StageTimer() {
  if (!split_.enabled) return;
  split_.stageSeconds[stage_] += secondsSince(start_);
  split_.stage = outer_;
}

ProductTimer::ProductTimer(bool active) : split_(timeSplit()), active_(active && split_.enabled) {
  if (active_) start_ = std::chrono::steady_clock::now();
}

ProductTimer::~ProductTimer() {
  if (!active_) return;
  split_.productSeconds[split_.stage] += secondsSince(start_);
  ++split_.productCalls[split_.stage];
}

}  // namespace e2dc

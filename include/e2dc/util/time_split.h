// Where a thread's time goes, by stage and split into matrix products and everything else, from
// clocks around the real code (bench/learner_bench.cpp prints a learner update's). Off by default;
// when on, each stage and each product costs two clock reads.
#pragma once

#include <chrono>

namespace e2dc {

struct TimeSplit {
  static constexpr int kMaxStages = 8;
  bool enabled = false;
  int stage = 0;  // the stage products are counted under
  double stageSeconds[kMaxStages] = {};
  double productSeconds[kMaxStages] = {};
  long productCalls[kMaxStages] = {};

  void reset();
};

// This thread's split.
TimeSplit& timeSplit();

// Counts the time until its end under `stage` (also the stage of the products inside it).
class StageTimer {
 public:
  explicit StageTimer(int stage);
  ~StageTimer();
  StageTimer(const StageTimer&) = delete;
  StageTimer& operator=(const StageTimer&) = delete;

 private:
  TimeSplit& split_;
  int stage_ = 0, outer_ = 0;
  std::chrono::steady_clock::time_point start_;
};

// Counts the time until its end as one matrix product of the current stage (when `active`).
class ProductTimer {
 public:
  explicit ProductTimer(bool active = true);
  ~ProductTimer();
  ProductTimer(const ProductTimer&) = delete;
  ProductTimer& operator=(const ProductTimer&) = delete;

 private:
  TimeSplit& split_;
  bool active_ = false;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace e2dc

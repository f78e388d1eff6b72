#include "e2dc/train/step_breakdown.h"

#include <cstdio>

namespace e2dc {
namespace train {

const std::array<StepPhase, 10>& stepPhases() {
  static const std::array<StepPhase, 10> phases = {{
      {"act", &StepBreakdown::act},
      {"env", &StepBreakdown::env},
      {"store", &StepBreakdown::store},
      {"sample", &StepBreakdown::sample},
      {"update", &StepBreakdown::update},
      {"sync", &StepBreakdown::sync},
      {"eval", &StepBreakdown::eval},
      {"log", &StepBreakdown::log},
      {"checkpoint", &StepBreakdown::checkpoint},
      {"other", &StepBreakdown::other},
  }};
  return phases;
}

double StepBreakdown::seconds() const {
  double s = 0;
  for (const StepPhase& p : stepPhases()) s += this->*p.seconds;
  return s;
}

StepBreakdown operator-(const StepBreakdown& later, const StepBreakdown& earlier) {
  StepBreakdown d;
  d.steps = later.steps - earlier.steps;
  d.updates = later.updates - earlier.updates;
  for (const StepPhase& p : stepPhases()) d.*p.seconds = later.*p.seconds - earlier.*p.seconds;
  return d;
}

std::string describe(const StepBreakdown& b) {
  const double total = b.seconds();
  std::string out;
  char cell[96];
  for (const StepPhase& p : stepPhases()) {
    const double s = b.*p.seconds;
    std::snprintf(cell, sizeof(cell), "%s %.1f%% %.3f ms | ", p.name,
                  total > 0 ? 100 * s / total : 0.0, b.steps > 0 ? 1e3 * s / b.steps : 0.0);
    out += cell;
  }
  std::snprintf(cell, sizeof(cell), "%.1f s over %lld steps, %lld updates", total,
                static_cast<long long>(b.steps), static_cast<long long>(b.updates));
  return out + cell;
}

void PhaseClock::start() {
  last_ = std::chrono::steady_clock::now();
}

void PhaseClock::lap(double StepBreakdown::*phase) {
  const auto t = std::chrono::steady_clock::now();
  b_.*phase += std::chrono::duration<double>(t - last_).count();
  last_ = t;
}

double PhaseClock::lastLapSeconds() const {
  return std::chrono::duration<double>(last_.time_since_epoch()).count();
}

}  // namespace train
}  // namespace e2dc

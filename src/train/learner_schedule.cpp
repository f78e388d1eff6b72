#include "e2dc/train/learner_schedule.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace e2dc {
namespace train {

LearnerSchedule::LearnerSchedule(const LoopSettings& loop, int batchSize)
    : ratio_(loop.updatesPerStep),
      learningStarts_(loop.learningStartsFor(batchSize)),
      batchSize_(batchSize),
      utdSlack_(loop.utdSlack),
      pushEvery_(loop.pushEvery),
      checkpointEvery_(loop.checkpointEveryUpdates),
      checkpointPeriod_(loop.checkpointPeriod),
      checkpointFirst_(loop.checkpointFirst) {}

bool LearnerSchedule::updateDue(int64_t transitions, int64_t replaySize, int64_t updates) const {
  if (transitions < learningStarts_ || replaySize < batchSize_) return false;
  return static_cast<double>(updates) <
         ratio_ * static_cast<double>(transitions - learningStarts_ + 1);
}

uint64_t LearnerSchedule::allowedTransitions(int64_t updates) const {
  if (!(ratio_ > 0)) return std::numeric_limits<uint64_t>::max();
  return static_cast<uint64_t>(learningStarts_) +
         static_cast<uint64_t>(std::floor(static_cast<double>(updates) / ratio_)) +
         static_cast<uint64_t>(utdSlack_);
}

double LearnerSchedule::updateToData(int64_t updates, int64_t transitions) const {
  const int64_t after = transitions - learningStarts_ + 1;
  return after > 0 ? static_cast<double>(updates) / static_cast<double>(after) : 0.0;
}

bool LearnerSchedule::pushDue(int64_t updates) const {
  return pushedUpdates_ < 0 || updates - pushedUpdates_ >= pushEvery_;
}

void LearnerSchedule::resumedAt(int64_t updates) {
  attemptUpdates_ = updates;
  pushedUpdates_ = -1;
}

void LearnerSchedule::markCheckpoint(int64_t updates, double now) {
  attemptUpdates_ = updates;
  checkpointTime_ = now;
  attempted_ = true;
}

bool LearnerSchedule::checkpointDue(int64_t updates, double now) const {
  const int64_t since = updates - attemptUpdates_;
  if (since <= 0) return false;
  if (checkpointEvery_ > 0 && since >= checkpointEvery_) return true;
  const double wait = !attempted_ && checkpointFirst_ > 0
                          ? std::min(checkpointFirst_, checkpointPeriod_)
                          : checkpointPeriod_;
  return checkpointPeriod_ > 0 && checkpointTime_ >= 0 && now - checkpointTime_ >= wait;
}

}  // namespace train
}  // namespace e2dc

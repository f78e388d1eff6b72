#include "e2dc/train/learner_service.h"

#include <algorithm>
#include <cstdio>

namespace e2dc {
namespace train {

LearnerService::LearnerService(const Settings& s, const CheckpointPlan& plan)
    : settings_(s), plan_(plan) {}

std::unique_ptr<LearnerService> LearnerService::create(const Settings& s,
                                                       const CheckpointPlan& plan,
                                                       std::string* error) {
  std::unique_ptr<LearnerService> service(new LearnerService(s, plan));
  std::vector<char> block;  // the loop's caller block: the transition ledger
  std::string why;
  service->loop_ = LearnerLoop::create(s, &block, &why);
  if (!service->loop_) {
    if (error) *error = s.loop.resume ? "cannot resume: " + why : why;
    return nullptr;
  }
  if (s.loop.resume && !service->ledger_.resume(block, &why)) {
    if (error) *error = "cannot resume: '" + s.loop.checkpoint + "': " + why;
    return nullptr;
  }
  return service;
}

bool LearnerService::screen(const TransitionSizes& sizes) {
  if (!oversized(sizes, settings_.learner.obsDim, settings_.learner.actDim)) return true;
  ++oversizedDropped_;
  return false;
}

Intake LearnerService::take(const TransitionView& t) {
  Intake in;
  in.accepted = loop_->add(t, &in.refusal);
  if (in.accepted && t.agent) in.lost = ledger_.accepted(*t.agent, t.seq);
  return in;
}

std::vector<std::string> LearnerService::forgetSilent(double now) {
  std::vector<std::string> gone = loop_->forgetSilent(now);
  for (const std::string& agent : gone) ledger_.forget(agent);
  return gone;
}

CheckpointPoll LearnerService::pollCheckpoint(double now) {
  CheckpointPoll poll;
  using Event = CheckpointPoll::Event;
  if (loop_->checkpointPending()) {
    if (loop_->checkpointBusy()) return poll;
    if (!loop_->finishCheckpoint(&poll.error)) {
      poll.event = Event::kWriteFailed;
      return poll;
    }
    poll.event = Event::kWritten;
    return poll;
  }
  if (!loop_->checkpointDue(now)) return poll;
  poll.event = loop_->startCheckpoint(ledger_.encode(), now, &poll.error) ? Event::kStarted
                                                                          : Event::kStartFailed;
  return poll;
}

bool LearnerService::finishPending(std::string* error) {
  return !loop_->checkpointPending() || loop_->finishCheckpoint(error);
}

bool LearnerService::saveFinal(double now, std::string* error) {
  return loop_->saveCheckpoint(ledger_.encode(), now, error);
}

bool LearnerService::pruneOlderRuns(std::vector<std::string>* removed, std::string* error) {
  if (!plan_.automatic || pruned_) return true;
  pruned_ = true;
  return pruneRuns(plan_.folder, plan_.stem, settings_.loop.checkpointKeep,
                   settings_.loop.checkpoint, removed, error);
}

std::vector<Note> LearnerService::describeCheckpoint() const {
  std::vector<Note> notes;
  auto say = [&](Note::Level level, const std::string& text) { notes.push_back({level, text}); };
  const LoopSettings& ls = settings_.loop;
  if (ls.checkpoint.empty()) {
    say(Note::Level::kWarn, "no checkpoint: a crash of this learner loses the whole run");
    return notes;
  }
  if (ls.resume && !ledger_.counted())
    say(Note::Level::kWarn, "'" + ls.checkpoint +
                                "' has no transition ledger (e2dc_train's, or an older "
                                "learner_node's): the transitions lost in this restart are not "
                                "counted");
  std::string when;
  if (ls.checkpointPeriod > 0) {
    const double first = ls.checkpointFirst > 0 ? std::min(ls.checkpointFirst, ls.checkpointPeriod)
                                                : ls.checkpointPeriod;
    char text[128];
    std::snprintf(text, sizeof text, "the first save %g s after the start, then every %g s", first,
                  ls.checkpointPeriod);
    when = text;
  }
  if (ls.checkpointEveryUpdates > 0)
    when += (when.empty() ? "every " : " and every ") + std::to_string(ls.checkpointEveryUpdates) +
            " updates";
  when = when.empty() ? "saved only at shutdown" : when + ", and at shutdown";
  say(Note::Level::kInfo, "checkpoint " + ls.checkpoint + ": " + when);
  const std::string again = plan_.automatic
                                ? "resume:=latest task:=" + settings_.task.task +
                                      " variant:=" + rl::variantName(settings_.learner.variant) +
                                      " seed:=" + std::to_string(settings_.learner.seed)
                                : "resume:=true checkpoint:=" + ls.checkpoint;
  say(Note::Level::kInfo,
      "a learner started again by this launch resumes it; to continue it later: roslaunch e2dc "
      "train.launch " +
          again);
  return notes;
}

}  // namespace train
}  // namespace e2dc

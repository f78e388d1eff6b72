#include "e2dc/train/health.h"

#include <algorithm>
#include <cstdio>

namespace e2dc {
namespace train {

namespace {

std::string num(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}
std::string count(int64_t v) {
  return std::to_string(v);
}
// Seconds, or "never" for a time that has not happened.
std::string since(double s) {
  return s < 0 ? "never" : num(s, 1);
}
std::string yesNo(bool b) {
  return b ? "true" : "false";
}
// The rate of what a period counted; 0 for an empty period.
double rate(int64_t n, double period) {
  return period > 0 ? static_cast<double>(n) / period : 0.0;
}
// A short number for messages: 612, 0.998, 1e+06.
std::string shortNum(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

}  // namespace

const char* healthLevelName(HealthLevel l) {
  switch (l) {
    case HealthLevel::kOk:
      return "OK";
    case HealthLevel::kWarn:
      return "WARN";
    case HealthLevel::kError:
      return "ERROR";
  }
  return "?";
}

void Health::raise(HealthLevel l, const std::string& why) {
  // The first problem replaces the OK message; later ones are appended.
  if (level == HealthLevel::kOk)
    message = why;
  else
    message += "; " + why;
  level = std::max(level, l);
}

std::string Health::value(const std::string& key) const {
  for (const auto& kv : values)
    if (kv.first == key) return kv.second;
  return "";
}

// ---- the learner

Health learnerHealth(const LearnerHealthInput& in, const HealthSettings& t) {
  const LoopStats& s = in.stats;
  Health h;
  const bool learning = s.transitions >= s.learningStarts;
  if (!learning)
    h.message = "filling the replay buffer: " + count(s.transitions) + " of " +
                count(s.learningStarts) + " transitions before learning starts";
  else if (in.updateDue || in.updateRate > 0)
    h.message = "training: " + shortNum(in.updateRate) + " updates/s, update-to-data " +
                num(s.updateToData, 3) + " (target " + shortNum(s.updateToDataTarget) + ")";
  else
    h.message = "idle: no update due (waiting for transitions)";

  // A stall is the learner's own fault: updates are due and none happens (a training thread
  // stuck in a checkpoint write or a weight push). Waiting for transitions is not a stall.
  const std::string stall =
      "stalled: no update for " + num(in.stalledFor, 1) + " s while updates are due";
  if (t.stallError > 0 && in.stalledFor >= t.stallError)
    h.raise(HealthLevel::kError, stall);
  else if (t.stallWarn > 0 && in.stalledFor >= t.stallWarn)
    h.raise(HealthLevel::kWarn, stall);

  // The throttle lets the agents run utd_slack transitions each (and the one that makes an
  // update due) ahead of the ratio, so that many missing updates, plus the one under way, are by
  // design; right after learning starts they are most of the ratio.
  const double target = s.updateToDataTarget;
  if (learning && target > 0) {
    const double expected = target * static_cast<double>(s.transitions - s.learningStarts + 1);
    const double behind = expected - static_cast<double>(s.updates);
    const double tolerated =
        target * static_cast<double>(in.utdSlack * std::max(1, in.agents) + 1) + 1;
    if (s.updateToData < (1.0 - t.utdTolerance) * target && behind > tolerated)
      h.raise(HealthLevel::kWarn, "update-to-data " + num(s.updateToData, 3) + " is more than " +
                                      shortNum(100 * t.utdTolerance) + "% below its target " +
                                      shortNum(target) + " (" + num(behind, 0) +
                                      " updates behind)");
  }

  if (in.refusedInPeriod > 0)
    h.raise(HealthLevel::kWarn, count(in.refusedInPeriod) + " transition(s) refused in the last " +
                                    num(in.period, 1) + " s");

  h.values = {
      {"updates", count(s.updates)},
      {"update_rate", num(in.updateRate, 1)},
      {"transitions", count(s.transitions)},
      {"transition_rate", num(in.transitionRate, 1)},
      {"update_to_data", num(s.updateToData, 4)},
      {"update_to_data_target", shortNum(target)},
      {"learning_starts", count(s.learningStarts)},
      {"replay_size", count(s.replaySize)},
      {"replay_capacity", count(s.replayCapacity)},
      {"replay_fill",
       num(s.replayCapacity > 0 ? static_cast<double>(s.replaySize) / s.replayCapacity : 0.0, 4)},
      {"refused", count(s.refused)},
      {"refused_last_period", count(in.refusedInPeriod)},
      {"update_due", yesNo(in.updateDue)},
      {"stalled_for", num(in.stalledFor, 1)},
      {"since_update", since(in.sinceUpdate)},
      {"since_weight_push",
       in.agents == 0 && in.sincePush < 0 ? "never (no agents)" : since(in.sincePush)},
      {"since_checkpoint", in.checkpointing ? since(in.sinceCheckpoint) : "off (no checkpoint)"},
      {"agents", count(in.agents)},
  };
  return h;
}

void LearnerHealthTracker::observe(const LoopStats& s, bool updateDue, int64_t pushMarker,
                                   int agents, int64_t utdSlack, bool checkpointing, double now) {
  if (!observed_) {
    // What a resumed loop starts with is not news: only changes from here on count.
    observed_ = true;
    start_ = now;
    stats_ = s;
    pushMarker_ = pushMarker;
    reportUpdates_ = s.updates;
    reportTransitions_ = s.transitions;
    reportRefused_ = s.refused;
  }
  if (s.updates != stats_.updates) lastUpdate_ = now;
  if (pushMarker != pushMarker_) lastPush_ = now;
  if (s.checkpointUpdates != stats_.checkpointUpdates) lastCheckpoint_ = now;
  // The stall clock runs from the later of the last update and the moment updates became due,
  // so a learner that waited an hour for data is not stalled the instant a transition arrives.
  if (!updateDue)
    dueSince_ = -1;
  else if (dueSince_ < 0)
    dueSince_ = now;
  stats_ = s;
  due_ = updateDue;
  pushMarker_ = pushMarker;
  agents_ = agents;
  utdSlack_ = utdSlack;
  checkpointing_ = checkpointing;
}

LearnerHealthInput LearnerHealthTracker::report(double now) {
  LearnerHealthInput in;
  if (!observed_) return in;
  in.stats = stats_;
  in.agents = agents_;
  in.utdSlack = utdSlack_;
  in.checkpointing = checkpointing_;
  in.period = now - (reportTime_ < 0 ? start_ : reportTime_);
  in.updateRate = rate(stats_.updates - reportUpdates_, in.period);
  in.transitionRate = rate(stats_.transitions - reportTransitions_, in.period);
  in.refusedInPeriod = stats_.refused - reportRefused_;
  in.updateDue = due_;
  in.stalledFor = due_ ? now - std::max(dueSince_, lastUpdate_) : 0.0;
  in.sinceUpdate = lastUpdate_ < 0 ? -1 : now - lastUpdate_;
  in.sincePush = lastPush_ < 0 ? -1 : now - lastPush_;
  in.sinceCheckpoint = lastCheckpoint_ < 0 ? -1 : now - lastCheckpoint_;
  reportTime_ = now;
  reportUpdates_ = stats_.updates;
  reportTransitions_ = stats_.transitions;
  reportRefused_ = stats_.refused;
  return in;
}

// ---- the agent

Health agentHealth(const AgentHealthInput& in, const HealthSettings& t) {
  const AgentState& s = in.state;
  Health h;
  const std::string mode = s.eval ? "eval" : "train";
  // In lockstep the throttle holds the agent for a moment before most updates: a hold is news
  // only when it took the whole period.
  if (in.latencyMean >= 0)
    h.message = "acting (" + mode + ", " + s.rule + "): " + shortNum(in.decisionRate) +
                " decisions/s, " + num(1e3 * in.latencyMean, 2) + " ms each";
  else if (in.held)
    h.message = "held by the throttle for " + num(in.heldFor, 1) + " s";
  else
    h.message =
        "waiting for an observation for " + num(in.sinceObservation, 1) + " s (" + mode + ")";

  if (s.throttled && in.held && t.heldWarn > 0 && in.heldFor >= t.heldWarn)
    h.raise(HealthLevel::kWarn,
            "held by the throttle for " + num(in.heldFor, 1) + " s (is the learner updating?)");
  if (t.observationWarn > 0 && in.sinceObservation >= t.observationWarn)
    h.raise(HealthLevel::kWarn,
            "no observation for " + num(in.sinceObservation, 1) + " s (is the simulator running?)");
  // Before the learner's first push (warm-up) and in eval mode no new weights are expected.
  if (!s.eval && !s.warmup && t.policyAgeWarn > 0 && in.policyAge >= t.policyAgeWarn)
    h.raise(HealthLevel::kWarn, "policy version " + std::to_string(s.policyVersion) +
                                    " unchanged for " + num(in.policyAge, 0) +
                                    " s (are weight pushes arriving?)");

  h.values = {
      {"mode", mode},
      {"rule", s.rule},
      {"warmup", yesNo(s.warmup)},
      {"decisions", count(s.decisions)},
      {"decision_rate", num(in.decisionRate, 1)},
      {"decision_latency_ms", in.latencyMean < 0 ? "none" : num(1e3 * in.latencyMean, 3)},
      {"decision_latency_max_ms", in.latencyMax < 0 ? "none" : num(1e3 * in.latencyMax, 3)},
      {"policy_version", std::to_string(s.policyVersion)},
      {"policy_age", num(in.policyAge, 1)},
      {"throttle", !s.throttled ? "off"
                   : in.held    ? "held"
                                : "acting"},
      {"held_for", num(in.heldFor, 1)},
      {"transitions_published", count(s.published)},
      {"since_observation", num(in.sinceObservation, 1)},
  };
  return h;
}

void AgentHealthTracker::start(uint64_t policyVersion, double now) {
  start_ = versionTime_ = now;
  version_ = policyVersion;
}

void AgentHealthTracker::onTry(bool acted, double seconds, bool pending, double now) {
  if (acted) {
    ++decisions_;
    latencySum_ += seconds;
    latencyMax_ = std::max(latencyMax_, seconds);
  }
  // Held: the observation is still waiting after a try (only the throttle refuses to act).
  const bool held = !acted && pending;
  if (!held)
    heldSince_ = -1;
  else if (heldSince_ < 0)
    heldSince_ = now;
}

void AgentHealthTracker::noteVersion(uint64_t version, double now) {
  if (version != version_) {
    version_ = version;
    versionTime_ = now;
  }
}

AgentHealthInput AgentHealthTracker::report(const AgentState& state, double now) {
  noteVersion(state.policyVersion, now);
  AgentHealthInput in;
  in.state = state;
  in.period = now - (reportTime_ < 0 ? start_ : reportTime_);
  in.decisionRate = rate(decisions_, in.period);
  if (decisions_ > 0) {
    in.latencyMean = latencySum_ / static_cast<double>(decisions_);
    in.latencyMax = latencyMax_;
  }
  in.policyAge = now - versionTime_;
  in.held = heldSince_ >= 0;
  in.heldFor = in.held ? now - heldSince_ : 0.0;
  in.sinceObservation = now - (lastObservation_ < 0 ? start_ : lastObservation_);
  reportTime_ = now;
  decisions_ = 0;
  latencySum_ = latencyMax_ = 0;
  return in;
}

// ---- the simulator

Health simHealth(const SimHealthInput& in) {
  Health h;
  if (in.stepRate > 0)
    h.message = "stepping: " + shortNum(in.stepRate) + " steps/s";
  else
    h.message = in.lockstep ? "waiting for an action (lockstep)" : "not stepping (realtime)";
  if (in.divergencesInPeriod > 0)
    h.raise(HealthLevel::kWarn, count(in.divergencesInPeriod) + " divergence(s) in the last " +
                                    num(in.period, 1) + " s: " + in.lastDivergence);
  h.values = {
      {"mode", in.lockstep ? "lockstep" : "realtime"},
      {"steps", count(in.steps)},
      {"step_rate", num(in.stepRate, 1)},
      {"episodes", count(in.episodes)},
      {"divergences", count(in.divergences)},
      {"divergences_last_period", count(in.divergencesInPeriod)},
      {"last_divergence", in.lastDivergence.empty() ? "none" : in.lastDivergence},
      {"since_step", since(in.sinceStep)},
  };
  return h;
}

void SimHealthTracker::onStep(bool diverged, const std::string& warning, bool episodeEnded,
                              double now) {
  ++steps_;
  if (episodeEnded) ++episodes_;
  if (diverged) {
    ++divergences_;
    lastDivergence_ = warning;
  }
  lastStep_ = now;
}

SimHealthInput SimHealthTracker::report(bool lockstep, double now) {
  SimHealthInput in;
  in.lockstep = lockstep;
  in.steps = steps_;
  in.episodes = episodes_;
  in.divergences = divergences_;
  in.divergencesInPeriod = divergences_ - reportDivergences_;
  in.period = now - (reportTime_ < 0 ? start_ : reportTime_);
  in.stepRate = rate(steps_ - reportSteps_, in.period);
  in.sinceStep = lastStep_ < 0 ? -1 : now - lastStep_;
  in.lastDivergence = lastDivergence_;
  reportTime_ = now;
  reportSteps_ = steps_;
  reportDivergences_ = divergences_;
  return in;
}

}  // namespace train
}  // namespace e2dc

#include "e2dc/train/learner_loop.h"

#include <chrono>
#include <cmath>
#include <limits>
#include <system_error>

#include "e2dc/rl/checkpoint.h"
#include "e2dc/rl/signing.h"
#include "e2dc/rl/weights_file.h"
#include "e2dc/util/binary_io.h"
#include "e2dc/util/check_values.h"
#include "e2dc/util/threads.h"

namespace e2dc {
namespace train {

namespace {
constexpr uint32_t kLoopTag = 0x504f4f4c;  // "LOOP": the loop's block in a checkpoint
constexpr size_t kMaxCallerBlock = size_t(1) << 30;

double steadySeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace

std::unique_ptr<LearnerLoop> LearnerLoop::create(const Settings& s, std::vector<char>* extra,
                                                 std::string* error) {
  auto fail = [&](const std::string& why) -> std::unique_ptr<LearnerLoop> {
    if (error) *error = why;
    return nullptr;
  };
  std::string why;
  if (!rl::validate(s.learner, &why)) return fail(why);
  std::unique_ptr<LearnerLoop> l(new LearnerLoop());
  const std::string& path = s.loop.checkpoint;
  if (!path.empty() &&
      !prepareCheckpointPath(path, s.loop.resume, s.loop.overwrite, &l->notes_, &why))
    return fail(why);
  l->settings_ = s;
  l->runId_ = randomId();
  l->learningStarts_ = s.loop.learningStartsFor(s.learner.batchSize);
  setThreads(s.learner.threads);
  l->learner_ = std::make_unique<rl::Learner<float>>(s.learner);
  l->replay_ =
      std::make_unique<rl::ReplayBuffer>(s.learner.obsDim, s.learner.actDim, s.loop.replayCapacity);
  l->replay_->reserveBatch(s.learner.batchSize);
  const int64_t perTransition =
      static_cast<int64_t>(sizeof(float)) * (2 * s.learner.obsDim + s.learner.actDim + 2);
  l->sideCapacity_ = std::min<int64_t>(s.loop.replayCapacity,
                                       std::max<int64_t>(1, kSideListBytes / perTransition));
  if (s.loop.resume) {
    std::vector<char> block;
    if (!rl::loadCheckpoint(s.loop.checkpoint, l->learner_.get(), l->replay_.get(), &block, &why))
      return fail(why);
    ByteReader r(block.data(), block.size());
    uint32_t tag = 0;
    std::vector<double> recent;
    std::vector<char> caller;
    if (!r.get(&tag) || tag != kLoopTag || !r.get(&l->refused_) || !r.get(&l->episodes_) ||
        !r.getVector(&recent, kRecentEpisodes) || !r.getVector(&caller, kMaxCallerBlock) ||
        r.remaining() != 0)
      return fail("checkpoint '" + s.loop.checkpoint + "': the training loop's block is corrupt");
    l->recent_ = recent;
    if (extra) *extra = std::move(caller);
    l->resumed_ = true;
    l->resumedUpdates_ = l->checkpointUpdates_ = l->attemptUpdates_ = l->learner_->updates();
    l->resumedReplay_ = l->replay_->size();
    l->pushedUpdates_ = -1;  // push the resumed weights at once
    reconcileCompanions(path, rl::encodeWeights(l->learner_->snapshot()), l->summary(), &l->notes_);
  }
  return l;
}

void LearnerLoop::setKey(const Key& key) {
  mac_ = std::make_unique<Hmac>(key);
}

Tag LearnerLoop::signWeights(const rl::WeightSnapshot& snap) {
  return mac_ ? rl::signWeights(mac_.get(), runId_, snap.version, snap) : Tag{};
}

LearnerLoop::~LearnerLoop() {
  if (writer_.joinable()) writer_.join();
}

bool LearnerLoop::add(const TransitionView& t, std::string* error) {
  constexpr size_t kMax = 1 << 24;  // sizes beyond an int are refused before any cast
  if (replay_->sideFull()) {        // a save slower than the side list is long: wait, lose nothing
    ++checkpointWaits_;
    completeCheckpoint();
  }
  const LoopSettings& ls = settings_.loop;
  if (mac_) {
    if (!tagMatches(rl::signTransition(mac_.get(), signedFields(t)), t.mac, t.macSize)) {
      ++refused_;
      ++unauthenticated_;
      if (error) *error = "not signed with this stack's key (unauthenticated transition)";
      return false;
    }
  }
  std::string why = checkFinite("reward", t.reward);
  if (why.empty() && (t.obsSize > kMax || t.actionSize > kMax || t.nextObsSize > kMax))
    why = "an array of more than 2^24 values";
  auto it = t.agent ? agents_.find(*t.agent) : agents_.end();
  const bool known = it != agents_.end();
  if (why.empty() && t.agent && !known && agents_.size() >= static_cast<size_t>(ls.maxAgents))
    why = "the learner already has max_agents = " + std::to_string(ls.maxAgents) + " agents";
  clock_ = std::max(clock_, t.now);
  // Where the agent's count starts (a new one) or resumes (one silent for a while): level with
  // the least of the live others, so it neither races ahead nor holds them back.
  const int64_t least = t.agent ? leastActiveCount(t.agent) : -1;
  int64_t count = known ? it->second.count : std::max<int64_t>(least, 0);
  if (known && clock_ - it->second.lastHeard > kIdleSeconds) count = std::max(count, least);
  bool overShare = false;
  if (why.empty() && t.agent && ls.fairShare && least >= 0 && count - least >= ls.shareSlack) {
    why = "agent " + std::to_string(count - least) +
          " transitions ahead of the slowest live agent (fair_share, share_slack " +
          std::to_string(ls.shareSlack) + ")";
    overShare = true;
  }
  if (why.empty() && replay_->add(t.obs, static_cast<int>(t.obsSize), t.action,
                                  static_cast<int>(t.actionSize), static_cast<float>(t.reward),
                                  t.nextObs, static_cast<int>(t.nextObsSize), t.terminal, &why)) {
    if (!t.agent) return true;
    if (!known) joined_.push_back(*t.agent);
    AgentRecord& a = known ? it->second : agents_[*t.agent];
    a.count = count + 1;
    a.lastSeq = std::max(a.lastSeq, t.seq);
    a.lastHeard = t.now;
    ++a.accepted;
    // An episode's first transition: one cut off before its end (a simulator restarted) is
    // dropped from the returns rather than added to this one.
    if (t.step == 1) a.episodeReturn = 0;
    a.episodeReturn += t.reward;
    if (t.terminal || t.truncated) {
      if (recent_.size() < static_cast<size_t>(kRecentEpisodes))
        recent_.push_back(a.episodeReturn);
      else
        recent_[episodes_ % kRecentEpisodes] = a.episodeReturn;
      ++episodes_;
      a.episodeReturn = 0;
    }
    return true;
  }
  ++refused_;
  if (overShare) ++overShare_;
  if (error) *error = why;
  return false;
}

int64_t LearnerLoop::leastActiveCount(const std::string* except) const {
  int64_t least = -1;
  for (const auto& kv : agents_) {
    if ((except && kv.first == *except) || clock_ - kv.second.lastHeard > kIdleSeconds) continue;
    if (least < 0 || kv.second.count < least) least = kv.second.count;
  }
  return least;
}

uint64_t LearnerLoop::allowedGiven(const AgentRecord& a, int64_t leastOfOthers) const {
  if (!settings_.loop.fairShare || leastOfOthers < 0)  // off, or no other live agent
    return std::numeric_limits<uint64_t>::max();
  const int64_t room = std::max<int64_t>(0, leastOfOthers + settings_.loop.shareSlack - a.count);
  return a.lastSeq + static_cast<uint64_t>(room);
}

uint64_t LearnerLoop::agentAllowed(const std::string& id) const {
  auto it = agents_.find(id);
  if (it == agents_.end()) return std::numeric_limits<uint64_t>::max();
  return allowedGiven(it->second, leastActiveCount(&id));
}

void LearnerLoop::agentAllowances(std::vector<uint64_t>* out) const {
  // One pass for the least live count and the least but the holder's; each agent's "least of
  // the others" is one of the two. (agentAllowed per agent would be quadratic, and this runs
  // after every update.)
  int64_t least = -1, second = -1;
  const std::string* holder = nullptr;
  for (const auto& kv : agents_) {
    if (clock_ - kv.second.lastHeard > kIdleSeconds) continue;
    const int64_t c = kv.second.count;
    if (least < 0 || c < least) {
      second = least;
      least = c;
      holder = &kv.first;
    } else if (second < 0 || c < second) {
      second = c;
    }
  }
  out->clear();
  for (const auto& kv : agents_)
    out->push_back(allowedGiven(kv.second, &kv.first == holder ? second : least));
}

void LearnerLoop::addKnownAgent(const std::string& id, double now) {
  AgentRecord& a = agents_[id];
  a.configured = true;
  a.lastHeard = now;
}

std::vector<std::string> LearnerLoop::forgetSilent(double now) {
  std::vector<std::string> gone;
  const double timeout = settings_.loop.agentTimeout;
  if (!(timeout > 0)) return gone;
  for (auto it = agents_.begin(); it != agents_.end();) {
    if (!it->second.configured && now - it->second.lastHeard > timeout) {
      gone.push_back(it->first);
      it = agents_.erase(it);
    } else {
      ++it;
    }
  }
  return gone;
}

bool LearnerLoop::updateDue() const {
  const int64_t t = replay_->added();
  if (t < learningStarts_ || replay_->size() < settings_.learner.batchSize) return false;
  return static_cast<double>(learner_->updates()) <
         settings_.loop.updatesPerStep * static_cast<double>(t - learningStarts_ + 1);
}

const rl::UpdateStats& LearnerLoop::update() {
  replay_->sample(settings_.learner.batchSize, learner_->rng(), &batch_);
  last_ = learner_->update(batch_);
  return last_;
}

uint64_t LearnerLoop::allowedTransitions() const {
  const double ratio = settings_.loop.updatesPerStep;
  if (!(ratio > 0)) return std::numeric_limits<uint64_t>::max();
  return static_cast<uint64_t>(learningStarts_) +
         static_cast<uint64_t>(std::floor(static_cast<double>(learner_->updates()) / ratio)) +
         static_cast<uint64_t>(settings_.loop.utdSlack);
}

bool LearnerLoop::pushDue() const {
  return pushedUpdates_ < 0 || learner_->updates() - pushedUpdates_ >= settings_.loop.pushEvery;
}

bool LearnerLoop::checkpointDue(double now) const {
  if (settings_.loop.checkpoint.empty() || pending_) return false;
  const int64_t since = learner_->updates() - attemptUpdates_;
  if (since <= 0) return false;
  const int64_t every = settings_.loop.checkpointEveryUpdates;
  if (every > 0 && since >= every) return true;
  // With saves by time, the first of a process comes checkpoint_first after its start (at the
  // first update if that is later), so that a crash soon after learning starts loses little.
  const double period = settings_.loop.checkpointPeriod, first = settings_.loop.checkpointFirst;
  const double wait = !attempted_ && first > 0 ? std::min(first, period) : period;
  return period > 0 && checkpointTime_ >= 0 && now - checkpointTime_ >= wait;
}

void LearnerLoop::captureCheckpoint(const std::vector<char>& extra, double now) {
  ByteWriter block;
  block.put<uint32_t>(kLoopTag);
  block.put<int64_t>(refused_);
  block.put<int64_t>(episodes_);
  block.putVector(recent_);
  block.putVector(extra);
  job_ = rl::captureCheckpoint(*learner_, block.bytes());
  jobSummary_ = summary();
  jobStarted_ = steadySeconds();
  attemptUpdates_ = learner_->updates();
  checkpointTime_ = now;
  attempted_ = true;
}

CheckpointSummary LearnerLoop::summary() const {
  CheckpointSummary s;
  s.variant = rl::variantName(settings_.learner.variant);
  s.updates = learner_->updates();
  s.transitions = replay_->added();
  s.replaySize = replay_->size();
  s.refused = refused_;
  s.launchId = settings_.loop.launchId;
  return s;
}

void LearnerLoop::bookOutcome(bool ok, double seconds) {
  if (ok) {
    checkpointUpdates_ = job_.updates;
    checkpointSeconds_ = seconds;
  } else {
    ++checkpointFailures_;
  }
  job_ = rl::CheckpointParts();  // the learner's state as bytes: tens of MB at the paper's sizes
}

bool LearnerLoop::saveCheckpoint(const std::vector<char>& extra, double now, std::string* error) {
  if (pending_) {
    std::string superseded;  // by this newer checkpoint
    finishCheckpoint(&superseded);
  }
  const std::string& path = settings_.loop.checkpoint;
  if (path.empty()) {
    if (error) *error = "no checkpoint path is set";
    return false;
  }
  captureCheckpoint(extra, now);
  std::string why;
  const bool ok = writeCheckpointSet(path, job_, *replay_, jobSummary_, &why);
  bookOutcome(ok, steadySeconds() - jobStarted_);
  if (!ok && error) *error = why;
  return ok;
}

bool LearnerLoop::startCheckpoint(const std::vector<char>& extra, double now, std::string* error) {
  auto fail = [&](const std::string& why) {
    if (error) *error = why;
    return false;
  };
  const std::string& path = settings_.loop.checkpoint;
  if (path.empty()) return fail("no checkpoint path is set");
  if (pending_) return fail("checkpoint '" + path + "' is being written already");
  captureCheckpoint(extra, now);
  replay_->freeze(sideCapacity_);
  writerDone_.store(false);
  jobOk_ = false;
  jobError_.clear();
  try {
    // Reads only job_, jobSummary_ and the frozen buffer; the training thread leaves all three
    // alone until it joins this thread.
    writer_ = std::thread([this, path]() {
      jobOk_ = writeCheckpointSet(path, job_, *replay_, jobSummary_, &jobError_);
      jobSeconds_ = steadySeconds() - jobStarted_;
      writerDone_.store(true, std::memory_order_release);
    });
  } catch (const std::system_error& e) {
    replay_->thaw();
    ++checkpointFailures_;
    return fail("checkpoint '" + path + "': cannot start its writer thread: " + e.what());
  }
  pending_ = true;
  completed_ = false;
  return true;
}

bool LearnerLoop::checkpointBusy() const {
  return pending_ && !completed_ && !writerDone_.load(std::memory_order_acquire);
}

void LearnerLoop::completeCheckpoint() {
  if (!pending_ || completed_) return;
  writer_.join();
  replay_->thaw();
  bookOutcome(jobOk_, jobSeconds_);
  completed_ = true;
}

bool LearnerLoop::finishCheckpoint(std::string* error) {
  if (!pending_) {
    if (error) *error = "no checkpoint is being written";
    return false;
  }
  completeCheckpoint();
  pending_ = false;
  if (!jobOk_ && error) *error = jobError_;
  return jobOk_;
}

LoopStats LearnerLoop::stats() const {
  LoopStats s;
  s.updates = learner_->updates();
  s.transitions = replay_->added();
  s.refused = refused_;
  s.replaySize = replay_->size();
  s.replayCapacity = replay_->capacity();
  s.learningStarts = learningStarts_;
  s.episodes = episodes_;
  s.overShare = overShare_;
  s.unauthenticated = unauthenticated_;
  s.updateToDataTarget = settings_.loop.updatesPerStep;
  const int64_t after = s.transitions - learningStarts_ + 1;
  s.updateToData = after > 0 ? static_cast<double>(s.updates) / after : 0.0;
  double sum = 0;
  for (double r : recent_) sum += r;
  s.recentEpisodes = static_cast<int>(recent_.size());
  s.recentReturn = recent_.empty() ? 0.0 : sum / recent_.size();
  s.checkpointUpdates = checkpointUpdates_;
  s.checkpointBusy = checkpointBusy();
  s.checkpointFailures = checkpointFailures_;
  s.checkpointWaits = checkpointWaits_;
  s.checkpointSeconds = checkpointSeconds_;
  s.resumed = resumed_;
  s.resumedUpdates = resumedUpdates_;
  s.resumedReplaySize = resumedReplay_;
  return s;
}

}  // namespace train
}  // namespace e2dc

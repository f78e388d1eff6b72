#include "e2dc/train/learner_loop.h"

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
constexpr size_t kMaxValues = 1 << 24;  // sizes beyond an int are refused before any cast
}  // namespace

LearnerLoop::LearnerLoop(const Settings& s)
    : settings_(s), schedule_(s.loop, s.learner.batchSize), agents_(s.loop) {}

std::unique_ptr<LearnerLoop> LearnerLoop::create(const Settings& s, std::vector<char>* extra,
                                                 std::string* error) {
  auto fail = [&](const std::string& why) -> std::unique_ptr<LearnerLoop> {
    if (error) *error = why;
    return nullptr;
  };
  std::string why;
  if (!rl::validate(s.learner, &why)) return fail(why);
  std::unique_ptr<LearnerLoop> l(new LearnerLoop(s));
  const std::string& path = s.loop.checkpoint;
  if (!path.empty() &&
      !prepareCheckpointPath(path, s.loop.resume, s.loop.overwrite, &l->notes_, &why))
    return fail(why);
  l->runId_ = randomId();
  setThreads(s.learner.threads);
  l->learner_ = std::make_unique<rl::Learner<float>>(s.learner);
  l->replay_ =
      std::make_unique<rl::ReplayBuffer>(s.learner.obsDim, s.learner.actDim, s.loop.replayCapacity);
  l->replay_->reserveBatch(s.learner.batchSize);
  l->writer_ = std::make_unique<CheckpointWriter>(
      path, l->replay_.get(),
      CheckpointWriter::sideCapacityFor(s.learner.obsDim, s.learner.actDim, s.loop.replayCapacity));
  if (s.loop.resume) {
    std::vector<char> block;
    if (!rl::loadCheckpoint(path, l->learner_.get(), l->replay_.get(), &block, &why))
      return fail(why);
    if (!l->readCheckpointBlock(block, extra))
      return fail("checkpoint '" + path + "': the training loop's block is corrupt");
    l->resumed_ = true;
    l->resumedUpdates_ = l->learner_->updates();
    l->resumedReplay_ = l->replay_->size();
    l->schedule_.resumedAt(l->resumedUpdates_);  // and the resumed weights are pushed at once
    l->writer_->resumedFrom(l->resumedUpdates_);
    reconcileCompanions(path, rl::encodeWeights(l->learner_->snapshot()), l->summary(), &l->notes_);
  }
  return l;
}

LearnerLoop::~LearnerLoop() = default;

void LearnerLoop::setKey(const Key& key) {
  mac_ = std::make_unique<Hmac>(key);
}

Tag LearnerLoop::signWeights(const rl::WeightSnapshot& snap) {
  return mac_ ? rl::signWeights(mac_.get(), runId_, snap.version, snap) : Tag{};
}

bool LearnerLoop::add(const TransitionView& t, std::string* error) {
  if (replay_->sideFull()) {  // a save slower than the side list is long: wait, lose nothing
    ++checkpointWaits_;
    writer_->complete();
  }
  if (!authentic(t)) {
    ++unauthenticated_;
    return refuse("not signed with this stack's key (unauthenticated transition)", error);
  }
  agents_.tick(t.now);
  std::string why = checkValues(t);
  Admission admission;
  if (why.empty() && t.agent) {
    admission = agents_.admit(*t.agent);
    why = admission.refusal;
    if (admission.overShare) ++overShare_;
  }
  if (!why.empty() || !store(t, &why)) return refuse(why, error);
  if (t.agent) countEpisode(&agents_.record(*t.agent, admission, t.seq, t.now), t);
  return true;
}

bool LearnerLoop::authentic(const TransitionView& t) const {
  return !mac_ || tagMatches(signTransition(mac_.get(), t), t.mac, t.macSize);
}

std::string LearnerLoop::checkValues(const TransitionView& t) const {
  std::string why = checkFinite("reward", t.reward);
  if (why.empty() &&
      (t.obsSize > kMaxValues || t.actionSize > kMaxValues || t.nextObsSize > kMaxValues))
    why = "an array of more than 2^24 values";
  return why;
}

bool LearnerLoop::store(const TransitionView& t, std::string* why) {
  return replay_->add(t.obs, static_cast<int>(t.obsSize), t.action, static_cast<int>(t.actionSize),
                      static_cast<float>(t.reward), t.nextObs, static_cast<int>(t.nextObsSize),
                      t.terminal, why);
}

void LearnerLoop::countEpisode(AgentRecord* a, const TransitionView& t) {
  // An episode's first transition: one cut off before its end (a simulator restarted) is
  // dropped from the returns rather than added to this one.
  if (t.step == 1) a->episodeReturn = 0;
  a->episodeReturn += t.reward;
  if (!t.terminal && !t.truncated) return;
  if (recent_.size() < static_cast<size_t>(kRecentEpisodes))
    recent_.push_back(a->episodeReturn);
  else
    recent_[episodes_ % kRecentEpisodes] = a->episodeReturn;
  ++episodes_;
  a->episodeReturn = 0;
}

bool LearnerLoop::refuse(const std::string& why, std::string* error) {
  ++refused_;
  if (error) *error = why;
  return false;
}

bool LearnerLoop::updateDue() const {
  return schedule_.updateDue(replay_->added(), replay_->size(), learner_->updates());
}

const rl::UpdateStats& LearnerLoop::update() {
  sampleBatch();
  return updateOnBatch();
}

void LearnerLoop::sampleBatch() {
  replay_->sample(settings_.learner.batchSize, learner_->rng(), &batch_);
}

const rl::UpdateStats& LearnerLoop::updateOnBatch() {
  last_ = learner_->update(batch_);
  return last_;
}

uint64_t LearnerLoop::allowedTransitions() const {
  return schedule_.allowedTransitions(learner_->updates());
}

bool LearnerLoop::pushDue() const {
  return schedule_.pushDue(learner_->updates());
}

std::vector<std::string> LearnerLoop::pushTargets() {
  const bool updated = learner_->updates() > 0;
  if (!updated || !pushDue()) {
    std::vector<std::string> joined = takeJoined();
    if (!updated) joined.clear();
    return joined;
  }
  markPushed();
  takeJoined();  // every agent gets this push
  std::vector<std::string> all;
  all.reserve(agents().size());
  for (const auto& kv : agents()) all.push_back(kv.first);
  return all;
}

bool LearnerLoop::checkpointDue(double now) const {
  if (writer_->path().empty() || writer_->pending()) return false;
  return schedule_.checkpointDue(learner_->updates(), now);
}

std::vector<char> LearnerLoop::checkpointBlock(const std::vector<char>& extra) const {
  ByteWriter block;
  block.put<uint32_t>(kLoopTag);
  block.put<int64_t>(refused_);
  block.put<int64_t>(episodes_);
  block.putVector(recent_);
  block.putVector(extra);
  return block.bytes();
}

bool LearnerLoop::readCheckpointBlock(const std::vector<char>& block, std::vector<char>* extra) {
  ByteReader r(block.data(), block.size());
  uint32_t tag = 0;
  std::vector<double> recent;
  std::vector<char> caller;
  if (!r.get(&tag) || tag != kLoopTag || !r.get(&refused_) || !r.get(&episodes_) ||
      !r.getVector(&recent, kRecentEpisodes) || !r.getVector(&caller, kMaxCallerBlock) ||
      r.remaining() != 0)
    return false;
  recent_ = recent;
  if (extra) *extra = std::move(caller);
  return true;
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

bool LearnerLoop::saveCheckpoint(const std::vector<char>& extra, double now, std::string* error) {
  if (!writer_->path().empty()) schedule_.markCheckpoint(learner_->updates(), now);
  return writer_->write(*learner_, checkpointBlock(extra), summary(), error);
}

bool LearnerLoop::startCheckpoint(const std::vector<char>& extra, double now, std::string* error) {
  if (!writer_->path().empty() && !writer_->pending())
    schedule_.markCheckpoint(learner_->updates(), now);
  return writer_->start(*learner_, checkpointBlock(extra), summary(), error);
}

LoopStats LearnerLoop::stats() const {
  LoopStats s;
  s.updates = learner_->updates();
  s.transitions = replay_->added();
  s.refused = refused_;
  s.replaySize = replay_->size();
  s.replayCapacity = replay_->capacity();
  s.learningStarts = schedule_.learningStarts();
  s.episodes = episodes_;
  s.overShare = overShare_;
  s.unauthenticated = unauthenticated_;
  s.updateToDataTarget = schedule_.ratio();
  s.updateToData = schedule_.updateToData(s.updates, s.transitions);
  double sum = 0;
  for (double r : recent_) sum += r;
  s.recentEpisodes = static_cast<int>(recent_.size());
  s.recentReturn = recent_.empty() ? 0.0 : sum / recent_.size();
  s.checkpointUpdates = writer_->writtenUpdates();
  s.checkpointBusy = writer_->busy();
  s.checkpointFailures = writer_->failures();
  s.checkpointWaits = checkpointWaits_;
  s.checkpointSeconds = writer_->lastSeconds();
  s.resumed = resumed_;
  s.resumedUpdates = resumedUpdates_;
  s.resumedReplaySize = resumedReplay_;
  return s;
}

}  // namespace train
}  // namespace e2dc

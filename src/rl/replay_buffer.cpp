#include "e2dc/rl/replay_buffer.h"

#include "e2dc/util/check_values.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "e2dc/util/binary_io.h"

namespace e2dc {
namespace rl {

ReplayBuffer::ReplayBuffer(int obsDim, int actDim, int64_t capacity)
    : obsDim_(obsDim), actDim_(actDim), capacity_(capacity) {
  if (obsDim <= 0 || actDim <= 0 || capacity <= 0)
    throw std::invalid_argument("ReplayBuffer: dimensions and capacity must be > 0");
  const size_t c = static_cast<size_t>(capacity);
  obs_.resize(c * obsDim);
  action_.resize(c * actDim);
  reward_.resize(c);
  nextObs_.resize(c * obsDim);
  terminal_.resize(c);
}

static bool checkVector(const char* what, const float* v, int len, int want, std::string* error) {
  const std::string why =
      checkValues(what, v, static_cast<size_t>(std::max(len, 0)), static_cast<size_t>(want));
  if (why.empty() && len >= 0) return true;
  if (error) *error = why.empty() ? std::string(what) + " has a negative size" : why;
  return false;
}

bool ReplayBuffer::add(const float* obs, int obsLen, const float* action, int actLen, float reward,
                       const float* nextObs, int nextObsLen, bool terminal, std::string* error) {
  if (!checkVector("observation", obs, obsLen, obsDim_, error)) return false;
  if (!checkVector("action", action, actLen, actDim_, error)) return false;
  if (!checkVector("next observation", nextObs, nextObsLen, obsDim_, error)) return false;
  const std::string badReward = checkFinite("reward", reward);
  if (!badReward.empty()) {
    if (error) *error = badReward;
    return false;
  }
  if (frozen_) {
    if (sideCount_ >= sideCapacity_) {
      if (error)
        *error = "the replay buffer is frozen for a checkpoint and its side list of " +
                 std::to_string(sideCapacity_) + " transitions is full";
      return false;
    }
    sObs_.insert(sObs_.end(), obs, obs + obsDim_);
    sAction_.insert(sAction_.end(), action, action + actDim_);
    sReward_.push_back(reward);
    sNextObs_.insert(sNextObs_.end(), nextObs, nextObs + obsDim_);
    sTerminal_.push_back(terminal ? 1.f : 0.f);
    ++sideCount_;
    return true;
  }
  store(obs, action, reward, nextObs, terminal ? 1.f : 0.f);
  return true;
}

void ReplayBuffer::store(const float* obs, const float* action, float reward, const float* nextObs,
                         float terminal) {
  const size_t i = static_cast<size_t>(head_);
  std::copy(obs, obs + obsDim_, &obs_[i * obsDim_]);
  std::copy(action, action + actDim_, &action_[i * actDim_]);
  reward_[i] = reward;
  std::copy(nextObs, nextObs + obsDim_, &nextObs_[i * obsDim_]);
  terminal_[i] = terminal;
  head_ = (head_ + 1) % capacity_;
  size_ = std::min(size_ + 1, capacity_);
  ++added_;
}

void ReplayBuffer::freeze(int64_t sideCapacity) {
  if (frozen_) throw std::logic_error("ReplayBuffer::freeze: already frozen");
  frozen_ = true;
  sideCapacity_ = std::max<int64_t>(sideCapacity, 0);
}

void ReplayBuffer::thaw() {
  if (!frozen_) return;
  for (int64_t k = 0; k < sideCount_; ++k) {
    const size_t j = static_cast<size_t>(k);
    store(&sObs_[j * obsDim_], &sAction_[j * actDim_], sReward_[j], &sNextObs_[j * obsDim_],
          sTerminal_[j]);
  }
  // clear() keeps the capacity: the next freeze fills the same memory (bounded by sideCapacity).
  for (auto* v : {&sObs_, &sAction_, &sReward_, &sNextObs_, &sTerminal_}) v->clear();
  sideCount_ = 0;
  frozen_ = false;
}

void ReplayBuffer::reserveBatch(int n) {
  const size_t m = static_cast<size_t>(n);
  bObs_.resize(m * obsDim_);
  bAction_.resize(m * actDim_);
  bReward_.resize(m);
  bNextObs_.resize(m * obsDim_);
  bTerminal_.resize(m);
}

void ReplayBuffer::sample(int n, Rng& rng, Batch<float>* batch) {
  if (size_ == 0) throw std::logic_error("ReplayBuffer::sample: buffer is empty");
  if (bReward_.size() < static_cast<size_t>(n)) reserveBatch(n);
  for (int k = 0; k < n; ++k) {
    const size_t i = slot(static_cast<int64_t>(rng.below(static_cast<uint64_t>(size_))));
    std::copy(&obs_[i * obsDim_], &obs_[i * obsDim_] + obsDim_, &bObs_[k * obsDim_]);
    std::copy(&action_[i * actDim_], &action_[i * actDim_] + actDim_, &bAction_[k * actDim_]);
    bReward_[k] = reward_[i];
    std::copy(&nextObs_[i * obsDim_], &nextObs_[i * obsDim_] + obsDim_, &bNextObs_[k * obsDim_]);
    bTerminal_[k] = terminal_[i];
  }
  batch->size = n;
  batch->obs = bObs_.data();
  batch->action = bAction_.data();
  batch->reward = bReward_.data();
  batch->nextObs = bNextObs_.data();
  batch->terminal = bTerminal_.data();
}

void ReplayBuffer::save(ByteWriter& w) const {
  w.put<int32_t>(obsDim_);
  w.put<int32_t>(actDim_);
  w.put<int64_t>(size_);
  w.put<int64_t>(added_);
  // Oldest first, so a buffer of another capacity can take it: the ring holds that order as two
  // runs of slots, [slot(0), capacity) and [0, rest).
  const size_t n = static_cast<size_t>(size_);
  const size_t first = n == 0 ? 0 : slot(0);
  const size_t run = std::min(n, static_cast<size_t>(capacity_) - first);
  auto put = [&](const std::vector<float>& v, int width) {
    const size_t wd = static_cast<size_t>(width);
    w.put<uint64_t>(n * wd);
    w.putRaw(v.data() + first * wd, run * wd);
    w.putRaw(v.data(), (n - run) * wd);
  };
  put(obs_, obsDim_);
  put(action_, actDim_);
  put(reward_, 1);
  put(nextObs_, obsDim_);
  put(terminal_, 1);
}

bool ReplayBuffer::load(ByteReader& r, std::string* error, bool validateOnly) {
  if (frozen_) throw std::logic_error("ReplayBuffer::load: frozen for a checkpoint");
  int32_t od = 0, ad = 0;
  int64_t size = 0, added = 0;
  if (!r.get(&od) || !r.get(&ad) || !r.get(&size) || !r.get(&added)) {
    if (error) *error = "replay buffer section is truncated";
    return false;
  }
  if (od != obsDim_ || ad != actDim_) {
    if (error) {
      *error = "replay buffer holds obs " + std::to_string(od) + " / act " + std::to_string(ad) +
               ", this one obs " + std::to_string(obsDim_) + " / act " + std::to_string(actDim_);
    }
    return false;
  }
  if (size < 0 || size > capacity_ || added < size) {
    if (error) {
      *error = "replay buffer holds " + std::to_string(size) + " transitions, capacity is " +
               std::to_string(capacity_);
    }
    return false;
  }
  const size_t n = static_cast<size_t>(size);
  std::vector<float> o(n * od), a(n * ad), rw(n), no(n * od), t(n);
  if (!r.getArray(o.data(), o.size()) || !r.getArray(a.data(), a.size()) ||
      !r.getArray(rw.data(), rw.size()) || !r.getArray(no.data(), no.size()) ||
      !r.getArray(t.data(), t.size())) {
    if (error) *error = "replay buffer arrays are truncated or of the wrong length";
    return false;
  }
  for (const auto* v : {&o, &a, &rw, &no, &t}) {
    for (float x : *v) {
      if (!std::isfinite(x)) {
        if (error) *error = "replay buffer holds a non-finite value";
        return false;
      }
    }
  }
  if (validateOnly) return true;
  std::copy(o.begin(), o.end(), obs_.begin());
  std::copy(a.begin(), a.end(), action_.begin());
  std::copy(rw.begin(), rw.end(), reward_.begin());
  std::copy(no.begin(), no.end(), nextObs_.begin());
  std::copy(t.begin(), t.end(), terminal_.begin());
  size_ = size;
  head_ = size % capacity_;
  added_ = added;
  return true;
}

}  // namespace rl
}  // namespace e2dc

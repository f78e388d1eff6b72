// Fixed-capacity ring of transitions (obs, action, reward, next obs, terminal), sampled uniformly
// with replacement from a seeded generator. Nothing non-finite or of the wrong size gets in.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "e2dc/util/aligned_vector.h"
#include "e2dc/util/rng.h"

namespace e2dc {
class ByteWriter;
class ByteReader;

namespace rl {

// A batch of transitions in contiguous arrays: obs and nextObs (n x obsDim), action (n x actDim),
// reward and terminal (n). terminal is 1 only for a true termination, never for a time limit.
template <class T>
struct Batch {
  int size = 0;
  const T* obs = nullptr;
  const T* action = nullptr;
  const T* reward = nullptr;
  const T* nextObs = nullptr;
  const T* terminal = nullptr;
};

class ReplayBuffer {
 public:
  ReplayBuffer(int obsDim, int actDim, int64_t capacity);

  int obsDim() const { return obsDim_; }
  int actDim() const { return actDim_; }
  int64_t capacity() const { return capacity_; }
  int64_t size() const { return size_; }
  int64_t added() const { return added_; }  // transitions ever accepted

  // Adds one transition; refuses (false, *error names the problem) a wrong size or any NaN/Inf.
  bool add(const float* obs, int obsLen, const float* action, int actLen, float reward,
           const float* nextObs, int nextObsLen, bool terminal, std::string* error);

  // Samples n transitions uniformly with replacement into the storage of out (sized once by
  // reserveBatch) and points batch at it.
  void reserveBatch(int n);
  void sample(int n, Rng& rng, Batch<float>* batch);

  // Transition i (0 = oldest kept), for tests and tools.
  const float* obsAt(int64_t i) const { return &obs_[slot(i) * obsDim_]; }
  const float* actionAt(int64_t i) const { return &action_[slot(i) * actDim_]; }
  float rewardAt(int64_t i) const { return reward_[slot(i)]; }
  const float* nextObsAt(int64_t i) const { return &nextObs_[slot(i) * obsDim_]; }
  bool terminalAt(int64_t i) const { return terminal_[slot(i)] != 0; }

  void save(ByteWriter& w) const;
  // Refuses a buffer of other dimensions, a capacity smaller than the saved size, or non-finite
  // values. With validateOnly, checks everything and changes nothing.
  bool load(ByteReader& r, std::string* error, bool validateOnly = false);

 private:
  size_t slot(int64_t i) const {
    return static_cast<size_t>((head_ - size_ + i + capacity_) % capacity_);
  }

  int obsDim_, actDim_;
  int64_t capacity_;
  int64_t size_ = 0, head_ = 0, added_ = 0;
  std::vector<float> obs_, action_, reward_, nextObs_, terminal_;
  AlignedVector<float> bObs_, bAction_, bReward_, bNextObs_, bTerminal_;
};

}  // namespace rl
}  // namespace e2dc

// Fixed-capacity ring of transitions (obs, action, reward, next obs, terminal), sampled uniformly
// with replacement from a seeded generator. Nothing non-finite or of the wrong size gets in.
// It can be frozen while another thread saves it (a checkpoint written in the background): new
// transitions then wait on a bounded side list and join the ring at thaw().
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
  int64_t size() const { return size_; }  // transitions in the ring: what sample() draws from
  int64_t added() const { return added_ + sideCount_; }  // ever accepted (side list included)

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

  // Freezing, so that another thread may run save() while training goes on: while frozen nothing
  // save() reads changes. add() puts transitions on a side list of at most sideCapacity instead
  // (a full one refuses them: the owner thaws first, see sideFull()), sample() draws from the ring
  // alone, and added() counts both. thaw() moves the side list into the ring in arrival order, as
  // if each had been added then. Only save() may run on another thread, and only while frozen.
  void freeze(int64_t sideCapacity);
  void thaw();
  bool frozen() const { return frozen_; }
  int64_t sideCount() const { return sideCount_; }
  bool sideFull() const { return frozen_ && sideCount_ >= sideCapacity_; }

  // Oldest first, straight from the ring (no copy: a streaming writer sends it to a file as is).
  void save(ByteWriter& w) const;
  // Refuses a buffer of other dimensions, a capacity smaller than the saved size, or non-finite
  // values. With validateOnly, checks everything and changes nothing.
  bool load(ByteReader& r, std::string* error, bool validateOnly = false);

 private:
  size_t slot(int64_t i) const {
    return static_cast<size_t>((head_ - size_ + i + capacity_) % capacity_);
  }
  // Writes a checked transition at the head of the ring.
  void store(const float* obs, const float* action, float reward, const float* nextObs,
             float terminal);

  int obsDim_, actDim_;
  int64_t capacity_;
  int64_t size_ = 0, head_ = 0, added_ = 0;
  std::vector<float> obs_, action_, reward_, nextObs_, terminal_;
  bool frozen_ = false;
  int64_t sideCount_ = 0, sideCapacity_ = 0;
  std::vector<float> sObs_, sAction_, sReward_, sNextObs_, sTerminal_;  // the side list
  AlignedVector<float> bObs_, bAction_, bReward_, bNextObs_, bTerminal_;
};

}  // namespace rl
}  // namespace e2dc

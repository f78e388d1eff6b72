#include "e2dc/train/checkpoint_writer.h"

#include <algorithm>
#include <chrono>
#include <system_error>

namespace e2dc {
namespace train {

namespace {

double steadySeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace

int64_t CheckpointWriter::sideCapacityFor(int obsDim, int actDim, int64_t replayCapacity) {
  const int64_t perTransition =
      static_cast<int64_t>(sizeof(float)) * (2 * static_cast<int64_t>(obsDim) + actDim + 2);
  return std::min<int64_t>(replayCapacity, std::max<int64_t>(1, kSideListBytes / perTransition));
}

CheckpointWriter::CheckpointWriter(std::string path, rl::ReplayBuffer* replay, int64_t sideCapacity)
    : path_(std::move(path)), replay_(replay), sideCapacity_(sideCapacity) {}

CheckpointWriter::~CheckpointWriter() {
  complete();
}

void CheckpointWriter::capture(const rl::Learner<float>& learner, const std::vector<char>& block,
                               const CheckpointSummary& summary) {
  job_ = rl::captureCheckpoint(learner, block);
  jobSummary_ = summary;
  jobStarted_ = steadySeconds();  // lastSeconds(): the write, not the capture
}

void CheckpointWriter::book(bool ok, double seconds) {
  if (ok) {
    writtenUpdates_ = job_.updates;
    lastSeconds_ = seconds;
  } else {
    ++failures_;
  }
  job_ = rl::CheckpointParts();  // the learner's state as bytes: tens of MB at the paper's sizes
}

bool CheckpointWriter::write(const rl::Learner<float>& learner, const std::vector<char>& block,
                             const CheckpointSummary& summary, std::string* error) {
  complete();
  pending_ = false;
  if (path_.empty()) {
    if (error) *error = "no checkpoint path is set";
    return false;
  }
  capture(learner, block, summary);
  std::string why;
  const bool ok = writeCheckpointSet(path_, job_, *replay_, jobSummary_, &why);
  book(ok, steadySeconds() - jobStarted_);
  if (!ok && error) *error = why;
  return ok;
}

bool CheckpointWriter::start(const rl::Learner<float>& learner, const std::vector<char>& block,
                             const CheckpointSummary& summary, std::string* error) {
  auto fail = [&](const std::string& why) {
    if (error) *error = why;
    return false;
  };
  if (path_.empty()) return fail("no checkpoint path is set");
  if (pending_) return fail("checkpoint '" + path_ + "' is being written already");
  capture(learner, block, summary);
  replay_->freeze(sideCapacity_);
  done_.store(false);
  jobOk_ = false;
  jobError_.clear();
  try {
    // Reads only job_, jobSummary_ and the frozen buffer; the training thread leaves all three
    // alone until it joins this thread.
    thread_ = std::thread([this]() {
      jobOk_ = writeCheckpointSet(path_, job_, *replay_, jobSummary_, &jobError_);
      jobSeconds_ = steadySeconds() - jobStarted_;
      done_.store(true, std::memory_order_release);
    });
  } catch (const std::system_error& e) {
    replay_->thaw();
    book(false, 0);
    return fail("checkpoint '" + path_ + "': cannot start its writer thread: " + e.what());
  }
  pending_ = true;
  completed_ = false;
  return true;
}

bool CheckpointWriter::busy() const {
  return pending_ && !completed_ && !done_.load(std::memory_order_acquire);
}

void CheckpointWriter::complete() {
  if (!pending_ || completed_) return;
  thread_.join();
  replay_->thaw();
  book(jobOk_, jobSeconds_);
  completed_ = true;
}

bool CheckpointWriter::finish(std::string* error) {
  if (!pending_) {
    if (error) *error = "no checkpoint is being written";
    return false;
  }
  complete();
  pending_ = false;
  if (!jobOk_ && error) *error = jobError_;
  return jobOk_;
}

}  // namespace train
}  // namespace e2dc

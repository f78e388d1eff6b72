// Weight pushes off the training thread: one worker thread per agent, each holding only the
// newest request (an older one not yet sent is replaced), so a dead or hanging agent costs its
// own push and never an update or another agent's push. roscpp service calls have no timeout:
// a call that has not returned after push_timeout seconds is counted as timed out and that
// agent's worker is skipped until it returns (or the agent is forgotten).
#pragma once

#include <ros/ros.h>

#include <atomic>
#include <condition_variable>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "e2dc/SetWeights.h"

namespace e2dc {
namespace nodes {

struct PushCounts {
  uint64_t accepted = 0;    // pushes an agent took
  uint64_t refused = 0;     // pushes an agent answered with a refusal
  uint64_t failed = 0;      // calls that failed (no such service, connection lost)
  uint64_t timedOut = 0;    // calls still running after push_timeout
  uint64_t superseded = 0;  // requests replaced by a newer one before they were sent
};

class WeightPusher {
 public:
  WeightPusher(ros::NodeHandle nh, double timeout) : nh_(nh), timeout_(timeout) {}
  ~WeightPusher();

  // Hands the request to `agent`'s worker (started on first use); returns at once.
  void push(const std::string& agent, std::shared_ptr<const SetWeights::Request> request);
  // Stops pushing to an agent (its worker ends after any call in progress).
  void forget(const std::string& agent);
  // Counts a call running longer than the timeout once; call now and then from any thread.
  void checkTimeouts();
  PushCounts counts() const;
  // Seconds since an agent last took a push (infinity if never).
  double sinceAccepted(const std::string& agent) const;

 private:
  struct Worker {
    std::mutex mutex;
    std::condition_variable wake;
    std::shared_ptr<const SetWeights::Request> pending;
    bool stop = false;
    bool busy = false, reportedLate = false;
    ros::WallTime callStart, lastAccepted;
    std::thread thread;
  };
  void work(std::string agent, std::shared_ptr<Worker> w);
  // Ends a worker taken out of workers_: joined when idle, left to its call when busy.
  static void stop(const std::shared_ptr<Worker>& w);

  ros::NodeHandle nh_;
  double timeout_;
  mutable std::mutex mutex_;  // taken before a worker's mutex, never after
  std::map<std::string, std::shared_ptr<Worker>> workers_;
  PushCounts counts_;
};

}  // namespace nodes
}  // namespace e2dc

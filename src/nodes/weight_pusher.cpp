#include "weight_pusher.h"

#include <limits>

namespace e2dc {
namespace nodes {

WeightPusher::~WeightPusher() {
  std::map<std::string, std::shared_ptr<Worker>> workers;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    workers.swap(workers_);
  }
  for (auto& kv : workers) stop(kv.second);
}

void WeightPusher::stop(const std::shared_ptr<Worker>& w) {
  bool busy;
  {
    std::lock_guard<std::mutex> lock(w->mutex);
    w->stop = true;
    busy = w->busy;
  }
  w->wake.notify_all();
  // A worker stuck in a call to a hanging agent holds only its own Worker: let it go.
  if (busy)
    w->thread.detach();
  else
    w->thread.join();
}

void WeightPusher::push(const std::string& agent,
                        std::shared_ptr<const SetWeights::Request> request) {
  std::shared_ptr<Worker> w;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    auto& slot = workers_[agent];
    if (!slot) {
      slot = std::make_shared<Worker>();
      slot->thread = std::thread(&WeightPusher::work, this, agent, slot);
    }
    w = slot;
  }
  bool superseded;
  {
    std::lock_guard<std::mutex> lock(w->mutex);
    superseded = w->pending != nullptr;
    w->pending = std::move(request);
  }
  w->wake.notify_one();
  if (superseded) {
    std::lock_guard<std::mutex> lock(mutex_);  // never while holding a worker's mutex
    ++counts_.superseded;
  }
}

void WeightPusher::forget(const std::string& agent) {
  std::shared_ptr<Worker> w;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = workers_.find(agent);
    if (it == workers_.end()) return;
    w = it->second;
    workers_.erase(it);
  }
  stop(w);
}

void WeightPusher::checkTimeouts() {
  std::lock_guard<std::mutex> lock(mutex_);
  const ros::WallTime now = ros::WallTime::now();
  for (auto& kv : workers_) {
    Worker& w = *kv.second;
    std::lock_guard<std::mutex> l(w.mutex);
    if (w.busy && !w.reportedLate && (now - w.callStart).toSec() > timeout_) {
      w.reportedLate = true;
      ++counts_.timedOut;
      ROS_WARN(
          "learner_node: the weight push to %s has not returned after %.1f s; pushes to it "
          "wait until it does (training goes on)",
          kv.first.c_str(), timeout_);
    }
  }
}

PushCounts WeightPusher::counts() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return counts_;
}

double WeightPusher::sinceAccepted(const std::string& agent) const {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = workers_.find(agent);
  if (it == workers_.end()) return std::numeric_limits<double>::infinity();
  std::lock_guard<std::mutex> l(it->second->mutex);
  if (it->second->lastAccepted.isZero()) return std::numeric_limits<double>::infinity();
  return (ros::WallTime::now() - it->second->lastAccepted).toSec();
}

void WeightPusher::work(std::string agent, std::shared_ptr<Worker> w) {
  const std::string name = ros::names::append(agent, "set_weights");
  ros::ServiceClient client;
  for (;;) {
    SetWeights srv;
    {
      std::unique_lock<std::mutex> lock(w->mutex);
      w->wake.wait(lock, [&] { return w->stop || w->pending; });
      if (w->stop) return;
      srv.request = *w->pending;
      w->pending.reset();
      w->busy = true;
      w->reportedLate = false;
      w->callStart = ros::WallTime::now();
    }
    // A persistent connection per agent, remade when the agent went away.
    if (!client.isValid()) client = nh_.serviceClient<SetWeights>(name, /*persistent=*/true);
    const bool called = client.call(srv);
    if (!called) client.shutdown();
    {
      std::lock_guard<std::mutex> lock(w->mutex);
      w->busy = false;
      if (called && srv.response.accepted) w->lastAccepted = ros::WallTime::now();
      if (w->stop) return;
    }
    std::lock_guard<std::mutex> c(mutex_);
    if (!called) {
      ++counts_.failed;
    } else if (srv.response.accepted) {
      ++counts_.accepted;
    } else {
      ++counts_.refused;
      ROS_WARN_THROTTLE(10, "learner_node: weights version %lu not taken by %s: %s",
                        static_cast<unsigned long>(srv.request.version), agent.c_str(),
                        srv.response.reason.c_str());
    }
  }
}

}  // namespace nodes
}  // namespace e2dc

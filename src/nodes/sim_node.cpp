#include "sim_node.h"

#include <geometry_msgs/TransformStamped.h>

#include <stdexcept>

#include "conversions.h"
#include "scene_markers.h"

namespace e2dc {
namespace nodes {

SimNode::SimNode(ros::NodeHandle nh, ros::NodeHandle pnh) : nh_(nh), pnh_(pnh) {
  std::string error;
  train::Settings settings;
  require(loadSettings(pnh_, train::kSimNode, &settings, &error), error);
  task_ = train::makeTask(settings.task, &error);
  require(task_ != nullptr, pnh_.resolveName("task") + " = '" + settings.task.task + "': " + error);
  const train::SimSettings& sim = settings.sim;
  lockstep_ = sim.mode == train::SimMode::kLockstep;
  const std::string mode = lockstep_ ? "lockstep" : "realtime";
  const double factor = sim.realtimeFactor;
  resendPeriod_ = sim.resendPeriod;
  tfPeriod_ = sim.tfPeriod;
  rng_.reseed(settings.learner.seed);

  // Frames: <world_frame> -> <base_frame>; the default base frame carries the namespace so that
  // several simulators can share one tf tree.
  worldFrame_ = sim.worldFrame;
  std::string ns = ros::this_node::getNamespace();
  while (!ns.empty() && ns.front() == '/') ns.erase(ns.begin());
  framePrefix_ = ns.empty() ? "" : ns + "/";
  baseFrame_ = sim.baseFrame.empty() ? framePrefix_ + "base" : sim.baseFrame;
  sceneMarkers_ = sim.sceneMarkers;
  rayMarkers_ = sim.rayMarkers;
  transforms_.resize(1);
  transforms_[0].header.frame_id = worldFrame_;
  transforms_[0].child_frame_id = baseFrame_;
  if (sceneMarkers_)
    markersPub_ = nh_.advertise<visualization_msgs::MarkerArray>("scene_markers", 1, true);
  if (rayMarkers_) {
    raysPub_ = nh_.advertise<visualization_msgs::Marker>("scene_rays", 1);
    rayMarker(rays_, worldFrame_, framePrefix_, &rayMarker_);
  }

  const sim::TaskSpec& spec = task_->spec();
  obs_.resize(spec.obsDim);
  action_.assign(spec.actDim, 0.0);
  obsPub_ = nh_.advertise<Observation>("observation", 10, /*latch=*/true);
  actionSub_ =
      nh_.subscribe("action", 10, &SimNode::onAction, this, ros::TransportHints().tcpNoDelay());
  resetSrv_ = nh_.advertiseService("reset", &SimNode::onReset, this);
  ROS_INFO("sim_node: task %s (obs %d, act %d, dt %.4f s, %d steps per episode), %s mode",
           spec.name.c_str(), spec.obsDim, spec.actDim, spec.dt, spec.maxSteps, mode.c_str());

  diagnostics_ = std::make_unique<SimDiagnostics>(nh_, pnh_, lockstep_, settings.health.period);
  startEpisode();
  if (lockstep_) {
    if (resendPeriod_ > 0)
      resendTimer_ =
          nh_.createWallTimer(ros::WallDuration(resendPeriod_ / 4), &SimNode::onResendTimer, this);
  } else {
    stepTimer_ =
        nh_.createWallTimer(ros::WallDuration(spec.dt / factor), &SimNode::onStepTimer, this);
  }
}

void SimNode::onAction(const Action::ConstPtr& msg) {
  const std::string why = checkVector("action", msg->action, action_.size());
  if (!why.empty()) {
    if (refusals_.count())
      ROS_WARN("sim_node: refusing an action for episode %lu step %u: %s (%ld refused so far)",
               static_cast<unsigned long>(msg->episode), msg->step, why.c_str(),
               static_cast<long>(refusals_.total()));
    return;
  }
  if (lockstep_) {
    // Only the answer to the current observation steps; resent or stale actions are dropped.
    if (msg->episode != episode_ || msg->step != static_cast<uint32_t>(task_->episodeStep()))
      return;
  }
  for (size_t i = 0; i < action_.size(); ++i) action_[i] = msg->action[i];
  if (lockstep_) step();
}

bool SimNode::onReset(Reset::Request& req, Reset::Response& res) {
  if (req.reseed) rng_.reseed(req.seed);
  ++episode_;
  startEpisode();
  res.success = true;
  res.episode = episode_;
  res.observation = last_.observation;
  return true;
}

void SimNode::onStepTimer(const ros::WallTimerEvent&) {
  step();
}

void SimNode::onResendTimer(const ros::WallTimerEvent&) {
  // A lockstep simulator waiting for an action repeats its observation, so an agent that started
  // late or missed a message still gets it.
  if ((ros::WallTime::now() - lastPublish_).toSec() >= resendPeriod_) {
    last_.header.stamp = ros::Time::now();
    obsPub_.publish(last_);
    lastPublish_ = ros::WallTime::now();
  }
}

void SimNode::step() {
  sim::StepResult result;
  std::string error;
  if (!task_->step(action_.data(), static_cast<int>(action_.size()), obs_.data(), &result,
                   &error)) {
    ROS_WARN("sim_node: step refused: %s", error.c_str());
    return;
  }
  if (result.diverged)
    ROS_WARN("sim_node: episode %lu diverged: %s", static_cast<unsigned long>(episode_),
             result.warning.c_str());
  diagnostics_->afterStep(result);
  appliedAction_.assign(action_.begin(), action_.end());
  publish(&result);
  publishPose(false);
  if (result.terminated || result.truncated) {
    ++episode_;
    startEpisode();
  }
}

void SimNode::startEpisode() {
  task_->reset(rng_, obs_.data());
  appliedAction_.clear();
  std::fill(action_.begin(), action_.end(), 0.0);
  publish(nullptr);
  publishScene();
  publishPose(true);
}

void SimNode::publishScene() {
  if (!sceneMarkers_) return;
  const uint64_t version = task_->sceneVersion();
  if (sceneShown_ && version == layoutVersion_) return;
  sceneShown_ = true;
  layoutVersion_ = version;
  task_->sceneLayout(&layout_);
  const std::vector<std::string> frames = bodyFrames(layout_, framePrefix_);
  transforms_.resize(1 + frames.size());
  for (size_t b = 0; b < frames.size(); ++b) {
    transforms_[1 + b].header.frame_id = worldFrame_;
    transforms_[1 + b].child_frame_id = frames[b];
  }
  visualization_msgs::MarkerArray markers;
  sceneMarkers(layout_, frames, worldFrame_, framePrefix_, &markers);
  // Stamp 0: RViz draws them at the frames' latest transforms, which frame_locked then follows.
  markersPub_.publish(markers);
}

void SimNode::publish(const sim::StepResult* r) {
  Observation& m = last_;
  m.header.stamp = ros::Time::now();
  m.header.frame_id = task_->spec().name;
  m.episode = episode_;
  m.step = static_cast<uint32_t>(task_->episodeStep());
  m.observation.assign(obs_.begin(), obs_.end());
  m.applied_action = appliedAction_;
  m.reward = r ? static_cast<float>(r->reward) : 0.f;
  m.terminal = r && r->terminated;
  m.truncated = r && r->truncated && !r->terminated;
  const std::vector<std::string>& names = task_->spec().rewardTerms;
  m.reward_term_names = names;
  m.reward_terms.resize(names.size());
  for (size_t i = 0; i < names.size(); ++i)
    m.reward_terms[i] = r ? static_cast<float>(r->terms[i]) : 0.f;
  obsPub_.publish(m);
  lastPublish_ = ros::WallTime::now();
}

void SimNode::publishPose(bool force) {
  const ros::WallTime now = ros::WallTime::now();
  if (!force && (now - lastTf_).toSec() < tfPeriod_) return;
  lastTf_ = now;
  const ros::Time stamp = ros::Time::now();
  sim::Pose root;
  task_->rootPose(root.pos, root.quat);
  setTransform(root, stamp, &transforms_[0]);
  if (sceneMarkers_) {
    task_->bodyPoses(&poses_);
    // A task whose body count disagrees with its layout shows its root only.
    if (poses_.size() + 1 == transforms_.size())
      for (size_t b = 0; b < poses_.size(); ++b)
        setTransform(poses_[b], stamp, &transforms_[1 + b]);
    else
      ROS_WARN_THROTTLE(10, "sim_node: task %s reports %zu body poses for %zu bodies",
                        task_->spec().name.c_str(), poses_.size(), transforms_.size() - 1);
  }
  tf_.sendTransform(transforms_);
  if (rayMarkers_) {
    task_->sceneRays(&rays_);
    rayMarker(rays_, worldFrame_, framePrefix_, &rayMarker_);
    rayMarker_.header.stamp = stamp;
    raysPub_.publish(rayMarker_);
  }
}

}  // namespace nodes
}  // namespace e2dc

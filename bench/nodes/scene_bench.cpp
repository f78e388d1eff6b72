// What the simulator node's scene costs per simulator step (e2dc_scene_bench, `make bench`):
//   BM_SceneTf/<task>: Task::step, then the tf work sim_node does when it publishes (every step
//     at tf_period 0): the body poses, the TransformStamped of the base and every body, and the
//     serialisation of the TFMessage that roscpp makes once per publish when someone subscribes,
//     each timed on its own clock. Reports step_us, tf_us (per step) and tf_per_step =
//     tf_us / step_us, from the same run.
//   BM_SceneMarkers/<task>: the layout, its MarkerArray and its serialisation: once per layout
//     (at start, and per walker episode).
// Both run the node library's own functions (src/nodes/scene_markers.h) without a ROS master.
#include <benchmark/benchmark.h>
#include <ros/serialization.h>
#include <tf2_msgs/TFMessage.h>

#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "e2dc/sim/task_registry.h"
#include "scene_markers.h"

namespace e2dc {
namespace nodes {
namespace {

constexpr int kChunk = 32;

struct Stepper {
  std::unique_ptr<sim::Task> task;
  std::vector<double> obs, action;
  Rng rng{1};
  std::string error;

  explicit Stepper(const std::string& name) {
    task = sim::makeTask(name, "", &error);
    if (!task) return;
    obs.resize(task->spec().obsDim);
    action.assign(task->spec().actDim, 0.0);
    task->reset(rng, obs.data());
  }

  void step() {
    for (double& a : action) a = rng.uniform(-1.0, 1.0);
    sim::StepResult r;
    task->step(action.data(), task->spec().actDim, obs.data(), &r, &error);
    if (r.terminated || r.truncated) task->reset(rng, obs.data());
  }
};

void sceneTf(benchmark::State& state, const std::string& name) {
  using Clock = std::chrono::steady_clock;
  Stepper s(name);
  if (!s.task) {
    state.SkipWithError(s.error.c_str());
    return;
  }
  sim::SceneLayout layout;
  s.task->sceneLayout(&layout);
  const std::vector<std::string> frames = bodyFrames(layout, "actor_0/");
  tf2_msgs::TFMessage msg;
  msg.transforms.resize(1 + frames.size());
  msg.transforms[0].header.frame_id = "world";
  msg.transforms[0].child_frame_id = "actor_0/base";
  for (size_t b = 0; b < frames.size(); ++b) {
    msg.transforms[1 + b].header.frame_id = "world";
    msg.transforms[1 + b].child_frame_id = frames[b];
  }
  std::vector<sim::Pose> poses;
  double stepping = 0, tf = 0;
  size_t bytes = 0;
  for (auto _ : state) {
    double chunk = 0;
    for (int c = 0; c < kChunk; ++c) {
      const auto t0 = Clock::now();
      s.step();
      const auto t1 = Clock::now();
      const ros::Time stamp(1.0 + c);
      sim::Pose root;
      s.task->rootPose(root.pos, root.quat);
      setTransform(root, stamp, &msg.transforms[0]);
      s.task->bodyPoses(&poses);
      for (size_t b = 0; b < poses.size() && b + 1 < msg.transforms.size(); ++b)
        setTransform(poses[b], stamp, &msg.transforms[1 + b]);
      const ros::SerializedMessage m = ros::serialization::serializeMessage(msg);
      bytes = m.num_bytes;
      benchmark::DoNotOptimize(m.buf.get());
      const auto t2 = Clock::now();
      stepping += std::chrono::duration<double>(t1 - t0).count();
      tf += std::chrono::duration<double>(t2 - t1).count();
      chunk += std::chrono::duration<double>(t2 - t0).count();
    }
    state.SetIterationTime(chunk);
  }
  const double steps = static_cast<double>(state.iterations()) * kChunk;
  const double stepUs = 1e6 * stepping / steps, tfUs = 1e6 * tf / steps;
  state.counters["step_us"] = stepUs;
  state.counters["tf_us"] = tfUs;
  state.counters["tf_per_step"] = tfUs / stepUs;
  state.counters["frames"] = static_cast<double>(msg.transforms.size());
  state.counters["tf_bytes"] = static_cast<double>(bytes);
}

void sceneMarkerArray(benchmark::State& state, const std::string& name) {
  Stepper s(name);
  if (!s.task) {
    state.SkipWithError(s.error.c_str());
    return;
  }
  sim::SceneLayout layout;
  visualization_msgs::MarkerArray arr;
  size_t bytes = 0;
  for (auto _ : state) {
    s.task->sceneLayout(&layout);
    sceneMarkers(layout, bodyFrames(layout, "actor_0/"), "world", "actor_0/", &arr);
    const ros::SerializedMessage m = ros::serialization::serializeMessage(arr);
    bytes = m.num_bytes;
    benchmark::DoNotOptimize(m.buf.get());
  }
  state.counters["markers"] = static_cast<double>(arr.markers.size());
  state.counters["bytes"] = static_cast<double>(bytes);
}

const bool kRegistered = [] {
  for (const std::string& name : sim::taskNames()) {
    benchmark::RegisterBenchmark(("BM_SceneTf/" + name).c_str(), sceneTf, name)
        ->UseManualTime()
        ->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("BM_SceneMarkers/" + name).c_str(), sceneMarkerArray, name)
        ->Unit(benchmark::kMicrosecond);
  }
  return true;
}();

}  // namespace
}  // namespace nodes
}  // namespace e2dc

BENCHMARK_MAIN();

// Links e2dc_core from another package: makes a MuJoCo task from the models the core finds at run
// time, steps it with random actions into a replay buffer, samples a batch and destroys the buffer
// here, so that this package's inline code frees the aligned storage the core allocated. Prints the
// model directory and the dimensions; exit status 0 on success, 1 on any failure.
//   e2dc_downstream_test [TASK]   (default hopper)
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "e2dc/rl/replay_buffer.h"
#include "e2dc/sim/task_registry.h"
#include "e2dc/util/rng.h"

namespace {

int fail(const std::string& message) {
  std::fprintf(stderr, "e2dc_downstream_test: %s\n", message.c_str());
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string name = argc > 1 ? argv[1] : "hopper";
  std::string error;
  std::unique_ptr<e2dc::sim::Task> task = e2dc::sim::makeTask(name, "", &error);
  if (!task) return fail(error);
  const e2dc::sim::TaskSpec& spec = task->spec();
  std::printf("model_dir %s\n", e2dc::sim::modelDirectory().c_str());
  std::printf("task %s obs_dim %d act_dim %d\n", spec.name.c_str(), spec.obsDim, spec.actDim);

  e2dc::Rng rng(1);
  std::vector<double> obs(spec.obsDim), next(spec.obsDim), action(spec.actDim);
  {
    e2dc::rl::ReplayBuffer replay(spec.obsDim, spec.actDim, 64);
    task->reset(rng, obs.data());
    for (int i = 0; i < 100; ++i) {
      for (double& a : action) a = rng.uniform(-1.0, 1.0);
      e2dc::sim::StepResult r;
      if (!task->step(action.data(), spec.actDim, next.data(), &r, &error)) return fail(error);
      const std::vector<float> o(obs.begin(), obs.end()), a(action.begin(), action.end()),
          n(next.begin(), next.end());
      if (!replay.add(o.data(), spec.obsDim, a.data(), spec.actDim, static_cast<float>(r.reward),
                      n.data(), spec.obsDim, r.terminated, &error))
        return fail(error);
      obs = next;
      if (r.terminated || r.truncated) task->reset(rng, obs.data());
    }
    replay.reserveBatch(16);
    e2dc::rl::Batch<float> batch;
    replay.sample(16, rng, &batch);
    std::printf("sampled %d of %lld transitions\n", batch.size,
                static_cast<long long>(replay.size()));
  }
  std::printf("ok\n");
  return 0;
}

// e2dc_record: a video of a policy. Loads the weights of a learner checkpoint or a weights file as
// agent_node does, runs the deterministic policy tanh(mu) (or the actor's exploring decision, or
// its best-of-L choice) on the task of the settings for some episodes, and writes every frame (or
// every K-th) drawn by e2dc_render to an .mp4, .gif or animated .png through ffmpeg. Prints each
// episode's return and steps and the frames per second it rendered and encoded.
// Exit status: 0 on success, 1 when something fails (files, task, GL, encoder), 2 on a bad
// command line.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "e2dc/render/frame_renderer.h"
#include "e2dc/render/text_overlay.h"
#include "e2dc/render/video_writer.h"
#include "e2dc/rl/actor.h"
#include "e2dc/rl/checkpoint.h"
#include "e2dc/rl/weights_file.h"
#include "e2dc/sim/task_registry.h"
#include "e2dc/train/settings.h"
#include "e2dc/util/flat_yaml.h"

namespace {

const char* kUsage =
    "usage: e2dc_record --out FILE (--checkpoint PATH | --weights_file PATH) [--config FILE]...\n"
    "                   [--KEY VALUE]...\n"
    "  Give the --config files and flags the policy was trained with (e2dc_train's keys: task,\n"
    "  model, variant, hidden, embed_dim, num_quantiles, ...). Weights of another task or size\n"
    "  are refused with both sizes.\n"
    "  --out FILE          the video; its extension picks the format: .mp4 (H.264), .gif, or\n"
    "                      .png (an animated PNG) (required)\n"
    "  --checkpoint PATH   a learner checkpoint: its weights, PATH.weights, else the copy at the\n"
    "                      checkpoint's front\n"
    "  --weights_file PATH a weights file (agent_node's weights_file)\n"
    "  --policy MODE       deterministic: tanh(mu) (default); explore: the exploring decision\n"
    "                      (by selection: one sample, or the best of ucb_candidates scored at\n"
    "                      drawn fractions); candidates: the best of ucb_candidates scored at\n"
    "                      fixed fractions (agent_node's eval_candidates)\n"
    "  --episodes N        episodes, one after the other in one file (default 1)\n"
    "  --seed S            the settings' seed: episode resets draw from Rng(S), and so do the\n"
    "                      exploring decisions (default 0)\n"
    "  --max_steps N       end an episode after N steps (default: the task's time limit)\n"
    "  --width W, --height H  the frame (default 480 x 480; even for .mp4)\n"
    "  --every K           a frame every K steps (default 1; for .gif the smallest K that keeps\n"
    "                      the rate at most 50 frames per second, GIF's timing being 1/100 s)\n"
    "  --fps F             the video's frames per second (default: 1 / (K x the task's dt), real\n"
    "                      time)\n"
    "  --text BOOL         draw the episode, step and return on each frame (default true)\n"
    "  --shadows BOOL      MuJoCo tasks: draw the shadows (default true; false renders about\n"
    "                      twice as fast)\n"
    "  --ffmpeg PATH       the encoder program (default: ffmpeg on PATH)\n"
    "A frame is drawn after each reset and after every K-th step. Each episode prints\n"
    "'episode i: return R, steps n (terminated|truncated|stopped)'; the last line is\n"
    "'recorded F frames in T s: X frames/s (render r ms, encode e ms per frame)'.\n";

int fail(const std::string& s, int status) {
  std::fprintf(stderr, "e2dc_record: %s\n", s.c_str());
  return status;
}

enum class Policy { kDeterministic, kExplore, kCandidates };

// The policy's sizes in a snapshot: observation (l1's inputs), width (l1's outputs) and action
// (the mean head's outputs); false when it holds no policy.
bool policySizes(const e2dc::rl::WeightSnapshot& snap, int* obs, int* hidden, int* act) {
  bool l1 = false, mean = false;
  for (const auto& t : snap.layout) {
    if (t.name == "policy/l1.weight") l1 = true, *obs = t.cols, *hidden = t.rows;
    if (t.name == "policy/mean.weight") mean = true, *act = t.rows;
  }
  return l1 && mean;
}

// The snapshot agent_node starts from (train/agent_loop.h): weights_file, else
// <checkpoint>.weights, else the copy at the checkpoint's front. *from: the file read.
bool loadSnapshot(const e2dc::train::Settings& s, e2dc::rl::WeightSnapshot* snap, std::string* from,
                  std::string* error) {
  const std::string& checkpoint = s.loop.checkpoint;
  *from = !s.agent.weightsFile.empty() ? s.agent.weightsFile : checkpoint + ".weights";
  if (!s.agent.weightsFile.empty() || std::ifstream(*from).good())
    return e2dc::rl::loadWeightsFile(*from, snap, error);
  *from = checkpoint;
  if (!std::ifstream(checkpoint).good()) {
    *error = "checkpoint '" + checkpoint + "' does not exist";
    return false;
  }
  return e2dc::rl::loadCheckpointWeights(checkpoint, snap, error);
}

// The tasks the registry knows with these sizes, for the message about weights of another task.
std::string tasksOfSizes(int obs, int act) {
  std::string names;
  for (const auto& t : e2dc::sim::registeredTasks())
    if (t.obsDim == obs && t.actDim == act) names += (names.empty() ? "" : ", ") + t.name;
  return names.empty() ? "none of the registered tasks" : names;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace e2dc;
  std::string out, ffmpeg = "ffmpeg", policyName = "deterministic", error;
  long long episodes = 1, width = 480, height = 480, every = 0, maxSteps = 0;
  double fps = 0;
  bool text = true;
  render::RenderOptions look;
  // The tool's own flags; every other one goes to the settings table (variant first).
  using train::ProgramFlag;
  train::SettingsBuilder settings(train::kTrainer | train::kAgentNode);
  const std::vector<ProgramFlag> own = {
      ProgramFlag::text("out", &out),
      ProgramFlag::text("ffmpeg", &ffmpeg),
      {"policy", true,
       [&](const std::string& value, std::string* why) {
         policyName = value;
         if (value == "deterministic" || value == "explore" || value == "candidates") return true;
         *why = "policy = " + value + " is invalid: deterministic, explore or candidates";
         return false;
       }},
      ProgramFlag::integer("episodes", 1, 1000000, &episodes),
      ProgramFlag::integer("width", 1, 8192, &width),
      ProgramFlag::integer("height", 1, 8192, &height),
      ProgramFlag::integer("every", 1, 1000000, &every),
      ProgramFlag::integer("max_steps", 1, 1000000000, &maxSteps),
      ProgramFlag::number("fps", 0, 1000, &fps),
      ProgramFlag::boolean("text", &text),
      ProgramFlag::boolean("shadows", &look.shadows),
  };
  bool help = false;
  if (!settings.addFlags(argc, argv, &help, &error, own)) return fail(error, 2);
  if (help) {
    std::printf("%s", kUsage);
    return 0;
  }
  if (out.empty()) return fail("--out FILE is required (see --help)", 2);
  train::Settings s = settings.build();
  if (s.loop.checkpoint.empty() && s.agent.weightsFile.empty())
    return fail("give the policy: --checkpoint PATH or --weights_file PATH (see --help)", 2);
  render::VideoFormat format;
  if (!render::videoFormatOf(out, &format, &error)) return fail(error, 2);
  if (format == render::VideoFormat::kMp4 && (width % 2 != 0 || height % 2 != 0))
    return fail("an .mp4 (H.264, yuv420p) needs an even width and height, not " +
                    std::to_string(width) + " x " + std::to_string(height),
                2);

  auto task = train::makeTask(s.task, &error);
  if (!task) return fail(error, 1);
  const sim::TaskSpec& spec = task->spec();
  s.learner.obsDim = spec.obsDim;
  s.learner.actDim = spec.actDim;
  if (!train::validate(s, train::kAgentNode, &error)) return fail(error, 2);

  // The weights, checked against the task before the actor takes them.
  rl::WeightSnapshot snap;
  std::string from;
  if (!loadSnapshot(s, &snap, &from, &error)) return fail(error, 1);
  int obs = 0, hidden = 0, act = 0;
  if (!policySizes(snap, &obs, &hidden, &act))
    return fail(from + ": holds no policy (no policy/l1.weight and policy/mean.weight)", 1);
  if (obs != spec.obsDim || act != spec.actDim) {
    return fail(
        from + " holds a policy for observations of " + std::to_string(obs) + " and actions of " +
            std::to_string(act) + " (tasks of those sizes: " + tasksOfSizes(obs, act) +
            "), but task '" + spec.name + "' has " + std::to_string(spec.obsDim) + " and " +
            std::to_string(spec.actDim) + ": give the task it was trained on (--task, --config)",
        1);
  }
  if (hidden != s.learner.hidden) {
    return fail(from + " holds a policy of width " + std::to_string(hidden) +
                    ", the settings say hidden " + std::to_string(s.learner.hidden) +
                    ": give the --config and flags it was trained with",
                1);
  }
  rl::Actor actor(s.learner, s.actor);
  if (!actor.loadWeights(snap, &error, /*requireNewer=*/false))
    return fail(from + ": " + error + " (give the --config and flags it was trained with)", 1);
  const Policy policy = policyName == "explore"      ? Policy::kExplore
                        : policyName == "candidates" ? Policy::kCandidates
                                                     : Policy::kDeterministic;

  auto renderer = render::FrameRenderer::create(*task, static_cast<int>(width),
                                                static_cast<int>(height), &error, look);
  if (!renderer) return fail(error, 1);
  const double stepRate = 1.0 / spec.dt;
  if (every == 0) every = render::defaultFrameEvery(format, stepRate);
  if (fps == 0) fps = render::realTimeFrameRate(stepRate, every);
  render::VideoWriter writer;
  if (!writer.open(out, static_cast<int>(width), static_cast<int>(height), fps, &error, ffmpeg))
    return fail(error, 1);
  std::printf(
      "e2dc_record: task %s, policy %s, weights version %llu from %s; %lld episode(s) to %s "
      "(%s, %lld x %lld, %.4g frames/s, a frame every %lld step(s))\n",
      spec.name.c_str(), policyName.c_str(), static_cast<unsigned long long>(snap.version),
      from.c_str(), episodes, out.c_str(), render::videoFormatName(format), width, height, fps,
      every);
  std::fflush(stdout);

  std::vector<uint8_t> rgb(static_cast<size_t>(width) * height * 3);
  render::TextOverlay overlay(static_cast<int>(width), static_cast<int>(height));
  std::vector<double> o(spec.obsDim), a(spec.actDim);
  std::vector<float> oF(spec.obsDim);
  Rng rng(s.learner.seed);
  using Clock = std::chrono::steady_clock;
  double renderSeconds = 0, encodeSeconds = 0;
  const auto start = Clock::now();
  for (long long ep = 1; ep <= episodes; ++ep) {
    task->reset(rng, o.data());
    double ret = 0;
    int steps = 0;
    auto frame = [&]() {
      const auto t0 = Clock::now();
      if (!renderer->render(*task, rgb.data(), &error)) return false;
      if (text) {
        char line[128];
        std::snprintf(line, sizeof(line), "ep %lld  step %d  return %.1f", ep, steps, ret);
        overlay.draw(line, rgb.data());
      }
      const auto t1 = Clock::now();
      const bool ok = writer.write(rgb.data(), &error);
      renderSeconds += std::chrono::duration<double>(t1 - t0).count();
      encodeSeconds += std::chrono::duration<double>(Clock::now() - t1).count();
      return ok;
    };
    if (!frame()) return fail(error, 1);
    const char* end = "stopped";
    while (true) {
      for (int i = 0; i < spec.obsDim; ++i) oF[i] = static_cast<float>(o[i]);
      const rl::Decision& d = policy == Policy::kExplore      ? actor.act(oF.data(), rng)
                              : policy == Policy::kCandidates ? actor.actCandidates(oF.data(), rng)
                                                              : actor.actDeterministic(oF.data());
      for (int i = 0; i < spec.actDim; ++i) a[i] = d.action()[i];
      sim::StepResult r;
      if (!task->step(a.data(), spec.actDim, o.data(), &r, &error)) return fail(error, 1);
      ret += r.reward;
      ++steps;
      const bool done = r.terminated || r.truncated || (maxSteps > 0 && steps >= maxSteps);
      if ((steps % every == 0 || done) && !frame()) return fail(error, 1);
      if (done) {
        end = r.terminated ? "terminated" : r.truncated ? "truncated" : "stopped";
        break;
      }
    }
    std::printf("episode %lld: return %.2f, steps %d (%s)\n", ep, ret, steps, end);
    std::fflush(stdout);
  }
  const auto t0 = Clock::now();
  if (!writer.close(&error)) return fail(error, 1);
  encodeSeconds += std::chrono::duration<double>(Clock::now() - t0).count();
  const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
  const long long frames = writer.frames();
  std::printf("wrote %s: %lld frames, %lld x %lld, %.4g frames/s (%.2f s of video)\n", out.c_str(),
              frames, width, height, fps, frames / fps);
  std::printf(
      "recorded %lld frames in %.2f s: %.1f frames/s (render %.1f ms, encode %.1f ms per "
      "frame)\n",
      frames, seconds, frames / seconds, 1e3 * renderSeconds / frames,
      1e3 * encodeSeconds / frames);
  return 0;
}

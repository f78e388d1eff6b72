// e2dc_record, the built program, on checkpoints e2dc_train writes: the video holds the frames
// (one after each reset and after every K-th step) and size asked for, read back with ffprobe;
// each thing that can go wrong (unknown task, weights of another task, a missing or corrupt
// file, no usable GL context, an output that cannot be written, no encoder) is a message and
// status 1, with no video left behind.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <regex>
#include <string>

#include "run_command.h"

namespace e2dc {
namespace {

using testing::binDir;
using testing::contains;
using testing::runCommand;

const std::string kSmoke = std::string(E2DC_SOURCE_DIR) + "/config/presets/smoke.yaml";

std::string dir() {
  static const std::string d =
      ::testing::TempDir() + "/e2dc_record_test_" + std::to_string(getpid());
  return d;
}

std::string record(const std::string& args) {
  return binDir() + "/e2dc_record --config " + kSmoke + " " + args;
}

// "frames x width x height" of a video, by ffprobe.
std::string probe(const std::string& path) {
  const auto r = runCommand(
      "ffprobe -v error -count_frames -select_streams v:0 -show_entries "
      "stream=nb_read_frames,width,height -of csv=p=0:s=x '" +
      path + "'");
  EXPECT_EQ(r.status, 0) << r.output;
  std::string s = r.output;
  while (!s.empty() && s.back() == '\n') s.pop_back();
  // csv gives width x height x frames.
  const size_t a = s.find('x'), b = s.rfind('x');
  if (a == std::string::npos || a == b) return s;
  return s.substr(b + 1) + " x " + s.substr(0, a) + " x " + s.substr(a + 1, b - a - 1);
}

// The frames e2dc_record draws for its printed episodes: one after the reset, one after every
// K-th step and one after the last.
int expectedFrames(const std::string& output, int every, int* episodes) {
  const std::regex line("episode [0-9]+: return -?[0-9.]+, steps ([0-9]+) \\(");
  int frames = 0;
  *episodes = 0;
  for (std::sregex_iterator it(output.begin(), output.end(), line), end; it != end; ++it) {
    const int steps = std::stoi((*it)[1]);
    frames += 1 + steps / every + (steps % every != 0);
    ++*episodes;
  }
  return frames;
}

class Record : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    ASSERT_EQ(runCommand("mkdir -p '" + dir() + "'").status, 0);
    for (const char* task : {"hopper", "bipedal_walker"}) {
      const auto r = runCommand(binDir() + "/e2dc_train --config " + kSmoke + " --task " + task +
                                " --steps 1100 --warmup_steps 1000 --eval_every 0 --log_every 0" +
                                " --checkpoint " + dir() + "/" + task + ".ckpt");
      ASSERT_EQ(r.status, 0) << r.output;
    }
  }
  static void TearDownTestSuite() { runCommand("rm -rf '" + dir() + "'"); }
};

TEST_F(Record, Help) {
  const auto r = runCommand(binDir() + "/e2dc_record --help");
  EXPECT_EQ(r.status, 0);
  EXPECT_TRUE(contains(r.output, "usage: e2dc_record --out FILE")) << r.output;
}

struct Case {
  const char* task;
  const char* out;
  const char* flags;
  int every;
  const char* size;
};

class Formats : public Record, public ::testing::WithParamInterface<Case> {};

TEST_P(Formats, FramesAndSizeAsAsked) {
  const Case& c = GetParam();
  const std::string out = dir() + "/" + c.out;
  const auto r = runCommand(record(std::string("--task ") + c.task + " --checkpoint " + dir() +
                                   "/" + c.task + ".ckpt --out " + out + " " + c.flags));
  ASSERT_EQ(r.status, 0) << r.output;
  int episodes = 0;
  const int frames = expectedFrames(r.output, c.every, &episodes);
  EXPECT_EQ(episodes, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "wrote " + out + ": " + std::to_string(frames) + " frames"))
      << r.output;
  EXPECT_TRUE(contains(r.output, "frames/s (render")) << r.output;
  EXPECT_EQ(probe(out), std::to_string(frames) + " x " + c.size) << r.output;
}

INSTANTIATE_TEST_SUITE_P(
    Record, Formats,
    ::testing::Values(Case{"hopper", "hopper.mp4",
                           "--episodes 2 --max_steps 30 --width 320 --height 240", 1, "320 x 240"},
                      Case{
                          "bipedal_walker", "walker.gif",
                          "--episodes 2 --max_steps 40 --every 3 --width 300 --height 200 --seed 4",
                          3, "300 x 200"},
                      Case{"bipedal_walker", "walker.png",
                           "--episodes 2 --max_steps 10 --width 64 --height 48", 1, "64 x 48"},
                      Case{"hopper", "hopper_explore.mp4",
                           "--episodes 2 --max_steps 25 --every 4 --policy explore --text false", 4,
                           "480 x 480"}));

// Each failure: status 1, a message naming it, and no video file.
struct Failure {
  const char* name;
  const char* env;
  const char* args;  // DIR stands for the test's folder (here and in the message)
  const char* message;
};

class Failures : public Record, public ::testing::WithParamInterface<Failure> {};

TEST_P(Failures, ClearMessageAndStatus) {
  const Failure& f = GetParam();
  auto inDir = [](std::string s) {
    for (size_t at; (at = s.find("DIR")) != std::string::npos;) s.replace(at, 3, dir());
    return s;
  };
  const std::string args = inDir(f.args), message = inDir(f.message);
  const std::string out = dir() + "/failed.mp4";
  const auto r =
      runCommand(std::string(f.env) + " " + record(args + " --out " + out + " --max_steps 5"));
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_EQ(r.output.rfind("e2dc_record: ", 0), 0u) << r.output;
  EXPECT_TRUE(contains(r.output, message)) << r.output;
  EXPECT_NE(access(out.c_str(), F_OK), 0) << out << " was left behind";
}

INSTANTIATE_TEST_SUITE_P(
    Record, Failures,
    ::testing::Values(
        Failure{"unknown_task", "", "--task nosuch --checkpoint DIR/hopper.ckpt",
                "unknown task 'nosuch'"},
        Failure{"other_task", "", "--task halfcheetah --checkpoint DIR/hopper.ckpt",
                "DIR/hopper.ckpt.weights holds a policy for observations of 11 and actions of 3 "
                "(tasks of those sizes: hopper), but task 'halfcheetah' has 17 and 6"},
        Failure{"other_width", "", "--task hopper --checkpoint DIR/hopper.ckpt --hidden 64",
                "holds a policy of width 32, the settings say hidden 64"},
        Failure{"missing_checkpoint", "", "--task hopper --checkpoint DIR/none.ckpt",
                "checkpoint 'DIR/none.ckpt' does not exist"},
        Failure{"corrupt_weights", "", "--task hopper --weights_file DIR/hopper.ckpt.yaml",
                "weights file 'DIR/hopper.ckpt.yaml':"},
        Failure{"no_gl", "MESA_GL_VERSION_OVERRIDE=1.1",
                "--task hopper --checkpoint DIR/hopper.ckpt",
                "cannot render task 'hopper': no usable GL context: OSMesa offers OpenGL 1.1"},
        Failure{"no_encoder", "",
                "--task hopper --checkpoint DIR/hopper.ckpt --ffmpeg /nonexistent/ffmpeg",
                "cannot run the encoder '/nonexistent/ffmpeg': No such file"}),
    [](const ::testing::TestParamInfo<Failure>& i) { return std::string(i.param.name); });

TEST_F(Record, OutputThatCannotBeWritten) {
  const auto r = runCommand(record("--task hopper --checkpoint " + dir() +
                                   "/hopper.ckpt --out /nonexistent-folder/x.mp4"));
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_TRUE(contains(r.output, "video '/nonexistent-folder/x.mp4': cannot be written"))
      << r.output;
}

TEST_F(Record, BadCommandLines) {
  for (const std::string& args :
       {std::string("--task hopper --checkpoint x.ckpt"), std::string("--task hopper --out x.mp4"),
        std::string("--task hopper --checkpoint x.ckpt --out x.avi"),
        std::string("--task hopper --checkpoint x.ckpt --out x.mp4 --width 321"),
        std::string("--task hopper --checkpoint x.ckpt --out x.mp4 --policy greedy")}) {
    const auto r = runCommand(record(args));
    EXPECT_EQ(r.status, 2) << args << ": " << r.output;
    EXPECT_TRUE(contains(r.output, "e2dc_record: ")) << r.output;
  }
}

}  // namespace
}  // namespace e2dc

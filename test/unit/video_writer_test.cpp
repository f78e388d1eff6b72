// VideoWriter with Debian's real ffmpeg: each format's file holds the frames and size asked for,
// read back with ffprobe; what cannot be written or encoded is an error, not a hang.
#include "e2dc/render/video_writer.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <string>
#include <vector>

#include "run_command.h"

namespace e2dc {
namespace {

using testing::contains;
using testing::runCommand;

std::string tempPath(const std::string& name) {
  return ::testing::TempDir() + "/e2dc_video_writer_test_" + std::to_string(getpid()) + "_" + name;
}

// ffprobe's count of decoded frames and the stream's size: "frames x width x height".
std::string probe(const std::string& path) {
  const auto r = runCommand(
      "ffprobe -v error -count_frames -select_streams v:0 -show_entries "
      "stream=nb_read_frames,width,height -of default=noprint_wrappers=1 '" +
      path + "'");
  EXPECT_EQ(r.status, 0) << r.output;
  auto value = [&](const std::string& key) {
    const size_t at = r.output.find(key + "=");
    if (at == std::string::npos) return std::string("?");
    const size_t from = at + key.size() + 1;
    return r.output.substr(from, r.output.find('\n', from) - from);
  };
  return value("nb_read_frames") + " x " + value("width") + " x " + value("height");
}

// A frame that changes with i: a bar moving across a gradient.
std::vector<uint8_t> frame(int w, int h, int i) {
  std::vector<uint8_t> rgb(static_cast<size_t>(w) * h * 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      uint8_t* p = rgb.data() + (static_cast<size_t>(y) * w + x) * 3;
      const bool bar = (x / 8) == i % (w / 8);
      p[0] = bar ? 255 : static_cast<uint8_t>(x * 255 / w);
      p[1] = static_cast<uint8_t>(y * 255 / h);
      p[2] = bar ? 0 : 128;
    }
  return rgb;
}

class Formats : public ::testing::TestWithParam<const char*> {};

TEST_P(Formats, FramesAndSizeAsAsked) {
  const std::string path = tempPath(std::string("clip.") + GetParam());
  const int w = 480, h = 270, n = 17;
  render::VideoWriter writer;
  std::string error;
  ASSERT_TRUE(writer.open(path, w, h, 25, &error)) << error;
  EXPECT_TRUE(writer.isOpen());
  for (int i = 0; i < n; ++i) {
    const auto rgb = frame(w, h, i);
    ASSERT_TRUE(writer.write(rgb.data(), &error)) << error;
  }
  EXPECT_EQ(writer.frames(), n);
  ASSERT_TRUE(writer.close(&error)) << error;
  EXPECT_FALSE(writer.isOpen());
  EXPECT_EQ(probe(path), "17 x 480 x 270");
  std::remove(path.c_str());
}

INSTANTIATE_TEST_SUITE_P(VideoWriter, Formats, ::testing::Values("mp4", "gif", "png"));

TEST(VideoWriter, RefusesBadRequests) {
  render::VideoWriter writer;
  std::string error;
  EXPECT_FALSE(writer.open(tempPath("clip.avi"), 64, 64, 25, &error));
  EXPECT_TRUE(contains(error, "unknown format, the name must end in .mp4, .gif or .png")) << error;
  EXPECT_FALSE(writer.open(tempPath("odd.mp4"), 63, 64, 25, &error));
  EXPECT_TRUE(contains(error, "needs an even width and height, not 63 x 64")) << error;
  EXPECT_FALSE(writer.open(tempPath("slow.mp4"), 64, 64, 0, &error));
  EXPECT_TRUE(contains(error, "fps 0 is not in (0, 1000]")) << error;
  EXPECT_FALSE(writer.open("/nonexistent-folder/clip.mp4", 64, 64, 25, &error));
  EXPECT_TRUE(contains(error, "'/nonexistent-folder/clip.mp4': cannot be written: No such file"))
      << error;
  EXPECT_FALSE(writer.isOpen());
  const auto rgb = frame(64, 64, 0);
  EXPECT_FALSE(writer.write(rgb.data(), &error));
  EXPECT_TRUE(contains(error, "write before open")) << error;
}

// No encoder program: an error naming it, and no file left behind.
TEST(VideoWriter, MissingEncoder) {
  const std::string path = tempPath("none.mp4");
  render::VideoWriter writer;
  std::string error;
  EXPECT_FALSE(writer.open(path, 64, 64, 25, &error, "/nonexistent/ffmpeg"));
  EXPECT_TRUE(contains(error, "cannot run the encoder '/nonexistent/ffmpeg': No such file"))
      << error;
  EXPECT_NE(access(path.c_str(), F_OK), 0);
}

// An encoder program that exits at once (`false`): write or close reports it with its status, the
// partial file is removed, and nothing waits.
TEST(VideoWriter, FailingEncoder) {
  const std::string path = tempPath("failing.mp4");
  render::VideoWriter writer;
  std::string error;
  ASSERT_TRUE(writer.open(path, 320, 240, 25, &error, "false")) << error;
  const auto rgb = frame(320, 240, 0);
  bool ok = true;
  for (int i = 0; i < 50 && ok; ++i) ok = writer.write(rgb.data(), &error);
  if (ok) ok = writer.close(&error);
  EXPECT_FALSE(ok);
  EXPECT_TRUE(contains(error, "the encoder")) << error;
  EXPECT_FALSE(writer.isOpen());
  EXPECT_NE(access(path.c_str(), F_OK), 0);
}

// ffmpeg's own message reaches the error: libx264 refuses a frame of 40000 x 2 pixels.
TEST(VideoWriter, QuotesTheEncodersMessage) {
  const std::string path = tempPath("refused.mp4");
  render::VideoWriter writer;
  std::string error;
  ASSERT_TRUE(writer.open(path, 40000, 2, 25, &error)) << error;
  const std::vector<uint8_t> rgb(40000 * 2 * 3, 100);
  bool ok = writer.write(rgb.data(), &error);
  if (ok) ok = writer.close(&error);
  EXPECT_FALSE(ok);
  EXPECT_TRUE(contains(error, "ffmpeg said: [libx264")) << error;
  EXPECT_TRUE(contains(error, "invalid width x height (40000x2)")) << error;
  EXPECT_NE(access(path.c_str(), F_OK), 0);
}

}  // namespace
}  // namespace e2dc

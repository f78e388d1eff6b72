// Frames to a video file through Debian's ffmpeg program, fed raw RGB frames on a pipe; the
// format follows the file's extension:
//   .mp4  H.264 (libx264), yuv420p: width and height must be even;
//   .gif  an animated GIF, a palette per frame (palettegen/paletteuse, so nothing is buffered);
//   .png  an animated PNG (APNG, looping); viewers without APNG show the first frame.
// ffmpeg's messages go to a temporary file and are quoted in the error when it fails; a missing
// ffmpeg, an output that cannot be written, or an encoder that exits or stops reading gives an
// error (after at most kStallSeconds), never a hang, and the encoder is killed.
#pragma once

#include <sys/types.h>

#include <cstdint>
#include <string>

namespace e2dc {
namespace render {

enum class VideoFormat { kMp4, kGif, kPng };
const char* videoFormatName(VideoFormat f);  // mp4 | gif | png
// The format of a path by its extension (case-insensitive); false with *error for another one.
bool videoFormatOf(const std::string& path, VideoFormat* format, std::string* error);

// Of a task stepping stepRate times a simulated second: the steps per frame a video takes by
// default (1; for .gif the fewest that keep it at 50 frames per second or fewer, GIF's delays
// being whole hundredths of a second), and the frames per second that play it in real time
// (at most 1000).
int64_t defaultFrameEvery(VideoFormat format, double stepRate);
double realTimeFrameRate(double stepRate, int64_t every);

class VideoWriter {
 public:
  static constexpr int kStallSeconds = 60;  // the longest a frame or the end may wait on ffmpeg

  VideoWriter() = default;
  ~VideoWriter();  // an encoder still open is killed and its partial file removed
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  // Starts the encoder for frames of width x height at fps frames per second (> 0, at most
  // 1000). `ffmpeg`: the program, by name on PATH or a path. False with *error naming the
  // problem (bad size or rate, unknown extension, the file cannot be created, no such program).
  bool open(const std::string& path, int width, int height, double fps, std::string* error,
            const std::string& ffmpeg = "ffmpeg");
  // One frame: width * height * 3 bytes, rows top-down, R G B.
  bool write(const uint8_t* rgb, std::string* error);
  // Ends the file and waits for the encoder; false with its message when it failed (the partial
  // file is then removed).
  bool close(std::string* error);

  bool isOpen() const { return pid_ > 0; }
  int64_t frames() const { return frames_; }
  const std::string& path() const { return path_; }

 private:
  bool fail(const std::string& why, std::string* error);  // kills the encoder, fills *error
  std::string encoderMessages() const;                    // the tail of ffmpeg's stderr
  void kill();

  std::string path_, logPath_;
  int width_ = 0, height_ = 0;
  pid_t pid_ = -1;
  int pipe_ = -1;
  int64_t frames_ = 0;
};

}  // namespace render
}  // namespace e2dc

#include "e2dc/render/video_writer.h"

#include <fcntl.h>
#include <poll.h>
#include <pthread.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <thread>
#include <vector>

extern char** environ;

namespace e2dc {
namespace render {

namespace {

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

bool endsWith(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

// SIGPIPE blocked in this thread while it writes, so that an encoder that died gives EPIPE (an
// error to report) instead of ending the process; a SIGPIPE raised meanwhile is taken back.
class PipeSignalGuard {
 public:
  PipeSignalGuard() {
    sigemptyset(&pipe_);
    sigaddset(&pipe_, SIGPIPE);
    sigset_t pending;
    sigpending(&pending);
    wasPending_ = sigismember(&pending, SIGPIPE) == 1;
    pthread_sigmask(SIG_BLOCK, &pipe_, &old_);
  }
  ~PipeSignalGuard() {
    if (raised && !wasPending_) {
      const timespec zero = {0, 0};
      sigtimedwait(&pipe_, nullptr, &zero);
    }
    pthread_sigmask(SIG_SETMASK, &old_, nullptr);
  }
  bool raised = false;

 private:
  sigset_t pipe_, old_;
  bool wasPending_ = false;
};

std::string fpsText(double fps) {
  char b[32];
  std::snprintf(b, sizeof(b), "%.6g", fps);
  return b;
}

}  // namespace

const char* videoFormatName(VideoFormat f) {
  switch (f) {
    case VideoFormat::kMp4:
      return "mp4";
    case VideoFormat::kGif:
      return "gif";
    case VideoFormat::kPng:
      return "png";
  }
  return "unknown";
}

int64_t defaultFrameEvery(VideoFormat format, double stepRate) {
  return format == VideoFormat::kGif ? std::max<int64_t>(1, std::ceil(stepRate / 50)) : 1;
}

double realTimeFrameRate(double stepRate, int64_t every) {
  return std::min(1000.0, stepRate / static_cast<double>(every));
}

bool videoFormatOf(const std::string& path, VideoFormat* format, std::string* error) {
  const std::string p = lower(path);
  if (endsWith(p, ".mp4")) {
    *format = VideoFormat::kMp4;
  } else if (endsWith(p, ".gif")) {
    *format = VideoFormat::kGif;
  } else if (endsWith(p, ".png")) {
    *format = VideoFormat::kPng;
  } else {
    if (error)
      *error = "video '" + path + "': unknown format, the name must end in .mp4, .gif or .png";
    return false;
  }
  return true;
}

VideoWriter::~VideoWriter() {
  if (isOpen()) {
    kill();
    std::remove(path_.c_str());
  }
  if (!logPath_.empty()) std::remove(logPath_.c_str());
}

bool VideoWriter::open(const std::string& path, int width, int height, double fps,
                       std::string* error, const std::string& ffmpeg) {
  auto refuse = [&](const std::string& why) {
    if (error) *error = "video '" + path + "': " + why;
    return false;
  };
  if (isOpen()) return refuse("this writer is already writing '" + path_ + "'");
  VideoFormat format;
  if (!videoFormatOf(path, &format, error)) return false;
  if (width < 1 || height < 1)
    return refuse("frame size " + std::to_string(width) + " x " + std::to_string(height));
  if (format == VideoFormat::kMp4 && (width % 2 != 0 || height % 2 != 0))
    return refuse("H.264 in yuv420p needs an even width and height, not " + std::to_string(width) +
                  " x " + std::to_string(height));
  if (!(fps > 0 && fps <= 1000)) return refuse("fps " + fpsText(fps) + " is not in (0, 1000]");
  {  // ffmpeg opens its output only once frames arrive: find out now.
    const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0) return refuse(std::string("cannot be written: ") + std::strerror(errno));
    ::close(fd);
  }
  const char* tmp = std::getenv("TMPDIR");
  std::string logTemplate = std::string(tmp && *tmp ? tmp : "/tmp") + "/e2dc_ffmpeg_XXXXXX";
  std::vector<char> logName(logTemplate.begin(), logTemplate.end());
  logName.push_back('\0');
  const int logFd = mkstemp(logName.data());
  if (logFd < 0)
    return refuse(std::string("no temporary file for ffmpeg's messages: ") + std::strerror(errno));
  logPath_ = logName.data();
  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0) {
    ::close(logFd);
    return refuse(std::string("no pipe: ") + std::strerror(errno));
  }

  std::vector<std::string> args = {ffmpeg,
                                   "-hide_banner",
                                   "-nostdin",
                                   "-loglevel",
                                   "error",
                                   "-f",
                                   "rawvideo",
                                   "-pix_fmt",
                                   "rgb24",
                                   "-video_size",
                                   std::to_string(width) + "x" + std::to_string(height),
                                   "-framerate",
                                   fpsText(fps),
                                   "-i",
                                   "pipe:0",
                                   "-an"};
  const std::vector<std::string> encoder =
      format == VideoFormat::kMp4
          ? std::vector<std::string>{"-c:v",    "libx264",   "-preset",    "veryfast", "-pix_fmt",
                                     "yuv420p", "-movflags", "+faststart", "-f",       "mp4"}
      : format == VideoFormat::kGif
          ? std::vector<std::string>{"-vf",
                                     "split[a][b];[a]palettegen=stats_mode=single[p];"
                                     "[b][p]paletteuse=new=1",
                                     "-loop",
                                     "0",
                                     "-f",
                                     "gif"}
          : std::vector<std::string>{"-plays", "0", "-f", "apng"};
  args.insert(args.end(), encoder.begin(), encoder.end());
  // The output's rate too: else the MP4 muxer may guess another one and drop a frame.
  args.push_back("-r");
  args.push_back(fpsText(fps));
  args.push_back("-y");
  args.push_back("file:" + path);
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(&a[0]);
  argv.push_back(nullptr);

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, fds[0], 0);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_adddup2(&actions, logFd, 2);
  pid_t pid = -1;
  const int spawned = posix_spawnp(&pid, ffmpeg.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(fds[0]);
  ::close(logFd);
  if (spawned != 0) {
    ::close(fds[1]);
    std::remove(path.c_str());
    return refuse("cannot run the encoder '" + ffmpeg + "': " + std::strerror(spawned) +
                  (spawned == ENOENT ? " (install Debian's ffmpeg: scripts/install_deps.sh)" : ""));
  }
  fcntl(fds[1], F_SETFL, fcntl(fds[1], F_GETFL) | O_NONBLOCK);
  path_ = path;
  width_ = width;
  height_ = height;
  pid_ = pid;
  pipe_ = fds[1];
  frames_ = 0;
  return true;
}

bool VideoWriter::write(const uint8_t* rgb, std::string* error) {
  if (!isOpen()) {
    if (error) *error = "video: write before open (or after an error)";
    return false;
  }
  const size_t size = static_cast<size_t>(width_) * height_ * 3;
  size_t done = 0;
  PipeSignalGuard guard;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(kStallSeconds);
  while (done < size) {
    const ssize_t n = ::write(pipe_, rgb + done, size - done);
    if (n > 0) {
      done += static_cast<size_t>(n);
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && errno == EPIPE) {
      guard.raised = true;
      int status = 0;
      if (waitpid(pid_, &status, 0) == pid_) pid_ = -1;
      return fail("the encoder stopped after " + std::to_string(frames_) + " frames", error);
    }
    if (n < 0 && errno != EAGAIN)
      return fail(std::string("writing to the encoder: ") + std::strerror(errno), error);
    int status = 0;
    if (waitpid(pid_, &status, WNOHANG) == pid_) {
      pid_ = -1;
      return fail("the encoder exited after " + std::to_string(frames_) + " frames", error);
    }
    if (std::chrono::steady_clock::now() > deadline)
      return fail("the encoder took no data for " + std::to_string(kStallSeconds) + " s", error);
    pollfd p = {pipe_, POLLOUT, 0};
    poll(&p, 1, 100);
  }
  ++frames_;
  return true;
}

bool VideoWriter::close(std::string* error) {
  if (!isOpen()) {
    if (error) *error = "video: close without an open video";
    return false;
  }
  ::close(pipe_);
  pipe_ = -1;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(kStallSeconds);
  int status = 0;
  while (waitpid(pid_, &status, WNOHANG) != pid_) {
    if (std::chrono::steady_clock::now() > deadline)
      return fail("the encoder did not finish within " + std::to_string(kStallSeconds) + " s",
                  error);
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  pid_ = -1;
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    const std::string how = WIFEXITED(status)
                                ? "exited with status " + std::to_string(WEXITSTATUS(status))
                                : "was killed by signal " + std::to_string(WTERMSIG(status));
    return fail("the encoder " + how, error);
  }
  std::remove(logPath_.c_str());
  logPath_.clear();
  return true;
}

std::string VideoWriter::encoderMessages() const {
  std::ifstream in(logPath_);
  std::stringstream ss;
  ss << in.rdbuf();
  std::string s = ss.str();
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.pop_back();
  if (s.size() > 2000) s = "..." + s.substr(s.size() - 2000);
  for (char& c : s)
    if (c == '\n') c = ' ';
  return s;
}

bool VideoWriter::fail(const std::string& why, std::string* error) {
  kill();
  const std::string said = encoderMessages();
  if (error)
    *error = "video '" + path_ + "': " + why + (said.empty() ? "" : ": ffmpeg said: " + said);
  std::remove(path_.c_str());
  if (!logPath_.empty()) std::remove(logPath_.c_str());
  logPath_.clear();
  return false;
}

void VideoWriter::kill() {
  if (pipe_ >= 0) ::close(pipe_);
  pipe_ = -1;
  if (pid_ > 0) {
    ::kill(pid_, SIGKILL);
    int status = 0;
    waitpid(pid_, &status, 0);
  }
  pid_ = -1;
}

}  // namespace render
}  // namespace e2dc

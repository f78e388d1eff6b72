#include "sim_recorder.h"

#include <cstdio>

namespace e2dc {
namespace nodes {

bool SimRecorder::open(const sim::Task& task, const std::string& path, int width, int height,
                       int64_t episodes, std::string* error) {
  render::VideoFormat format;
  if (!render::videoFormatOf(path, &format, error)) return false;
  renderer_ = render::FrameRenderer::create(task, width, height, error);
  if (!renderer_) return false;
  const double stepRate = 1.0 / task.spec().dt;
  every_ = render::defaultFrameEvery(format, stepRate);
  if (!writer_.open(path, width, height, render::realTimeFrameRate(stepRate, every_), error))
    return false;
  text_ = std::make_unique<render::TextOverlay>(width, height);
  rgb_.assign(static_cast<size_t>(width) * height * 3, 0);
  untilStop_ = episodes <= 0;
  episodesLeft_ = episodes;
  return true;
}

bool SimRecorder::frame(sim::Task& task, uint64_t episode, std::string* error) {
  if (!renderer_->render(task, rgb_.data(), error)) {
    writer_.close(nullptr);
    return false;
  }
  char label[96];
  std::snprintf(label, sizeof(label), "episode %llu  step %lld  return %.1f",
                static_cast<unsigned long long>(episode), static_cast<long long>(stepsInEpisode_),
                episodeReturn_);
  text_->draw(label, rgb_.data());
  return writer_.write(rgb_.data(), error);
}

bool SimRecorder::afterReset(sim::Task& task, uint64_t episode, std::string* error) {
  if (!active()) return true;
  stepsInEpisode_ = 0;
  episodeReturn_ = 0;
  return frame(task, episode, error);
}

bool SimRecorder::afterStep(sim::Task& task, uint64_t episode, double reward, bool episodeEnds,
                            std::string* error) {
  if (!active()) return true;
  ++stepsInEpisode_;
  episodeReturn_ += reward;
  if ((stepsInEpisode_ % every_ == 0 || episodeEnds) && !frame(task, episode, error)) return false;
  if (episodeEnds && !untilStop_ && --episodesLeft_ == 0) return close(error);
  return true;
}

bool SimRecorder::close(std::string* error) {
  if (!active()) return true;
  return writer_.close(error);
}

}  // namespace nodes
}  // namespace e2dc

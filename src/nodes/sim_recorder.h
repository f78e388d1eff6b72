// The simulator node's video (its `record` setting; eval.launch record:=FILE): the episodes it
// steps, drawn by e2dc_render (render/frame_renderer.h) after every reset and every K-th step
// and encoded by render::VideoWriter, so a policy run through ROS is recorded as e2dc_record
// records one. The file is closed after `episodes` episodes (0: when the node stops). A failure
// (no GL context, an encoder that fails) ends the recording with an error and leaves the
// simulation running.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "e2dc/render/frame_renderer.h"
#include "e2dc/render/text_overlay.h"
#include "e2dc/render/video_writer.h"
#include "e2dc/sim/task.h"

namespace e2dc {
namespace nodes {

class SimRecorder {
 public:
  // Starts the file; false with *error when the renderer or the encoder cannot start.
  bool open(const sim::Task& task, const std::string& path, int width, int height, int64_t episodes,
            std::string* error);

  // After a reset or a step: draws and writes a frame when one is due, labelled with the episode,
  // its step and its return so far. False with *error when the recording failed (it is then
  // off, the frames so far kept).
  bool afterReset(sim::Task& task, uint64_t episode, std::string* error);
  bool afterStep(sim::Task& task, uint64_t episode, double reward, bool episodeEnds,
                 std::string* error);

  // Ends the file (at shutdown, or by itself after `episodes`). False with *error on failure.
  bool close(std::string* error);

  bool active() const { return writer_.isOpen(); }
  int64_t frames() const { return writer_.frames(); }
  const std::string& path() const { return writer_.path(); }

 private:
  bool frame(sim::Task& task, uint64_t episode, std::string* error);

  std::unique_ptr<render::FrameRenderer> renderer_;
  std::unique_ptr<render::TextOverlay> text_;
  render::VideoWriter writer_;
  std::vector<uint8_t> rgb_;
  int64_t every_ = 1, episodesLeft_ = 0;
  bool untilStop_ = true;
  int64_t stepsInEpisode_ = 0;
  double episodeReturn_ = 0;
};

}  // namespace nodes
}  // namespace e2dc

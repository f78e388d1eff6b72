// Text drawn onto an RGB frame with cairo (e.g. the episode's return on a video frame).
#pragma once

#include <cstdint>
#include <memory>
#include <string>

namespace e2dc {
namespace render {

class CairoFrame;

// Draws one line of text at the frame's top left, white on a translucent dark box, its height
// a 24th of the frame's smaller side (at least 10 pixels). rgb: width * height * 3 bytes, rows
// top-down. Uses a scratch surface of its own: call it from one thread at a time per overlay.
class TextOverlay {
 public:
  TextOverlay(int width, int height);
  ~TextOverlay();
  TextOverlay(const TextOverlay&) = delete;
  TextOverlay& operator=(const TextOverlay&) = delete;

  void draw(const std::string& text, uint8_t* rgb);

 private:
  int width_, height_;
  std::unique_ptr<CairoFrame> frame_;
};

}  // namespace render
}  // namespace e2dc

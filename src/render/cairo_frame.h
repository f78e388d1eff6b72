// A cairo image surface of a frame's size and its conversion to and from packed RGB rows (cairo's
// RGB24 pixels are 32-bit words 0x00RRGGBB).
#pragma once

#include <cairo/cairo.h>

#include <cstdint>

namespace e2dc {
namespace render {

class CairoFrame {
 public:
  CairoFrame(int width, int height);
  ~CairoFrame();
  CairoFrame(const CairoFrame&) = delete;
  CairoFrame& operator=(const CairoFrame&) = delete;

  bool ok() const;  // the surface could be made
  cairo_t* cr() { return cr_; }
  void fromRgb(const uint8_t* rgb);  // rgb: width * height * 3 bytes, rows top-down
  void toRgb(uint8_t* rgb);

 private:
  int width_, height_;
  cairo_surface_t* surface_;
  cairo_t* cr_;
};

}  // namespace render
}  // namespace e2dc

#include "cairo_frame.h"

#include <cstddef>

namespace e2dc {
namespace render {

CairoFrame::CairoFrame(int width, int height)
    : width_(width),
      height_(height),
      surface_(cairo_image_surface_create(CAIRO_FORMAT_RGB24, width, height)),
      cr_(cairo_create(surface_)) {}

CairoFrame::~CairoFrame() {
  cairo_destroy(cr_);
  cairo_surface_destroy(surface_);
}

bool CairoFrame::ok() const {
  return cairo_surface_status(surface_) == CAIRO_STATUS_SUCCESS &&
         cairo_status(cr_) == CAIRO_STATUS_SUCCESS;
}

void CairoFrame::fromRgb(const uint8_t* rgb) {
  cairo_surface_flush(surface_);
  unsigned char* data = cairo_image_surface_get_data(surface_);
  const int stride = cairo_image_surface_get_stride(surface_);
  for (int y = 0; y < height_; ++y) {
    auto* row = reinterpret_cast<uint32_t*>(data + static_cast<size_t>(stride) * y);
    const uint8_t* in = rgb + static_cast<size_t>(width_) * 3 * y;
    for (int x = 0; x < width_; ++x, in += 3)
      row[x] = (uint32_t{in[0]} << 16) | (uint32_t{in[1]} << 8) | in[2];
  }
  cairo_surface_mark_dirty(surface_);
}

void CairoFrame::toRgb(uint8_t* rgb) {
  cairo_surface_flush(surface_);
  const unsigned char* data = cairo_image_surface_get_data(surface_);
  const int stride = cairo_image_surface_get_stride(surface_);
  for (int y = 0; y < height_; ++y) {
    const auto* row = reinterpret_cast<const uint32_t*>(data + static_cast<size_t>(stride) * y);
    uint8_t* out = rgb + static_cast<size_t>(width_) * 3 * y;
    for (int x = 0; x < width_; ++x, out += 3) {
      out[0] = static_cast<uint8_t>(row[x] >> 16);
      out[1] = static_cast<uint8_t>(row[x] >> 8);
      out[2] = static_cast<uint8_t>(row[x]);
    }
  }
}

}  // namespace render
}  // namespace e2dc

#include "e2dc/render/text_overlay.h"

#include <algorithm>

#include "cairo_frame.h"

namespace e2dc {
namespace render {

TextOverlay::TextOverlay(int width, int height)
    : width_(width), height_(height), frame_(std::make_unique<CairoFrame>(width, height)) {}

TextOverlay::~TextOverlay() = default;

void TextOverlay::draw(const std::string& text, uint8_t* rgb) {
  CairoFrame& f = *frame_;
  if (!f.ok() || text.empty()) return;
  f.fromRgb(rgb);
  cairo_t* cr = f.cr();
  const double size = std::max(10.0, std::min(width_, height_) / 24.0), pad = size / 3;
  cairo_select_font_face(cr, "monospace", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_BOLD);
  cairo_set_font_size(cr, size);
  cairo_text_extents_t ext;
  cairo_text_extents(cr, text.c_str(), &ext);
  cairo_set_source_rgba(cr, 0, 0, 0, 0.55);
  cairo_rectangle(cr, 0, 0, std::min<double>(width_, ext.x_advance + 2 * pad), size + 2 * pad);
  cairo_fill(cr);
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_move_to(cr, pad, pad + size * 0.8);
  cairo_show_text(cr, text.c_str());
  f.toRgb(rgb);
}

}  // namespace render
}  // namespace e2dc

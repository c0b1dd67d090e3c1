// An 8-bit image with straight alpha, rows top to bottom. The common currency
// between the renderer (which reads back the GL frame into it), the 2D
// overlays, PNG and video.
//
// Its bytes are R, G, B, A per pixel unless `layout` says B, G, R, A: on a
// little-endian machine that is Cairo's ARGB32 word of an opaque pixel and
// what GL reads back as GL_BGRA, so a movie frame goes from the read-back
// through the overlay to the encoder without a conversion (docs/benchmarks.md,
// "One pixel layout from read-back to encoder"). at() and set() read and
// write colours in either layout; code that reads `pixels` itself must look
// at `layout` (every image is Rgba unless it asked for Bgra).
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

namespace panflow {

struct Rgba {
  std::uint8_t r = 0, g = 0, b = 0, a = 255;
  bool operator==(const Rgba&) const = default;
};

enum class PixelLayout : std::uint8_t { Rgba, Bgra };

struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> pixels;  // width * height * 4, row 0 at the top
  PixelLayout layout = PixelLayout::Rgba;

  Image() = default;
  Image(int w, int h, Rgba fill = {}, PixelLayout pixel_layout = PixelLayout::Rgba)
      : width(w), height(h), pixels(std::size_t(w) * h * 4), layout(pixel_layout) {
    for (std::size_t i = 0; i < pixels.size(); i += 4) setBytes(&pixels[i], fill);
  }
  Rgba at(int x, int y) const {
    const std::uint8_t* p = &pixels[(std::size_t(y) * width + x) * 4];
    if (layout == PixelLayout::Bgra) return {p[2], p[1], p[0], p[3]};
    return {p[0], p[1], p[2], p[3]};
  }
  void set(int x, int y, Rgba c) { setBytes(&pixels[(std::size_t(y) * width + x) * 4], c); }
  bool contains(int x, int y) const { return x >= 0 && y >= 0 && x < width && y < height; }

 private:
  void setBytes(std::uint8_t* p, Rgba c) const {
    const bool bgra = layout == PixelLayout::Bgra;
    p[0] = bgra ? c.b : c.r, p[1] = c.g, p[2] = bgra ? c.r : c.b, p[3] = c.a;
  }
};

// The image with its bytes in `layout` (red and blue swapped when it differs).
inline Image withLayout(Image image, PixelLayout layout) {
  if (image.layout != layout) {
    for (std::size_t i = 0; i + 3 < image.pixels.size(); i += 4)
      std::swap(image.pixels[i], image.pixels[i + 2]);
    image.layout = layout;
  }
  return image;
}

}  // namespace panflow

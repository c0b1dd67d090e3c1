// An 8-bit RGBA image, rows top to bottom. The common currency between the
// renderer (which reads back the GL frame into it), the 2D overlays, PNG and
// video.
#pragma once

#include <cstdint>
#include <vector>

namespace panflow {

struct Rgba {
  std::uint8_t r = 0, g = 0, b = 0, a = 255;
  bool operator==(const Rgba&) const = default;
};

struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> pixels;  // width * height * 4, row 0 at the top

  Image() = default;
  Image(int w, int h, Rgba fill = {}) : width(w), height(h), pixels(std::size_t(w) * h * 4) {
    for (std::size_t i = 0; i < pixels.size(); i += 4) {
      pixels[i] = fill.r, pixels[i + 1] = fill.g, pixels[i + 2] = fill.b, pixels[i + 3] = fill.a;
    }
  }
  Rgba at(int x, int y) const {
    const std::uint8_t* p = &pixels[(std::size_t(y) * width + x) * 4];
    return {p[0], p[1], p[2], p[3]};
  }
  void set(int x, int y, Rgba c) {
    std::uint8_t* p = &pixels[(std::size_t(y) * width + x) * 4];
    p[0] = c.r, p[1] = c.g, p[2] = c.b, p[3] = c.a;
  }
  bool contains(int x, int y) const { return x >= 0 && y >= 0 && x < width && y < height; }
};

}  // namespace panflow

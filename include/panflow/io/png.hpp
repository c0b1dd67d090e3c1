// PNG files (libpng).
//
// writePng is all or nothing: the image goes to "<path>.tmp.<pid>.<random>" through an
// AtomicFile and is renamed onto <path> only when complete, so a failure (or
// Ctrl-C, via the AtomicFile temp registry) never leaves a partial PNG.
#pragma once

#include <string>

#include "panflow/core/image.hpp"

namespace panflow::io {

// Writes `image` as an 8-bit PNG: RGB (colour type 2) when every alpha value
// is 255, else RGBA (colour type 6), the same file from either pixel layout
// (Image::layout). Rows are stored top to bottom, as in Image.
// compression_level is zlib's 0..9: levels 1 and 2 use the SUB filter only
// (about 3x faster than libpng's default for ≤ 10% larger files, which is
// what a frame sequence wants), level 0 stores without filtering, 3..9 use
// libpng's adaptive filter choice. Throws panflow::Error naming the path if
// the image is empty or inconsistent (pixels.size() != width * height * 4),
// the level is out of range, or the file cannot be created, written or
// renamed; the final path is then untouched.
// The file carries its provenance in two tEXt chunks: "Software" (panflow and
// its version) and "Comment" (`provenance`, or io::provenanceLine() if empty:
// version, command line and, where the caller gives it, the scene hash).
// A pHYs chunk gives the pixel density, kPngPixelsPerMetre in x and y: 72 dpi,
// the figures' own (one pixel is one point of their SVG and PDF), for every
// PNG panflow writes.
inline constexpr unsigned kPngPixelsPerMetre = 2835;  // 72 / 0.0254, rounded
void writePng(const std::string& path, const Image& image, int compression_level = 1,
              const std::string& provenance = "");

// Reads any PNG libpng reads (grey, grey+alpha, palette, RGB, RGBA; 1..16
// bits; interlaced or not) and converts it to RGBA8: palettes and low bit
// depths are expanded, tRNS becomes alpha, 16-bit samples are scaled to 8
// bits (rounded), missing alpha is 255. No gamma or colour-profile
// conversion is applied. Throws panflow::InputError naming the file if it
// cannot be opened, is not a PNG, or is corrupt or truncated.
Image readPng(const std::string& path);

}  // namespace panflow::io

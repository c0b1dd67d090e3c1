// Text on canvases: a TrueType face loaded with FreeType and drawn and
// measured by Cairo (glyph outlines, so SVG and PDF get real text), UTF-8
// input (Greek letters, degree, plus-minus, ... anything the font has; a
// missing glyph draws the font's .notdef box).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "panflow/core/image.hpp"
#include "panflow/figures/canvas.hpp"

namespace panflow::figures {

// The font the project uses: DejaVu Sans from the Debian package
// fonts-dejavu-core (/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf).
std::string defaultFontPath();

// UTF-8 to code points; malformed sequences become U+FFFD.
std::u32string decodeUtf8(const std::string& utf8);

// Ink box of a text relative to the pen origin (x, baseline): pixels
// [left, right) x [top, bottom), top < 0 above the baseline. Empty text (or
// only spaces): left == right.
struct TextBounds {
  int left = 0, top = 0, right = 0, bottom = 0;
  bool empty() const { return right <= left || bottom <= top; }
};

// A TrueType/OpenType face. Not copyable; movable. Drawing and measuring are
// const and thread-safe (the per-size cache is guarded by a mutex). Metrics
// are unhinted, so a layout is the same on every surface.
class Font {
 public:
  // panflow::Error naming the path (and the package fonts-dejavu-core) if the
  // file is missing or not a font FreeType can read.
  explicit Font(const std::string& ttf_path = defaultFontPath());
  ~Font();
  Font(Font&&) noexcept;
  Font& operator=(Font&&) noexcept;
  Font(const Font&) = delete;
  Font& operator=(const Font&) = delete;

  // Draws one line of text with its pen starting at x and its baseline at
  // y_baseline (row 0 at the top), glyphs pixel_size pixels high (the em),
  // blended with colour (its alpha scales the coverage). Newlines and other
  // control characters are skipped. pixel_size < 1 draws nothing.
  void draw(Canvas& canvas, double x, double y_baseline, const std::string& utf8, int pixel_size,
            Rgba colour) const;
  // The same, reading upwards (rotated 90 degrees counter-clockwise about the
  // pen origin).
  void drawUp(Canvas& canvas, double x, double y_baseline, const std::string& utf8, int pixel_size,
              Rgba colour) const;
  // Appends the text's outline to the current Cairo path (for halos).
  void path(Canvas& canvas, double x, double y_baseline, const std::string& utf8,
            int pixel_size) const;
  // Advance width in pixels: where the pen ends (the layout width).
  int width(const std::string& utf8, int pixel_size) const;
  // The ink box, relative to (x, y_baseline), in whole pixels.
  TextBounds bounds(const std::string& utf8, int pixel_size) const;

  // Font metrics at pixel_size, in whole pixels: ascender above the baseline,
  // descender below it (positive), recommended line spacing.
  int ascent(int pixel_size) const;
  int descent(int pixel_size) const;
  int lineHeight(int pixel_size) const;
  // Whether the face has a glyph for code point c.
  bool hasGlyph(char32_t c) const;
  const std::string& fontPath() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// `s` broken at spaces into lines of at most max_width pixels at pixel size
// px (a word wider than that keeps a line of its own: text is never cut).
// Empty text: no lines.
std::vector<std::string> wrapText(const Font& font, const std::string& s, int px, int max_width);

// Texts drawn so far (by any Font) whose ink reached outside their canvas:
// a layout that leaves every text whole and inside keeps this unchanged.
long textOverflows();

}  // namespace panflow::figures

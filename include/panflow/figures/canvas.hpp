// The drawing surface of every figure and overlay: a Cairo context on either
// a recording (a figure, written as PNG, SVG or PDF from the one drawing) or a
// raster image (a movie frame or thumbnail drawn over in place).
//
// Coordinates are pixels (points in SVG/PDF: one pixel is one point), x to
// the right, y down, row 0 at the top. Pixel (i, j) is centred at (i, j): the
// canvas's base transform shifts Cairo's pixel corners by half a pixel, so
// drawLine(c, 10, 5, 50, 5, 1, colour) covers exactly row 5, and
// fillRect(c, {x, y, w, h}, colour) covers exactly columns x..x+w-1.
#pragma once

#include <cairo.h>

#include <string>
#include <vector>

#include "panflow/core/image.hpp"

namespace panflow::figures {

struct Rect {
  int x = 0, y = 0, w = 0, h = 0;       // top-left corner and size
  int right() const { return x + w; }   // exclusive
  int bottom() const { return y + h; }  // exclusive
  bool empty() const { return w <= 0 || h <= 0; }
  bool operator==(const Rect&) const = default;
};
// Smallest rect containing both (an empty one is ignored).
Rect unite(const Rect& a, const Rect& b);

enum class FigureFormat { Png, Svg, Pdf };
// "png", "svg", "pdf".
std::string formatExtension(FigureFormat format);
// The format named `name` (png, svg or pdf); InputError naming `what` (the
// option) and the valid names otherwise.
FigureFormat parseFigureFormat(const std::string& name, const std::string& what = "--format");

class Canvas {
 public:
  // A recording canvas width x height pixels (figures); InputError unless
  // both are positive.
  Canvas(int width, int height);
  // A raster canvas holding a copy of `image` to draw over; image() returns
  // the result.
  explicit Canvas(const Image& image);
  // A raster canvas drawing on `image`'s own pixels: they are converted in
  // place to Cairo's premultiplied words, which for opaque rows in the Bgra
  // layout on a little-endian machine (a movie frame) is no work at all.
  // take() hands them back.
  explicit Canvas(Image&& image);
  ~Canvas();
  Canvas(Canvas&& other) noexcept;
  Canvas& operator=(Canvas&& other) noexcept;
  Canvas(const Canvas&) = delete;
  Canvas& operator=(const Canvas&) = delete;

  int width() const { return width_; }
  int height() const { return height_; }
  bool isRaster() const { return raster_; }
  cairo_t* cairo() const { return cr_; }

  // The pixels: a raster canvas's image, or the recording rasterised
  // (transparent where nothing was drawn).
  Image image() const;
  // A raster canvas's pixels with straight alpha in Cairo's byte order (Bgra
  // on a little-endian machine, else Rgba): for a canvas made from Image&&
  // its own buffer, converted in place (nothing to do for opaque rows), else
  // a copy. The canvas is empty afterwards (image(), pixel() and take() then
  // throw Error). Error for a recording (use image()).
  Image take();
  // One pixel of a raster canvas (straight alpha); Error for a recording
  // (use image()) or outside the canvas.
  Rgba pixel(int x, int y) const;
  // The drawing as an SVG or PDF document of width x height points (PNG:
  // write image()). InputError for Png.
  std::string encode(FigureFormat format) const;

 private:
  void release();
  int width_ = 0, height_ = 0;
  bool raster_ = false;
  Image pixels_;  // the surface's memory when made from Image&&
  cairo_surface_t* surface_ = nullptr;
  cairo_t* cr_ = nullptr;
};

// Saves the Cairo state and clips drawing to `keep` (whole pixels) until it
// goes out of scope.
class ClipTo {
 public:
  ClipTo(Canvas& canvas, const Rect& keep);
  ~ClipTo();
  ClipTo(const ClipTo&) = delete;
  ClipTo& operator=(const ClipTo&) = delete;

 private:
  cairo_t* cr_;
};

// Paints the drawing of `source` onto `target` with its top-left corner at
// pixel corner (x, y) (source over).
void drawCanvas(Canvas& target, const Canvas& source, int x, int y);
// The same, scaled to fill the pixel corners of `dest`.
void drawCanvasScaled(Canvas& target, const Canvas& source, const Rect& dest);

// Sets the Cairo source to c (alpha included).
void setColour(cairo_t* cr, Rgba c);

}  // namespace panflow::figures

// Cairo canvases (see canvas.hpp).
#include "panflow/figures/canvas.hpp"

#include <cairo-pdf.h>
#include <cairo-svg.h>

#include <algorithm>
#include <cstring>
#include <utility>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "panflow/core/error.hpp"

namespace panflow::figures {

Rect unite(const Rect& a, const Rect& b) {
  if (a.empty()) return b;
  if (b.empty()) return a;
  const int x = std::min(a.x, b.x), y = std::min(a.y, b.y);
  return {x, y, std::max(a.right(), b.right()) - x, std::max(a.bottom(), b.bottom()) - y};
}

std::string formatExtension(FigureFormat format) {
  switch (format) {
    case FigureFormat::Png:
      return "png";
    case FigureFormat::Svg:
      return "svg";
    case FigureFormat::Pdf:
      return "pdf";
  }
  return "png";
}

FigureFormat parseFigureFormat(const std::string& name, const std::string& what) {
  if (name == "png") return FigureFormat::Png;
  if (name == "svg") return FigureFormat::Svg;
  if (name == "pdf") return FigureFormat::Pdf;
  throw InputError(what + ": unknown figure format '" + name + "'; valid formats: png, svg, pdf");
}

void setColour(cairo_t* cr, Rgba c) {
  cairo_set_source_rgba(cr, c.r / 255.0, c.g / 255.0, c.b / 255.0, c.a / 255.0);
}

namespace {

// Text measured and drawn the same way on every surface: metrics unhinted
// (a layout must not depend on the output format), outlines lightly hinted.
void setTextOptions(cairo_t* cr) {
  cairo_font_options_t* options = cairo_font_options_create();
  cairo_font_options_set_hint_metrics(options, CAIRO_HINT_METRICS_OFF);
  cairo_font_options_set_hint_style(options, CAIRO_HINT_STYLE_NONE);
  cairo_font_options_set_antialias(options, CAIRO_ANTIALIAS_GRAY);
  cairo_set_font_options(cr, options);
  cairo_font_options_destroy(options);
}

void prepare(cairo_t* cr) {
  // Pixel centres at integer coordinates.
  cairo_translate(cr, 0.5, 0.5);
  setTextOptions(cr);
}

// A row of opaque pixels (every row of a rendered movie frame) needs no
// multiply or divide between straight and premultiplied colour
// ((v * 255 + 127) / 255 == v): such rows take a loop without branches, which
// the compiler vectorises, or no loop at all; the bytes are the same.
// The word order below holds on a little-endian machine; elsewhere every row
// takes the general per-byte conversion (same bytes, slower).
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
constexpr bool kWordsAreBgra = true;
#else
constexpr bool kWordsAreBgra = false;
#endif
// The layout take() hands back: Cairo's own bytes where a layout matches them.
constexpr PixelLayout kCairoLayout = kWordsAreBgra ? PixelLayout::Bgra : PixelLayout::Rgba;

// On a little-endian machine the bytes R, G, B, A read as one word and Cairo's
// opaque ARGB32 word differ by the places of red and blue alone.
std::uint32_t swapRedBlue(std::uint32_t p) {
  return (p & 0xff00ff00u) | ((p >> 16) & 0xffu) | ((p & 0xffu) << 16);
}

// Whether every pixel of a row is opaque: its alpha is byte 3 in both
// layouts and the top byte of a Cairo word on a little-endian machine. Four
// 16-byte ANDs at a time (about 0.3 instructions a pixel: the movie checks
// every row twice a frame).
bool opaqueRow(const void* row, int n) {
  const auto* bytes = static_cast<const std::uint8_t*>(row);
  int x = 0;
#if defined(__SSE2__)
  __m128i all = _mm_set1_epi32(-1);
  for (; x + 16 <= n; x += 16) {
    const auto* p = reinterpret_cast<const __m128i*>(bytes + 4 * x);
    all = _mm_and_si128(
        all, _mm_and_si128(_mm_and_si128(_mm_loadu_si128(p), _mm_loadu_si128(p + 1)),
                           _mm_and_si128(_mm_loadu_si128(p + 2), _mm_loadu_si128(p + 3))));
  }
  const __m128i alpha = _mm_set1_epi32(int(0xff000000u));
  if (_mm_movemask_epi8(_mm_cmpeq_epi32(_mm_and_si128(all, alpha), alpha)) != 0xffff) return false;
#endif
  std::uint8_t tail = 255;
  for (; x < n; ++x) tail &= bytes[4 * x + 3];
  return tail == 255;
}

// The byte offsets of red and blue in a layout.
int redAt(PixelLayout layout) {
  return layout == PixelLayout::Bgra ? 2 : 0;
}
int blueAt(PixelLayout layout) {
  return 2 - redAt(layout);
}

// An opaque row between Cairo's words and `layout` (either way: where alpha is
// 255, premultiplied and straight colours are the same bytes, and with
// little-endian words Bgra is Cairo's order); `out` may be `in`.
void convertOpaqueRow(const void* in, int n, PixelLayout layout, void* out) {
  if (layout == PixelLayout::Bgra) {
    if (in != out) std::memcpy(out, in, std::size_t(n) * 4);
    return;
  }
  const auto* from = static_cast<const std::uint8_t*>(in);
  auto* to = static_cast<std::uint8_t*>(out);
  for (int x = 0; x < n; ++x) {
    std::uint32_t word;
    std::memcpy(&word, from + 4 * x, 4);
    word = swapRedBlue(word);
    std::memcpy(to + 4 * x, &word, 4);
  }
}

// One row of straight colours in `layout` to Cairo's premultiplied words;
// `out` may be `in` (each pixel is read before it is written).
void toCairoRow(const std::uint8_t* in, PixelLayout layout, int n, std::uint32_t* out) {
  if (kWordsAreBgra && opaqueRow(in, n)) return convertOpaqueRow(in, n, layout, out);
  const int r = redAt(layout), b = blueAt(layout);
  for (int x = 0; x < n; ++x) {
    const std::uint8_t* p = in + 4 * x;
    const unsigned a = p[3];
    auto pre = [a](unsigned v) { return (v * a + 127) / 255; };
    out[x] = (std::uint32_t(a) << 24) | (pre(p[r]) << 16) | (pre(p[1]) << 8) | pre(p[b]);
  }
}

// One row of Cairo's premultiplied words to straight colours in `layout`;
// `out` may be `in`.
void fromCairoRow(const std::uint32_t* in, int n, PixelLayout layout, std::uint8_t* out) {
  if (kWordsAreBgra && opaqueRow(in, n)) return convertOpaqueRow(in, n, layout, out);
  const int r = redAt(layout), b = blueAt(layout);
  for (int x = 0; x < n; ++x) {
    const std::uint32_t p = in[x];
    const unsigned a = p >> 24;
    auto un = [a](unsigned v) {
      return static_cast<std::uint8_t>(a == 0 ? 0 : std::min(255u, (v * 255 + a / 2) / a));
    };
    std::uint8_t* q = out + 4 * x;
    q[r] = un((p >> 16) & 255), q[1] = un((p >> 8) & 255), q[b] = un(p & 255),
    q[3] = std::uint8_t(a);
  }
}

// Cairo's ARGB32 (premultiplied, native-endian words) to straight RGBA bytes.
Image imageOf(cairo_surface_t* surface) {
  cairo_surface_flush(surface);
  const int w = cairo_image_surface_get_width(surface), h = cairo_image_surface_get_height(surface);
  const int stride = cairo_image_surface_get_stride(surface);
  const unsigned char* data = cairo_image_surface_get_data(surface);
  Image image;
  image.width = w, image.height = h;
  image.pixels.resize(std::size_t(w) * h * 4);
  for (int y = 0; y < h; ++y)
    fromCairoRow(reinterpret_cast<const std::uint32_t*>(data + std::size_t(y) * stride), w,
                 PixelLayout::Rgba, image.pixels.data() + std::size_t(y) * w * 4);
  return image;
}

// Straight colours (either layout) to Cairo's premultiplied words.
void copyInto(cairo_surface_t* surface, const Image& image) {
  cairo_surface_flush(surface);
  const int stride = cairo_image_surface_get_stride(surface);
  unsigned char* data = cairo_image_surface_get_data(surface);
  const int w = image.width;
  for (int y = 0; y < image.height; ++y)
    toCairoRow(image.pixels.data() + std::size_t(y) * w * 4, image.layout, w,
               reinterpret_cast<std::uint32_t*>(data + std::size_t(y) * stride));
  cairo_surface_mark_dirty(surface);
}

void checkPixelCount(const Image& image) {
  if (image.pixels.size() != std::size_t(image.width) * image.height * 4)
    throw Error("raster canvas: the image has " + std::to_string(image.pixels.size()) +
                " bytes, not width * height * 4 = " +
                std::to_string(std::size_t(image.width) * image.height * 4));
}

cairo_status_t appendTo(void* closure, const unsigned char* data, unsigned int length) {
  static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
  return CAIRO_STATUS_SUCCESS;
}

void checkStatus(cairo_status_t status, const char* what) {
  if (status != CAIRO_STATUS_SUCCESS)
    throw Error(std::string(what) + ": " + cairo_status_to_string(status));
}

}  // namespace

Canvas::Canvas(int width, int height) : width_(width), height_(height) {
  if (width <= 0 || height <= 0)
    throw InputError("figure size must be positive, not " + std::to_string(width) + " x " +
                     std::to_string(height) + " pixels");
  const cairo_rectangle_t extents{0, 0, double(width), double(height)};
  surface_ = cairo_recording_surface_create(CAIRO_CONTENT_COLOR_ALPHA, &extents);
  cr_ = cairo_create(surface_);
  checkStatus(cairo_status(cr_), "figure canvas");
  prepare(cr_);
}

Canvas::Canvas(const Image& image) : width_(image.width), height_(image.height), raster_(true) {
  if (width_ <= 0 || height_ <= 0) throw InputError("cannot draw on an empty image");
  checkPixelCount(image);
  surface_ = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, width_, height_);
  checkStatus(cairo_surface_status(surface_), "raster canvas");
  copyInto(surface_, image);
  cr_ = cairo_create(surface_);
  prepare(cr_);
}

Canvas::Canvas(Image&& image) : width_(image.width), height_(image.height), raster_(true) {
  if (width_ <= 0 || height_ <= 0) throw InputError("cannot draw on an empty image");
  checkPixelCount(image);
  const int stride = width_ * 4;  // Cairo's own stride for ARGB32: rows 4-byte aligned
  if (cairo_format_stride_for_width(CAIRO_FORMAT_ARGB32, width_) != stride)
    throw Error("raster canvas: Cairo wants another row stride for " + std::to_string(width_) +
                " pixels");
  pixels_ = std::move(image);
  std::uint8_t* data = pixels_.pixels.data();
  for (int y = 0; y < height_; ++y) {
    std::uint8_t* row = data + std::size_t(y) * stride;
    toCairoRow(row, pixels_.layout, width_, reinterpret_cast<std::uint32_t*>(row));
  }
  surface_ =
      cairo_image_surface_create_for_data(data, CAIRO_FORMAT_ARGB32, width_, height_, stride);
  checkStatus(cairo_surface_status(surface_), "raster canvas");
  cr_ = cairo_create(surface_);
  prepare(cr_);
}

void Canvas::release() {
  if (cr_) cairo_destroy(cr_);
  if (surface_) cairo_surface_destroy(surface_);
  cr_ = nullptr, surface_ = nullptr;
}

Canvas::~Canvas() {
  release();
}

Canvas::Canvas(Canvas&& o) noexcept
    : width_(o.width_),
      height_(o.height_),
      raster_(o.raster_),
      pixels_(std::move(o.pixels_)),  // the vector's buffer, and so the surface's memory, stays
      surface_(o.surface_),
      cr_(o.cr_) {
  o.surface_ = nullptr, o.cr_ = nullptr;
}

Canvas& Canvas::operator=(Canvas&& o) noexcept {
  if (this != &o) {
    release();
    width_ = o.width_, height_ = o.height_, raster_ = o.raster_;
    pixels_ = std::move(o.pixels_);
    surface_ = std::exchange(o.surface_, nullptr);
    cr_ = std::exchange(o.cr_, nullptr);
  }
  return *this;
}

Image Canvas::image() const {
  if (!surface_) throw Error("Canvas::image: the pixels were taken");
  if (raster_) return imageOf(surface_);
  cairo_surface_t* target = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, width_, height_);
  cairo_t* cr = cairo_create(target);
  cairo_set_source_surface(cr, surface_, 0, 0);
  cairo_paint(cr);
  cairo_destroy(cr);
  Image out = imageOf(target);
  cairo_surface_destroy(target);
  return out;
}

Image Canvas::take() {
  if (!raster_) throw Error("Canvas::take: a recording has no pixels; use image()");
  if (!surface_) throw Error("Canvas::take: the pixels were already taken");
  Image out;
  if (pixels_.pixels.empty()) {  // a copy of a const Image: Cairo owns the memory
    out = withLayout(imageOf(surface_), kCairoLayout);
    release();
  } else {
    cairo_surface_flush(surface_);
    release();  // the surface drew on pixels_, which outlives it
    out = std::move(pixels_);
    std::uint8_t* data = out.pixels.data();
    for (int y = 0; y < height_; ++y) {
      std::uint8_t* row = data + std::size_t(y) * width_ * 4;
      fromCairoRow(reinterpret_cast<const std::uint32_t*>(row), width_, kCairoLayout, row);
    }
    out.layout = kCairoLayout;
  }
  pixels_ = Image();
  width_ = height_ = 0;
  return out;
}

Rgba Canvas::pixel(int x, int y) const {
  if (!raster_) throw Error("Canvas::pixel: a recording has no pixels; use image()");
  if (!surface_) throw Error("Canvas::pixel: the pixels were taken");
  if (x < 0 || y < 0 || x >= width_ || y >= height_)
    throw Error("Canvas::pixel: (" + std::to_string(x) + ", " + std::to_string(y) +
                ") is outside the canvas");
  cairo_surface_flush(surface_);
  const unsigned char* data = cairo_image_surface_get_data(surface_);
  const std::uint32_t p = reinterpret_cast<const std::uint32_t*>(
      data + std::size_t(y) * cairo_image_surface_get_stride(surface_))[x];
  const unsigned a = p >> 24;
  auto un = [a](unsigned v) {
    return static_cast<std::uint8_t>(a == 0 ? 0 : std::min(255u, (v * 255 + a / 2) / a));
  };
  return {un((p >> 16) & 255), un((p >> 8) & 255), un(p & 255), static_cast<std::uint8_t>(a)};
}

std::string Canvas::encode(FigureFormat format) const {
  if (format == FigureFormat::Png) throw InputError("Canvas::encode: write PNG from image()");
  std::string bytes;
  cairo_surface_t* target =
      format == FigureFormat::Svg
          ? cairo_svg_surface_create_for_stream(appendTo, &bytes, width_, height_)
          : cairo_pdf_surface_create_for_stream(appendTo, &bytes, width_, height_);
  checkStatus(cairo_surface_status(target), "vector figure");
  if (format == FigureFormat::Svg) cairo_svg_surface_set_document_unit(target, CAIRO_SVG_UNIT_PT);
  cairo_t* cr = cairo_create(target);
  cairo_set_source_surface(cr, surface_, 0, 0);
  cairo_paint(cr);
  cairo_show_page(cr);
  cairo_destroy(cr);
  cairo_surface_finish(target);
  const cairo_status_t status = cairo_surface_status(target);
  cairo_surface_destroy(target);
  checkStatus(status, "vector figure");
  return bytes;
}

void drawCanvas(Canvas& target, const Canvas& source, int x, int y) {
  cairo_t* cr = target.cairo();
  cairo_save(cr);
  cairo_identity_matrix(cr);
  cairo_set_source_surface(cr, cairo_get_target(source.cairo()), x, y);
  cairo_rectangle(cr, x, y, source.width(), source.height());
  cairo_fill(cr);
  cairo_restore(cr);
}

void drawCanvasScaled(Canvas& target, const Canvas& source, const Rect& dest) {
  if (dest.empty() || source.width() < 1 || source.height() < 1) return;
  cairo_t* cr = target.cairo();
  cairo_save(cr);
  cairo_identity_matrix(cr);
  cairo_translate(cr, dest.x, dest.y);
  cairo_scale(cr, double(dest.w) / source.width(), double(dest.h) / source.height());
  cairo_set_source_surface(cr, cairo_get_target(source.cairo()), 0, 0);
  cairo_pattern_set_filter(cairo_get_source(cr), CAIRO_FILTER_GOOD);
  cairo_rectangle(cr, 0, 0, source.width(), source.height());
  cairo_fill(cr);
  cairo_restore(cr);
}

ClipTo::ClipTo(Canvas& canvas, const Rect& keep) : cr_(canvas.cairo()) {
  cairo_save(cr_);
  cairo_rectangle(cr_, keep.x - 0.5, keep.y - 0.5, std::max(0, keep.w), std::max(0, keep.h));
  cairo_clip(cr_);
}

ClipTo::~ClipTo() {
  cairo_restore(cr_);
}

}  // namespace panflow::figures

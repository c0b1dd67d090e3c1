// Text on canvases: FreeType loads the face, Cairo draws and measures it (see text.hpp).
#include "panflow/figures/text.hpp"

#include <cairo-ft.h>
#include <ft2build.h>
#include FT_FREETYPE_H

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <map>
#include <mutex>
#include <utility>
#include <vector>

#include "panflow/core/error.hpp"

#ifndef PANFLOW_FONT_PATH
#define PANFLOW_FONT_PATH "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf"
#endif

namespace panflow::figures {

std::string defaultFontPath() {
  return PANFLOW_FONT_PATH;
}

std::u32string decodeUtf8(const std::string& s) {
  std::u32string out;
  out.reserve(s.size());
  const auto* p = reinterpret_cast<const unsigned char*>(s.data());
  const std::size_t n = s.size();
  std::size_t i = 0;
  while (i < n) {
    const unsigned char c = p[i];
    int len;
    char32_t cp;
    if (c < 0x80) {
      out.push_back(c);
      ++i;
      continue;
    } else if ((c & 0xE0) == 0xC0) {
      len = 2, cp = c & 0x1F;
    } else if ((c & 0xF0) == 0xE0) {
      len = 3, cp = c & 0x0F;
    } else if ((c & 0xF8) == 0xF0) {
      len = 4, cp = c & 0x07;
    } else {
      out.push_back(0xFFFD);  // stray continuation byte or invalid lead byte
      ++i;
      continue;
    }
    int k = 1;
    for (; k < len && i + k < n && (p[i + k] & 0xC0) == 0x80; ++k)
      cp = (cp << 6) | (p[i + k] & 0x3F);
    if (k < len) {  // truncated sequence: replace what we consumed
      out.push_back(0xFFFD);
      i += k;
      continue;
    }
    static constexpr char32_t min_for_len[5] = {0, 0, 0x80, 0x800, 0x10000};
    const bool bad = cp < min_for_len[len] || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF);
    out.push_back(bad ? 0xFFFD : cp);
    i += len;
  }
  return out;
}

namespace {

FT_Library freetype() {
  // One library for the process (faces are created under Font::Impl's lock).
  static FT_Library library = [] {
    FT_Library lib = nullptr;
    if (FT_Init_FreeType(&lib)) throw Error("FreeType failed to initialise");
    return lib;
  }();
  return library;
}

std::mutex& freetypeMutex() {
  static std::mutex m;
  return m;
}

const cairo_user_data_key_t kFaceKey{};

void doneFace(void* face) {
  std::lock_guard lock(freetypeMutex());
  FT_Done_Face(static_cast<FT_Face>(face));
}

// Control characters (newlines, tabs) are not drawn.
std::string printable(const std::string& s) {
  std::string out;
  for (char c : s)
    if (static_cast<unsigned char>(c) >= 0x20 && c != 0x7f) out += c;
  return out;
}

}  // namespace

namespace {

// Far off the canvas (Cairo's fixed point would wrap): nothing to draw.
bool offCanvas(const Canvas& canvas, double x, double y, int px) {
  const double reach = 1e5 + 4.0 * px;
  return !(std::abs(x) < reach + canvas.width()) || !(std::abs(y) < reach + canvas.height());
}

}  // namespace

namespace {

std::atomic<long> overflows{0};

// Counts a text whose ink box reaches outside the canvas.
void noteTextExtent(const Canvas& canvas, double x, double y, const TextBounds& b, bool upwards) {
  if (b.empty()) return;
  // Ink box in canvas pixels (reading upwards: rotated about the pen).
  const double x0 = upwards ? x + b.top : x + b.left, x1 = upwards ? x + b.bottom : x + b.right;
  const double y0 = upwards ? y - b.right : y + b.top, y1 = upwards ? y - b.left : y + b.bottom;
  if (x0 < -1 || y0 < -1 || x1 > canvas.width() + 1 || y1 > canvas.height() + 1) ++overflows;
}

}  // namespace

long textOverflows() {
  return overflows.load();
}

struct Font::Impl {
  std::string path;
  FT_Face face = nullptr;
  cairo_font_face_t* cairo_face = nullptr;
  mutable std::mutex mutex;
  mutable std::map<int, cairo_scaled_font_t*> sized;

  cairo_scaled_font_t* at(int px) const {
    auto it = sized.find(px);
    if (it != sized.end()) return it->second;
    cairo_matrix_t font_matrix, ctm;
    cairo_matrix_init_scale(&font_matrix, px, px);
    cairo_matrix_init_identity(&ctm);
    cairo_font_options_t* options = cairo_font_options_create();
    cairo_font_options_set_hint_metrics(options, CAIRO_HINT_METRICS_OFF);
    cairo_font_options_set_hint_style(options, CAIRO_HINT_STYLE_NONE);
    cairo_scaled_font_t* f = cairo_scaled_font_create(cairo_face, &font_matrix, &ctm, options);
    cairo_font_options_destroy(options);
    return sized[px] = f;
  }
  ~Impl() {
    for (auto& [px, f] : sized) cairo_scaled_font_destroy(f);
    if (cairo_face) cairo_font_face_destroy(cairo_face);  // frees the FT face when unused
  }
};

Font::Font(const std::string& ttf_path) : impl_(std::make_unique<Impl>()) {
  impl_->path = ttf_path;
  if (!std::filesystem::exists(ttf_path))
    throw Error("font file " + ttf_path +
                " not found (Debian package fonts-dejavu-core; run scripts/setup)");
  {
    std::lock_guard lock(freetypeMutex());
    if (FT_New_Face(freetype(), ttf_path.c_str(), 0, &impl_->face))
      throw Error("font file " + ttf_path + " is not a font FreeType can read");
  }
  impl_->cairo_face = cairo_ft_font_face_create_for_ft_face(impl_->face, 0);
  if (cairo_font_face_set_user_data(impl_->cairo_face, &kFaceKey, impl_->face, doneFace)) {
    cairo_font_face_destroy(impl_->cairo_face);
    doneFace(impl_->face);
    impl_->cairo_face = nullptr;
    throw Error("font file " + ttf_path + ": Cairo could not use the face");
  }
}

Font::~Font() = default;
Font::Font(Font&&) noexcept = default;
Font& Font::operator=(Font&&) noexcept = default;

const std::string& Font::fontPath() const {
  return impl_->path;
}

void Font::path(Canvas& canvas, double x, double y_baseline, const std::string& utf8,
                int pixel_size) const {
  if (pixel_size < 1 || offCanvas(canvas, x, y_baseline, pixel_size)) return;
  cairo_t* cr = canvas.cairo();
  cairo_set_font_face(cr, impl_->cairo_face);
  cairo_set_font_size(cr, pixel_size);
  cairo_move_to(cr, x - 0.5, y_baseline - 0.5);
  cairo_text_path(cr, printable(utf8).c_str());
}

void Font::draw(Canvas& canvas, double x, double y_baseline, const std::string& utf8,
                int pixel_size, Rgba colour) const {
  if (pixel_size < 1 || offCanvas(canvas, x, y_baseline, pixel_size)) return;
  cairo_t* cr = canvas.cairo();
  cairo_save(cr);
  cairo_set_font_face(cr, impl_->cairo_face);
  cairo_set_font_size(cr, pixel_size);
  setColour(cr, colour);
  noteTextExtent(canvas, x, y_baseline, bounds(utf8, pixel_size), false);
  // The pen origin on a pixel corner, as the glyph bitmaps of a text line are.
  cairo_move_to(cr, x - 0.5, y_baseline - 0.5);
  cairo_show_text(cr, printable(utf8).c_str());
  cairo_restore(cr);
}

void Font::drawUp(Canvas& canvas, double x, double y_baseline, const std::string& utf8,
                  int pixel_size, Rgba colour) const {
  if (pixel_size < 1 || offCanvas(canvas, x, y_baseline, pixel_size)) return;
  noteTextExtent(canvas, x, y_baseline, bounds(utf8, pixel_size), true);
  cairo_t* cr = canvas.cairo();
  cairo_save(cr);
  cairo_translate(cr, x - 0.5, y_baseline - 0.5);
  cairo_rotate(cr, -1.5707963267948966);
  cairo_set_font_face(cr, impl_->cairo_face);
  cairo_set_font_size(cr, pixel_size);
  setColour(cr, colour);
  cairo_move_to(cr, 0, 0);
  cairo_show_text(cr, printable(utf8).c_str());
  cairo_restore(cr);
}

int Font::width(const std::string& utf8, int pixel_size) const {
  if (pixel_size < 1) return 0;
  std::lock_guard lock(impl_->mutex);
  cairo_text_extents_t e;
  cairo_scaled_font_text_extents(impl_->at(pixel_size), printable(utf8).c_str(), &e);
  return static_cast<int>(std::ceil(e.x_advance - 1e-6));
}

TextBounds Font::bounds(const std::string& utf8, int pixel_size) const {
  if (pixel_size < 1) return {};
  std::lock_guard lock(impl_->mutex);
  cairo_text_extents_t e;
  cairo_scaled_font_text_extents(impl_->at(pixel_size), printable(utf8).c_str(), &e);
  if (!(e.width > 0) || !(e.height > 0)) return {};
  return {static_cast<int>(std::floor(e.x_bearing)), static_cast<int>(std::floor(e.y_bearing)),
          static_cast<int>(std::ceil(e.x_bearing + e.width)),
          static_cast<int>(std::ceil(e.y_bearing + e.height))};
}

int Font::ascent(int pixel_size) const {
  if (pixel_size < 1) return 0;
  std::lock_guard lock(impl_->mutex);
  cairo_font_extents_t e;
  cairo_scaled_font_extents(impl_->at(pixel_size), &e);
  return static_cast<int>(std::ceil(e.ascent - 1e-6));
}

int Font::descent(int pixel_size) const {
  if (pixel_size < 1) return 0;
  std::lock_guard lock(impl_->mutex);
  cairo_font_extents_t e;
  cairo_scaled_font_extents(impl_->at(pixel_size), &e);
  return static_cast<int>(std::ceil(e.descent - 1e-6));
}

int Font::lineHeight(int pixel_size) const {
  if (pixel_size < 1) return 0;
  std::lock_guard lock(impl_->mutex);
  cairo_font_extents_t e;
  cairo_scaled_font_extents(impl_->at(pixel_size), &e);
  return static_cast<int>(std::ceil(e.height - 1e-6));
}

bool Font::hasGlyph(char32_t c) const {
  std::lock_guard lock(freetypeMutex());
  return FT_Get_Char_Index(impl_->face, c) != 0;
}

std::vector<std::string> wrapText(const Font& font, const std::string& s, int px, int max_width) {
  std::vector<std::string> lines;
  std::string line, word;
  auto flushWord = [&] {
    if (word.empty()) return;
    const std::string joined = line.empty() ? word : line + " " + word;
    if (line.empty() || font.width(joined, px) <= max_width) {
      line = joined;
    } else {
      lines.push_back(line);
      line = word;
    }
    word.clear();
  };
  for (char c : s) {
    if (c == ' ')
      flushWord();
    else
      word += c;
  }
  flushWord();
  if (!line.empty()) lines.push_back(line);
  return lines;
}

}  // namespace panflow::figures

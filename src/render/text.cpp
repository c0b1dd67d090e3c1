// FreeType text rendering onto Images (see text.hpp).
#include "panflow/render/text.hpp"

#include <ft2build.h>
#include FT_FREETYPE_H

#include <algorithm>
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

namespace panflow::render {

std::string defaultFontPath() { return PANFLOW_FONT_PATH; }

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
    for (; k < len && i + k < n && (p[i + k] & 0xC0) == 0x80; ++k) cp = (cp << 6) | (p[i + k] & 0x3F);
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

struct Glyph {
  int width = 0, rows = 0;  // bitmap size
  int left = 0, top = 0;    // bitmap origin relative to the pen: x + left, baseline - top
  long advance = 0;         // 26.6 fixed point
  std::vector<std::uint8_t> coverage;  // rows * width, 0..255
};

// Blends `colour` with coverage `cov` (0..255, already scaled by alpha) onto
// the pixel; src-over in 8-bit sRGB.
inline void blend(std::uint8_t* px, Rgba colour, unsigned cov) {
  if (cov == 0) return;
  const unsigned inv = 255 - cov;
  px[0] = static_cast<std::uint8_t>((colour.r * cov + px[0] * inv + 127) / 255);
  px[1] = static_cast<std::uint8_t>((colour.g * cov + px[1] * inv + 127) / 255);
  px[2] = static_cast<std::uint8_t>((colour.b * cov + px[2] * inv + 127) / 255);
  px[3] = static_cast<std::uint8_t>((255 * cov + px[3] * inv + 127) / 255);
}

}  // namespace

struct Font::Impl {
  std::string path;
  FT_Library library = nullptr;
  FT_Face face = nullptr;
  int current_size = 0;
  mutable std::mutex mutex;
  std::map<std::pair<int, unsigned>, Glyph> cache;  // (pixel size, glyph index)

  ~Impl() {
    if (face) FT_Done_Face(face);
    if (library) FT_Done_FreeType(library);
  }

  void setSize(int px) {
    if (px == current_size) return;
    if (FT_Set_Pixel_Sizes(face, 0, static_cast<FT_UInt>(px)) != 0)
      throw Error("font " + path + ": cannot set pixel size " + std::to_string(px));
    current_size = px;
  }

  const Glyph& glyph(int px, unsigned index) {
    const auto key = std::make_pair(px, index);
    if (auto it = cache.find(key); it != cache.end()) return it->second;
    setSize(px);
    Glyph g;
    // Light hinting: snaps vertical metrics to the pixel grid (crisp
    // horizontal stems and baseline) without distorting glyph shapes.
    if (FT_Load_Glyph(face, index, FT_LOAD_DEFAULT | FT_LOAD_TARGET_LIGHT) == 0 &&
        FT_Render_Glyph(face->glyph, FT_RENDER_MODE_NORMAL) == 0) {
      const FT_GlyphSlot slot = face->glyph;
      const FT_Bitmap& bm = slot->bitmap;
      g.width = static_cast<int>(bm.width);
      g.rows = static_cast<int>(bm.rows);
      g.left = slot->bitmap_left;
      g.top = slot->bitmap_top;
      g.advance = slot->advance.x;
      g.coverage.resize(std::size_t(g.width) * g.rows);
      for (int r = 0; r < g.rows; ++r) {
        const unsigned char* src = bm.buffer + std::ptrdiff_t(r) * bm.pitch;
        if (bm.pixel_mode == FT_PIXEL_MODE_GRAY) {
          std::copy(src, src + g.width, g.coverage.begin() + std::ptrdiff_t(r) * g.width);
        } else if (bm.pixel_mode == FT_PIXEL_MODE_MONO) {
          for (int c = 0; c < g.width; ++c)
            g.coverage[std::size_t(r) * g.width + c] = (src[c >> 3] & (0x80 >> (c & 7))) ? 255 : 0;
        } else {
          g.width = g.rows = 0;
          g.coverage.clear();
          break;
        }
      }
    }
    return cache.emplace(key, std::move(g)).first->second;
  }

  // Calls f(glyph, origin_x) for every glyph of the line, origin relative to
  // the pen start; returns the final pen position in 26.6.
  template <class F>
  long layout(const std::string& utf8, int px, F&& f) {
    long pen = 0;
    unsigned previous = 0;
    const bool kerning = FT_HAS_KERNING(face);
    for (char32_t c : decodeUtf8(utf8)) {
      if (c < 0x20 || c == 0x7F) continue;  // control characters
      const unsigned index = FT_Get_Char_Index(face, c);
      if (kerning && previous && index) {
        setSize(px);
        FT_Vector delta;
        if (FT_Get_Kerning(face, previous, index, FT_KERNING_DEFAULT, &delta) == 0) pen += delta.x;
      }
      const Glyph& g = glyph(px, index);
      f(g, static_cast<long>((pen + 32) >> 6));
      pen += g.advance;
      previous = index;
    }
    return pen;
  }
};

Font::Font(const std::string& ttf_path) : impl_(std::make_unique<Impl>()) {
  impl_->path = ttf_path;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(ttf_path, ec))
    throw Error("font file not found: " + ttf_path +
                " (the default font is DejaVu Sans from the Debian package fonts-dejavu-core: "
                "apt-get install fonts-dejavu-core)");
  if (FT_Init_FreeType(&impl_->library) != 0) throw Error("cannot initialise FreeType");
  if (FT_New_Face(impl_->library, ttf_path.c_str(), 0, &impl_->face) != 0)
    throw Error("cannot read font file " + ttf_path +
                " (not a font FreeType can load; expected e.g. DejaVuSans.ttf from the Debian "
                "package fonts-dejavu-core)");
  if (!FT_IS_SCALABLE(impl_->face)) throw Error("font " + ttf_path + " is not scalable");
}

Font::~Font() = default;
Font::Font(Font&&) noexcept = default;
Font& Font::operator=(Font&&) noexcept = default;

const std::string& Font::path() const { return impl_->path; }

void Font::draw(Image& image, int x, int y_baseline, const std::string& utf8, int pixel_size,
                Rgba colour) const {
  if (pixel_size < 1 || colour.a == 0 || image.width <= 0 || image.height <= 0) return;
  std::lock_guard lock(impl_->mutex);
  impl_->layout(utf8, pixel_size, [&](const Glyph& g, long ox) {
    // Positions in 64-bit so far-off text cannot overflow.
    const long long gx = static_cast<long long>(x) + ox + g.left;
    const long long gy = static_cast<long long>(y_baseline) - g.top;
    const long long c0 = std::max<long long>(0, -gx);
    const long long c1 = std::min<long long>(g.width, image.width - gx);
    const long long r0 = std::max<long long>(0, -gy);
    const long long r1 = std::min<long long>(g.rows, image.height - gy);
    for (long long r = r0; r < r1; ++r) {
      const std::uint8_t* src = &g.coverage[std::size_t(r) * g.width];
      std::uint8_t* row = &image.pixels[(std::size_t(gy + r) * image.width) * 4];
      for (long long c = c0; c < c1; ++c) {
        const unsigned cov = (src[c] * unsigned(colour.a) + 127) / 255;
        blend(row + std::size_t(gx + c) * 4, colour, cov);
      }
    }
  });
}

int Font::width(const std::string& utf8, int pixel_size) const {
  if (pixel_size < 1) return 0;
  std::lock_guard lock(impl_->mutex);
  const long pen = impl_->layout(utf8, pixel_size, [](const Glyph&, long) {});
  return static_cast<int>((pen + 63) >> 6);
}

TextBounds Font::bounds(const std::string& utf8, int pixel_size) const {
  TextBounds b;
  if (pixel_size < 1) return b;
  std::lock_guard lock(impl_->mutex);
  bool any = false;
  impl_->layout(utf8, pixel_size, [&](const Glyph& g, long ox) {
    if (g.width <= 0 || g.rows <= 0) return;
    const int l = static_cast<int>(ox) + g.left, t = -g.top;
    const int r = l + g.width, btm = t + g.rows;
    if (!any) {
      b = {l, t, r, btm};
      any = true;
    } else {
      b.left = std::min(b.left, l), b.top = std::min(b.top, t);
      b.right = std::max(b.right, r), b.bottom = std::max(b.bottom, btm);
    }
  });
  return b;
}

int Font::ascent(int pixel_size) const {
  if (pixel_size < 1) return 0;
  std::lock_guard lock(impl_->mutex);
  impl_->setSize(pixel_size);
  return static_cast<int>((impl_->face->size->metrics.ascender + 63) >> 6);
}

int Font::descent(int pixel_size) const {
  if (pixel_size < 1) return 0;
  std::lock_guard lock(impl_->mutex);
  impl_->setSize(pixel_size);
  return static_cast<int>((-impl_->face->size->metrics.descender + 63) >> 6);
}

int Font::lineHeight(int pixel_size) const {
  if (pixel_size < 1) return 0;
  std::lock_guard lock(impl_->mutex);
  impl_->setSize(pixel_size);
  return static_cast<int>((impl_->face->size->metrics.height + 63) >> 6);
}

bool Font::hasGlyph(char32_t c) const {
  std::lock_guard lock(impl_->mutex);
  return FT_Get_Char_Index(impl_->face, c) != 0;
}

// Removes trailing code points until it fits, then adds an ellipsis.
std::string elideText(const Font& font, const std::string& s, int px, int max_width) {
  if (font.width(s, px) <= max_width) return s;
  std::string t = s;
  while (!t.empty()) {
    std::size_t cut = t.size() - 1;
    while (cut > 0 && (static_cast<unsigned char>(t[cut]) & 0xC0) == 0x80) --cut;
    t.resize(cut);
    if (font.width(t + "\u2026", px) <= max_width) return t + "\u2026";
  }
  return "";
}

}  // namespace panflow::render

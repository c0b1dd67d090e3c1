// Text and 2D overlays on a Cairo canvas.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <set>
#include <string>
#include <vector>

#include "panflow/analysis/colour_maps.hpp"
#include "panflow/core/error.hpp"
#include "panflow/core/types.hpp"
#include "panflow/figures/movie_layout.hpp"
#include "panflow/figures/overlay2d.hpp"
#include "panflow/figures/text.hpp"

namespace panflow::figures {
namespace {

// ----------------------------------------------------------------------- text

TEST(Utf8, Decodes) {
  EXPECT_EQ(decodeUtf8("a\u03b1\u20ac\U0001F600"), (std::u32string{0x61, 0x3B1, 0x20AC, 0x1F600}));
  EXPECT_EQ(decodeUtf8("\xff"), std::u32string{0xFFFD});
  EXPECT_EQ(decodeUtf8("x\xce"), (std::u32string{'x', 0xFFFD}));
  EXPECT_EQ(decodeUtf8("\xc0\xaf"), std::u32string{0xFFFD});      // overlong
  EXPECT_EQ(decodeUtf8("\xed\xa0\x80"), std::u32string{0xFFFD});  // surrogate
  EXPECT_EQ(decodeUtf8("\xce\xb1z"), (std::u32string{0x3B1, 'z'}));
}

const Font& font() {
  static const Font f;
  return f;
}

TEST(Font, MissingFileNamesPathAndPackage) {
  try {
    Font f("/nonexistent/dir/NoSuchFont.ttf");
    FAIL() << "no exception";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("/nonexistent/dir/NoSuchFont.ttf"), std::string::npos) << m;
    EXPECT_NE(m.find("fonts-dejavu-core"), std::string::npos) << m;
  }
}

TEST(Font, TextStaysInsideItsBox) {
  const Rgba bg{40, 40, 40, 255};
  const Image before(420, 80, bg);
  Canvas img(before);
  const std::string s = "t = 1.25 s  \u03b1 = 144\u00b0  \u03c9 \u03c3 \u00b1 Wg";
  const int px = 20, x = 12, base = 50;
  font().draw(img, x, base, s, px, Rgba{255, 255, 255, 255});
  const int w = font().width(s, px), asc = font().ascent(px), desc = font().descent(px);
  EXPECT_GT(w, 150);
  EXPECT_LT(w, 420 - x);
  int changed = 0, max_cov = 0;
  for (int yy = 0; yy < img.height(); ++yy)
    for (int xx = 0; xx < img.width(); ++xx) {
      if (img.pixel(xx, yy) == before.at(xx, yy)) continue;
      ++changed;
      max_cov = std::max(max_cov, int(img.pixel(xx, yy).r));
      EXPECT_GE(xx, x - 2) << "pixel left of the text box at " << xx << "," << yy;
      EXPECT_LE(xx, x + w + 1) << "pixel right of the text box at " << xx << "," << yy;
      EXPECT_GE(yy, base - asc) << "pixel above the text box at " << xx << "," << yy;
      EXPECT_LT(yy, base + desc) << "pixel below the text box at " << xx << "," << yy;
    }
  EXPECT_GT(changed, 300);
  EXPECT_EQ(max_cov, 255);  // stems reach full coverage: crisp, not washed out
  // bounds() is the ink box.
  const TextBounds b = font().bounds(s, px);
  EXPECT_GE(b.left, -2);
  EXPECT_LE(b.right, w + 2);
  EXPECT_GE(b.top, -asc);
  EXPECT_LE(b.bottom, desc);
}

TEST(Font, RendersGreekAndSymbols) {
  // Each must be a real glyph, not the .notdef box that a missing one draws.
  auto ink = [](const std::string& s) {
    Canvas img(Image(40, 40, Rgba{0, 0, 0, 255}));
    font().draw(img, 8, 30, s, 24, Rgba{255, 255, 255, 255});
    return img.image().pixels;
  };
  const auto notdef = ink("\uE000");  // private use: not in DejaVu Sans
  const Image blank(40, 40, Rgba{0, 0, 0, 255});
  for (const char* s : {"\u03b1", "\u03c9", "\u03c3", "\u00b0", "\u00b1", "\u03b3", "\u2212"}) {
    EXPECT_TRUE(font().hasGlyph(decodeUtf8(s)[0])) << s;
    const auto p = ink(s);
    EXPECT_NE(p, notdef) << s;
    EXPECT_NE(p, blank.pixels) << s;
  }
  EXPECT_FALSE(font().hasGlyph(0xE000));
}

TEST(Font, AlphaBlends) {
  Canvas img(Image(60, 40, Rgba{0, 0, 200, 255}));
  font().draw(img, 5, 30, "H", 30, Rgba{255, 0, 0, 128});
  int full = 0;
  for (int y = 0; y < img.height(); ++y)
    for (int x = 0; x < img.width(); ++x) {
      const Rgba c = img.pixel(x, y);
      if (c.r >= 127) {  // fully covered stem pixels: half red over blue
        EXPECT_NEAR(c.b, 100, 2);
        ++full;
      }
      EXPECT_LE(c.r, 129);
    }
  EXPECT_GT(full, 20);
}

TEST(Font, TextAtTheEdgesIsClipped) {
  Canvas img(Image(50, 30, Rgba{0, 0, 0, 255}));
  const Rgba white{255, 255, 255, 255};
  font().draw(img, -15, 10, "Wxyz \u03c9\u00b1", 24, white);  // off the left and top
  font().draw(img, 30, 35, "Wxyz \u03c9\u00b1", 24, white);   // off the right and bottom
  font().draw(img, INT_MAX - 3, 10, "W", 24, white);          // far outside
  font().draw(img, INT_MIN + 3, INT_MIN + 3, "W", 24, white);
  font().draw(img, 10, INT_MAX, "W", 24, white);
  font().draw(img, 0, 20, "W", 0, white);    // no size: nothing
  font().draw(img, 0, 20, "W", 300, white);  // glyph larger than the image
  EXPECT_EQ(cairo_status(img.cairo()), CAIRO_STATUS_SUCCESS);
  EXPECT_EQ(img.width(), 50);
  // The on-canvas text still drew.
  int lit = 0;
  for (int y = 0; y < 30; ++y)
    for (int x = 0; x < 50; ++x) lit += img.pixel(x, y).r > 128;
  EXPECT_GT(lit, 20);
  EXPECT_THROW(Canvas{Image()}, InputError);  // nothing to draw on
}

// --------------------------------------------------------------- 2D overlays

TEST(Text, WrapKeepsEveryWordAndTheWidth) {
  const std::string s =
      "mean lab velocity over 400 snapshots, seen from above (from snapshots.pfs)";
  const auto lines = wrapText(font(), s, 18, 250);
  ASSERT_GT(lines.size(), 1u);
  std::string joined;
  for (const auto& l : lines) {
    EXPECT_LE(font().width(l, 18), 250) << l;
    joined += (joined.empty() ? "" : " ") + l;
  }
  EXPECT_EQ(joined, s);  // nothing cut, nothing added
  EXPECT_EQ(wrapText(font(), "short", 18, 250), std::vector<std::string>{"short"});
  EXPECT_TRUE(wrapText(font(), "", 18, 250).empty());
  // A word wider than the line stays whole on a line of its own.
  EXPECT_EQ(wrapText(font(), "a " + std::string(40, 'M') + " b", 18, 100).size(), 3u);
}

TEST(Overlay, NiceTicks) {
  EXPECT_EQ(niceTicks(0, 1.13, 5),
            (std::vector<double>{0, 0.2, 0.4, 0.6000000000000001, 0.8, 1.0}));
  const auto sym = niceTicks(-0.37, 0.37, 5);
  ASSERT_EQ(sym.size(), 3u);
  EXPECT_EQ(sym[1], 0.0);
  EXPECT_DOUBLE_EQ(sym[0], -sym[2]);
  for (double a : {0.013, 0.7, 3.0, 47.0, 1234.0}) {
    const double step = niceStep(0, a, 5);
    const double mant = step / std::pow(10.0, std::floor(std::log10(step) + 1e-12));
    EXPECT_TRUE(std::abs(mant - 1) < 1e-9 || std::abs(mant - 2) < 1e-9 || std::abs(mant - 5) < 1e-9)
        << a << " step " << step;
    const auto t = niceTicks(0, a, 5);
    EXPECT_GE(t.size(), 3u);
    EXPECT_LE(t.size(), 8u);
  }
  EXPECT_TRUE(niceTicks(1, 1, 5).empty());
  EXPECT_TRUE(niceTicks(0, std::nan(""), 5).empty());
  EXPECT_EQ(formatTick(0.2, 0.2), "0.2");
  EXPECT_EQ(formatTick(-0.2, 0.2), "\u22120.2");
  EXPECT_EQ(formatTick(-1e-17, 0.2), "0");
  EXPECT_EQ(formatTick(0.005, 0.005), "0.005");
  EXPECT_EQ(formatTick(20, 10), "20");
  EXPECT_EQ(formatTick(1.5, 0.5), "1.5");
}

TEST(Overlay, ColourBarGradientMatchesTheMap) {
  for (const std::string map : {"viridis", "diverging"}) {
    Canvas img(Image(300, 420, Rgba{128, 128, 128, 255}));
    const Rect bar{40, 80, 22, 300};
    const Rect foot = drawColourBar(img, font(), bar, map, -0.5, 0.5, "tangential velocity [m/s]");
    for (int k = 0; k < bar.h; ++k) {
      const Rgba want = analysis::colourMap(map, k / double(bar.h - 1));
      for (int x : {bar.x, bar.x + bar.w / 2, bar.right() - 1})
        ASSERT_EQ(img.pixel(x, bar.bottom() - 1 - k), want) << map << " k=" << k << " x=" << x;
    }
    // The footprint holds the bar, the tick labels and the label right of it.
    EXPECT_LE(foot.x, bar.x - 1);
    EXPECT_LE(foot.y, bar.y - 1);
    EXPECT_GE(foot.bottom(), bar.bottom() + 1);
    EXPECT_GT(foot.right(), bar.right() + 50);
    EXPECT_LT(foot.right(), bar.right() + 140);  // narrow: the label is rotated
    // The rotated label has ink in the column band right of the tick labels.
    int label_ink = 0;
    for (int y = bar.y; y < bar.bottom(); ++y)
      for (int x = foot.right() - 20; x < foot.right(); ++x) label_ink += img.pixel(x, y).r > 200;
    EXPECT_GT(label_ink, 100);
    EXPECT_EQ(foot, colourBarFootprint(font(), bar, -0.5, 0.5, "tangential velocity [m/s]"));
    // Outside the footprint nothing changed.
    for (int y = 0; y < img.height(); ++y)
      for (int x = 0; x < img.width(); ++x)
        if (x < foot.x || x >= foot.right() || y < foot.y || y >= foot.bottom()) {
          ASSERT_EQ(img.pixel(x, y), (Rgba{128, 128, 128, 255})) << x << "," << y;
        }
  }
  // Horizontal: min at the left.
  Canvas img(Image(400, 120, Rgba{0, 0, 0, 255}));
  const Rect bar{30, 40, 256, 16};
  drawColourBar(img, font(), bar, "viridis", 0, 2.5, "speed |v| [m/s]", 6);
  for (int k = 0; k < bar.w; ++k)
    ASSERT_EQ(img.pixel(bar.x + k, bar.y + 8), analysis::colourMap("viridis", k / 255.0)) << k;
  EXPECT_THROW(drawColourBar(img, font(), bar, "nope", 0, 1, ""), InputError);
}

TEST(Overlay, DrawLineCoversTheLineOnly) {
  Canvas img(Image(120, 100, Rgba{0, 0, 0, 255}));
  const double x0 = 10, y0 = 12, x1 = 105, y1 = 70, w = 2;
  drawLine(img, x0, y0, x1, y1, w, Rgba{255, 255, 255, 255});
  const double dx = x1 - x0, dy = y1 - y0, len = std::hypot(dx, dy);
  double ink = 0;
  for (int y = 0; y < img.height(); ++y)
    for (int x = 0; x < img.width(); ++x) {
      const double s = std::clamp(((x - x0) * dx + (y - y0) * dy) / (len * len), 0.0, 1.0);
      const double d = std::hypot(x - x0 - s * dx, y - y0 - s * dy);
      const int v = img.pixel(x, y).r;
      ink += v / 255.0;
      if (d > w / 2 + 0.75) {
        EXPECT_EQ(v, 0) << "stray ink at " << x << "," << y << " d=" << d;
      }
      // Pixels whose whole square lies inside the line are fully covered.
      if (d < w / 2 - 0.71) {
        EXPECT_GE(v, 250) << "hole at " << x << "," << y;
      }
    }
  // About width * length pixels of ink (plus the round caps).
  EXPECT_NEAR(ink, w * len + kPi * w * w / 4, 0.05 * w * len);

  // Integer coordinates hit pixel centres: a horizontal 1-px line is one row.
  Canvas row(Image(50, 10, Rgba{0, 0, 0, 255}));
  drawLine(row, 5, 4, 40, 4, 1, Rgba{255, 255, 255, 255});
  EXPECT_GT(row.pixel(5, 4).r, 128);  // the round caps cover most of the end pixels
  EXPECT_GT(row.pixel(40, 4).r, 128);
  for (int x = 5; x <= 40; ++x) {
    if (x > 5 && x < 40) {
      EXPECT_EQ(row.pixel(x, 4).r, 255) << x;
    }
    EXPECT_EQ(row.pixel(x, 3).r, 0) << x;
    EXPECT_EQ(row.pixel(x, 5).r, 0) << x;
  }
}

TEST(Overlay, DrawLineClips) {
  Canvas img(Image(30, 20, Rgba{0, 0, 0, 255}));
  const Rgba c{255, 0, 0, 255};
  drawLine(img, -100, -100, 200, 150, 3, c);
  drawLine(img, -1e9, 5, 1e9, 5, 1, c);
  drawLine(img, 100, 100, 200, 200, 4, c);  // entirely outside
  drawLine(img, 5, 5, 5, 5, 2, c);          // a dot
  drawLine(img, std::nan(""), 0, 3, 3, 1, c);
  EXPECT_EQ(cairo_status(img.cairo()), CAIRO_STATUS_SUCCESS);
  EXPECT_EQ(img.pixel(15, 5).r, 255);
}

TEST(Overlay, FillRectBlendsAndClips) {
  Canvas img(Image(20, 20, Rgba{0, 0, 0, 255}));
  fillRect(img, {-5, -5, 10, 10}, Rgba{255, 255, 255, 128});
  EXPECT_NEAR(img.pixel(0, 0).r, 128, 1);
  EXPECT_NEAR(img.pixel(4, 4).r, 128, 1);
  EXPECT_EQ(img.pixel(5, 5).r, 0);
  fillRect(img, {15, 15, INT_MAX, INT_MAX}, Rgba{0, 255, 0, 255});
  EXPECT_EQ(img.pixel(19, 19), (Rgba{0, 255, 0, 255}));
}

// A movie frame's text with numbers whose formatting the tests check.
FrameTextInfo sampleFrameText(const std::string& title) {
  FrameTextInfo info;
  info.title = title;
  info.time = 1.25;
  info.frequency = 25.5;
  info.alpha_deg = 144;
  info.frame = 37;
  info.frame_count = 300;
  info.omega_t = 0.123;
  info.omega_r = -0.045;
  return info;
}

TEST(Overlay, FrameTextPanel) {
  FrameTextInfo info = sampleFrameText("default scene: toroidal regime");
  const auto lines = frameTextLines(info);
  ASSERT_EQ(lines.size(), 5u);
  EXPECT_EQ(lines[0], info.title);
  EXPECT_EQ(lines[1], "t_drive = 1.2500 s");
  EXPECT_EQ(lines[2], "f = 25.5 Hz   \u03b1 = 144\u00b0");
  EXPECT_EQ(lines[3], "frame 37 / 300");
  EXPECT_EQ(lines[4], "\u03c9\u209c = 0.123 rad/s   \u03c9\u1d63 = \u22120.045 rad/s");
  EXPECT_TRUE(font().hasGlyph(0x209C));  // subscript t
  EXPECT_TRUE(font().hasGlyph(0x1D63));  // subscript r

  const Rgba bg{200, 210, 220, 255};
  for (Corner corner :
       {Corner::TopLeft, Corner::TopRight, Corner::BottomLeft, Corner::BottomRight}) {
    Canvas img(Image(640, 360, bg));
    const Rect r = drawFrameText(img, font(), lines, corner);
    EXPECT_GE(r.x, 0);
    EXPECT_GE(r.y, 0);
    EXPECT_LE(r.right(), img.width());
    EXPECT_LE(r.bottom(), img.height());
    EXPECT_GT(r.w, font().width(info.title, 22));
    const bool left = corner == Corner::TopLeft || corner == Corner::BottomLeft;
    const bool top = corner == Corner::TopLeft || corner == Corner::TopRight;
    EXPECT_EQ(left ? r.x : img.width() - r.right(), 12);
    EXPECT_EQ(top ? r.y : img.height() - r.bottom(), 12);
    int outside = 0;
    for (int y = 0; y < img.height(); ++y)
      for (int x = 0; x < img.width(); ++x)
        if ((x < r.x || x >= r.right() || y < r.y || y >= r.bottom()) && !(img.pixel(x, y) == bg))
          ++outside;
    EXPECT_EQ(outside, 0);
    EXPECT_LT(img.pixel(r.x + 1, r.y + 1).r, bg.r);  // the panel darkens
  }
  // A title far too wide for a small image wraps, whole, and stays inside.
  Canvas small(Image(220, 200, bg));
  const long overflows = textOverflows();
  const Rect r = drawFrameText(
      small, font(), {"Paper parameters, N = 2175, R = 12.5 sigma", "t = 0"}, Corner::TopRight);
  EXPECT_GE(r.x, 0);
  EXPECT_LE(r.right(), small.width());
  EXPECT_GT(r.h, 3 * font().lineHeight(16));  // the title took more than one line
  EXPECT_EQ(textOverflows(), overflows);
  EXPECT_TRUE(drawFrameText(small, font(), {}).empty());
}

}  // namespace
}  // namespace panflow::figures

namespace panflow::figures {
namespace {

// 300 pixels a row in many colours, opaque but for row 1's one translucent
// pixel and every other pixel of row 2, transparent.
Image mixedRows(int rows) {
  Image image(300, rows);
  for (int y = 0; y < rows; ++y)
    for (int x = 0; x < 300; ++x)
      image.set(x, y,
                {std::uint8_t(x % 256), std::uint8_t((7 * x + y) % 256),
                 std::uint8_t(255 - x % 256), 255});
  image.set(17, 1, {200, 100, 50, 128});
  for (int x = 0; x < 300; x += 2) image.set(x, 2, {0, 0, 0, 0});
  return image;
}

// A movie frame goes through Cairo's premultiplied words and back: opaque
// pixels must come back exactly, in rows with and without translucent ones.
TEST(Canvas, ImageRoundTripKeepsOpaquePixelsExactly) {
  const Image in = mixedRows(3);
  const Image out = Canvas(in).image();
  ASSERT_EQ(out.width, 300);
  ASSERT_EQ(out.height, 3);
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 300; ++x) {
      const Rgba a = in.at(x, y), b = out.at(x, y);
      if (a.a == 255) {
        ASSERT_EQ(b, a) << x << ", " << y;
      } else if (a.a == 0) {
        ASSERT_EQ(b, (Rgba{0, 0, 0, 0})) << x << ", " << y;
      }
    }
  // 200 * 128 / 255 rounds to 100, and back 100 * 255 / 128 to 199: one level of
  // premultiplied precision lost, the alpha kept.
  const Rgba translucent = out.at(17, 1);
  EXPECT_EQ(translucent.a, 128);
  EXPECT_NEAR(translucent.r, 200, 1);
  EXPECT_NEAR(translucent.g, 100, 1);
  EXPECT_NEAR(translucent.b, 50, 1);
}

// A movie frame in Cairo's own layout is drawn on in place: take() hands
// back the very buffer, in Bgra (on a little-endian machine), and what is
// drawn on it is what a canvas copying the same frame draws, pixel for pixel,
// whichever layout the frame came in.
TEST(Canvas, AdoptedImageIsDrawnOnInPlaceLikeACopy) {
  Image rgba = mixedRows(4);
  rgba.set(299, 3, {90, 60, 30, 200});  // row 3: one translucent pixel in the last columns
  auto draw = [](Canvas& c) {
    fillRect(c, {10, 0, 40, 4}, {255, 255, 255, 100});  // translucent over opaque and not
    fillRect(c, {290, 3, 10, 1}, {255, 255, 255, 100});
    drawLine(c, 100, 0.3, 220, 3.6, 1.5, {20, 40, 250, 255});  // antialiased edges
  };
  Canvas copied(rgba);
  draw(copied);
  const Image expected = copied.image();
  ASSERT_EQ(expected.layout, PixelLayout::Rgba);
  // White at alpha 100 over (90, 60, 30) at alpha 200, by hand: alpha 100 + 200 * 155 / 255,
  // colour (255 * 100 + c * 200 * 155 / 255) / 255 / alpha * 255.
  const double over_alpha = 100 + 200 * 155 / 255.0;
  auto over = [&](double c) { return (100 + c * 200 / 255.0 * 155 / 255.0) / over_alpha * 255; };
  const Rgba blended = expected.at(299, 3);
  EXPECT_NEAR(blended.a, over_alpha, 1);
  EXPECT_NEAR(blended.r, over(90), 2);
  EXPECT_NEAR(blended.g, over(60), 2);
  EXPECT_NEAR(blended.b, over(30), 2);

  for (PixelLayout layout : {PixelLayout::Rgba, PixelLayout::Bgra}) {
    SCOPED_TRACE(layout == PixelLayout::Bgra ? "from Bgra" : "from Rgba");
    Image frame = withLayout(rgba, layout);
    const std::uint8_t* buffer = frame.pixels.data();
    Canvas adopted(std::move(frame));
    draw(adopted);
    const Rgba seen = adopted.pixel(120, 1);
    Image out = adopted.take();
    EXPECT_EQ(out.pixels.data(), buffer);  // drawn in place, handed back without a copy
    if (std::endian::native == std::endian::little) {
      EXPECT_EQ(out.layout, PixelLayout::Bgra);
    }
    ASSERT_EQ(out.width, 300);
    ASSERT_EQ(out.height, 4);
    EXPECT_EQ(seen, expected.at(120, 1));
    for (int y = 0; y < 4; ++y)
      for (int x = 0; x < 300; ++x) ASSERT_EQ(out.at(x, y), expected.at(x, y)) << x << ", " << y;
    EXPECT_EQ(adopted.width(), 0);
    EXPECT_THROW(adopted.take(), Error);
    EXPECT_THROW(adopted.image(), Error);
  }
  // A canvas that copied its image hands back a copy in the same layout.
  Image taken = copied.take();
  if (std::endian::native == std::endian::little) {
    EXPECT_EQ(taken.layout, PixelLayout::Bgra);
  }
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 300; ++x) ASSERT_EQ(taken.at(x, y), expected.at(x, y)) << x << ", " << y;
}

// The swatch legend: each entry's colour fills its swatch exactly, the
// entries read top to bottom, nothing is drawn outside the panel, and a
// heading wider than max_width wraps rather than running out.
TEST(Overlay, SwatchLegendShowsEveryEntry) {
  const Font f;
  std::vector<SwatchLegendEntry> entries;
  for (int b = 4; b >= 0; --b)
    entries.push_back(
        {analysis::bandColour(b), "band " + std::to_string(b) + ": 1.00\u20132.00 \u03c3"});
  SwatchLegendStyle style;
  style.max_width = 200;
  const std::string heading = "tracer bands, equal counts: initial height above the bottom";
  const Rgba bg{90, 100, 110, 255};
  Canvas canvas(Image(400, 300, bg));
  const long overflows = textOverflows();
  const Rect panel = drawSwatchLegend(canvas, f, 30, 20, heading, entries, style);
  EXPECT_EQ(textOverflows(), overflows);
  EXPECT_EQ(panel, (Rect{30, 20, swatchLegendFootprint(f, heading, entries, style).w,
                         swatchLegendFootprint(f, heading, entries, style).h}));
  EXPECT_LE(panel.w, style.max_width);
  EXPECT_GT(panel.h, 2 * f.lineHeight(style.font_px) + 5 * style.swatch_px);  // heading wrapped
  int previous_y = -1;
  for (std::size_t k = 0; k < entries.size(); ++k) {
    const Rect s = swatchLegendSwatch(f, heading, entries, k, style);
    ASSERT_FALSE(s.empty());
    EXPECT_GT(s.y, previous_y);
    previous_y = s.y;
    for (int y = s.y; y < s.bottom(); ++y)
      for (int x = s.x; x < s.right(); ++x)
        ASSERT_EQ(canvas.pixel(panel.x + x, panel.y + y), entries[k].colour)
            << "entry " << k << " at " << x << ", " << y;
  }
  for (int y = 0; y < canvas.height(); ++y)
    for (int x = 0; x < canvas.width(); ++x) {
      if (x < panel.x || x >= panel.right() || y < panel.y || y >= panel.bottom()) {
        ASSERT_EQ(canvas.pixel(x, y), bg) << x << ", " << y;
      }
    }
}

}  // namespace
}  // namespace panflow::figures

namespace panflow::figures {
namespace {

// Compact frame text: the title, then time, drive and frame on one line,
// then the circulation and the extra lines.
TEST(Overlay, CompactFrameTextHasThreeLines) {
  FrameTextInfo info = sampleFrameText("default scene");
  info.extra = {"ω instantaneous (lab frame)"};
  info.compact = true;
  const auto lines = frameTextLines(info);
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(lines[1], "t_drive = 1.2500 s   f = 25.5 Hz   \u03b1 = 144\u00b0   frame 37 / 300");
  EXPECT_EQ(lines[2],
            "\u03c9\u209c = 0.123 rad/s   \u03c9\u1d63 = \u22120.045 rad/s   ω instantaneous (lab "
            "frame)");
}

// The panel drawn into a given rect: the size frameTextSize gives holds every
// line (nothing drawn outside it), and a narrower limit wraps to more height.
TEST(Overlay, FrameTextInAGivenPanel) {
  const std::vector<std::string> lines = {"Paper parameters, N = 2175, R = 12.5 sigma",
                                          "t_drive = 1.2500 s   f = 25.5 Hz", "frame 37 / 300"};
  const Rect wide = frameTextSize(font(), lines, 600);
  const Rect narrow = frameTextSize(font(), lines, 200);
  EXPECT_LE(wide.w, 600);
  EXPECT_LE(narrow.w, 200);
  EXPECT_GT(narrow.h, wide.h);
  EXPECT_TRUE(frameTextSize(font(), {}, 600).empty());
  const Rgba bg{200, 210, 220, 255};
  for (const Rect& size : {wide, narrow}) {
    Canvas img(Image(640, 360, bg));
    const Rect panel{30, 40, size.w, size.h};
    const long overflows = textOverflows();
    drawFrameTextIn(img, font(), lines, panel);
    EXPECT_EQ(textOverflows(), overflows);
    int outside = 0, text = 0;
    for (int y = 0; y < img.height(); ++y)
      for (int x = 0; x < img.width(); ++x) {
        const bool in = x >= panel.x && x < panel.right() && y >= panel.y && y < panel.bottom();
        if (!in && !(img.pixel(x, y) == bg)) ++outside;
        if (in && img.pixel(x, y).r > 200) ++text;
      }
    EXPECT_EQ(outside, 0);
    // Every line was written: the last line's ink is in the panel's last rows.
    int last_rows = 0;
    for (int y = panel.bottom() - font().lineHeight(16); y < panel.bottom(); ++y)
      for (int x = panel.x; x < panel.right(); ++x)
        if (img.pixel(x, y).r > 200) ++last_rows;
    EXPECT_GT(text, 200);
    EXPECT_GT(last_rows, 20);
  }
}

bool overlaps(const Rect& a, const Rect& b) {
  return !a.empty() && !b.empty() && a.x < b.right() && b.x < a.right() && a.y < b.bottom() &&
         b.y < a.bottom();
}

bool inside(const Rect& inner, const Rect& outer) {
  return inner.x >= outer.x && inner.y >= outer.y && inner.right() <= outer.right() &&
         inner.bottom() <= outer.bottom();
}

// The movie frame's parts do not overlap one another or the picture, stay
// in the frame, and the picture is the frame less the margins.
TEST(MovieLayout, PartsAreApartAndBesideThePicture) {
  for (auto [w, h] : {std::pair{1280, 720}, {480, 270}, {320, 240}}) {
    for (int parts = 0; parts < 8; ++parts) {
      SCOPED_TRACE(std::to_string(w) + "x" + std::to_string(h) + " parts " + std::to_string(parts));
      MovieLayoutRequest q;
      q.width = w, q.height = h;
      if (parts & 1) q.panel = {0, 0, w * 2 / 3, h / 6};
      if (parts & 2) q.key = {0, 0, w / 6, h / 2};
      if (parts & 4) q.inset = {0, 0, w * 3 / 10, h / 4};
      const MovieLayout l = movieFrameLayout(q);
      const Rect frame{0, 0, w, h};
      EXPECT_EQ(l.picture, (Rect{l.left, l.top, w - l.left - l.right, h - l.top - l.bottom}));
      EXPECT_GE(l.picture.w, w / 4);
      EXPECT_GE(l.picture.h, h / 4);
      const std::vector<Rect> placed = {l.panel, l.key, l.inset};
      for (std::size_t i = 0; i < placed.size(); ++i) {
        EXPECT_EQ(placed[i].empty(), !(parts & (1 << i))) << i;
        if (placed[i].empty()) continue;
        EXPECT_TRUE(inside(placed[i], frame)) << i;
        EXPECT_FALSE(overlaps(placed[i], l.picture)) << i;
        for (std::size_t j = i + 1; j < placed.size(); ++j)
          EXPECT_FALSE(overlaps(placed[i], placed[j])) << i << " and " << j;
      }
      // Parts that fit keep their size.
      if (parts & 1) {
        EXPECT_EQ(l.panel.w, q.panel.w);
      }
      if (parts & 2) {
        EXPECT_EQ(l.key.w, q.key.w);
      }
    }
  }
}

}  // namespace
}  // namespace panflow::figures

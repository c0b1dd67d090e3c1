// 2D overlays on Images (see overlay2d.hpp).
#include "panflow/render/overlay2d.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "panflow/render/colour.hpp"

namespace panflow::render {

Rect unite(const Rect& a, const Rect& b) {
  if (a.empty()) return b;
  if (b.empty()) return a;
  const int x = std::min(a.x, b.x), y = std::min(a.y, b.y);
  return {x, y, std::max(a.right(), b.right()) - x, std::max(a.bottom(), b.bottom()) - y};
}

void blendPixel(Image& image, int x, int y, Rgba c, double coverage) {
  if (!image.contains(x, y) || !(coverage > 0)) return;
  const double a = std::min(coverage, 1.0) * c.a / 255.0;
  const unsigned cov = static_cast<unsigned>(std::lround(a * 255.0));
  if (cov == 0) return;
  std::uint8_t* p = &image.pixels[(std::size_t(y) * image.width + x) * 4];
  const unsigned inv = 255 - cov;
  p[0] = static_cast<std::uint8_t>((c.r * cov + p[0] * inv + 127) / 255);
  p[1] = static_cast<std::uint8_t>((c.g * cov + p[1] * inv + 127) / 255);
  p[2] = static_cast<std::uint8_t>((c.b * cov + p[2] * inv + 127) / 255);
  p[3] = static_cast<std::uint8_t>((255 * cov + p[3] * inv + 127) / 255);
}

void fillDisc(Image& image, double cx, double cy, double r, Rgba colour) {
  const int x0 = std::max(0, static_cast<int>(std::floor(cx - r - 1)));
  const int x1 = std::min(image.width - 1, static_cast<int>(std::ceil(cx + r + 1)));
  const int y0 = std::max(0, static_cast<int>(std::floor(cy - r - 1)));
  const int y1 = std::min(image.height - 1, static_cast<int>(std::ceil(cy + r + 1)));
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) {
      const double coverage = std::clamp(r + 0.5 - std::hypot(x - cx, y - cy), 0.0, 1.0);
      if (coverage > 0) blendPixel(image, x, y, colour, coverage);
    }
}

void fillRect(Image& image, const Rect& r, Rgba c) {
  // Clip in 64-bit so huge rects cannot overflow.
  const long long x0 = std::max<long long>(0, r.x), y0 = std::max<long long>(0, r.y);
  const long long x1 = std::min<long long>(image.width, static_cast<long long>(r.x) + r.w);
  const long long y1 = std::min<long long>(image.height, static_cast<long long>(r.y) + r.h);
  for (long long y = y0; y < y1; ++y)
    for (long long x = x0; x < x1; ++x) {
      if (c.a == 255)
        image.set(static_cast<int>(x), static_cast<int>(y), c);
      else
        blendPixel(image, static_cast<int>(x), static_cast<int>(y), c);
    }
}

void strokeRect(Image& image, const Rect& r, int width, Rgba c) {
  if (r.empty() || width <= 0) return;
  width = std::min({width, (r.w + 1) / 2, (r.h + 1) / 2});
  fillRect(image, {r.x, r.y, r.w, width}, c);                          // top
  fillRect(image, {r.x, r.bottom() - width, r.w, width}, c);           // bottom
  fillRect(image, {r.x, r.y + width, width, r.h - 2 * width}, c);      // left
  fillRect(image, {r.right() - width, r.y + width, width, r.h - 2 * width}, c);  // right
}

void drawLine(Image& image, double x0, double y0, double x1, double y1, double width, Rgba c) {
  if (!(width > 0) || !std::isfinite(x0) || !std::isfinite(y0) || !std::isfinite(x1) ||
      !std::isfinite(y1) || !std::isfinite(width) || image.width <= 0 || image.height <= 0)
    return;
  // Lines thinner than a pixel are drawn one pixel wide with less ink.
  const double hw = std::max(width, 1.0) / 2, ink = std::min(width, 1.0);
  const double reach = hw + 0.5;  // coverage is zero from here on
  const double dx = x1 - x0, dy = y1 - y0, len2 = dx * dx + dy * dy, len = std::sqrt(len2);
  const double bx0 = std::max(std::min(x0, x1) - reach, 0.0);
  const double bx1 = std::min(std::max(x0, x1) + reach, image.width - 1.0);
  const double by0 = std::max(std::min(y0, y1) - reach, 0.0);
  const double by1 = std::min(std::max(y0, y1) + reach, image.height - 1.0);
  if (bx0 > bx1 || by0 > by1) return;
  const int ymin = static_cast<int>(std::ceil(by0)), ymax = static_cast<int>(std::floor(by1));
  for (int y = ymin; y <= ymax; ++y) {
    double xa = bx0, xb = bx1;
    if (len > 0 && std::abs(dy) > 1e-9 * len) {
      // Points within `reach` of the infinite line on this row.
      const double nx = dy / len, ny = -dx / len;
      const double base = x0 - ny * (y - y0) / nx, spread = reach / std::abs(nx);
      xa = std::max(xa, base - spread), xb = std::min(xb, base + spread);
    }
    const int xmin = static_cast<int>(std::ceil(xa)), xmax = static_cast<int>(std::floor(xb));
    for (int x = xmin; x <= xmax; ++x) {
      double px = x - x0, py = y - y0;
      if (len2 > 0) {
        const double s = std::clamp((px * dx + py * dy) / len2, 0.0, 1.0);
        px -= s * dx, py -= s * dy;
      }
      const double d = std::sqrt(px * px + py * py);
      const double cov = std::clamp(reach - d, 0.0, 1.0) * ink;
      if (cov > 0) blendPixel(image, x, y, c, cov);
    }
  }
}

double niceStep(double min, double max, int target) {
  if (!std::isfinite(min) || !std::isfinite(max) || !(min < max)) return 0;
  target = std::max(target, 2);
  const double raw = (max - min) / (target - 1);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double r = raw / mag;
  const double nice = r < 1.5 ? 1 : r < 3 ? 2 : r < 7 ? 5 : 10;
  return nice * mag;
}

std::vector<double> niceTicks(double min, double max, int target) {
  std::vector<double> ticks;
  const double step = niceStep(min, max, target);
  if (!(step > 0)) return ticks;
  const double eps = 1e-9;
  const long long k0 = static_cast<long long>(std::ceil(min / step - eps));
  const long long k1 = static_cast<long long>(std::floor(max / step + eps));
  for (long long k = k0; k <= k1 && ticks.size() < 1000; ++k) ticks.push_back(k == 0 ? 0.0 : k * step);
  return ticks;
}

namespace {

// Replaces an ASCII hyphen-minus used as a sign by U+2212 MINUS SIGN.
std::string trueMinus(std::string s) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const bool sign = s[i] == '-' && (i == 0 || s[i - 1] == 'e' || s[i - 1] == ' ');
    if (sign) out += "\u2212";
    else out += s[i];
  }
  return out;
}

std::string format(const char* fmt, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, v);
  return buf;
}


}  // namespace

std::string formatTick(double value, double step) {
  if (!std::isfinite(value)) return format("%g", value);
  if (step > 0 && std::abs(value) < step * 1e-6) return "0";
  if (step > 0) value = std::round(value / step) * step;
  if (value == 0) return "0";
  if (!(step > 0) || step < 1e-4 || std::abs(value) >= 1e6) return trueMinus(format("%.3g", value));
  const int decimals = std::max(0, static_cast<int>(std::ceil(-std::log10(step) - 1e-9)));
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, value);
  return trueMinus(buf);
}

namespace {

struct TickMark {
  std::string text;
  int pos;  // pixel row (vertical bar) or column (horizontal bar) of the tick
};

// Lays out (and with image != nullptr draws) the colour bar; returns the
// footprint without the panel.
Rect colourBarLayout(Image* image, const Font& font, const Rect& bar, const std::string& map,
                     double min, double max, const std::string& label, int ticks,
                     const ColourBarStyle& st) {
  if (bar.empty()) return {};
  const bool vertical = bar.h >= bar.w;
  const int px = st.font_px;
  const int length = vertical ? bar.h : bar.w;
  Rect foot{bar.x - 1, bar.y - 1, bar.w + 2, bar.h + 2};  // with the outline

  if (image) {
    for (int k = 0; k < length; ++k) {
      const Rgba c = colourMap(map, length > 1 ? double(k) / (length - 1) : 0.0);
      if (vertical)
        fillRect(*image, {bar.x, bar.bottom() - 1 - k, bar.w, 1}, c);
      else
        fillRect(*image, {bar.x + k, bar.y, 1, bar.h}, c);
    }
    // Outline just outside the gradient, so the gradient's pixels stay exact.
    strokeRect(*image, {bar.x - 1, bar.y - 1, bar.w + 2, bar.h + 2}, 1, st.outline);
  }

  // Ticks.
  std::vector<TickMark> marks;
  const double step = niceStep(min, max, ticks);
  if (min < max) {
    for (double v : niceTicks(min, max, ticks)) {
      const double f = (v - min) / (max - min) * (length - 1);
      const int pos = vertical ? bar.bottom() - 1 - static_cast<int>(std::lround(f))
                               : bar.x + static_cast<int>(std::lround(f));
      marks.push_back({formatTick(v, step), pos});
    }
  }
  const TextBounds digits = font.bounds("0123456789", px);
  const int digit_h = digits.empty() ? px * 3 / 4 : -digits.top;
  for (const TickMark& m : marks) {
    const TextBounds tb = font.bounds(m.text, px);
    int tx, baseline;
    Rect tick;
    if (vertical) {
      tick = {bar.right() + 1, m.pos, st.tick_length, 1};
      tx = tick.right() + 4;
      baseline = m.pos + (digit_h + 1) / 2;
    } else {
      tick = {m.pos, bar.bottom() + 1, 1, st.tick_length};
      tx = m.pos - font.width(m.text, px) / 2;
      baseline = tick.bottom() + 3 + digit_h;
    }
    foot = unite(foot, tick);
    if (!tb.empty())
      foot = unite(foot, {tx + tb.left, baseline + tb.top, tb.right - tb.left, tb.bottom - tb.top});
    if (image) {
      fillRect(*image, tick, st.outline);
      font.draw(*image, tx, baseline, m.text, px, st.text);
    }
  }

  // Vertical bar: the label runs along it, right of the tick labels, reading
  // upwards (as matplotlib does); it keeps the bar narrow enough for an edge.
  if (!label.empty() && vertical && st.label_along_bar) {
    const TextBounds lb = font.bounds(label, px);
    if (!lb.empty()) {
      const int tw = lb.right - lb.left, th = lb.bottom - lb.top;
      // Baseline at a fixed distance from the tick labels, whatever the ink.
      const int x0 = foot.right() + 6 + (font.ascent(px) + lb.top);
      const int y0 = bar.y + (bar.h - tw) / 2;
      foot = unite(foot, {x0, y0, th, tw});
      if (image) {
        Image glyphs(tw, th, Rgba{0, 0, 0, 255});
        font.draw(glyphs, -lb.left, -lb.top, label, px, Rgba{255, 255, 255, 255});
        // Rotate 90 degrees counter-clockwise: glyph pixel (u, v) goes to
        // (x0 + v, y0 + tw - 1 - u).
        for (int v = 0; v < th; ++v)
          for (int u = 0; u < tw; ++u) {
            const int cov = glyphs.at(u, v).r;
            if (cov) blendPixel(*image, x0 + v, y0 + tw - 1 - u, st.text, cov / 255.0);
          }
      }
    }
    return foot;
  }

  // Label above the bar.
  if (!label.empty()) {
    const TextBounds lb = font.bounds(label, px);
    const int baseline = bar.y - 1 - 6 - font.descent(px) / 2;
    if (!lb.empty())
      foot = unite(foot, {bar.x + lb.left, baseline + lb.top, lb.right - lb.left, lb.bottom - lb.top});
    if (image) font.draw(*image, bar.x, baseline, label, px, st.text);
  }
  return foot;
}

Rect padded(const Rect& r, int p) { return {r.x - p, r.y - p, r.w + 2 * p, r.h + 2 * p}; }

}  // namespace

Rect colourBarFootprint(const Font& font, const Rect& bar, double min, double max,
                        const std::string& label, int ticks, const ColourBarStyle& style) {
  const Rect foot = colourBarLayout(nullptr, font, bar, "viridis", min, max, label, ticks, style);
  return style.draw_panel && !foot.empty() ? padded(foot, style.padding) : foot;
}

Rect drawColourBar(Image& image, const Font& font, const Rect& bar, const std::string& map,
                   double min, double max, const std::string& label, int ticks,
                   const ColourBarStyle& style) {
  colourMap(map, 0);  // InputError for an unknown map, before drawing anything
  Rect foot = colourBarLayout(nullptr, font, bar, map, min, max, label, ticks, style);
  if (style.draw_panel && !foot.empty()) {
    foot = padded(foot, style.padding);
    fillRect(image, foot, style.panel);
  }
  colourBarLayout(&image, font, bar, map, min, max, label, ticks, style);
  return foot;
}

Rect drawFrameText(Image& image, const Font& font, const std::vector<std::string>& lines,
                   Corner corner, const TextPanelStyle& st) {
  if (lines.empty()) return {};
  const int max_text_w = std::max(1, image.width - 2 * st.margin - 2 * st.padding);
  std::vector<std::string> text;
  int w = 0, h = 0;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const int px = i == 0 ? st.title_px : st.body_px;
    text.push_back(elideText(font, lines[i], px, max_text_w));
    w = std::max(w, font.width(text.back(), px));
    h += font.ascent(px) + font.descent(px) + (i + 1 < lines.size() ? st.line_gap : 0);
  }
  Rect panel{0, 0, w + 2 * st.padding, h + 2 * st.padding};
  const bool left = corner == Corner::TopLeft || corner == Corner::BottomLeft;
  const bool top = corner == Corner::TopLeft || corner == Corner::TopRight;
  panel.x = left ? st.margin : image.width - st.margin - panel.w;
  panel.y = top ? st.margin : image.height - st.margin - panel.h;
  fillRect(image, panel, st.panel);
  int cursor = panel.y + st.padding;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const int px = i == 0 ? st.title_px : st.body_px;
    font.draw(image, panel.x + st.padding, cursor + font.ascent(px), text[i], px, st.text);
    cursor += font.ascent(px) + font.descent(px) + st.line_gap;
  }
  return panel;
}

std::vector<std::string> frameTextLines(const FrameTextInfo& info) {
  std::vector<std::string> lines;
  if (!info.title.empty()) lines.push_back(info.title);
  if (info.time) lines.push_back(trueMinus(format("t = %.4f s", *info.time)));
  std::string drive;
  if (info.frequency) drive = format("f = %g Hz", *info.frequency);
  if (info.alpha_deg)
    drive += (drive.empty() ? "" : "   ") + trueMinus(format("\u03b1 = %g\u00b0", *info.alpha_deg));
  if (!drive.empty()) lines.push_back(drive);
  if (info.frame) {
    std::string f = "frame " + std::to_string(*info.frame);
    if (info.frame_count) f += " / " + std::to_string(*info.frame_count);
    lines.push_back(f);
  }
  std::string omega;
  if (info.omega_t) omega = trueMinus(format("\u03c9\u209c = %.3g rad/s", *info.omega_t));
  if (info.omega_r)
    omega += (omega.empty() ? "" : "   ") + trueMinus(format("\u03c9\u1d63 = %.3g rad/s", *info.omega_r));
  if (!omega.empty()) lines.push_back(omega);
  for (const auto& e : info.extra) lines.push_back(e);
  return lines;
}

}  // namespace panflow::render

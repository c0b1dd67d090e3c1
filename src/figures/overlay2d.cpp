// 2D drawing primitives, colour bars and text panels on canvases (see overlay2d.hpp).
#include "panflow/figures/overlay2d.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "panflow/analysis/colour_maps.hpp"

namespace panflow::figures {

void fillDisc(Canvas& canvas, double cx, double cy, double r, Rgba colour) {
  if (!(r > 0) || !std::isfinite(cx) || !std::isfinite(cy) || !std::isfinite(r)) return;
  cairo_t* cr = canvas.cairo();
  cairo_new_path(cr);
  cairo_arc(cr, cx, cy, r, 0, 2 * 3.14159265358979323846);
  setColour(cr, colour);
  cairo_fill(cr);
}

void fillRect(Canvas& canvas, const Rect& r, Rgba c) {
  if (r.empty()) return;
  cairo_t* cr = canvas.cairo();
  // Clamp huge rects to the canvas (Cairo's fixed point has a limited range).
  const double x0 = std::max(-2.0, double(r.x) - 0.5), y0 = std::max(-2.0, double(r.y) - 0.5);
  const double x1 = std::min(canvas.width() + 2.0, double(r.x) + r.w - 0.5);
  const double y1 = std::min(canvas.height() + 2.0, double(r.y) + r.h - 0.5);
  if (!(x1 > x0) || !(y1 > y0)) return;
  cairo_new_path(cr);
  cairo_rectangle(cr, x0, y0, x1 - x0, y1 - y0);
  setColour(cr, c);
  cairo_fill(cr);
}

void strokeRect(Canvas& canvas, const Rect& r, int width, Rgba c) {
  if (r.empty() || width <= 0) return;
  width = std::min({width, (r.w + 1) / 2, (r.h + 1) / 2});
  cairo_t* cr = canvas.cairo();
  cairo_new_path(cr);
  // A frame as one even-odd shape: no double ink at the corners.
  cairo_rectangle(cr, r.x - 0.5, r.y - 0.5, r.w, r.h);
  cairo_rectangle(cr, r.x - 0.5 + width, r.y - 0.5 + width, r.w - 2.0 * width, r.h - 2.0 * width);
  cairo_save(cr);
  cairo_set_fill_rule(cr, CAIRO_FILL_RULE_EVEN_ODD);
  setColour(cr, c);
  cairo_fill(cr);
  cairo_restore(cr);
}

void drawLine(Canvas& canvas, double x0, double y0, double x1, double y1, double width, Rgba c) {
  if (!(width > 0) || !std::isfinite(x0) || !std::isfinite(y0) || !std::isfinite(x1) ||
      !std::isfinite(y1) || !std::isfinite(width))
    return;
  // Keep the coordinates within Cairo's fixed-point range: clip the segment
  // to a box around the canvas first.
  const double lo_x = -width - 4, hi_x = canvas.width() + width + 4;
  const double lo_y = -width - 4, hi_y = canvas.height() + width + 4;
  double t0 = 0, t1 = 1;
  const double dx = x1 - x0, dy = y1 - y0;
  auto clipEdge = [&](double p, double q) {
    if (p == 0) return q >= 0;
    const double t = q / p;
    if (p < 0) {
      if (t > t1) return false;
      t0 = std::max(t0, t);
    } else {
      if (t < t0) return false;
      t1 = std::min(t1, t);
    }
    return true;
  };
  if (!clipEdge(-dx, x0 - lo_x) || !clipEdge(dx, hi_x - x0) || !clipEdge(-dy, y0 - lo_y) ||
      !clipEdge(dy, hi_y - y0))
    return;
  cairo_t* cr = canvas.cairo();
  cairo_save(cr);
  cairo_new_path(cr);
  cairo_move_to(cr, x0 + t0 * dx, y0 + t0 * dy);
  cairo_line_to(cr, x0 + t1 * dx, y0 + t1 * dy);
  cairo_set_line_width(cr, width);
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
  setColour(cr, c);
  cairo_stroke(cr);
  cairo_restore(cr);
}

void drawCurvedArrow(Canvas& canvas, const std::vector<double>& xs, const std::vector<double>& ys,
                     double width, double head_length, double head_width, Rgba colour) {
  const std::size_t n = std::min(xs.size(), ys.size());
  if (n < 2 || !(width > 0) || !(head_length > 0)) return;
  for (std::size_t k = 0; k < n; ++k)
    if (!std::isfinite(xs[k]) || !std::isfinite(ys[k])) return;
  // Walk back from the tip to where the head's base lies on the path.
  const double tx = xs[n - 1], ty = ys[n - 1];
  std::size_t base = n - 1;
  double bx = tx, by = ty;
  for (std::size_t k = n - 1; k-- > 0;) {
    if (std::hypot(xs[k] - tx, ys[k] - ty) >= head_length) {
      // Interpolate between k and k + 1 to exactly head_length from the tip.
      const double d0 = std::hypot(xs[k] - tx, ys[k] - ty);
      const double d1 = std::hypot(xs[k + 1] - tx, ys[k + 1] - ty);
      const double f = d0 > d1 ? (d0 - head_length) / (d0 - d1) : 0.0;
      bx = xs[k] + f * (xs[k + 1] - xs[k]), by = ys[k] + f * (ys[k + 1] - ys[k]);
      base = k;
      break;
    }
  }
  if (base == n - 1) return;  // shorter than the head
  cairo_t* cr = canvas.cairo();
  cairo_save(cr);
  setColour(cr, colour);
  cairo_new_path(cr);
  cairo_move_to(cr, xs[0], ys[0]);
  for (std::size_t k = 1; k <= base; ++k) cairo_line_to(cr, xs[k], ys[k]);
  cairo_line_to(cr, bx, by);
  cairo_set_line_width(cr, width);
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  cairo_stroke(cr);
  const double dx = tx - bx, dy = ty - by, len = std::hypot(dx, dy);
  const double nx = -dy / len * 0.5 * head_width, ny = dx / len * 0.5 * head_width;
  cairo_new_path(cr);
  cairo_move_to(cr, tx, ty);
  cairo_line_to(cr, bx + nx, by + ny);
  cairo_line_to(cr, bx - nx, by - ny);
  cairo_close_path(cr);
  cairo_fill(cr);
  cairo_restore(cr);
}

void drawImage(Canvas& canvas, const Image& source, const Rect& dest) {
  if (source.width < 1 || source.height < 1 || dest.empty()) return;
  const Canvas picture(source);
  cairo_surface_t* surface = cairo_get_target(picture.cairo());
  cairo_t* cr = canvas.cairo();
  cairo_save(cr);
  cairo_translate(cr, dest.x - 0.5, dest.y - 0.5);
  cairo_scale(cr, double(dest.w) / source.width, double(dest.h) / source.height);
  cairo_set_source_surface(cr, surface, 0, 0);
  cairo_pattern_set_filter(cairo_get_source(cr), CAIRO_FILTER_GOOD);
  cairo_pattern_set_extend(cairo_get_source(cr), CAIRO_EXTEND_PAD);
  cairo_rectangle(cr, 0, 0, source.width, source.height);
  cairo_fill(cr);
  cairo_restore(cr);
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
  for (long long k = k0; k <= k1 && ticks.size() < 1000; ++k)
    ticks.push_back(k == 0 ? 0.0 : k * step);
  return ticks;
}

namespace {

// Replaces an ASCII hyphen-minus used as a sign by U+2212 MINUS SIGN.
std::string trueMinus(std::string s) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const bool sign = s[i] == '-' && (i == 0 || s[i - 1] == 'e' || s[i - 1] == ' ');
    if (sign)
      out += "\u2212";
    else
      out += s[i];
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
Rect colourBarLayout(Canvas* canvas, const Font& font, const Rect& bar, const std::string& map,
                     double min, double max, const std::string& label, int ticks,
                     const ColourBarStyle& st) {
  if (bar.empty()) return {};
  const bool vertical = bar.h >= bar.w;
  const int px = st.font_px;
  const int length = vertical ? bar.h : bar.w;
  Rect foot{bar.x - 1, bar.y - 1, bar.w + 2, bar.h + 2};  // with the outline

  if (canvas) {
    // One stripe per pixel, each reaching a little under the next one (which
    // covers it): no seams between stripes in SVG or PDF viewers.
    cairo_t* cr = canvas->cairo();
    for (int k = 0; k < length; ++k) {
      const Rgba c = analysis::colourMap(map, length > 1 ? double(k) / (length - 1) : 0.0);
      const double over = k + 1 < length ? 0.6 : 0.0;
      cairo_new_path(cr);
      if (vertical)
        cairo_rectangle(cr, bar.x - 0.5, bar.bottom() - 1.5 - k - over, bar.w, 1 + over);
      else
        cairo_rectangle(cr, bar.x + k - 0.5, bar.y - 0.5, 1 + over, bar.h);
      setColour(cr, c);
      cairo_fill(cr);
    }
    // Outline just outside the gradient, so the gradient's pixels stay exact.
    strokeRect(*canvas, {bar.x - 1, bar.y - 1, bar.w + 2, bar.h + 2}, 1, st.outline);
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
    if (canvas) {
      fillRect(*canvas, tick, st.outline);
      font.draw(*canvas, tx, baseline, m.text, px, st.text);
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
      if (canvas) {
        // Reading upwards: the pen starts at the bottom of the run, the
        // ink's left edge at y0 + tw.
        font.drawUp(*canvas, x0 - lb.top, y0 + tw + lb.left, label, px, st.text);
      }
    }
    return foot;
  }

  // Label above the bar.
  if (!label.empty()) {
    const TextBounds lb = font.bounds(label, px);
    const int baseline = bar.y - 1 - 6 - font.descent(px) / 2;
    if (!lb.empty())
      foot =
          unite(foot, {bar.x + lb.left, baseline + lb.top, lb.right - lb.left, lb.bottom - lb.top});
    if (canvas) font.draw(*canvas, bar.x, baseline, label, px, st.text);
  }
  return foot;
}

Rect padded(const Rect& r, int p) {
  return {r.x - p, r.y - p, r.w + 2 * p, r.h + 2 * p};
}

}  // namespace

Rect colourBarFootprint(const Font& font, const Rect& bar, double min, double max,
                        const std::string& label, int ticks, const ColourBarStyle& style) {
  const Rect foot = colourBarLayout(nullptr, font, bar, "viridis", min, max, label, ticks, style);
  return style.draw_panel && !foot.empty() ? padded(foot, style.padding) : foot;
}

Rect drawColourBar(Canvas& canvas, const Font& font, const Rect& bar, const std::string& map,
                   double min, double max, const std::string& label, int ticks,
                   const ColourBarStyle& style) {
  analysis::colourMap(map, 0);  // InputError for an unknown map, before drawing anything
  Rect foot = colourBarLayout(nullptr, font, bar, map, min, max, label, ticks, style);
  if (style.draw_panel && !foot.empty()) {
    foot = padded(foot, style.padding);
    fillRect(canvas, foot, style.panel);
  }
  colourBarLayout(&canvas, font, bar, map, min, max, label, ticks, style);
  return foot;
}

namespace {

// The swatch legend's rows: heading lines first, then entries (each entry
// may wrap too). Positions relative to the panel's top-left corner.
struct SwatchLegendLayout {
  struct Line {
    std::string text;
    int x, baseline;
  };
  std::vector<Line> lines;
  std::vector<Rect> swatches;
  Rect panel;
};

SwatchLegendLayout swatchLegendLayout(const Font& font, const std::string& heading,
                                      const std::vector<SwatchLegendEntry>& entries,
                                      const SwatchLegendStyle& st) {
  SwatchLegendLayout out;
  const int px = st.font_px, asc = font.ascent(px), desc = font.descent(px);
  const int row_h = std::max(asc + desc, st.swatch_px) + st.row_gap;
  const int text_x = st.swatch_px + 6;
  const int wrap = st.max_width > 0 ? std::max(1, st.max_width - 2 * st.padding) : 1 << 28;
  int y = st.padding, w = 0;
  for (const std::string& l : wrapText(font, heading, px, wrap)) {
    out.lines.push_back({l, st.padding, y + asc});
    w = std::max(w, font.width(l, px));
    y += asc + desc + st.row_gap;
  }
  for (const SwatchLegendEntry& e : entries) {
    const std::vector<std::string> parts = wrapText(font, e.text, px, std::max(1, wrap - text_x));
    const int centre = y + row_h / 2;
    out.swatches.push_back({st.padding, centre - st.swatch_px / 2, st.swatch_px, st.swatch_px});
    int baseline = centre + (asc - desc) / 2;
    for (const std::string& l : parts) {
      out.lines.push_back({l, st.padding + text_x, baseline});
      w = std::max(w, text_x + font.width(l, px));
      baseline += asc + desc;
    }
    y += row_h + std::max<int>(0, static_cast<int>(parts.size()) - 1) * (asc + desc);
  }
  out.panel = {0, 0, w + 2 * st.padding, y - st.row_gap + st.padding};
  return out;
}

}  // namespace

Rect swatchLegendFootprint(const Font& font, const std::string& heading,
                           const std::vector<SwatchLegendEntry>& entries,
                           const SwatchLegendStyle& style) {
  return swatchLegendLayout(font, heading, entries, style).panel;
}

Rect swatchLegendSwatch(const Font& font, const std::string& heading,
                        const std::vector<SwatchLegendEntry>& entries, std::size_t k,
                        const SwatchLegendStyle& style) {
  const SwatchLegendLayout l = swatchLegendLayout(font, heading, entries, style);
  return k < l.swatches.size() ? l.swatches[k] : Rect{};
}

Rect drawSwatchLegend(Canvas& canvas, const Font& font, int x, int y, const std::string& heading,
                      const std::vector<SwatchLegendEntry>& entries, const SwatchLegendStyle& st) {
  const SwatchLegendLayout l = swatchLegendLayout(font, heading, entries, st);
  const Rect panel{x, y, l.panel.w, l.panel.h};
  fillRect(canvas, panel, st.panel);
  for (std::size_t k = 0; k < l.swatches.size(); ++k) {
    const Rect& s = l.swatches[k];
    const Rect at{x + s.x, y + s.y, s.w, s.h};
    fillRect(canvas, at, entries[k].colour);
    strokeRect(canvas, {at.x - 1, at.y - 1, at.w + 2, at.h + 2}, 1, st.swatch_outline);
  }
  for (const auto& line : l.lines)
    font.draw(canvas, x + line.x, y + line.baseline, line.text, st.font_px, st.text);
  return panel;
}

namespace {

// The text panel's wrapped lines (each with its size) and its size, text
// wrapped to max_text_w pixels.
struct FrameTextLayout {
  std::vector<std::string> text;
  std::vector<int> sizes;
  int w = 0, h = 0;  // the panel, padding included
};

FrameTextLayout frameTextLayout(const Font& font, const std::vector<std::string>& lines,
                                int max_text_w, const TextPanelStyle& st) {
  FrameTextLayout l;
  max_text_w = std::max(1, max_text_w);
  // Lines too wide wrap (the title keeps its size on each of its lines).
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const int px = i == 0 ? st.title_px : st.body_px;
    for (const std::string& t : wrapText(font, lines[i], px, max_text_w))
      l.text.push_back(t), l.sizes.push_back(px);
  }
  if (l.text.empty()) return l;
  int w = 0, h = 0;
  for (std::size_t i = 0; i < l.text.size(); ++i) {
    w = std::max(w, font.width(l.text[i], l.sizes[i]));
    h += font.ascent(l.sizes[i]) + font.descent(l.sizes[i]) +
         (i + 1 < l.text.size() ? st.line_gap : 0);
  }
  l.w = w + 2 * st.padding, l.h = h + 2 * st.padding;
  return l;
}

void drawFrameTextLayout(Canvas& canvas, const Font& font, const FrameTextLayout& l,
                         const Rect& panel, const TextPanelStyle& st) {
  fillRect(canvas, panel, st.panel);
  int cursor = panel.y + st.padding;
  for (std::size_t i = 0; i < l.text.size(); ++i) {
    const int px = l.sizes[i];
    if (cursor + font.ascent(px) + font.descent(px) > panel.bottom() - st.padding + 1) break;
    font.draw(canvas, panel.x + st.padding, cursor + font.ascent(px), l.text[i], px, st.text);
    cursor += font.ascent(px) + font.descent(px) + st.line_gap;
  }
}

}  // namespace

Rect drawFrameText(Canvas& canvas, const Font& font, const std::vector<std::string>& lines,
                   Corner corner, const TextPanelStyle& st) {
  const FrameTextLayout l =
      frameTextLayout(font, lines, canvas.width() - 2 * st.margin - 2 * st.padding, st);
  if (l.text.empty()) return {};
  Rect panel{0, 0, l.w, l.h};
  const bool left = corner == Corner::TopLeft || corner == Corner::BottomLeft;
  const bool top = corner == Corner::TopLeft || corner == Corner::TopRight;
  panel.x = left ? st.margin : canvas.width() - st.margin - panel.w;
  panel.y = top ? st.margin : canvas.height() - st.margin - panel.h;
  drawFrameTextLayout(canvas, font, l, panel, st);
  return panel;
}

Rect frameTextSize(const Font& font, const std::vector<std::string>& lines, int max_width,
                   const TextPanelStyle& st) {
  const FrameTextLayout l = frameTextLayout(font, lines, max_width - 2 * st.padding, st);
  return l.text.empty() ? Rect{} : Rect{0, 0, l.w, l.h};
}

void drawFrameTextIn(Canvas& canvas, const Font& font, const std::vector<std::string>& lines,
                     const Rect& panel, const TextPanelStyle& st) {
  if (panel.empty()) return;
  const FrameTextLayout l = frameTextLayout(font, lines, panel.w - 2 * st.padding, st);
  if (!l.text.empty()) drawFrameTextLayout(canvas, font, l, panel, st);
}

std::vector<std::string> frameTextLines(const FrameTextInfo& info) {
  std::vector<std::string> lines;
  // Compact: the parts of the time, drive and frame lines on one line, the
  // circulation and the extra lines on the next.
  auto add = [&](std::string& to, const std::string& part) {
    if (part.empty()) return;
    if (!info.compact) {
      lines.push_back(part);
      return;
    }
    to += (to.empty() ? "" : "   ") + part;
  };
  std::string numbers, measures;
  if (!info.title.empty()) lines.push_back(info.title);
  if (info.time) add(numbers, trueMinus(format("t_drive = %.4f s", *info.time)));
  std::string drive;
  if (info.frequency) drive = format("f = %g Hz", *info.frequency);
  if (info.alpha_deg)
    drive += (drive.empty() ? "" : "   ") + trueMinus(format("\u03b1 = %g\u00b0", *info.alpha_deg));
  add(numbers, drive);
  if (info.frame) {
    std::string f = "frame " + std::to_string(*info.frame);
    if (info.frame_count) f += " / " + std::to_string(*info.frame_count);
    add(numbers, f);
  }
  std::string omega;
  if (info.omega_t) omega = trueMinus(format("\u03c9\u209c = %.3g rad/s", *info.omega_t));
  if (info.omega_r)
    omega += (omega.empty() ? "" : "   ") +
             trueMinus(format("\u03c9\u1d63 = %.3g rad/s", *info.omega_r));
  add(measures, omega);
  for (const auto& e : info.extra) add(measures, e);
  for (std::string* l : {&numbers, &measures})
    if (!l->empty()) lines.push_back(*l);
  return lines;
}

}  // namespace panflow::figures

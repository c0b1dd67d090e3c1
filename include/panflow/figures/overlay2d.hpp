// 2D drawing on a Canvas (Cairo): antialiased lines, discs, (translucent)
// rectangles, a colour bar with nice tick labels, and the title/time text
// block. Everything is clipped at the canvas edges.
//
// Coordinates as in canvas.hpp: pixel (i, j) is centred at (i, j), so
// drawLine(c, 10, 5, 50, 5, 1, colour) covers exactly row 5.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "panflow/core/image.hpp"
#include "panflow/figures/canvas.hpp"
#include "panflow/figures/text.hpp"

namespace panflow::figures {

// Antialiased disc of radius r [px] about (cx, cy), blended over the canvas.
void fillDisc(Canvas& canvas, double cx, double cy, double r, Rgba colour);
// Fills the pixels of r with c blended over the canvas.
void fillRect(Canvas& canvas, const Rect& r, Rgba c);
// A frame `width` pixels wide just inside r.
void strokeRect(Canvas& canvas, const Rect& r, int width, Rgba c);
// Antialiased line of the given width (round caps); non-finite ends or
// width draw nothing.
void drawLine(Canvas& canvas, double x0, double y0, double x1, double y1, double width, Rgba c);

// A curved arrow along the polyline (xs[k], ys[k]) (pixels, tail first): a
// round-capped line `width` px wide, the last head_length px of it replaced
// by a filled head head_width px wide whose tip is the last point, pointing
// along the path's direction there. Fewer than two points, or a path shorter
// than the head, draw nothing.
void drawCurvedArrow(Canvas& canvas, const std::vector<double>& xs, const std::vector<double>& ys,
                     double width, double head_length, double head_width, Rgba colour);

// `source` scaled to fill `dest` (smoothly filtered, alpha blended).
void drawImage(Canvas& canvas, const Image& source, const Rect& dest);

// About `target` "nice" tick values (1, 2 or 5 times a power of ten apart)
// inside [min, max], ascending; includes 0 when 0 is inside. Empty if
// min >= max or either is not finite.
std::vector<double> niceTicks(double min, double max, int target);
// The step niceTicks uses (0 if none).
double niceStep(double min, double max, int target);
// A tick label: as many decimals as the step needs ("0.005", "1.5", "20"),
// a true minus sign (U+2212), never "-0"; printf %.3g ("2e−05") when the step
// is below 1e-4 or the value reaches 1e6.
std::string formatTick(double value, double step);

struct ColourBarStyle {
  int font_px = 15;
  Rgba text = {255, 255, 255, 255};
  Rgba outline = {255, 255, 255, 255};  // 1 px frame just outside the gradient
  Rgba panel = {0, 0, 0, 150};          // translucent backdrop behind it all
  bool draw_panel = true;
  int padding = 8;      // panel padding around the footprint
  int tick_length = 5;  // outside the gradient
  // Vertical bars: the label runs along the bar, right of the tick labels,
  // reading upwards; false puts it above the bar as for horizontal bars.
  bool label_along_bar = true;
};

// The colour bar's gradient fills `bar` exactly (vertical when bar.h >= bar.w,
// min at the bottom; horizontal otherwise, min at the left): the pixel at
// offset k along it has analysis::colourMap(map, k / (length - 1)). Ticks
// (niceTicks(min, max, ticks)) and their labels go to the right (vertical) or
// below (horizontal); the label along the bar right of the tick labels
// (vertical, see label_along_bar) or above the bar. Returns the rect of
// everything drawn (panel included). InputError for an unknown map.
Rect drawColourBar(Canvas& canvas, const Font& font, const Rect& bar, const std::string& map,
                   double min, double max, const std::string& label, int ticks = 5,
                   const ColourBarStyle& style = {});
// What drawColourBar would cover, without drawing (to place it).
Rect colourBarFootprint(const Font& font, const Rect& bar, double min, double max,
                        const std::string& label, int ticks = 5, const ColourBarStyle& style = {});

// A legend of categorical colours (tracer bands): a heading (wrapped at
// max_width), then one row per entry, a square swatch of its colour and its
// text, first entry on top; on a translucent panel.
struct SwatchLegendEntry {
  Rgba colour;
  std::string text;
};
struct SwatchLegendStyle {
  int font_px = 15;
  Rgba text = {255, 255, 255, 255};
  Rgba panel = {0, 0, 0, 150};
  Rgba swatch_outline = {255, 255, 255, 255};
  int padding = 8;
  int swatch_px = 14;
  int row_gap = 4;
  int max_width = 0;  // text wraps beyond this many pixels; 0: never
};
// Draws it with the panel's top-left corner at (x, y); returns the panel.
Rect drawSwatchLegend(Canvas& canvas, const Font& font, int x, int y, const std::string& heading,
                      const std::vector<SwatchLegendEntry>& entries,
                      const SwatchLegendStyle& style = {});
// The panel's size (at x = y = 0) without drawing; the swatch of entry k
// is swatchRect(..., k) (for tests and placement).
Rect swatchLegendFootprint(const Font& font, const std::string& heading,
                           const std::vector<SwatchLegendEntry>& entries,
                           const SwatchLegendStyle& style = {});
Rect swatchLegendSwatch(const Font& font, const std::string& heading,
                        const std::vector<SwatchLegendEntry>& entries, std::size_t k,
                        const SwatchLegendStyle& style = {});

enum class Corner { TopLeft, TopRight, BottomLeft, BottomRight };

struct TextPanelStyle {
  int title_px = 22;  // first line
  int body_px = 16;   // the others
  Rgba text = {255, 255, 255, 255};
  Rgba panel = {0, 0, 0, 160};
  int margin = 12;   // panel to image edge
  int padding = 10;  // text to panel edge
  int line_gap = 3;  // extra pixels between lines
};

// A title block: lines[0] in title size, the rest in body size, left-aligned
// in a translucent panel at `corner`. Lines too wide for the canvas wrap at
// spaces. Returns the panel rect (empty if no lines).
Rect drawFrameText(Canvas& canvas, const Font& font, const std::vector<std::string>& lines,
                   Corner corner = Corner::TopLeft, const TextPanelStyle& style = {});
// The panel drawFrameText would draw with the panel at most max_width
// pixels wide (its text wrapped to fit): {0, 0, w, h}; empty if no lines.
Rect frameTextSize(const Font& font, const std::vector<std::string>& lines, int max_width,
                   const TextPanelStyle& style = {});
// Fills `panel` and writes the lines in it as drawFrameText does, wrapped to
// its width; lines that would reach below it are left out (size the panel
// with frameTextSize).
void drawFrameTextIn(Canvas& canvas, const Font& font, const std::vector<std::string>& lines,
                     const Rect& panel, const TextPanelStyle& style = {});

// What the title block says for one frame; missing values are left out.
struct FrameTextInfo {
  std::string title;
  std::optional<double> time;       // drive time (docs/model.md M1) [s]
  std::optional<double> frequency;  // f [Hz]
  std::optional<double> alpha_deg;  // phase shift alpha [deg]
  std::optional<long> frame;        // frame number
  std::optional<long> frame_count;  // "frame 12 / 300"
  std::optional<double> omega_t;    // tangential circulation [rad/s]
  std::optional<double> omega_r;    // radial circulation [rad/s]
  std::vector<std::string> extra;   // further lines, as given
  // Three lines at most: the title, then time, drive and frame on one line,
  // then the circulation and the extra lines on one.
  bool compact = false;
};
// The lines for drawFrameText: title, "t_drive = 1.2345 s", "f = 25.5 Hz   α = 144°",
// "frame 12 / 300", "ωₜ = 0.123 rad/s   ωᵣ = −0.045 rad/s" (U+209C, U+1D63:
// DejaVu Sans has these subscripts), extra...
std::vector<std::string> frameTextLines(const FrameTextInfo& info);

}  // namespace panflow::figures

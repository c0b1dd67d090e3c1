// 2D overlays drawn on the CPU onto a rendered Image: antialiased lines,
// (translucent) rectangles, a colour bar with nice tick labels, and the
// title/time text block. Everything is clipped at the image edges.
//
// Coordinates are pixels, x to the right, y down, row 0 at the top; for lines,
// pixel (i, j) is centred at (i, j), so drawLine(img, 10, 5, 50, 5, 1, c)
// covers exactly row 5.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "panflow/core/image.hpp"
#include "panflow/render/text.hpp"

namespace panflow::render {

struct Rect {
  int x = 0, y = 0, w = 0, h = 0;  // top-left corner and size
  int right() const { return x + w; }   // exclusive
  int bottom() const { return y + h; }  // exclusive
  bool empty() const { return w <= 0 || h <= 0; }
  bool operator==(const Rect&) const = default;
};
// Smallest rect containing both (an empty one is ignored).
Rect unite(const Rect& a, const Rect& b);

// Source-over blend of c onto pixel (x, y) with extra coverage in [0, 1]
// (c.a scales it too); does nothing outside the image.
void blendPixel(Image& image, int x, int y, Rgba c, double coverage = 1.0);
// Antialiased disc of radius r [px] about (cx, cy) (pixel centres at
// integers), blended over the image; coverage from the distance to the edge.
void fillDisc(Image& image, double cx, double cy, double r, Rgba colour);
// Fills r with c blended over the image (c.a = 255: plain fill).
void fillRect(Image& image, const Rect& r, Rgba c);
// A frame `width` pixels wide just inside r.
void strokeRect(Image& image, const Rect& r, int width, Rgba c);
// Antialiased line of the given width (round caps); coverage per pixel from
// its centre's distance to the segment (a box filter), so a line of width w
// deposits about w pixels of ink per unit length.
void drawLine(Image& image, double x0, double y0, double x1, double y1, double width, Rgba c);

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
// offset k along it has colourMap(map, k / (length - 1)). Ticks
// (niceTicks(min, max, ticks)) and their labels go to the right (vertical) or
// below (horizontal); the label along the bar right of the tick labels
// (vertical, see label_along_bar) or above the bar. Returns the rect of
// everything drawn (panel included). InputError for an unknown map.
Rect drawColourBar(Image& image, const Font& font, const Rect& bar, const std::string& map,
                   double min, double max, const std::string& label, int ticks = 5,
                   const ColourBarStyle& style = {});
// What drawColourBar would cover, without drawing (to place it).
Rect colourBarFootprint(const Font& font, const Rect& bar, double min, double max,
                        const std::string& label, int ticks = 5, const ColourBarStyle& style = {});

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
// in a translucent panel at `corner`. Lines too wide for the image are cut
// with an ellipsis. Returns the panel rect (empty if no lines).
Rect drawFrameText(Image& image, const Font& font, const std::vector<std::string>& lines,
                   Corner corner = Corner::TopLeft, const TextPanelStyle& style = {});

// What the title block says for one frame; missing values are left out.
struct FrameTextInfo {
  std::string title;
  std::optional<double> time;         // [s]
  std::optional<double> frequency;    // f [Hz]
  std::optional<double> alpha_deg;    // phase shift alpha [deg]
  std::optional<long> frame;          // frame number
  std::optional<long> frame_count;    // "frame 12 / 300"
  std::optional<double> omega_t;      // tangential circulation [rad/s]
  std::optional<double> omega_r;      // radial circulation [rad/s]
  std::vector<std::string> extra;     // further lines, as given
};
// The lines for drawFrameText: title, "t = 1.2345 s", "f = 25.5 Hz   α = 144°",
// "frame 12 / 300", "ωₜ = 0.123 rad/s   ωᵣ = −0.045 rad/s" (U+209C, U+1D63:
// DejaVu Sans has these subscripts), extra...
std::vector<std::string> frameTextLines(const FrameTextInfo& info);

}  // namespace panflow::render

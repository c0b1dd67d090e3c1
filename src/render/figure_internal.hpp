// Helpers shared by the CPU figures (figure.cpp, plot.cpp, sweep_figures.cpp):
// number formatting, clipping, rotated text, filled shapes, and the pieces of
// the axes layout (title block, tick-label rows and columns, the frame with
// its ticks and labels). Not installed: an implementation detail of
// panflow_render. Pixels as in overlay2d.hpp: pixel (i, j) is centred at (i, j).
#pragma once

#include <algorithm>
#include <cstddef>
#include <string>
#include <vector>

#include "panflow/core/image.hpp"
#include "panflow/render/figure.hpp"
#include "panflow/render/overlay2d.hpp"
#include "panflow/render/text.hpp"

namespace panflow::render::detail {

inline constexpr int kBarWidth = 26;
inline constexpr int kBarGap = 26;       // frame to colour bar
inline constexpr int kTitleGap = 16;     // subtitle (or title) to the frame
inline constexpr int kLineGap = 6;       // title to subtitle
inline constexpr int kTickLabelGap = 5;  // tick to its label
inline constexpr int kLabelGap = 10;     // tick labels to the axis label

// printf of one double.
std::string format(const char* fmt, double v);
// Replaces an ASCII hyphen-minus used as a sign by U+2212 MINUS SIGN.
std::string trueMinus(const std::string& s);
inline double clamp01(double v) {
  return std::clamp(v, 0.0, 1.0);
}

// Restores every pixel outside `keep` on destruction: what is drawn while it
// lives is clipped to `keep`. (It copies the image: use it per layer, not per
// primitive.)
class ClipTo {
 public:
  ClipTo(Image& image, const Rect& keep) : image_(image), saved_(image), keep_(keep) {}
  ~ClipTo() {
    for (int y = 0; y < image_.height; ++y) {
      const bool row_in = y >= keep_.y && y < keep_.bottom();
      for (int x = 0; x < image_.width; ++x) {
        if (row_in && x >= keep_.x && x < keep_.right()) continue;
        const std::size_t k = (std::size_t(y) * image_.width + x) * 4;
        std::copy_n(&saved_.pixels[k], 4, &image_.pixels[k]);
      }
    }
  }
  ClipTo(const ClipTo&) = delete;
  ClipTo& operator=(const ClipTo&) = delete;

 private:
  Image& image_;
  Image saved_;
  Rect keep_;
};

// Text rotated 90 degrees counter-clockwise (reading upwards): its ink box
// has its left edge at x and is centred vertically on y_centre. Returns the
// rect covered (image nullptr: only measures).
Rect drawTextUp(Image* image, const Font& font, int x, int y_centre, const std::string& text,
                int px, Rgba colour);
// Filled triangle, antialiased by the distance of each pixel centre to the
// nearest edge.
void fillTriangle(Image& image, double ax, double ay, double bx, double by, double cx, double cy,
                  Rgba colour);
// Antialiased disc of radius r [px] about (cx, cy).
void fillDisc(Image& image, double cx, double cy, double r, Rgba colour);
// Antialiased ring of radius r [px] about (cx, cy), width_px wide.
void strokeRing(Image& image, double cx, double cy, double r, double width_px, Rgba colour);

// ---------------------------------------------------------------- layout pieces

// The colour-bar look of the figures (dark outline and text, no panel).
ColourBarStyle barStyle(const FigureStyle& style);
// The tick count asked of niceStep for an axis `pixels` long.
int tickTarget(int pixels, const FigureStyle& style);
// The multiples of step inside [min, max] (empty if step <= 0 or min >= max).
std::vector<double> ticksWithStep(double min, double max, double step);
// The widest formatTick(v, step) of the ticks.
int maxLabelWidth(const Font& font, const std::vector<double>& ticks, double step, int px);

// Image top to the top of the frame: margin, title, subtitle, gap and frame.
int titleBlockHeight(const Font& font, const FigureStyle& style, const std::string& title,
                     const std::string& subtitle);
// Plot bottom to the bottom of the x label row (or legend row), margin not
// included: frame, ticks, [tick labels], [x label / legend row].
int xAxisBlockHeight(const Font& font, const FigureStyle& style, bool tick_labels, bool label_row,
                     bool legend);
// Plot left edge to the left of the y label, margin not included: frame,
// ticks, the widest tick label, [the y label reading upwards].
int yAxisBlockWidth(const Font& font, const FigureStyle& style, int widest_tick_label,
                    const std::string& y_label);

// One major tick: its continuous pixel coordinate along the axis (column
// for x ticks, row for y ticks) and its label.
struct AxisTick {
  double pixel = 0;
  std::string label;
};

// Frame just outside `plot`, outward ticks (tick at lround(pixel)), their
// labels, the axis labels (y reading upwards) and the title and subtitle
// centred over the plot (cut with an ellipsis when too long). The layout
// these assume is the one of titleBlockHeight, xAxisBlockHeight and
// yAxisBlockWidth.
void drawFrameTicksAndLabels(Image& image, const Font& font, const FigureStyle& style,
                             const Rect& plot, const std::vector<AxisTick>& x_ticks,
                             const std::vector<AxisTick>& y_ticks, const std::string& x_label,
                             const std::string& y_label, const std::string& title,
                             const std::string& subtitle);

}  // namespace panflow::render::detail

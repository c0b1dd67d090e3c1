// Paper figures of the fields of model.md M5, drawn on the CPU (no GL) onto
// an Image: white background, dark text, a framed plot area with equal aspect
// ratio, nice ticks, axis labels, a title and subtitle line, and
//   - arrow fields (the bottom-layer velocity seen from above; the vertical
//     cross-section, whose arrows the paper draws at fixed length),
//   - filled scalar maps and labelled contour lines (the contact-zone
//     pressure), each with a colour bar,
//   - the contact-zone markers: pan rim, the projection of the pan normal n
//     and -n, the rising half of the bottom shaded, the pressure maximum.
//
// Coordinates. The fields are in metres (m/s for velocities); an Axes shows
// them in units of `unit` metres (sigma: the caller passes sigma), so a field
// coordinate x [m] is drawn at axis coordinate x / unit. Marker functions take
// axis units. Angles are radians, counter-clockwise from +x.
//
// Pixels as in overlay2d.hpp: pixel (i, j) is centred at (i, j), y down.
// Everything a data-drawing function draws is clipped to Axes::plot, except
// its colour bar and legend, which go to the places the layout reserved.
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "panflow/analysis/contours.hpp"
#include "panflow/analysis/fields.hpp"
#include "panflow/core/image.hpp"
#include "panflow/figures/canvas.hpp"
#include "panflow/figures/overlay2d.hpp"
#include "panflow/figures/text.hpp"

namespace panflow::figures {

// The font figures use unless an Axes names another: DejaVu Sans
// (defaultFontPath()), loaded once. panflow::Error if it is missing.
const Font& figureFont();

struct FigureStyle {
  Rgba background = {255, 255, 255, 255};
  Rgba text = {20, 20, 20, 255};  // title, labels, tick labels
  Rgba subtitle_text = {70, 70, 70, 255};
  Rgba frame = {20, 20, 20, 255};  // plot frame, ticks, colour-bar outline
  int title_px = 26;
  int subtitle_px = 18;
  int label_px = 21;          // axis labels, colour-bar label
  int tick_px = 17;           // tick labels
  int frame_px = 2;           // frame width, drawn just outside the plot rect
  int tick_length = 7;        // outward
  int margin = 18;            // canvas edge to the outermost text
  int tick_spacing_px = 130;  // about one major tick per this many pixels
};

// What the layout must leave room for besides the plot.
struct AxesLayoutOptions {
  std::string title, subtitle;
  std::string x_label = "x / \u03c3", y_label = "y / \u03c3";
  // A vertical colour bar right of the plot: its range and label decide the
  // width of the tick labels (nothing is reserved if !colour_bar).
  bool colour_bar = false;
  double colour_min = 0, colour_max = 1;
  std::string colour_label;
  // A legend row below the x axis (the scale arrow of length-by-magnitude
  // arrow fields); it shares the row of the x label, right-aligned.
  bool legend = false;
  FigureStyle style;
  const Font* font = nullptr;  // nullptr: figureFont(); must outlive the Axes
};

// Maps axis coordinates (x right, y up) onto the pixel rect `plot` with one
// scale for both directions (equal aspect ratio).
struct Axes {
  double x_min = 0, x_max = 1, y_min = 0, y_max = 1;  // data range [axis units]
  double unit = 1;   // metres per axis unit (sigma): field coordinates are divided by it
  Rect plot;         // pixels of the data range
  double scale = 1;  // pixels per axis unit
  std::string title, subtitle, x_label, y_label;
  Rect colour_bar;  // the gradient rect of the reserved colour bar (empty: none)
  double colour_min = 0, colour_max = 1;  // the range the layout reserved it for
  std::string colour_label;
  int legend_baseline = -1;  // baseline of the legend row (-1: none)
  FigureStyle style;
  const Font* font = nullptr;  // nullptr: figureFont()

  // Axes filling `area` of a canvas: the largest plot of equal aspect ratio
  // that leaves room for the title block, ticks, labels, colour bar and
  // legend, centred in what remains. panflow::Error unless x_min < x_max,
  // y_min < y_max, unit > 0 and the plot gets at least 16 px each way.
  static Axes layout(const Rect& area, double x_min, double x_max, double y_min, double y_max,
                     double unit, const AxesLayoutOptions& options = {});
  // The canvas height for `width` at which layout() fills the width exactly
  // (no bands left over above and below the plot).
  static int fittedHeight(int width, double x_min, double x_max, double y_min, double y_max,
                          const AxesLayoutOptions& options = {});

  const Font& textFont() const { return font ? *font : figureFont(); }
  // Axis coordinates to continuous pixel coordinates: x_min lies on the left
  // edge of the plot's first column (plot.x - 0.5), y_max on the top edge.
  double pixelX(double x) const { return plot.x - 0.5 + (x - x_min) * scale; }
  double pixelY(double y) const { return plot.bottom() - 0.5 - (y - y_min) * scale; }
  // Field coordinates [m] to pixels.
  double fieldPixelX(double x) const { return pixelX(x / unit); }
  double fieldPixelY(double y) const { return pixelY(y / unit); }
  double dataX(double px) const { return x_min + (px - plot.x + 0.5) / scale; }
  double dataY(double py) const { return y_min + (plot.bottom() - 0.5 - py) / scale; }
  // Major tick values: multiples of one nice step (niceStep for about one
  // tick per style.tick_spacing_px along the longer side, shared by both
  // axes since they have one scale; an axis it would give fewer than two
  // ticks gets its own step).
  std::vector<double> xTicks() const;
  std::vector<double> yTicks() const;
  double xTickStep() const;
  double yTickStep() const;
};

// Background fill of the whole canvas.
void clearFigure(Canvas& canvas, const FigureStyle& style = {});
// Frame (just outside axes.plot), outward ticks at xTicks()/yTicks() (tick
// mark of value v: column lround(pixelX(v)) below the frame, row
// lround(pixelY(v)) left of it), tick labels, axis labels (the y label reads
// upwards) and the title and subtitle centred over the plot (too long:
// wrapped, in the height the layout reserved). Draw it after the data.
void drawAxes(Canvas& canvas, const Axes& axes);

// A vertical colour bar in axes.colour_bar (figure style: dark outline and
// text, no panel). Nothing if the layout reserved none. Returns its footprint.
Rect drawFigureColourBar(Canvas& canvas, const Axes& axes, const std::string& map, double min,
                         double max, const std::string& label);

// ---------------------------------------------------------------- arrows

enum class ArrowLength {
  Magnitude,  // length proportional to |(u, v)|, with a scale arrow in the legend
  Fixed,      // every arrow the same length: direction only (the paper's cross-section)
};

struct ArrowStyle {
  ArrowLength length = ArrowLength::Magnitude;
  // Magnitude mode: pixels per unit of the field's value (e.g. per m/s).
  // 0: automatic, the 95th percentile of the drawn magnitudes gets
  // `typical_cells` cell widths.
  double pixels_per_value = 0;
  double typical_cells = 0.9;
  // Fixed mode: the arrow length in cell widths (the smaller of dx, dy).
  double fixed_cells = 0.8;
  // Colour by magnitude through `map` on [colour_min, colour_max]; both 0:
  // automatic, 0 to the largest drawn magnitude. by_magnitude = false draws
  // every arrow in `colour` and no colour bar.
  bool by_magnitude = true;
  std::string map = "viridis";
  double colour_min = 0, colour_max = 0;
  Rgba colour = {20, 20, 20, 255};
  // Cells with fewer samples than max(min_count, ceil(min_count_fraction x
  // the median count of the non-empty cells)) get no arrow, nor do cells with
  // count 0 or a non-finite value. (Lab-frame grids have rim cells the pan
  // covers only now and then: a handful of samples with a biased mean.)
  std::int64_t min_count = 1;
  double min_count_fraction = 0.05;
  double shaft_px = 0;        // 0: scaled with the cell size (about cell / 18, at least 1.3)
  double head_length = 0.38;  // fraction of the arrow length, capped by max_head_cells
  double max_head_cells = 0.32;
  double head_width = 0.8;  // head base width / head length
  // > 0: every arrow stays inside the disc of this radius [axis units] about
  // (0, 0) (the pan): one reaching out of it slides back along its own line,
  // and is shortened to the chord only if longer; one whose line misses the
  // disc is left out.
  double clip_radius = 0;
  // Colour bar in the reserved place (if any) with this label.
  bool colour_bar = true;
  std::string colour_label = "speed |v| [m/s]";
  // Magnitude mode: the scale arrow in the legend row, labelled
  // "<legend_value> <unit>"; legend_value 0: the value among 1, 2, 2.5, 5
  // times a power of ten nearest (in ratio) to the 95th percentile magnitude.
  bool legend = true;
  double legend_value = 0;
  std::string unit = "m/s";
};

struct ArrowFieldResult {
  int arrows = 0;               // glyphs drawn
  std::int64_t min_count = 1;   // the sample threshold used
  double pixels_per_value = 0;  // magnitude mode: the scale used
  double colour_min = 0, colour_max = 0;
  double legend_value = 0;  // 0 if no legend was drawn
  Rect colour_bar, legend;  // what was drawn there (empty if nothing)
};

// Arrow glyphs centred on the cell centres (shaft and filled head, pointing
// along (u, v) with y up), then the colour bar and (magnitude mode) the scale
// arrow in the places the layout reserved. InputError for an unknown map.
ArrowFieldResult drawArrowField(Canvas& canvas, const Axes& axes,
                                const analysis::VectorField& field, const ArrowStyle& style = {});
// The colour range and the magnitude scale drawArrowField would use.
ArrowFieldResult arrowFieldScale(const Axes& axes, const analysis::VectorField& field,
                                 const ArrowStyle& style = {});

// One arrow from (x0, y0) to (x1, y1) in pixels: shaft of width `shaft_px`,
// filled antialiased head of the given length and base width.
void drawArrow(Canvas& canvas, double x0, double y0, double x1, double y1, double shaft_px,
               double head_length_px, double head_width_px, Rgba colour);

// ---------------------------------------------------------------- scalars

struct ScalarMapOptions {
  // Cells with fewer samples than this are left empty (0: every cell with a
  // finite value is drawn, e.g. pressure squares without hits, value 0).
  std::int64_t min_count = 0;
  // > 0: only pixels within this radius [axis units] of (clip_cx, clip_cy)
  // are painted (the pan bottom).
  double clip_radius = 0, clip_cx = 0, clip_cy = 0;
};

// Fills each cell with analysis::colourMap(map, (value - min) / (max - min)) (clamped);
// NaN cells are left as they are. InputError for an unknown map,
// panflow::Error unless min < max.
void drawScalarMap(Canvas& canvas, const Axes& axes, const analysis::ScalarField& field,
                   const std::string& map, double min, double max,
                   const ScalarMapOptions& options = {});

struct ContourStyle {
  // Line colour: uniform `colour`, or (map non-empty) analysis::colourMap(map, t) of the
  // level on [colour_min, colour_max].
  Rgba colour = {25, 25, 25, 255};
  std::string map;
  double colour_min = 0, colour_max = 1;
  double width_px = 1.6;
  bool labels = true;
  int label_px = 15;
  // Pixel areas labels must not overlap (markers drawn over the contours).
  std::vector<Rect> avoid;
  Rgba label_text = {20, 20, 20, 255};
  Rgba halo = {255, 255, 255, 255};
  int halo_px = 2;
  // Labels with formatTick(level, label_step); 0: the smallest spacing of
  // the levels.
  double label_step = 0;
};

struct ContourResult {
  int segments = 0;
  std::vector<double> labelled;  // the levels that got a label
  std::vector<Rect> label_boxes;
};

// Contour lines of the field (analysis::contourSegments, nodes at the cell
// centres) at each level, clipped to the plot. Each level gets at most one
// label (formatTick of the level), in small text with a halo, on one of its
// connected lines long enough to carry it: inside the plot, overlapping no
// earlier label and no `avoid` rect, preferring places far from those, on
// straight stretches near the middle of long lines.
ContourResult drawContours(Canvas& canvas, const Axes& axes, const analysis::ScalarField& field,
                           const std::vector<double>& levels, const ContourStyle& style = {});

// ---------------------------------------------------------------- markers

// Circle of the given radius [axis units] about (cx, cy), antialiased, width in pixels.
void strokeCircle(Canvas& canvas, const Axes& axes, double cx, double cy, double radius,
                  double width_px, Rgba colour);
// Annular sector r_inner <= r <= r_outer [axis units] about (cx, cy) from
// angle a0 counter-clockwise to a1 (radians): the sweep is a1 - a0 reduced to
// [0, 2 pi), or a full turn if |a1 - a0| >= 2 pi. Blended with colour (its
// alpha scales the coverage), antialiased edges, clipped to the plot.
void fillSector(Canvas& canvas, const Axes& axes, double cx, double cy, double r_inner,
                double r_outer, double a0, double a1, Rgba colour);
// Text with a halo (the text's ink dilated by halo_px) drawn first.
void drawHaloText(Canvas& canvas, const Font& font, int x, int baseline, const std::string& text,
                  int px, Rgba colour, Rgba halo, int halo_px);

struct ContactZoneMarkers {
  double pan_radius = 12.5;  // [axis units] (R / sigma); 0: no rim
  // Azimuth of the projection of the pan normal n in the map's frame. In the
  // co-rotating frame of analysis::PressureAccumulator (theta = omega t on
  // +x) model.md M1 puts it at phi - omega t = -alpha: see contactZoneAngles.
  double normal_azimuth = 0;
  double normal_length = 0.55;  // arrow length, fraction of pan_radius
  bool normal_arrows = true;    // "n" and "−n"
  // The rising half of the bottom, shaded: from rising_from counter-clockwise
  // to rising_to (radians). NaN: none.
  double rising_from = std::numeric_limits<double>::quiet_NaN();
  double rising_to = std::numeric_limits<double>::quiet_NaN();
  // Inside the rim (shade over the whole half: draw it under the data) or as
  // a band just outside the rim (over a filled map).
  bool rising_outside = false;
  Rgba rising_colour = {70, 130, 200, 46};
  // Label just outside the rim near the middle of the rising arc, moved
  // along the arc away from label_avoid_azimuth (the maximum's marker) when
  // within 35 degrees of it; empty: none. Drawn by drawContactZoneMarkers.
  std::string rising_label = "rising";
  double label_avoid_azimuth = std::numeric_limits<double>::quiet_NaN();
  Rgba rim_colour = {20, 20, 20, 255};
  double rim_px = 2.0;
  Rgba arrow_colour = {20, 20, 20, 255};
};

// The rising-half shading (if any). Call before the data when inside the rim.
void drawRisingHalf(Canvas& canvas, const Axes& axes, const ContactZoneMarkers& markers);
// Rim circle, the rising half's label, n and −n arrows with their labels.
void drawContactZoneMarkers(Canvas& canvas, const Axes& axes, const ContactZoneMarkers& markers);
// A marker at azimuth `azimuth` [rad]: a filled triangle just outside the
// circle of radius `rim_radius` pointing at the centre, labelled `label`, and
// (radius > 0) a ring around the point (radius, azimuth).
void drawAzimuthMarker(Canvas& canvas, const Axes& axes, double azimuth, double rim_radius,
                       double radius, const std::string& label, Rgba colour);

// The angles of model.md M1 in the co-rotating frame (theta = omega t along
// +x): the bottom normal's horizontal projection points at phi - omega t =
// -alpha (where the bottom is lowest), and a bottom point at relative azimuth
// theta' rises (dz/dt > 0) for theta' in (-alpha - pi, -alpha).
struct ContactZoneAngles {
  double normal_azimuth;
  double rising_from, rising_to;
};
ContactZoneAngles contactZoneAngles(double alpha_rad);

// The rotation arrow of a plan view: an arc of radius `radius` [axis units]
// about (0, 0) from azimuth a_from to a_to (radians; the head at a_to), in
// pixels, with its label beside the head. Clipped to the plot.
void drawRotationArrow(Canvas& canvas, const Axes& axes, double radius, double a_from, double a_to,
                       const std::string& label, Rgba colour);

// ---------------------------------------------------------------- whole figures

struct FigureInfo {
  std::string title;                 // e.g. "f = 25.5 Hz, α = 144° — bottom-layer velocity"
  std::string subtitle;              // optional second line
  double sigma = 0.0115;             // [m]: the length unit of the axes
  std::string unit_name = "\u03c3";  // axis labels "<x_name> / <unit_name>"
  double pan_radius = 0.14375;       // R [m]; 0: no rim drawn
  int width = 1200;
  int height = 0;  // 0: fitted to the data's aspect ratio (Axes::fittedHeight)
  FigureStyle style;
  // Velocity figures.
  ArrowStyle arrows;
  bool draw_rim = true;  // the rim circle on plan views (fields named x, y)
  // Vertical sections (fields named s, z; with draw_rim): the pan's outline
  // under the arrows, the bottom z = section_bottom_slope * s between the
  // side wall lines s = -pan_radius and s = +pan_radius, and the lid,
  // parallel to the bottom at lid_height [m] above it (0: no lid). The z axis
  // ends one sigma above the highest cell with an arrow, or at the lid if
  // that is lower.
  double section_bottom_slope = 0;
  double lid_height = 0;
  // Plan views: a curved arrow just outside the rim for the pan's sense of
  // rotation, +1 counter-clockwise (model.md M1, f > 0), -1 clockwise, 0
  // none; from 25 to 65 degrees, labelled rotation_label.
  int rotation_sense = 0;
  std::string rotation_label = "pan orbit";
  // Pressure figures.
  std::string pressure_map = "viridis";
  std::string colour_label = "pressure [Pa]";
  double pressure_min = 0, pressure_max = 0;  // both 0: 0 to the largest value
  // false (the paper's style): contour lines coloured by level on white, the
  // rising half shaded inside the rim. true: filled map clipped to the rim
  // under dark contours, the rising half as a band outside the rim.
  bool pressure_fill = false;
  // contourLevels(lo, hi, contour_count): lo, hi the range of the squares
  // with hits (or pressure_min, pressure_max when given).
  int contour_count = 8;
  // Squares whose centres lie farther than this [m] from the pan centre are
  // left out of the contours (they reach beyond the contact disc R - sigma/2
  // and collect fewer hits than their area suggests); < 0: R - sigma; 0: none.
  double contour_radius = -1;
  // Passes of a 1-2-1 smoothing over finite neighbours applied to the values
  // before contouring (not to the filled map); 0: none.
  int contour_smoothing = 0;
  double normal_azimuth = 0;  // see ContactZoneMarkers (contactZoneAngles gives M1's)
  double rising_from = std::numeric_limits<double>::quiet_NaN();
  double rising_to = std::numeric_limits<double>::quiet_NaN();
  bool peak_marker = true;  // marker at the maximum's azimuth, spread in the subtitle
};

// The velocity field (bottom layer: x, y; slab: s, z — axis labels from the
// field's x_name / y_name) as arrows with colour bar and (magnitude mode)
// scale arrow; the pan rim on plan views (the arrows kept inside it), the
// bottom, side wall and lid on sections.
Canvas velocityFigure(const analysis::VectorField& field, const FigureInfo& info);
// The axes velocityFigure draws into.
Axes velocityFigureAxes(const analysis::VectorField& field, const FigureInfo& info);

// The contact-zone pressure: labelled contours, optionally over a filled map
// (pressure_fill; squares without hits are measured zeros and drawn), colour
// bar, rim, n and −n, rising half, and the maximum's marker; the subtitle gets "max at θ − ωt = 38°
// (r = 9.5σ), block maxima 41° ± 15° (n = 300)".
Canvas pressureFigure(const analysis::ScalarField& field, const analysis::PressurePeak& peak,
                      const FigureInfo& info);
// The subtitle text pressureFigure appends for `peak`.
std::string pressurePeakText(const analysis::PressurePeak& peak, double sigma,
                             const std::string& unit_name = "\u03c3");

}  // namespace panflow::figures

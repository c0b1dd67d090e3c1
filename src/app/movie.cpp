#include "movie.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <mutex>
#include <optional>
#include <type_traits>

#include "interrupt.hpp"
#include "memory_owner.hpp"
#include "panflow/analysis/colour_maps.hpp"
#include "panflow/analysis/fields.hpp"
#include "panflow/analysis/measures.hpp"
#include "panflow/core/error.hpp"
#include "panflow/core/library_pages.hpp"
#include "panflow/core/pipeline.hpp"
#include "panflow/figures/figure.hpp"
#include "panflow/figures/movie_layout.hpp"
#include "panflow/figures/overlay2d.hpp"
#include "panflow/figures/text.hpp"
#include "panflow/io/png.hpp"
#include "panflow/io/video.hpp"
#include "panflow/render/colour.hpp"
#include "panflow/render/renderer.hpp"
#include "panflow/render/timemap.hpp"
#include "panflow/sim/initial.hpp"

namespace panflow::app {

namespace {

// A movie longer than this is a mistake in the settings (9 h at 30 fps).
constexpr long kMaxMovieFrames = 1000000;

std::string shortNumber(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", x);
  return b;
}

render::TimeMap makeTimeMap(const render::RenderConfig& rc, double drive_start, double period,
                            double t0, double t_end) {
  double start = std::max(t0, drive_start + rc.start);
  if (start > t_end) start = rc.length > 0 ? std::max(t0, t_end - rc.length) : t0;
  const double end = rc.length > 0 ? std::min(t_end, start + rc.length) : t_end;
  return render::TimeMap(rc, start, end, drive_start, period);
}

// Frames in the movie. Bounded: a time mapping asking for absurdly many
// frames (slow_motion = 1e12), or frames closer than the clock can tell
// apart, is refused.
long movieFrameCount(const io::Scene& scene, const render::TimeMap& map) {
  long n = 0;
  for (double previous = -INFINITY; std::isfinite(map.time(n)); ++n) {
    const double t = map.time(n);
    if (n >= kMaxMovieFrames || !(t > previous))
      throw InputError(
          scene.source + ": the movie settings (render.time_mapping, render.slow_motion = " +
          shortNumber(scene.render.slow_motion) +
          ", render.fps = " + shortNumber(scene.render.fps) +
          ", render.length = " + shortNumber(scene.render.length) + " s) ask for " +
          (t > previous
               ? "more than " + std::to_string(kMaxMovieFrames) + " frames"
               : "frames closer together than the clock resolves at t = " + shortNumber(t) + " s"));
    previous = t;
    if (stopRequested()) break;
  }
  return n;
}

// Ink of the arrow for the pan's sense of rotation and its label.
const Rgba kRotationArrowColour{170, 40, 30, 255};

// Frame-size scale of the overlays' text and gaps (1 at 720 rows).
double overlayScale(int height) {
  return std::clamp(height / 720.0, 0.5, 3.0);
}

int scaled(double px, double scale, int at_least) {
  return std::max(at_least, static_cast<int>(std::lround(px * scale)));
}

// The particle colours of the movie. Without a configured range, colours
// are scaled by the drive rather than by the first frame (which may be a bed
// at rest): speeds by the pan's orbital speed A_c omega, heights by the bed
// depth, spins by A_c omega / (sigma/2).
render::ParticleColours movieColours(const io::Scene& scene, const sim::SimConfig& config,
                                     const sim::PanKinematics& kin,
                                     const analysis::MeasureGeometry& geometry) {
  render::ParticleColours colours(scene.render, kin);
  if (scene.render.colour_min < scene.render.colour_max) return colours;
  const double orbit_speed = config.pan.orbit_radius * kin.omega();
  if (!(orbit_speed > 0)) return colours;  // static pan: leave it to the first frame
  using render::ColourMode;
  switch (scene.render.colour) {
    case ColourMode::Speed:
      colours.setRange(0, 1.5 * orbit_speed);
      break;
    case ColourMode::Tangential:
    case ColourMode::Radial:
      colours.setRange(-orbit_speed, orbit_speed);
      break;
    case ColourMode::Height:
      colours.setRange(0, 2 * geometry.bed_depth);
      break;
    case ColourMode::Spin:
      colours.setRange(0, 2 * orbit_speed / config.material.sigma);
      break;
    default:
      break;
  }
  return colours;
}

// Field overlays average a trailing window of the movie's own frames (about
// 0.1 s of simulated time, at least 5 frames).
std::size_t overlayWindow(const render::TimeMap& map, long frame_count) {
  const double spacing = frame_count > 1 ? map.time(1) - map.time(0) : 1.0;
  return static_cast<std::size_t>(std::clamp(0.1 / spacing, 5.0, 400.0));
}

// What drawing one movie frame needs of the simulation, taken from the frame
// on the engine's thread: the spheres' centres and colours, the overlay's
// arrows or field, the measures the text shows and the colour key. About 30
// bytes a particle instead of the frame's 80, so that many frames can wait
// for the renderer while the engine runs on.
struct PreparedFrame {
  long index = 0;      // of the movie's frames, from 0 (the text counts from 1)
  sim::Frame spheres;  // times, pan phase and positions only
  std::vector<Rgba> colours;
  std::vector<render::SceneArrow> arrows;        // render.overlay = "bottom-arrows"
  std::optional<analysis::VectorField> section;  // render.overlay = "section"
  bool has_omega = false;                        // false: the text shows no circulation
  double omega_t = 0, omega_r = 0;
  double range_min = 0, range_max = 0;   // the colour bar (fixed on the first frame)
  std::vector<std::string> band_labels;  // the tracer key (tracer modes)
};

std::size_t preparedBytes(const PreparedFrame& f) {
  std::size_t bytes = sizeof(PreparedFrame) + sizeof(Vec3) * f.spheres.position.size() +
                      sizeof(Rgba) * f.colours.size() +
                      sizeof(render::SceneArrow) * f.arrows.size();
  if (f.section) bytes += sizeof(double) * (f.section->u.size() + f.section->v.size());
  for (const std::string& s : f.band_labels) bytes += sizeof(s) + s.size();
  return bytes;
}

// Takes each movie frame from the simulation in order, on the engine's
// thread (the colours, the overlay's running field averages and the
// stroboscopic circulation carry state from frame to frame). Every movie
// frame passes here, drawn or not, so that a frame drawn alone (the poster of
// a run without movie) shows what it shows in the movie.
class MovieFramePrep {
 public:
  // `window`: frames averaged by a field overlay (overlayWindow).
  MovieFramePrep(const io::Scene& scene, const sim::SimConfig& config, std::size_t window)
      : scene_(scene),
        config_(config),
        kin_(config.pan),
        geometry_(analysis::MeasureGeometry::fromConfig(config)),
        colours_(movieColours(scene, config, kin_, geometry_)) {
    if (scene.render.overlay == render::Overlay::BottomArrows) {
      auto o = analysis::BottomFieldOptions::forGeometry(geometry_, config.pan);
      o.window = window;
      bottom_field_.emplace(kin_, o);
    } else if (scene.render.overlay == render::Overlay::Section) {
      auto o = analysis::SlabFieldOptions::forGeometry(geometry_, config.pan);
      o.window = window;
      section_field_.emplace(kin_, o);
    }
  }

  // Movie frame `index`. Not `drawn`: only the state carried to later
  // frames is updated, and the result is empty.
  PreparedFrame prepare(const sim::Frame& frame, long index, bool drawn) {
    const render::RenderConfig& rc = scene_.render;
    PreparedFrame p;
    p.index = index;
    colours_.colours(frame, p.colours);  // fixes the range or the bands on the first frame
    std::optional<analysis::Circulation> strobe;
    if (rc.show_text && rc.time_mapping == render::TimeMapping::Stroboscopic)
      strobe = strobe_.add(frame);
    if (bottom_field_) bottom_field_->add(frame);
    if (section_field_) section_field_->add(frame);
    if (!drawn) {
      p.colours.clear();
      return p;
    }
    p.spheres.time = frame.time;
    p.spheres.drive_time = frame.drive_time;
    p.spheres.pan_phase = frame.pan_phase;
    p.spheres.position = frame.position;
    p.range_min = colours_.rangeMin();
    p.range_max = colours_.rangeMax();
    if (rc.show_colour_bar && render::isTracerMode(colours_.mode()))
      p.band_labels = colours_.bandLabels(config_.material.sigma);
    if (bottom_field_) p.arrows = bottomArrows(frame);
    if (section_field_) p.section = section_field_->field();
    if (rc.show_text) {
      // Stroboscopic frames are one period apart: their displacement gives
      // the period-averaged circulation (M5); otherwise show instantaneous.
      if (rc.time_mapping == render::TimeMapping::Stroboscopic) {
        if (strobe) p.has_omega = true, p.omega_t = strobe->omega_t, p.omega_r = strobe->omega_r;
      } else {
        const auto m = analysis::measure(frame, geometry_, kin_);
        p.has_omega = true, p.omega_t = m.omega_t, p.omega_r = m.omega_r;
      }
    }
    return p;
  }

 private:
  // Bottom-layer arrows in the 3D view: from each cell centre, one sigma
  // above the bottom plane (on top of the bottom layer), along the mean
  // velocity of the field's window up to `frame`; two cells long at the
  // pan's orbital speed. The renderer hides them behind the particles above
  // the bottom layer.
  std::vector<render::SceneArrow> bottomArrows(const sim::Frame& frame) const {
    std::vector<render::SceneArrow> arrows;
    const analysis::VectorField field = bottom_field_->field();
    const double length = analysis::bottomArrowLengthPerSpeed(field, kin_, config_.pan);
    for (const auto& [c, tail] :
         analysis::bottomArrowAnchors(field, kin_, kin_.pose(frame.time), config_.material.sigma))
      arrows.push_back({tail, tail + Vec3(field.u[c], field.v[c], 0) * length});
    return arrows;
  }

  const io::Scene& scene_;
  sim::SimConfig config_;
  sim::PanKinematics kin_;
  analysis::MeasureGeometry geometry_;
  render::ParticleColours colours_;
  analysis::PeriodAverager strobe_{geometry_};
  std::optional<analysis::BottomVelocityField> bottom_field_;
  std::optional<analysis::SlabVelocityField> section_field_;
};

// Draws the movie's prepared frames in order: the 3D view, overlays, colour
// bar and text. Lives on one thread (it owns the GL context).
class MovieFrames {
 public:
  // `frame_count`: the movie's frames (the text counts them); `t_end`: the
  // run's end, which bounds the time the text shows.
  MovieFrames(const io::Scene& scene, const sim::SimConfig& config, long frame_count, double t_end)
      : scene_(scene),
        config_(config),
        kin_(config.pan),
        geometry_(analysis::MeasureGeometry::fromConfig(config)),
        colours_(movieColours(scene, config, kin_, geometry_)),
        frame_count_(frame_count) {
    layOut(t_end - config.pan.drive_start);
    render::RenderConfig rc = scene.render;
    rc.margins = {layout_.left, layout_.top, layout_.right, layout_.bottom};
    rc.read_back = PixelLayout::Bgra;  // see draw()
    renderer_ = std::make_unique<render::Renderer>(rc, config);
  }

  // Renders a bed of the scene's size twice (the first compiles the
  // shaders); the second's wall time in seconds estimates a frame's cost
  // before the first real frame. Leaves no state behind: every frame
  // uploads all it draws.
  double warmUp() {
    sim::Frame bed;
    bed.position = sim::makeRandomBed(config_, 0.35, 1).position;
    bed.time = config_.pan.drive_start;
    renderer_->render(bed, {}, {}, PixelLayout::Bgra);
    const auto start = std::chrono::steady_clock::now();
    renderer_->render(bed, {}, {}, PixelLayout::Bgra);
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }

  // Draws `frame`. `next`, if given, returns the frame after it when that
  // one is already queued: then the two are pipelined. The renderer's CPU
  // side of the next frame runs while llvmpipe rasterizes this one, and the
  // next frame goes to GL as soon as this one is read back, so that llvmpipe
  // rasterizes it while this thread draws this frame's overlays; the next
  // call finds it submitted (docs/benchmarks.md, "The render thread beside
  // llvmpipe"). Same frames, same pixels, in the same order. `reuse`: an
  // encoded frame's image, whose buffer this frame is read back into.
  Image draw(const PreparedFrame& frame, Image reuse,
             const std::function<PreparedFrame*()>& next = {}) {
    const render::RenderConfig& rc = scene_.render;
    if (!renderer_->hasSubmitted()) {  // else the call before submitted this frame
      renderer_->prepare(frame.spheres, frame.colours, frame.arrows);
      renderer_->submit();
    }
    const PreparedFrame* following = next ? next() : nullptr;
    if (following) renderer_->prepare(following->spheres, following->colours, following->arrows);
    // One pixel layout from the read-back through the overlay to the encoder:
    // Cairo's own (docs/benchmarks.md), so no frame-sized conversion.
    figures::Canvas canvas(renderer_->readBackSubmitted(PixelLayout::Bgra, std::move(reuse)));
    if (following) renderer_->submit();
    if (frame.section) drawSectionInset(canvas, *frame.section, frame);
    if (showsColourBar()) {
      const figures::Rect foot = figures::colourBarFootprint(font_, bar_size_, frame.range_min,
                                                             frame.range_max, colours_.label());
      const figures::Rect bar{layout_.key.right() - foot.right(),
                              layout_.key.y + (layout_.key.h - foot.h) / 2 - foot.y, bar_size_.w,
                              bar_size_.h};
      figures::drawColourBar(canvas, font_, bar, colours_.mapName(), frame.range_min,
                             frame.range_max, colours_.label());
    } else if (showsTracerKey()) {
      drawTracerLegend(canvas, frame.band_labels);
    }
    if (rc.show_rotation) drawRotationArrow(canvas, frame.spheres.time);
    if (rc.show_text) {
      figures::FrameTextInfo info = textInfo();
      info.time = frame.spheres.drive_time;
      info.frame = frame.index + 1;
      if (frame.has_omega)
        info.omega_t = frame.omega_t, info.omega_r = frame.omega_r;
      else
        info.extra.clear();
      figures::drawFrameTextIn(canvas, font_, figures::frameTextLines(info), layout_.panel,
                               text_style_);
    }
    return canvas.take();
  }

  // The pan's sense of rotation: the renderer's arc under the pan's foot,
  // dark over a light outline, labelled under its middle (above it when the
  // frame's bottom edge is too close).
  void drawRotationArrow(figures::Canvas& canvas, double time) {
    const std::vector<Eigen::Vector2d> path = renderer_->orbitArrowPath(time);
    if (path.size() < 2) return;
    std::vector<double> xs, ys;
    for (const Eigen::Vector2d& p : path) xs.push_back(p.x()), ys.push_back(p.y());
    const double scale = std::clamp(canvas.height() / 720.0, 0.4, 3.0);
    const double width = std::max(2.2, 3.2 * scale), head = std::max(9.0, 16 * scale);
    figures::drawCurvedArrow(canvas, xs, ys, width + 3, head + 3, head + 3, {255, 255, 255, 200});
    figures::drawCurvedArrow(canvas, xs, ys, width, head, 0.9 * head, kRotationArrowColour);
    const int px = std::clamp(static_cast<int>(std::lround(15 * scale)), 10, 36);
    const std::string label = "pan orbit";
    const figures::TextBounds b = font_.bounds(label, px);
    // Beside the head, on the side it points to; else under (or over) the arc.
    const Eigen::Vector2d tail = path.front(), tip = path.back();
    const int gap = static_cast<int>(std::lround(8 * scale));
    const int w = b.right - b.left;
    int x = tip.x() >= tail.x() ? static_cast<int>(std::lround(tip.x())) + gap - b.left
                                : static_cast<int>(std::lround(tip.x())) - gap - b.right;
    int baseline = static_cast<int>(std::lround(tip.y() - 0.5 * (b.top + b.bottom)));
    if (x + b.left < 2 || x + b.right > canvas.width() - 2) {
      const double lowest = *std::max_element(ys.begin(), ys.end());
      x = static_cast<int>(std::lround(path[path.size() / 2].x())) - w / 2 - b.left;
      baseline = static_cast<int>(std::lround(lowest + 6 * scale)) - b.top;
      if (baseline + b.bottom > canvas.height() - 2)
        baseline =
            static_cast<int>(std::lround(*std::min_element(ys.begin(), ys.end()) - 6 * scale)) -
            b.bottom;
    }
    figures::fillRect(
        canvas, {x + b.left - 3, baseline + b.top - 2, b.right - b.left + 6, b.bottom - b.top + 4},
        {255, 255, 255, 170});
    font_.draw(canvas, x, baseline, label, px, kRotationArrowColour);
  }

  // The tracer bands' key in the key column: one swatch per band, the
  // highest values on top, with each band's initial range in sigma.
  void drawTracerLegend(figures::Canvas& canvas, const std::vector<std::string>& labels) {
    const std::vector<figures::SwatchLegendEntry> entries = tracerEntries(labels);
    const std::string heading = colours_.bandHeading();
    const figures::Rect size = figures::swatchLegendFootprint(font_, heading, entries, key_style_);
    figures::drawSwatchLegend(canvas, font_, layout_.key.right() - size.w,
                              layout_.key.y + (layout_.key.h - size.h) / 2, heading, entries,
                              key_style_);
  }

  // The vertical section's velocity field as an inset at the lower left,
  // beside the picture. One colour scale per frame: with the speed colouring
  // its arrows take the frame's colour bar (map and range); otherwise they
  // are drawn in one colour. It has no colour bar of its own.
  void drawSectionInset(figures::Canvas& canvas, const analysis::VectorField& field,
                        const PreparedFrame& frame) {
    const figures::Canvas inset = sectionFigure(field, frame.range_min, frame.range_max);
    figures::drawCanvasScaled(canvas, inset, layout_.inset);
  }

 private:
  bool showsColourBar() const { return scene_.render.show_colour_bar && colours_.hasColourBar(); }
  bool showsTracerKey() const {
    return scene_.render.show_colour_bar && render::isTracerMode(colours_.mode());
  }

  // The text of every frame; the time, frame number and circulation are
  // the frame's own.
  figures::FrameTextInfo textInfo() const {
    const render::RenderConfig& rc = scene_.render;
    figures::FrameTextInfo info;
    info.compact = true;
    info.title = rc.title.empty() ? (scene_.description.empty() ? scene_.name : scene_.description)
                                  : rc.title;
    info.frequency = config_.pan.frequency;
    info.alpha_deg = radToDeg(config_.pan.phase_shift);
    info.frame_count = frame_count_;
    info.extra.push_back(rc.time_mapping == render::TimeMapping::Stroboscopic
                             ? "ω over the last period (period-averaged)"
                             : "ω instantaneous (lab frame)");
    return info;
  }

  std::vector<figures::SwatchLegendEntry> tracerEntries(
      const std::vector<std::string>& labels) const {
    std::vector<figures::SwatchLegendEntry> entries;
    for (int b = static_cast<int>(labels.size()) - 1; b >= 0; --b)
      entries.push_back({analysis::bandColour(b), labels[static_cast<std::size_t>(b)]});
    return entries;
  }

  figures::Canvas sectionFigure(const analysis::VectorField& field, double range_min,
                                double range_max) const {
    figures::FigureInfo info;
    info.sigma = config_.material.sigma;
    info.pan_radius = config_.pan.radius;
    info.width = inset_design_width_;
    info.title = "vertical section, velocity direction";
    info.arrows.length = figures::ArrowLength::Fixed;
    info.arrows.colour_bar = false;
    if (colours_.mode() == render::ColourMode::Speed && showsColourBar()) {
      info.arrows.map = colours_.mapName();
      info.arrows.colour_min = range_min;
      info.arrows.colour_max = range_max;
      info.subtitle = "colour: mean speed on the frame's colour bar";
    } else {
      info.arrows.by_magnitude = false;
      info.subtitle = "direction only (no colour scale)";
    }
    return figures::velocityFigure(field, info);
  }

  // Sizes every part from its widest content and places them
  // (figures::movieFrameLayout); `last_drive_time` bounds the time shown.
  void layOut(double last_drive_time) {
    const render::RenderConfig& rc = scene_.render;
    const int w = rc.width, h = rc.height;
    const double s = overlayScale(h);
    text_style_.title_px = scaled(22, s, 11);
    text_style_.body_px = scaled(16, s, 10);
    text_style_.padding = scaled(10, s, 4);
    text_style_.line_gap = scaled(3, s, 1);
    figures::MovieLayoutRequest q;
    q.width = w, q.height = h;
    q.gap = scaled(12, s, 4);
    if (rc.show_text) {
      // The widest numbers the frames may show (DejaVu's digits share one width).
      figures::FrameTextInfo info = textInfo();
      info.time = -std::max(88.8888, std::abs(last_drive_time) * 1.5 + 8);
      info.frame = info.frame_count;
      info.omega_t = info.omega_r = -8.88e-55;
      q.panel =
          figures::frameTextSize(font_, figures::frameTextLines(info), w - 2 * q.gap, text_style_);
    }
    const int top_estimate = q.panel.empty() ? 0 : q.panel.h + 2 * q.gap;
    if (showsColourBar()) {
      bar_size_ = {0, 0, std::max(12, w / 80), std::min(h / 2, (h - top_estimate) * 2 / 3)};
      const double lo = colours_.hasFixedRange() ? colours_.rangeMin() : -0.888;
      const double hi = colours_.hasFixedRange() ? colours_.rangeMax() : 0.888;
      const figures::Rect foot =
          figures::colourBarFootprint(font_, bar_size_, lo, hi, colours_.label());
      q.key = {0, 0, foot.w, foot.h};
    } else if (showsTracerKey()) {
      key_style_.font_px = std::clamp(h / 48, 10, 18);
      key_style_.swatch_px = key_style_.font_px - 1;
      key_style_.max_width = std::max(120, w / 6);
      const std::vector<std::string> labels(static_cast<std::size_t>(colours_.tracerBands()),
                                            "88.88\u201388.88 \u03c3 (bottom)");
      q.key = figures::swatchLegendFootprint(font_, colours_.bandHeading(), tracerEntries(labels),
                                             key_style_);
    }
    if (rc.overlay == render::Overlay::Section) {
      // Drawn at a width its text suits, scaled into its place: an empty
      // field of the overlay's shape.
      inset_design_width_ = std::max(440, w * 3 / 10);
      const analysis::SlabVelocityField empty(
          kin_, analysis::SlabFieldOptions::forGeometry(geometry_, config_.pan));
      const figures::Canvas sample =
          sectionFigure(empty.field(), colours_.rangeMin(), colours_.rangeMax());
      const int target = std::max(160, w * 3 / 10);
      q.inset = {0, 0, target, sample.height() * target / sample.width()};
    }
    layout_ = figures::movieFrameLayout(q);
  }

  const io::Scene& scene_;
  sim::SimConfig config_;
  sim::PanKinematics kin_;
  analysis::MeasureGeometry geometry_;
  render::ParticleColours colours_;
  figures::Font font_;
  long frame_count_ = 0;
  figures::TextPanelStyle text_style_;
  figures::SwatchLegendStyle key_style_;
  figures::Rect bar_size_;  // the colour bar's gradient (size only)
  int inset_design_width_ = 440;
  figures::MovieLayout layout_;
  std::unique_ptr<render::Renderer> renderer_;  // after the layout: it fits the pan beside it
};

// Prepared frames waiting for the renderer or being drawn (the look-ahead frame
// too): up to 24 MiB (the whole movie window of the default scene, 300 frames
// of 61 kB; about 57 frames at N = 15000); images waiting for the encoder: 1.
// The movie's frames come in a burst (the movie window), which the engine
// simulates several times faster than they are drawn: with room for the burst
// the engine runs on to the end of the run beside the renderer instead of
// waiting for it, and the renderer then has both cores (docs/benchmarks.md, "A
// movie window's frames queued whole"). The queue fills after the shaders are
// compiled and the libraries paged out, below the run's earlier peak.
constexpr std::size_t kFrameQueueBytes = std::size_t(24) << 20;
constexpr std::size_t kImageQueueLength = 1;

// Images the encoder is done with, handed back to be drawn in again: a frame
// then needs no new buffer (3.7 MB at 1280x720, zeroed when allocated, and
// page faults if the allocator returned the last one to the system). At most
// kSpareImages wait here; the others are freed as before, so the frames in
// flight stay bounded by the queues.
class ImagePool {
 public:
  static constexpr std::size_t kSpareImages = 2;

  Image take() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (spare_.empty()) return Image();
    Image image = std::move(spare_.back());
    spare_.pop_back();
    return image;
  }
  void give(Image image) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (spare_.size() < kSpareImages && !image.pixels.empty()) spare_.push_back(std::move(image));
  }

 private:
  std::mutex mutex_;
  std::vector<Image> spare_;
};

// The movie sink of a run. Pipelined: consume() prepares the frame
// (MovieFramePrep, on the engine's thread), queues it (kFrameQueueBytes) and
// returns; a render thread draws the frames in order and hands the images to
// an encoder thread. Serial: consume() prepares, draws and encodes the frame
// before it returns (the engine waits meanwhile). Without movie
// (render.movie = false) only the last frame is drawn, for the poster.
class MovieSink final : public MovieOutput {
 public:
  MovieSink(const io::Scene& scene, const sim::SimConfig& config, const std::string& out_dir,
            double t0, double t_end, MovieThreading threading, const MovieStageHooks& hooks)
      : scene_(scene),
        map_(makeTimeMap(scene.render, config.pan.drive_start,
                         sim::PanKinematics(config.pan).period(), t0, t_end)),
        frame_count_(movieFrameCount(scene, map_)),
        drawn_count_(scene.render.movie    ? frame_count_
                     : scene.render.poster ? std::min(frame_count_, 1L)
                                           : 0),
        out_dir_(out_dir),
        prep_(scene, config, overlayWindow(map_, frame_count_)) {
    if (scene.render.movie && frame_count_ > 0)
      encoder_ = std::make_unique<io::VideoEncoder>(
          (std::filesystem::path(out_dir) / "movie.mp4").string(), scene.render.width,
          scene.render.height, scene.render.fps, scene.render.crf);
    if (threading == MovieThreading::Serial || frame_count_ == 0) {
      frames_ = std::make_unique<MovieFrames>(scene, config, frame_count_, t_end);
      return;
    }
    auto make_render_stage = [this, &scene, config, frame_count = frame_count_, t_end,
                              hook = hooks.before_draw](Pipeline::WarmUp& warm_up) {
      auto frames = std::make_shared<MovieFrames>(scene, config, frame_count, t_end);
      warm_up = [this, frames] {
        seconds_per_frame_prior_ = frames->warmUp();
        // The shaders are compiled: most pages of the libraries that loading
        // and compiling touched are not needed again (about 40 MB of the
        // run's peak; the movie is the same).
        pageOutLibraries();
      };
      Pipeline::FirstStage draw = [this, frames](PreparedFrame& frame,
                                                 const Pipeline::Lookahead& next) {
        const auto start = Clock::now();
        Image image = frames->draw(frame, images_.take(), next);
        addBusy(render_busy_ns_, start);
        return image;
      };
      if (hook)
        draw = [draw, hook](PreparedFrame& frame, const Pipeline::Lookahead& next) {
          hook(frame.index);
          return draw(frame, next);
        };
      return Pipeline::FirstStage(
          [this, draw](PreparedFrame& frame, const Pipeline::Lookahead& next) {
            return forFrame("drawn", frame.index, [&] { return draw(frame, next); });
          });
    };
    Pipeline::SecondStage encode_stage = [this](Image& image) { encode(image); };
    if (hooks.before_encode)
      encode_stage = [this, hook = hooks.before_encode](Image& image) {
        hook(encodedIndex());
        encode(image);
      };
    pipeline_ = std::make_unique<Pipeline>(
        make_render_stage,
        [this, encode_stage](Image& image) {
          forFrame("encoded", encodedIndex(), [&] { encode_stage(image); });
        },
        kFrameQueueBytes, kImageQueueLength);
  }

  ~MovieSink() override {
    // Before the members the stages use go away.
    pipeline_.reset();
  }

  double nextTime() const override { return map_.time(k_); }

  long frameCount() const override { return frame_count_; }

  void consume(const sim::Frame& frame) override {
    const long index = k_++;
    // Without movie, the poster's frame only (the last).
    const bool drawn = scene_.render.movie || (scene_.render.poster && index == frame_count_ - 1);
    PreparedFrame prepared = prep_.prepare(frame, index, drawn);
    if (!drawn) return;
    if (pipeline_) {
      const std::size_t bytes = preparedBytes(prepared);
      pipeline_->push(std::move(prepared), bytes);
      return;
    }
    const auto start = Clock::now();
    Image image = forFrame("drawn", index, [&] { return frames_->draw(prepared, images_.take()); });
    addBusy(render_busy_ns_, start);
    forFrame("encoded", index, [&] { encode(image); });
  }

  void rethrowFailure() override {
    if (pipeline_) pipeline_->rethrowFailure();
  }

  Backlog backlog() const override {
    Backlog b;
    b.name = scene_.render.movie ? "movie" : "poster";
    b.total = drawn_count_;
    b.done = encoded_;
    // The slower of the two stages sets the pace of the movie.
    const double per_frame =
        b.done > 0
            ? 1e-9 * double(std::max(render_busy_ns_.load(), encode_busy_ns_.load())) / b.done
            : seconds_per_frame_prior_.load();
    b.seconds_per_item = per_frame;
    return b;
  }

  bool waitDone(double seconds) override {
    if (!pipeline_) return true;
    return pipeline_->waitDone(std::chrono::milliseconds(std::lround(1000 * seconds)));
  }

  void commit() override {
    if (pipeline_) pipeline_->finish();
    if (encoder_) encoder_->finish();
    if (scene_.render.poster && last_.width > 0)
      io::writePng((std::filesystem::path(out_dir_) / "poster.png").string(), last_);
  }

 private:
  using Clock = std::chrono::steady_clock;
  using Pipeline = TwoStagePipeline<PreparedFrame, Image>;

  // Does `work` for movie frame `index` (`done`: "drawn", "encoded"); its
  // failure becomes an output error that names the frame.
  template <class Work>
  std::invoke_result_t<Work&> forFrame(const char* done, long index, Work&& work) const {
    try {
      return work();
    } catch (const std::exception& e) {
      throw Error("movie frame " + std::to_string(index + 1) + " of " +
                  std::to_string(frame_count_) + " (" +
                  (scene_.render.movie ? "movie.mp4" : "poster.png") + " in " + out_dir_ +
                  ") could not be " + done + ": " + e.what());
    }
  }

  // The frame the encoding stage takes next: the frames are drawn in order,
  // all of them with the movie, else the last only.
  long encodedIndex() const { return scene_.render.movie ? encoded_.load() : frame_count_ - 1; }

  static void addBusy(std::atomic<long long>& total, Clock::time_point start) {
    total += std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - start).count();
  }

  void encode(Image& image) {
    const auto start = Clock::now();
    if (encoder_) encoder_->add(image);
    std::swap(last_, image);  // the poster: the last frame
    images_.give(std::move(image));
    addBusy(encode_busy_ns_, start);
    ++encoded_;
  }

  const io::Scene& scene_;
  render::TimeMap map_;
  long frame_count_;
  long drawn_count_;  // of the frame_count_ frames: all, or the poster's only
  std::string out_dir_;
  MovieFramePrep prep_;                        // the engine's thread
  std::unique_ptr<io::VideoEncoder> encoder_;  // used by the encoding stage only
  std::unique_ptr<MovieFrames> frames_;        // serial only
  Image last_;                                 // the poster
  ImagePool images_;                           // from the encoding stage to the drawing one
  long k_ = 0;                                 // frames handed over
  std::atomic<long> encoded_{0};
  std::atomic<long long> render_busy_ns_{0}, encode_busy_ns_{0};
  std::atomic<double> seconds_per_frame_prior_{0};
  std::unique_ptr<Pipeline> pipeline_;  // last: its threads use the members above
};

}  // namespace

std::unique_ptr<MovieOutput> makeMovieSink(const io::Scene& scene, const sim::SimConfig& config,
                                           const std::string& out_dir, double t0, double t_end,
                                           MovieThreading threading, MovieStageHooks hooks) {
  const std::string what = scene.source + ": the movie's frame buffers (render.width = " +
                           std::to_string(scene.render.width) +
                           ", render.height = " + std::to_string(scene.render.height) +
                           ", render.samples = " + std::to_string(scene.render.samples) + ")";
  return allocatingFor(what, [&]() -> std::unique_ptr<MovieOutput> {
    return std::make_unique<MovieSink>(scene, config, out_dir, t0, t_end, threading, hooks);
  });
}

}  // namespace panflow::app

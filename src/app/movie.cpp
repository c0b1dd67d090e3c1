#include "movie.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>

#include "interrupt.hpp"
#include "panflow/analysis/fields.hpp"
#include "panflow/analysis/measures.hpp"
#include "panflow/core/error.hpp"
#include "panflow/figures/figure.hpp"
#include "panflow/figures/overlay2d.hpp"
#include "panflow/figures/text.hpp"
#include "panflow/io/png.hpp"
#include "panflow/io/video.hpp"
#include "panflow/render/colour.hpp"
#include "panflow/render/renderer.hpp"
#include "panflow/render/timemap.hpp"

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

class MovieSink final : public FrameSink {
 public:
  MovieSink(const io::Scene& scene, const sim::SimConfig& config, const std::string& out_dir,
            double t0, double t_end)
      : scene_(scene),
        config_(config),
        kin_(config.pan),
        geometry_(analysis::MeasureGeometry::fromConfig(config)),
        renderer_(scene.render, config),
        colours_(scene.render, kin_),
        map_(makeTimeMap(scene.render, config.pan.drive_start, kin_.period(), t0, t_end)),
        out_dir_(out_dir) {
    // Bounded: a time mapping asking for absurdly many frames (slow_motion =
    // 1e12), or frames closer than the clock can tell apart, is refused.
    for (double previous = -INFINITY; std::isfinite(map_.time(frame_count_)); ++frame_count_) {
      const double t = map_.time(frame_count_);
      if (frame_count_ >= kMaxMovieFrames || !(t > previous))
        throw InputError(scene.source +
                         ": the movie settings (render.time_mapping, render.slow_motion = " +
                         shortNumber(scene.render.slow_motion) +
                         ", render.fps = " + shortNumber(scene.render.fps) +
                         ", render.length = " + shortNumber(scene.render.length) + " s) ask for " +
                         (t > previous ? "more than " + std::to_string(kMaxMovieFrames) + " frames"
                                       : "frames closer together than the clock resolves at t = " +
                                             shortNumber(t) + " s"));
      previous = t;
      if (stopRequested()) break;
    }
    if (!(scene.render.colour_min < scene.render.colour_max)) setPhysicalRange();
    // Field overlays average a trailing window of the movie's own frames
    // (about 0.1 s of simulated time, at least 5 frames).
    const double spacing = frame_count_ > 1 ? map_.time(1) - map_.time(0) : 1.0;
    const std::size_t window = static_cast<std::size_t>(std::clamp(0.1 / spacing, 5.0, 400.0));
    if (scene.render.overlay == "bottom-arrows") {
      auto o = analysis::BottomFieldOptions::forGeometry(geometry_, config.pan);
      o.window = window;
      bottom_field_.emplace(kin_, o);
    } else if (scene.render.overlay == "section") {
      auto o = analysis::SlabFieldOptions::forGeometry(geometry_, config.pan);
      o.window = window;
      section_field_.emplace(kin_, o);
    }
    if (scene.render.movie && frame_count_ > 0)
      encoder_ = std::make_unique<io::VideoEncoder>(
          (std::filesystem::path(out_dir) / "movie.mp4").string(), scene.render.width,
          scene.render.height, scene.render.fps, scene.render.crf);
  }

  double nextTime() const override { return map_.time(k_); }

  // Without a configured range, scale colours by the drive rather than by the
  // first frame (which may be a bed at rest): speeds by the pan's orbital
  // speed A_c omega, heights by the bed depth, spins by A_c omega / (sigma/2).
  void setPhysicalRange() {
    const double orbit_speed = config_.pan.orbit_radius * kin_.omega();
    if (!(orbit_speed > 0)) return;  // static pan: leave it to the first frame
    using render::ColourMode;
    switch (scene_.render.colour) {
      case ColourMode::Speed:
        colours_.setRange(0, 1.5 * orbit_speed);
        break;
      case ColourMode::Tangential:
      case ColourMode::Radial:
        colours_.setRange(-orbit_speed, orbit_speed);
        break;
      case ColourMode::Height:
        colours_.setRange(0, 2 * geometry_.bed_depth);
        break;
      case ColourMode::Spin:
        colours_.setRange(0, 2 * orbit_speed / config_.material.sigma);
        break;
      default:
        break;
    }
  }

  void consume(const sim::Frame& frame) override {
    const render::RenderConfig& rc = scene_.render;
    figures::Canvas canvas(renderer_.render(frame, colours_.colours(frame)));
    if (bottom_field_) drawBottomArrows(canvas, frame);
    if (section_field_) drawSectionInset(canvas, frame);
    if (rc.show_colour_bar && colours_.hasColourBar()) {
      const int bar_h = canvas.height() / 2, bar_w = std::max(12, canvas.width() / 80);
      const figures::Rect bar{canvas.width() - bar_w - canvas.width() / 12,
                              (canvas.height() - bar_h) / 2, bar_w, bar_h};
      figures::drawColourBar(canvas, font_, bar, colours_.mapName(), colours_.rangeMin(),
                             colours_.rangeMax(), colours_.label());
    }
    if (rc.show_text) {
      figures::FrameTextInfo info;
      info.title = rc.title.empty()
                       ? (scene_.description.empty() ? scene_.name : scene_.description)
                       : rc.title;
      info.time = frame.drive_time;
      info.frequency = config_.pan.frequency;
      info.alpha_deg = radToDeg(config_.pan.phase_shift);
      info.frame = k_ + 1;
      info.frame_count = frame_count_;
      // Stroboscopic frames are one period apart: their displacement gives
      // the period-averaged circulation (M5); otherwise show instantaneous.
      if (rc.time_mapping == render::TimeMapping::Stroboscopic) {
        if (auto c = strobe_.add(frame)) {
          info.omega_t = c->omega_t, info.omega_r = c->omega_r;
          info.extra.push_back("ω over the last period (period-averaged)");
        }
      } else {
        const auto m = analysis::measure(frame, geometry_, kin_);
        info.omega_t = m.omega_t, info.omega_r = m.omega_r;
        info.extra.push_back("ω instantaneous (lab frame)");
      }
      figures::drawFrameText(canvas, font_, figures::frameTextLines(info));
    }
    Image image = canvas.image();
    if (encoder_) encoder_->add(image);
    last_ = std::move(image);
    ++k_;
  }

  // Bottom-layer arrows in the 3D view: from each cell centre on the bottom
  // plane, along the mean velocity; two cells long at the pan's orbital speed,
  // white over a dark outline so they read over any colour map.
  void drawBottomArrows(figures::Canvas& canvas, const sim::Frame& frame) {
    bottom_field_->add(frame);
    const analysis::VectorField field = bottom_field_->field();
    const sim::PanPose pose = kin_.pose(frame.time);
    const double sigma = config_.material.sigma;
    const double speed_scale = std::max(config_.pan.orbit_radius * kin_.omega(), 1e-3);
    const double lift = kin_.bottomOffset() + 0.5 * sigma;
    for (std::size_t c = 0; c < field.grid.size(); ++c) {
      if (field.count[c] == 0) continue;
      const double x = field.grid.centreX(static_cast<int>(c % field.grid.nx));
      const double y = field.grid.centreY(static_cast<int>(c / field.grid.nx));
      // Height of the bottom plane n.r = d under (x, y), plus sigma/2.
      const double z = (lift - pose.normal.x() * x - pose.normal.y() * y) / pose.normal.z();
      const Vec3 a(x, y, z);
      const Vec3 v(field.u[c], field.v[c], 0);
      const Vec3 b = a + v * (2 * field.grid.dx / speed_scale);
      const Eigen::Vector2d pa = renderer_.project(a, frame.time),
                            pb = renderer_.project(b, frame.time);
      const double len = (pb - pa).norm();
      if (len < 1) continue;
      const double head = std::min(0.4 * len, 9.0);
      figures::drawArrow(canvas, pa.x(), pa.y(), pb.x(), pb.y(), 3.4, head + 1.5, 0.8 * head + 2,
                         {20, 20, 20, 200});
      figures::drawArrow(canvas, pa.x(), pa.y(), pb.x(), pb.y(), 1.6, head, 0.8 * head,
                         {255, 255, 255, 255});
    }
  }

  // The vertical section's velocity field as an inset in the lower left
  // (the text panel is top left, the colour bar right).
  void drawSectionInset(figures::Canvas& canvas, const sim::Frame& frame) {
    section_field_->add(frame);
    figures::FigureInfo info;
    info.sigma = config_.material.sigma;
    info.pan_radius = config_.pan.radius;
    info.width = std::max(320, canvas.width() * 2 / 5);
    info.title = "vertical section, velocity direction";
    info.arrows.length = figures::ArrowLength::Fixed;
    const figures::Canvas inset = figures::velocityFigure(section_field_->field(), info);
    figures::drawCanvas(canvas, inset, 8, canvas.height() - inset.height() - 8);
  }

  void commit() override {
    if (encoder_) encoder_->finish();
    if (scene_.render.poster && last_.width > 0)
      io::writePng((std::filesystem::path(out_dir_) / "poster.png").string(), last_);
  }

 private:
  const io::Scene& scene_;
  sim::SimConfig config_;
  sim::PanKinematics kin_;
  analysis::MeasureGeometry geometry_;
  render::Renderer renderer_;
  render::ParticleColours colours_;
  figures::Font font_;
  render::TimeMap map_;
  analysis::PeriodAverager strobe_{geometry_};
  std::optional<analysis::BottomVelocityField> bottom_field_;
  std::optional<analysis::SlabVelocityField> section_field_;
  std::string out_dir_;
  std::unique_ptr<io::VideoEncoder> encoder_;
  Image last_;
  long k_ = 0, frame_count_ = 0;
};

}  // namespace

std::unique_ptr<FrameSink> makeMovieSink(const io::Scene& scene, const sim::SimConfig& config,
                                         const std::string& out_dir, double t0, double t_end) {
  return std::make_unique<MovieSink>(scene, config, out_dir, t0, t_end);
}

}  // namespace panflow::app

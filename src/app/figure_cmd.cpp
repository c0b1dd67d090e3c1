#include "figure_cmd.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <sstream>

#include "counted.hpp"
#include "figure_files.hpp"
#include "panflow/analysis/fields.hpp"
#include "panflow/analysis/measures.hpp"
#include "panflow/core/error.hpp"
#include "panflow/figures/figure.hpp"
#include "panflow/io/atomic_file.hpp"
#include "panflow/io/csv.hpp"
#include "panflow/io/png.hpp"
#include "panflow/io/provenance.hpp"
#include "panflow/io/scene.hpp"
#include "panflow/io/snapshot.hpp"
#include "saved_frames.hpp"
#include "simulate.hpp"

namespace panflow::app {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// docs/model.md M4: nothing is averaged over the first 2 s of drive.
constexpr double kTransientDriveTime = 2.0;
// Frame times are sums of intervals: times this close [s] are the same.
constexpr double kTimeTolerance = 1e-9;

std::string timeText(double seconds) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", seconds);
  return buf;
}

// The drive times a velocity figure averages: the frames in (start, end].
struct WindowRequest {
  double start, end;
};

std::string windowOptionsText(const FigureOptions& o) {
  std::ostringstream s;
  s << "--window " << (o.window > 0 ? o.window : kDefaultFigureWindow) << " s";
  if (std::isfinite(o.window_end)) s << ", --window-end " << o.window_end << " s";
  return s.str();
}

// last_drive_time: of the last frame there is (of the file or the run).
WindowRequest windowRequest(const FigureOptions& o, double last_drive_time) {
  const double length = o.window > 0 ? o.window : kDefaultFigureWindow;
  double end = last_drive_time;
  if (std::isfinite(o.window_end)) {
    if (o.window_end > last_drive_time + kTimeTolerance)
      throw InputError("--window-end " + timeText(o.window_end) +
                       ": after the last frame (drive time " + timeText(last_drive_time) +
                       " s); leave --window-end out to end the window there" +
                       (o.from.empty() ? ", or simulate longer (--duration)" : ""));
    end = o.window_end;
  }
  return {end - length, end};
}

InputError emptyWindow(const FigureOptions& o, const WindowRequest& w, double first_drive_time,
                       double last_drive_time, double spacing) {
  return InputError(windowOptionsText(o) + ": no frame has a drive time in (" + timeText(w.start) +
                    ", " + timeText(w.end) + "] s (the frames are " + timeText(spacing) +
                    " s apart, from drive time " + timeText(first_drive_time) + " to " +
                    timeText(last_drive_time) +
                    " s); give a longer --window or another "
                    "--window-end");
}

// On stderr: the window averages the pan at rest or the flow before it is
// steady, or asks for more frames than there are.
void warnAboutWindow(const FigureOptions& o, const WindowRequest& w, double first_drive_time,
                     double spacing, double from, double to, long frames) {
  std::vector<std::string> reasons;
  if (w.start < first_drive_time - spacing + kTimeTolerance)
    reasons.push_back("starts before the first frame (drive time " + timeText(first_drive_time) +
                      " s)");
  if (from < -kTimeTolerance)
    reasons.push_back("reaches into the settle (drive time < 0: the pan at rest)");
  else if (from < kTransientDriveTime - kTimeTolerance)
    reasons.push_back(
        "reaches into the first 2 s of drive, the transient that docs/model.md M4 "
        "leaves out of every average");
  if (reasons.empty()) return;
  std::string text;
  for (std::size_t i = 0; i < reasons.size(); ++i)
    text += (i == 0 ? "" : i + 1 == reasons.size() ? " and " : ", ") + reasons[i];
  std::fprintf(stderr,
               "panflow figure: warning: the window (drive time %s to %s s, %s; %s) %s; "
               "a run of at least 2 s plus the window (--duration) averages the steady flow "
               "only\n",
               timeText(from).c_str(), timeText(to).c_str(),
               counted(static_cast<std::size_t>(frames), "frame").c_str(),
               windowOptionsText(o).c_str(), text.c_str());
}

std::string stateText(const sim::SimConfig& c) {
  std::ostringstream s;
  s.precision(4);
  s << "f = " << c.pan.frequency << " Hz, \u03b1 = " << radToDeg(c.pan.phase_shift) << "\u00b0";
  return s.str();
}

// What a figure averages: velocity fields of the window's frames, or the
// contact-zone pressure of every bottom hit after the transient.
class FieldCollector {
 public:
  FieldCollector(const FigureOptions& o, const sim::SimConfig& config)
      : options_(o),
        config_(config),
        kin_(config.pan),
        geometry_(analysis::MeasureGeometry::fromConfig(config)) {
    if (o.kind == FigureKind::VelocityBottom) {
      bottom_.emplace(kin_, analysis::BottomFieldOptions::forGeometry(geometry_, config.pan));
    } else if (o.kind == FigureKind::VelocitySection || o.kind == FigureKind::Slice) {
      slab_.emplace(kin_, analysis::SlabFieldOptions::forGeometry(
                              geometry_, config.pan,
                              o.follow_normal ? analysis::SlabAzimuth::FollowNormal
                                              : analysis::SlabAzimuth::Fixed,
                              degToRad(o.azimuth_deg)));
    }
  }
  void add(const sim::Frame& f) {
    if (added_ == 0) first_drive_time_ = f.drive_time;
    ++added_;
    if (bottom_) bottom_->add(f);
    if (slab_) slab_->add(f);
    if (pressure_) pressure_->add(f);
    last_ = f;
  }
  void startPressure(double start_time) {
    auto opts = analysis::PressureOptions::forGeometry(geometry_, config_.pan);
    opts.revolutions = options_.revolutions;  // 0: as many as the run gives
    pressure_.emplace(kin_, opts, start_time);
  }
  // The frames averaged, as the subtitles and the CSV say it.
  std::string windowText() const {
    return "drive time " + timeText(first_drive_time_) + "\u2013" + timeText(last_.drive_time) +
           " s (" + counted(static_cast<std::size_t>(frames()), "snapshot") + ")";
  }
  long frames() const {
    return bottom_     ? bottom_->frames()
           : slab_     ? slab_->frames()
           : pressure_ ? pressure_->windows()
                       : 0;
  }

  // Draws the figure and writes <kind>.<format> and <kind>.csv into out.
  void write(const std::string& out, const std::string& source_note) const {
    namespace fs = std::filesystem;
    figures::FigureInfo info;
    info.sigma = config_.material.sigma;
    info.pan_radius = config_.pan.radius;
    const std::string state = stateText(config_);
    analysis::FieldTable table;
    std::optional<figures::Canvas> canvas;
    if (bottom_) {
      const auto field = bottom_->field();
      info.title = state + " \u2014 velocity of the bottom layer";
      figures::Axes probe;
      probe.unit = info.sigma;
      const std::int64_t min_samples =
          figures::arrowFieldScale(probe, field, info.arrows).min_count;
      info.subtitle = "mean lab velocity over " + windowText() + ", seen from above; arrows on " +
                      "columns with at least " + std::to_string(min_samples) + " particle samples" +
                      source_note;
      // model.md M1: the pan orbits counter-clockwise seen from above (f > 0).
      info.rotation_sense = config_.pan.frequency > 0 ? 1 : 0;
      canvas = figures::velocityFigure(field, info);
      table = analysis::toTable(field);
    } else if (slab_ && options_.kind == FigureKind::VelocitySection) {
      const auto field = slab_->field();
      info.title = state + " \u2014 velocity in the vertical section";
      info.subtitle =
          sectionText() + ", " + windowText() + "; arrows show direction only" + source_note;
      info.arrows.length = figures::ArrowLength::Fixed;
      // model.md M1: the bottom through C(t) tilts by gamma towards phi; a
      // fixed section sees it rock about z = 0, one following the normal
      // sees it lowest towards +s.
      if (options_.follow_normal)
        info.section_bottom_slope =
            -std::tan(config_.pan.tilt) * std::cos(degToRad(options_.azimuth_deg));
      if (config_.pan.has_lid) info.lid_height = config_.pan.lid_height;
      canvas = figures::velocityFigure(field, info);
      table = analysis::toTable(field);
    } else if (slab_) {
      canvas = sliceFigure(info, state, source_note);
      table = analysis::toTable(slab_->field());
    } else if (pressure_) {
      const auto map = pressure_->map();
      const auto peak = pressure_->peak();
      const auto angles = figures::contactZoneAngles(config_.pan.phase_shift);
      info.title = state + " \u2014 contact-zone pressure (co-rotating with \u03c9t)";
      std::ostringstream sub;
      sub.precision(3);
      // pressureFigure appends the maximum's text (FigureInfo::peak_marker).
      sub << pressure_->revolutions() << " revolutions, " << pressure_->acceptedHits()
          << " bottom hits";
      info.subtitle = sub.str();
      info.normal_azimuth = angles.normal_azimuth;
      info.rising_from = angles.rising_from;
      info.rising_to = angles.rising_to;
      info.pressure_fill = true;  // labelled contours over a filled map
      canvas = figures::pressureFigure(map, peak, info);
      table = analysis::toTable(map);
    }
    const fs::path dir(out);
    const std::string& name = figureKindName(options_.kind);
    writeFigure(*canvas, dir / name, figureFormats(options_.formats));
    std::vector<std::string> notes;
    if (!pressure_)
      notes.push_back("window: drive_time_start=" + io::formatCsvNumber(first_drive_time_) +
                      " s, drive_time_end=" + io::formatCsvNumber(last_.drive_time) +
                      " s, frames=" + std::to_string(frames()));
    io::CsvWriter csv((dir / (name + ".csv")).string(), table.columns, "", notes);
    for (const auto& row : table.rows) csv.row(row);
    csv.commit();
  }

 private:
  std::string sectionText() const {
    std::ostringstream s;
    s.precision(4);
    if (options_.follow_normal)
      s << "slab one \u03c3 thick through the pan centre, along the pan normal's azimuth";
    else
      s << "slab one \u03c3 thick through the pan centre at azimuth " << options_.azimuth_deg
        << "\u00b0";
    return s.str();
  }

  // The particles of the slab in the last frame, drawn as discs in (s, z),
  // with the slab's mean in-plane velocity (direction only) over them.
  figures::Canvas sliceFigure(figures::FigureInfo& info, const std::string& state,
                              const std::string& source_note) const {
    const auto field = slab_->field();
    const double sigma = config_.material.sigma;
    figures::AxesLayoutOptions lo;
    lo.title = state + " \u2014 cross-section slice";
    lo.subtitle = sectionText() + "; particles of the last snapshot, mean velocity over " +
                  windowText() + source_note;
    lo.x_label = "s / \u03c3";
    lo.y_label = "z / \u03c3";
    const auto& g = field.grid;
    const double x0 = g.x0 / sigma, x1 = (g.x0 + g.nx * g.dx) / sigma;
    const double y0 = g.y0 / sigma, y1 = (g.y0 + g.ny * g.dy) / sigma;
    const int width = info.width;
    figures::ArrowStyle arrows;
    arrows.length = figures::ArrowLength::Fixed;
    {
      // The arrows are coloured by speed: reserve their colour bar.
      const figures::Axes probe =
          figures::Axes::layout({0, 0, width, width}, x0, x1, y0, y1, sigma, lo);
      const figures::ArrowFieldResult scale = figures::arrowFieldScale(probe, field, arrows);
      lo.colour_bar = true;
      lo.colour_min = scale.colour_min, lo.colour_max = scale.colour_max;
      lo.colour_label = arrows.colour_label;
    }
    const int height = figures::Axes::fittedHeight(width, x0, x1, y0, y1, lo);
    figures::Canvas canvas(width, height);
    figures::clearFigure(canvas, lo.style);
    const figures::Axes axes =
        figures::Axes::layout({0, 0, width, height}, x0, x1, y0, y1, sigma, lo);
    // Discs: particles whose centre lies within half a sigma of the mid-plane.
    const double psi = slab_->azimuthAt(last_.time);
    const Vec3 s_hat(std::cos(psi), std::sin(psi), 0);
    const Vec3 origin = kin_.pose(last_.time).centre;
    for (const Vec3& r : last_.position) {
      const Vec3 d = r - origin;
      const double off = d.x() * -s_hat.y() + d.y() * s_hat.x();
      if (std::abs(off) > 0.5 * sigma) continue;
      const double s = d.dot(s_hat) / sigma, z = r.z() / sigma;
      // Cut at the mid-plane: the disc shows the sphere's section there.
      const double radius = std::sqrt(std::max(0.25 - (off / sigma) * (off / sigma), 0.0));
      figures::fillSector(canvas, axes, s, z, 0, radius, 0, 2 * kPi, {200, 200, 205, 255});
      figures::strokeCircle(canvas, axes, s, z, radius, 1.0, {120, 120, 130, 255});
    }
    figures::drawAxes(canvas, axes);
    figures::drawArrowField(canvas, axes, field, arrows);
    return canvas;
  }

  const FigureOptions& options_;
  sim::SimConfig config_;
  sim::PanKinematics kin_;
  analysis::MeasureGeometry geometry_;
  std::optional<analysis::BottomVelocityField> bottom_;
  std::optional<analysis::SlabVelocityField> slab_;
  std::optional<analysis::PressureAccumulator> pressure_;
  sim::Frame last_;
  long added_ = 0;
  double first_drive_time_ = 0;
};

// Frames of a run for the figure: velocity kinds take `count` snapshot times
// from `first`; pressure sees every frame after the transient (bottom hits
// come with whichever frame is next).
class FigureSink final : public FrameSink {
 public:
  FigureSink(FieldCollector& c, bool pressure, double first, double dt, long count,
             double pressure_start)
      : c_(c),
        pressure_(pressure),
        first_(first),
        dt_(dt),
        count_(count),
        pressure_start_(pressure_start) {}
  double nextTime() const override {
    return pressure_ || k_ >= count_ ? kInf : first_ + double(k_) * dt_;
  }
  bool everyFrame() const override { return pressure_; }
  void consume(const sim::Frame& f) override {
    if (pressure_) {
      if (!started_ && f.time >= pressure_start_) c_.startPressure(f.time), started_ = true;
      if (started_) c_.add(f);
      return;
    }
    c_.add(f);
    ++k_;
  }

 private:
  FieldCollector& c_;
  bool pressure_;
  double first_, dt_;
  long count_;
  double pressure_start_;
  long k_ = 0;
  bool started_ = false;
};

}  // namespace

const std::vector<std::string>& figureKinds() {
  static const std::vector<std::string> kinds{"velocity-bottom", "velocity-section", "pressure",
                                              "slice"};
  return kinds;
}

const std::string& figureKindName(FigureKind kind) {
  return figureKinds()[static_cast<std::size_t>(kind)];
}

FigureKind parseFigureKind(const std::string& name) {
  const auto& kinds = figureKinds();
  const auto it = std::find(kinds.begin(), kinds.end(), name);
  if (it == kinds.end())
    throw InputError(
        "--kind " + name +
        ": not a figure kind; valid: velocity-bottom, velocity-section, pressure, slice");
  return static_cast<FigureKind>(it - kinds.begin());
}

int makeFigure(const FigureOptions& o) {
  namespace fs = std::filesystem;
  const std::string& kind_name = figureKindName(o.kind);
  const std::vector<figures::FigureFormat> formats = figureFormats(o.formats);
  std::vector<std::string> sets = o.sets;
  if (o.duration > 0) sets.push_back(io::setting("run.duration", o.duration));
  if (o.kind == FigureKind::Pressure && (o.window > 0 || std::isfinite(o.window_end)))
    throw InputError(
        "--window and --window-end are for the velocity figures: pressure averages every bottom "
        "hit after the 2 s transient (docs/model.md M4), over --revolutions R if given");

  if (!o.from.empty()) {
    if (o.kind == FigureKind::Pressure)
      throw InputError("--kind pressure --from " + o.from +
                       ": snapshot files do not store bottom collisions; run the figure from the "
                       "scene (without --from)");
    io::SnapshotReader reader(o.from);
    const io::Scene scene =
        o.scene.empty()
            ? io::parseEmbeddedScene(reader.header().scene_text, o.from + " (embedded scene)", sets)
            : io::loadScene(o.scene, sets);
    if (reader.frameCount() == 0) throw InputError("snapshot file " + o.from + ": no frames");
    io::checkSnapshotMatchesScene(reader.header(), o.from, scene.sim, scene.source);
    io::setSceneHash(
        io::sceneHash(io::resolvedSceneToml(scene)));  // the figure's PNG and CSV carry it
    sim::SimConfig config = scene.sim;
    const sim::Frame first = reader.read(0);
    config.pan.drive_start = first.time - first.drive_time;
    FieldCollector collector(o, config);
    const std::size_t n = reader.frameCount();
    const double first_drive_time = reader.driveTime(0), last_drive_time = reader.driveTime(n - 1);
    const double spacing = n > 1 ? (last_drive_time - first_drive_time) / double(n - 1) : 0;
    const WindowRequest window = windowRequest(o, last_drive_time);
    std::size_t past = n;  // the window's frames: [begin, past)
    while (past > 0 && reader.driveTime(past - 1) > window.end + kTimeTolerance) --past;
    std::size_t begin = past;
    while (begin > 0 && reader.driveTime(begin - 1) > window.start + kTimeTolerance) --begin;
    if (begin == past) throw emptyWindow(o, window, first_drive_time, last_drive_time, spacing);
    warnAboutWindow(o, window, first_drive_time, spacing, reader.driveTime(begin),
                    reader.driveTime(past - 1), long(past - begin));
    for (std::size_t i = begin; i < past; ++i) {
      if (stopRequested()) return 130;
      const sim::Frame frame = reader.read(i);
      checkFrameFitsScene(frame, scene, "snapshot file " + o.from + ", frame " + std::to_string(i));
      collector.add(frame);
    }
    const fs::path out = o.out_dir.empty() ? fs::path(o.from).parent_path() : fs::path(o.out_dir);
    std::vector<std::string> outputs{kind_name + ".csv"};
    for (figures::FigureFormat f : formats)
      outputs.push_back(kind_name + "." + figures::formatExtension(f));
    io::claimOutputFolder(out.empty() ? "." : out.string(), outputs);
    collector.write(out.string(), " (from " + fs::path(o.from).filename().string() + ")");
    std::fprintf(stderr, "panflow figure: %s (%s) and %s.csv in %s, averaged over %s\n",
                 kind_name.c_str(), formatList(formats).c_str(), kind_name.c_str(),
                 out.string().c_str(), collector.windowText().c_str());
    return 0;
  }

  if (o.kind == FigureKind::Pressure)
    sets.push_back(io::setting("engine.record_bottom_hits", true));

  if (o.kind == FigureKind::Pressure && o.revolutions > 0) {
    // The 2 s transient (M4), then the requested whole revolutions.
    const io::Scene probe = io::loadSceneOrDefault(o.scene, sets);
    if (!(probe.sim.pan.frequency > 0))
      throw InputError("--revolutions needs a moving pan (drive.frequency > 0)");
    sets.push_back(
        io::setting("run.duration", kTransientDriveTime + o.revolutions / probe.sim.pan.frequency));
  }
  sets.push_back(io::setting("output.snapshots", false));
  const io::Scene scene = io::loadSceneOrDefault(o.scene, sets);
  RunOptions options;
  options.progress = o.progress;
  RunPlan plan = planRun(scene, o.out_dir);
  const sim::SimConfig& config = plan.config;
  FieldCollector collector(o, config);
  // The window's frames on the snapshot grid t0 + k dt (the run's frames).
  const double dt = scene.run.snapshot_interval;
  const double drive_start = config.pan.drive_start;
  const long k_end = static_cast<long>(std::floor((plan.t_end - plan.t0 + kTimeTolerance) / dt));
  const WindowRequest window = windowRequest(o, plan.t0 + double(k_end) * dt - drive_start);
  const auto driveTimeOf = [&](long k) { return plan.t0 + double(k) * dt - drive_start; };
  const long k_last = std::min(
      k_end, static_cast<long>(std::floor((window.end - driveTimeOf(0) + kTimeTolerance) / dt)));
  const long k_first = std::max(
      0L, static_cast<long>(std::floor((window.start - driveTimeOf(0) + kTimeTolerance) / dt)) + 1);
  if (o.kind != FigureKind::Pressure) {
    if (k_last < k_first) throw emptyWindow(o, window, driveTimeOf(0), driveTimeOf(k_end), dt);
    warnAboutWindow(o, window, driveTimeOf(0), dt, driveTimeOf(k_first), driveTimeOf(k_last),
                    k_last - k_first + 1);
  }
  // M4 protocol: pressure after the 2 s transient (half a shorter run).
  const double pressure_start =
      config.pan.drive_start +
      (o.revolutions > 0 ? kTransientDriveTime
                         : std::min(kTransientDriveTime, 0.5 * (plan.t_end - drive_start)));
  FrameSinks figure_sink;
  figure_sink.push_back(std::make_unique<FigureSink>(collector, o.kind == FigureKind::Pressure,
                                                     plan.t0 + double(k_first) * dt, dt,
                                                     k_last - k_first + 1, pressure_start));
  const int status = runPlanned(plan, std::move(figure_sink), options).exit_code;
  if (status != 0) return status;
  const std::string out_dir = plan.out_dir.string();
  collector.write(out_dir, "");
  const std::string averaged =
      o.kind == FigureKind::Pressure ? "" : ", averaged over " + collector.windowText();
  std::fprintf(stderr, "panflow figure: %s (%s) and %s.csv in %s%s\n", kind_name.c_str(),
               formatList(formats).c_str(), kind_name.c_str(), out_dir.c_str(), averaged.c_str());
  return 0;
}

}  // namespace panflow::app

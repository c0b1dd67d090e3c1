// Frame consumers of a run. Each asks for frames at its own times; the run
// loop advances the engine to the earliest request and hands the frame to
// every sink that asked for that instant. Outputs are committed only when the
// whole run succeeded.
#pragma once

#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "panflow/analysis/fields.hpp"
#include "panflow/analysis/measures.hpp"
#include "panflow/io/csv.hpp"
#include "panflow/io/snapshot.hpp"
#include "panflow/io/trajectory.hpp"
#include "panflow/sim/frame.hpp"

namespace panflow::app {

class FrameSink {
 public:
  virtual ~FrameSink() = default;
  // Lab time of the next frame wanted; +infinity when done.
  virtual double nextTime() const = 0;
  virtual void consume(const sim::Frame& frame) = 0;
  virtual void commit() {}
  // True for sinks that must see every frame the run makes (bottom hits are
  // handed out once, with whichever frame comes next).
  virtual bool everyFrame() const { return false; }

  // Work a sink does behind the run loop (the movie's frames, drawn and
  // encoded on threads of their own), for the progress line: items done of
  // the total, and the seconds one item takes (measured, or estimated
  // before the first).
  struct Backlog {
    const char* name = "";  // what the items make ("movie", "poster")
    long done = 0, total = 0;
    double seconds_per_item = 0;
  };
  virtual Backlog backlog() const { return {}; }
  // After the last consume(): waits up to `seconds` for that work to finish;
  // true once it has. Rethrows its failure.
  virtual bool waitDone(double /*seconds*/) { return true; }
  // Rethrows the failure of that work, if it failed: asked after every frame,
  // so that the run stops at once rather than at the next frame the sink
  // takes (which may be long after, or never).
  virtual void rethrowFailure() {}
};

// Running mean (NaN without samples).
struct Mean {
  double sum = 0;
  long n = 0;
  void add(double x) { sum += x, ++n; }
  double mean() const { return n ? sum / n : std::nan(""); }
};

// Snapshot times t0 + k dt: measures.csv rows, snapshots.pfs frames (every
// stride-th), and the means after the transient.
class SnapshotSink final : public FrameSink {
 public:
  SnapshotSink(double t0, double dt, const analysis::MeasureGeometry& geometry,
               const sim::PanKinematics& kinematics, double transient,
               std::unique_ptr<io::CsvWriter> csv, std::unique_ptr<io::SnapshotWriter> snapshots,
               long stride);
  double nextTime() const override { return t0_ + k_ * dt_; }
  void consume(const sim::Frame& frame) override;
  void commit() override;
  // The columns of measures.csv, in the order consume() writes them.
  static std::vector<std::string> csvColumns();
  Mean omega_t, omega_r;  // instantaneous, after the transient
  // Bed statistics after the transient, every stats_stride-th snapshot (a
  // 10 ms spacing is plenty for means of a bed that moves on the pan period
  // and keeps the cost of the cube sort out of the run's budget).
  std::vector<analysis::BedStatistics> bed;
  long stats_stride = 1;

 private:
  double t0_, dt_;
  long k_ = 0;
  analysis::MeasureGeometry geometry_;
  const sim::PanKinematics& kin_;
  double transient_;
  std::unique_ptr<io::CsvWriter> csv_;
  std::unique_ptr<io::SnapshotWriter> snapshots_;
  long stride_;
  long stats_count_ = 0;
  sim::EventCounts previous_;
};

// The snapshot file's frames (t0 + k stride dt) as a trajectory other tools
// open (output.trajectory); frame k of the .pfs is frame k of the trajectory.
class TrajectorySink final : public FrameSink {
 public:
  TrajectorySink(double t0, double dt, long stride, std::unique_ptr<io::TrajectoryWriter> writer)
      : t0_(t0), dt_(dt), stride_(stride), writer_(std::move(writer)) {}
  // The same arithmetic as SnapshotSink, so both ask for the same instants.
  double nextTime() const override { return t0_ + static_cast<double>(k_ * stride_) * dt_; }
  void consume(const sim::Frame& frame) override {
    writer_->write(frame, static_cast<std::size_t>(k_++));
  }
  void commit() override { writer_->commit(); }

 private:
  double t0_, dt_;
  long stride_;
  long k_ = 0;
  std::unique_ptr<io::TrajectoryWriter> writer_;
};

// Period marks drive_start + m T: period-averaged circulation (M5).
class PeriodSink final : public FrameSink {
 public:
  PeriodSink(double t0, double drive_start, double period, const analysis::MeasureGeometry& g,
             double transient, std::unique_ptr<io::CsvWriter> csv);
  double nextTime() const override;
  void consume(const sim::Frame& frame) override;
  void commit() override;
  // The columns of period_measures.csv, in the order consume() writes them.
  static std::vector<std::string> csvColumns();
  // The after-transient periods' circulation (for block averages), and the
  // stroboscopic frames (pan phase 0) at their start and end.
  std::vector<double> omega_t_series, omega_r_series;
  std::vector<analysis::RadialZones> zone_series;  // the radial field per period
  sim::Frame first_mark, last_mark;                // empty positions: none yet

 private:
  double drive_start_, period_;
  long m_ = 0;
  analysis::PeriodAverager averager_;
  double transient_;
  std::unique_ptr<io::CsvWriter> csv_;
};

// Every frame after the transient when bottom hits are recorded: the
// direction of the contact zone in the frame turning with omega t (M5), as
// the first angular harmonic of the co-rotated bottom impulses (the
// impulse-weighted mean direction; robust where the single hottest square
// of the map jumps between neighbours), per pan period, so that its
// standard error comes from independent-ish blocks.
class ContactZoneSink final : public FrameSink {
 public:
  ContactZoneSink(double drive_start, double omega, double start_time)
      : drive_start_(drive_start), omega_(omega), start_(start_time) {}
  double nextTime() const override { return std::numeric_limits<double>::infinity(); }
  bool everyFrame() const override { return true; }
  void consume(const sim::Frame& frame) override;
  // Mean direction over the periods [deg, relative to omega t] and its
  // standard error (circular standard deviation of the period directions /
  // sqrt(periods)); NaN without hits (SE: with fewer than 2 periods).
  double azimuthDeg() const;
  double azimuthSeDeg() const;
  long periods() const { return static_cast<long>(blocks_.size()); }

 private:
  // Each period with hits: the direction of its impulse-weighted sum and
  // that sum's length.
  void blockDirections(std::vector<double>& angles, std::vector<double>& impulses) const;

  double drive_start_, omega_, start_;
  std::vector<std::pair<double, double>> blocks_;  // impulse-weighted (cos, sin) sums per period
};

}  // namespace panflow::app

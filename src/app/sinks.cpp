#include "sinks.hpp"

namespace panflow::app {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}

SnapshotSink::SnapshotSink(double t0, double dt, const analysis::MeasureGeometry& geometry,
                           const sim::PanKinematics& kinematics, double transient,
                           std::unique_ptr<io::CsvWriter> csv,
                           std::unique_ptr<io::SnapshotWriter> snapshots, long stride)
    : t0_(t0),
      dt_(dt),
      geometry_(geometry),
      kin_(kinematics),
      transient_(transient),
      csv_(std::move(csv)),
      snapshots_(std::move(snapshots)),
      stride_(stride) {}

std::vector<std::string> SnapshotSink::csvColumns() {
  std::vector<std::string> columns{"time",     "drive_time", "pan_phase",  "omega_t",   "omega_r",
                                   "ke_trans", "ke_rot",     "com_height", "max_height"};
  for (int kind = 0; kind < sim::kEventKinds; ++kind)
    columns.push_back(std::string("events_") +
                      sim::eventKindName(static_cast<sim::EventKind>(kind)));
  return columns;
}

void SnapshotSink::consume(const sim::Frame& frame) {
  const analysis::InstantMeasures im = analysis::measure(frame, geometry_, kin_);
  if (frame.drive_time >= transient_ - 1e-12) {
    omega_t.add(im.omega_t), omega_r.add(im.omega_r);
    if (stats_count_++ % stats_stride == 0)
      bed.push_back(analysis::bedStatistics(frame, geometry_, kin_));
  }
  if (csv_) {
    std::vector<double> row{frame.time, frame.drive_time, frame.pan_phase,
                            im.omega_t, im.omega_r,       im.ke_trans,
                            im.ke_rot,  im.com_height,    im.max_height};
    for (int kind = 0; kind < sim::kEventKinds; ++kind)
      row.push_back(static_cast<double>(frame.counts.by_kind[kind] - previous_.by_kind[kind]));
    csv_->row(row);
  }
  previous_ = frame.counts;
  if (snapshots_ && k_ % stride_ == 0) snapshots_->write(frame);
  ++k_;
}

void SnapshotSink::commit() {
  if (csv_) csv_->commit();
  if (snapshots_) snapshots_->commit();
}

PeriodSink::PeriodSink(double t0, double drive_start, double period,
                       const analysis::MeasureGeometry& g, double transient,
                       std::unique_ptr<io::CsvWriter> csv)
    : drive_start_(drive_start),
      period_(period),
      averager_(g),
      transient_(transient),
      csv_(std::move(csv)) {
  if (std::isfinite(period))
    m_ = static_cast<long>(std::max(0.0, std::ceil((t0 - drive_start) / period - 1e-9)));
}

std::vector<std::string> PeriodSink::csvColumns() {
  return {"period", "time", "drive_time", "omega_t_period", "omega_r_period"};
}

double PeriodSink::nextTime() const {
  return std::isfinite(period_) ? drive_start_ + m_ * period_ : kInf;
}

void PeriodSink::consume(const sim::Frame& frame) {
  if (auto c = averager_.add(frame)) {
    if (csv_)
      csv_->row({static_cast<double>(m_), frame.time, frame.drive_time, c->omega_t, c->omega_r});
    // The period ending here started after the transient.
    if (frame.drive_time - period_ >= transient_ - 1e-12) {
      omega_t_series.push_back(c->omega_t), omega_r_series.push_back(c->omega_r);
      zone_series.push_back(averager_.zones());
      last_mark = frame;
    }
  }
  if (first_mark.position.empty() && frame.drive_time >= transient_ - 1e-12) first_mark = frame;
  ++m_;
}

void PeriodSink::commit() {
  if (csv_) csv_->commit();
}

void ContactZoneSink::consume(const sim::Frame& frame) {
  const double period = 2 * kPi / omega_;
  for (const sim::BottomHit& hit : frame.bottom_hits) {
    if (hit.time < start_) continue;
    const auto block = static_cast<std::size_t>((hit.time - start_) / period);
    if (block >= blocks_.size()) blocks_.resize(block + 1, {0.0, 0.0});
    const double angle = std::atan2(hit.y, hit.x) - omega_ * (hit.time - drive_start_);
    blocks_[block].first += hit.impulse * std::cos(angle);
    blocks_[block].second += hit.impulse * std::sin(angle);
  }
}

void ContactZoneSink::blockDirections(std::vector<double>& angles,
                                      std::vector<double>& impulses) const {
  angles.clear();
  impulses.clear();
  for (const auto& [bc, bs] : blocks_) {
    const double impulse = std::hypot(bc, bs);
    if (impulse == 0) continue;
    angles.push_back(std::atan2(bs, bc));
    impulses.push_back(impulse);
  }
}

double ContactZoneSink::azimuthDeg() const {
  // The mean of the periods' directions weighted by their resultant impulse
  // is the direction of all hits' impulse-weighted sum.
  std::vector<double> angles, impulses;
  blockDirections(angles, impulses);
  return analysis::circularStats(angles, impulses).mean * 180 / kPi;
}

double ContactZoneSink::azimuthSeDeg() const {
  // Each period one unit direction: circular spread / sqrt(periods).
  std::vector<double> angles, impulses;
  blockDirections(angles, impulses);
  if (angles.size() < 2) return std::nan("");
  const analysis::CircularStats stats = analysis::circularStats(angles);
  return stats.spread / std::sqrt(static_cast<double>(stats.samples)) * 180 / kPi;
}

}  // namespace panflow::app

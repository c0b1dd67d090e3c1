#include "panflow/analysis/fields.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include "panflow/core/error.hpp"

namespace panflow::analysis {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

void requirePositive(double value, const char* what) {
  if (!(value > 0) || !std::isfinite(value))
    throw Error(std::string(what) + " must be a positive finite number, got " +
                std::to_string(value));
}

// Cells per side for a span of `length` with cells of `cell`: whole cells,
// tolerant of round-off in length / cell (25.0000000001 is 25).
int cellsFor(double length, double cell) {
  const double n = std::ceil(length / cell - 1e-9);
  if (!(n >= 1) || n > 1e6)
    throw Error("field grid of " + std::to_string(length) + " m with cells of " +
                std::to_string(cell) + " m: need between 1 and 1e6 cells per side");
  return static_cast<int>(n);
}

CircularStats statsFromSums(double c, double s, double w, long n) {
  CircularStats st;
  st.weight = w;
  st.samples = n;
  if (n == 0 || !(w > 0)) {
    st.mean = st.resultant = st.spread = kNaN;
    return st;
  }
  st.mean = std::atan2(s, c);
  st.resultant = std::min(1.0, std::hypot(c, s) / w);
  st.spread = st.resultant > 0 ? std::sqrt(-2 * std::log(st.resultant)) : kInf;
  return st;
}

void checkFrame(const sim::Frame& frame) {
  if (frame.velocity.size() != frame.position.size())
    throw Error("frame at t = " + std::to_string(frame.time) + " has " +
                std::to_string(frame.position.size()) + " positions but " +
                std::to_string(frame.velocity.size()) + " velocities");
}

VectorField meanField(const FieldGrid& grid, const CellSums& sums, std::string x, std::string y,
                      std::string u, std::string v) {
  VectorField f;
  f.grid = grid;
  // (moved in rather than assigned from literals: GCC 12 warns falsely,
  // -Wrestrict, on assigning a short literal to a string)
  f.x_name = std::move(x);
  f.y_name = std::move(y);
  f.u_name = std::move(u);
  f.v_name = std::move(v);
  f.frames = sums.frames();
  const std::size_t n = grid.size();
  f.u.resize(n);
  f.v.resize(n);
  f.count.resize(n);
  for (std::size_t c = 0; c < n; ++c) {
    const std::int64_t k = sums.count(c);
    f.count[c] = k;
    f.u[c] = k > 0 ? sums.sumA(c) / static_cast<double>(k) : kNaN;
    f.v[c] = k > 0 ? sums.sumB(c) / static_cast<double>(k) : kNaN;
  }
  return f;
}

}  // namespace

// --- FieldGrid --------------------------------------------------------------

std::ptrdiff_t FieldGrid::cellIndex(double x, double y) const {
  const double fx = (x - x0) / dx, fy = (y - y0) / dy;
  if (!(fx >= 0 && fx < nx && fy >= 0 && fy < ny)) return -1;  // also rejects NaN
  const int i = std::min(static_cast<int>(fx), nx - 1);
  const int j = std::min(static_cast<int>(fy), ny - 1);
  return static_cast<std::ptrdiff_t>(i) + static_cast<std::ptrdiff_t>(nx) * j;
}

FieldGrid FieldGrid::centred(double half_width, double cell) {
  requirePositive(cell, "field cell size");
  requirePositive(half_width, "field half width");
  FieldGrid g;
  g.nx = g.ny = cellsFor(2 * half_width, cell);
  g.dx = g.dy = cell;
  g.x0 = g.y0 = -0.5 * g.nx * cell;
  return g;
}

// --- tables ----------------------------------------------------------------

FieldTable toTable(const VectorField& f) {
  FieldTable t;
  t.columns = {f.x_name, f.y_name, f.u_name, f.v_name, "count"};
  t.rows.reserve(f.grid.size());
  for (int j = 0; j < f.grid.ny; ++j)
    for (int i = 0; i < f.grid.nx; ++i) {
      const std::size_t c = static_cast<std::size_t>(i) + static_cast<std::size_t>(f.grid.nx) * j;
      t.rows.push_back(
          {f.grid.centreX(i), f.grid.centreY(j), f.u[c], f.v[c], static_cast<double>(f.count[c])});
    }
  return t;
}

FieldTable toTable(const ScalarField& f) {
  FieldTable t;
  t.columns = {f.x_name, f.y_name, f.value_name, "count"};
  t.rows.reserve(f.grid.size());
  for (int j = 0; j < f.grid.ny; ++j)
    for (int i = 0; i < f.grid.nx; ++i) {
      const std::size_t c = static_cast<std::size_t>(i) + static_cast<std::size_t>(f.grid.nx) * j;
      t.rows.push_back(
          {f.grid.centreX(i), f.grid.centreY(j), f.value[c], static_cast<double>(f.count[c])});
    }
  return t;
}

// --- CellSums --------------------------------------------------------------

CellSums::CellSums(std::size_t cells, std::size_t window)
    : sum_a_(cells, 0.0), sum_b_(cells, 0.0), count_(cells, 0), window_(window) {}

void CellSums::addFrame(std::vector<Sample> samples) {
  for (const Sample& s : samples) {
    if (s.cell >= count_.size())
      throw Error("field sample in cell " + std::to_string(s.cell) + " of a grid of " +
                  std::to_string(count_.size()) + " cells");
    sum_a_[s.cell] += s.a;
    sum_b_[s.cell] += s.b;
    ++count_[s.cell];
  }
  if (window_ == 0) {
    ++frames_;
    return;
  }
  ring_.push_back(std::move(samples));
  if (ring_.size() > window_) {
    for (const Sample& s : ring_.front()) {
      if (--count_[s.cell] == 0) {
        sum_a_[s.cell] = sum_b_[s.cell] = 0;  // exact: nothing left in the cell
      } else {
        sum_a_[s.cell] -= s.a;
        sum_b_[s.cell] -= s.b;
      }
    }
    ring_.pop_front();
    if (++expired_ >= window_) rebuild();
  }
  frames_ = static_cast<long>(ring_.size());
}

void CellSums::rebuild() {
  std::fill(sum_a_.begin(), sum_a_.end(), 0.0);
  std::fill(sum_b_.begin(), sum_b_.end(), 0.0);
  std::fill(count_.begin(), count_.end(), 0);
  for (const auto& frame : ring_)
    for (const Sample& s : frame) {
      sum_a_[s.cell] += s.a;
      sum_b_[s.cell] += s.b;
      ++count_[s.cell];
    }
  expired_ = 0;
}

void CellSums::clear() {
  ring_.clear();
  expired_ = 0;
  frames_ = 0;
  rebuild();
}

// --- bottom layer ----------------------------------------------------------

BottomFieldOptions BottomFieldOptions::forGeometry(const MeasureGeometry& geometry,
                                                   const sim::PanParams& pan,
                                                   PlanCoordinates coordinates) {
  BottomFieldOptions o;
  o.cell = geometry.sigma;
  o.layer_height = geometry.sigma;
  o.coordinates = coordinates;
  o.half_width = coordinates == PlanCoordinates::Lab ? geometry.pan_radius + pan.orbit_radius
                                                     : geometry.pan_radius;
  return o;
}

BottomVelocityField::BottomVelocityField(const sim::PanKinematics& kinematics,
                                         const BottomFieldOptions& options)
    : kin_(kinematics),
      options_(options),
      grid_(FieldGrid::centred(options.half_width, options.cell)),
      sums_(grid_.size(), options.window) {
  requirePositive(options.layer_height, "bottom layer height");
}

void BottomVelocityField::add(const sim::Frame& frame) {
  checkFrame(frame);
  const sim::PanPose pose = kin_.pose(frame.time);
  const double d = kin_.bottomOffset();
  const bool pan = options_.coordinates == PlanCoordinates::Pan;
  const Eigen::Matrix3d qt = kin_.orientation(pose).transpose();
  std::vector<CellSums::Sample> samples;
  for (std::size_t k = 0; k < frame.position.size(); ++k) {
    const Vec3& r = frame.position[k];
    const Vec3& v = frame.velocity[k];
    if (!(pose.normal.dot(r) - d < options_.layer_height)) continue;  // M5: bottom layer
    std::ptrdiff_t cell;
    double a, b;
    if (pan) {
      const Vec3 p = qt * (r - pose.centre);
      const Vec3 w = qt * v;
      cell = grid_.cellIndex(p.x(), p.y());
      a = w.x();
      b = w.y();
    } else {
      cell = grid_.cellIndex(r.x(), r.y());
      a = v.x();
      b = v.y();
    }
    if (cell >= 0) samples.push_back({static_cast<std::uint32_t>(cell), a, b});
  }
  sums_.addFrame(std::move(samples));
}

VectorField BottomVelocityField::field() const {
  return meanField(grid_, sums_, "x", "y", "vx", "vy");
}

// --- vertical slab ---------------------------------------------------------

SlabFieldOptions SlabFieldOptions::forGeometry(const MeasureGeometry& geometry,
                                               const sim::PanParams& /*pan*/, SlabAzimuth mode,
                                               double azimuth) {
  SlabFieldOptions o;
  const double s = geometry.sigma;
  o.cell = o.thickness = s;
  o.half_width = geometry.pan_radius;
  o.z_min = -s;
  o.z_max = o.z_min + s * std::ceil((3 * geometry.bed_depth - o.z_min) / s - 1e-9);
  o.mode = mode;
  o.azimuth = azimuth;
  return o;
}

SlabVelocityField::SlabVelocityField(const sim::PanKinematics& kinematics,
                                     const SlabFieldOptions& options)
    : kin_(kinematics), options_(options), sums_(0, 0) {
  requirePositive(options.cell, "slab cell size");
  requirePositive(options.thickness, "slab thickness");
  requirePositive(options.half_width, "slab half width");
  if (!(options.z_max > options.z_min) || !std::isfinite(options.z_min) ||
      !std::isfinite(options.z_max))
    throw Error("slab z range must have z_max > z_min, got [" + std::to_string(options.z_min) +
                ", " + std::to_string(options.z_max) + "]");
  grid_.nx = cellsFor(2 * options.half_width, options.cell);
  grid_.ny = cellsFor(options.z_max - options.z_min, options.cell);
  grid_.dx = grid_.dy = options.cell;
  grid_.x0 = -0.5 * grid_.nx * options.cell;
  grid_.y0 = options.z_min;
  sums_ = CellSums(grid_.size(), options.window);
}

double SlabVelocityField::azimuthAt(double time) const {
  if (options_.mode == SlabAzimuth::Fixed) return options_.azimuth;
  return kin_.pose(time).phi + options_.azimuth;
}

void SlabVelocityField::add(const sim::Frame& frame) {
  checkFrame(frame);
  const double psi = azimuthAt(frame.time);
  const double cs = std::cos(psi), sn = std::sin(psi);
  double ox = 0, oy = 0;
  if (options_.origin == SlabOrigin::PanCentre) {
    const sim::PanPose pose = kin_.pose(frame.time);
    ox = pose.centre.x();
    oy = pose.centre.y();
  }
  const double half = 0.5 * options_.thickness;
  std::vector<CellSums::Sample> samples;
  for (std::size_t k = 0; k < frame.position.size(); ++k) {
    const Vec3& r = frame.position[k];
    const double hx = r.x() - ox, hy = r.y() - oy;
    const double q = -sn * hx + cs * hy;  // distance from the mid-plane
    if (!(std::abs(q) < half)) continue;
    const double s = cs * hx + sn * hy;
    const std::ptrdiff_t cell = grid_.cellIndex(s, r.z());
    if (cell < 0) continue;
    const Vec3& v = frame.velocity[k];
    samples.push_back({static_cast<std::uint32_t>(cell), cs * v.x() + sn * v.y(), v.z()});
  }
  sums_.addFrame(std::move(samples));
}

VectorField SlabVelocityField::field() const {
  return meanField(grid_, sums_, "s", "z", "vs", "vz");
}

// --- contact-zone pressure -------------------------------------------------

PressureOptions PressureOptions::forGeometry(const MeasureGeometry& geometry,
                                             const sim::PanParams& /*pan*/) {
  PressureOptions o;
  o.cell = geometry.sigma;
  o.half_width = geometry.pan_radius;
  return o;
}

PressureAccumulator::PressureAccumulator(const sim::PanKinematics& kinematics,
                                         const PressureOptions& options, double start_time)
    : kin_(kinematics), options_(options) {
  period_ = kin_.period();
  if (!(kin_.omega() > 0) || !std::isfinite(period_))
    throw Error(
        "contact-zone pressure needs a driven pan (frequency > 0): the map turns with omega t");
  requirePositive(options.window_fraction, "pressure window fraction");
  if (!(options.revolutions >= 0) || !std::isfinite(options.revolutions))
    throw Error("pressure revolutions must be >= 0 (0: no end), got " +
                std::to_string(options.revolutions));
  if (options.block_windows < 1)
    throw Error("pressure block_windows must be >= 1, got " +
                std::to_string(options.block_windows));
  if (!std::isfinite(start_time)) throw Error("pressure start time must be finite");
  grid_ = FieldGrid::centred(options.half_width, options.cell);
  window_ = options.window_fraction * period_;
  start_ = covered_ = start_time;
  end_ = options.revolutions > 0 ? start_time + options.revolutions * period_ : kInf;
  impulse_.assign(grid_.size(), 0.0);
  hits_.assign(grid_.size(), 0);
  block_impulse_.assign(grid_.size(), 0.0);
  block_mark_.assign(grid_.size(), 0);
}

double PressureAccumulator::driveAngle(double t) const {
  double a = std::fmod(kin_.omega() * kin_.driveTime(t), 2 * kPi);
  if (a < 0) a += 2 * kPi;
  return a;
}

long PressureAccumulator::windows() const {
  return static_cast<long>(std::floor(duration() / window_ + 1e-9));
}

void PressureAccumulator::add(const sim::Frame& frame) {
  addHits(frame.bottom_hits);
  advanceTo(frame.time);
}

void PressureAccumulator::addHits(std::span<const sim::BottomHit> hits) {
  for (const sim::BottomHit& h : hits) addHit(h);
}

void PressureAccumulator::addHit(const sim::BottomHit& hit) {
  if (!(hit.time >= start_ && hit.time < end_) || !std::isfinite(hit.impulse)) {
    ++ignored_;
    return;
  }
  ++accepted_;
  total_impulse_ += hit.impulse;
  // Rotate about the pan centre by -theta so that theta = omega t lies along +x.
  const double theta = driveAngle(hit.time);
  const double c = std::cos(theta), s = std::sin(theta);
  const double x = c * hit.x + s * hit.y;
  const double y = -s * hit.x + c * hit.y;
  const double r = std::hypot(x, y);
  if (r > 0) {
    hit_c_ += hit.impulse * x / r;
    hit_s_ += hit.impulse * y / r;
    hit_w_ += hit.impulse;
  }
  const long block = blockOf(hit.time);
  if (block > block_) {
    closeBlock();
    block_ = block;
  }
  const std::ptrdiff_t cell = grid_.cellIndex(x, y);
  if (cell >= 0) {
    impulse_[cell] += hit.impulse;
    ++hits_[cell];
    grid_impulse_ += hit.impulse;
    if (block == block_) {
      if (!block_mark_[cell]) {
        block_mark_[cell] = 1;
        block_touched_.push_back(static_cast<std::uint32_t>(cell));
      }
      block_impulse_[cell] += hit.impulse;
    }
  }
  covered_ = std::max(covered_, std::min(hit.time, end_));
}

long PressureAccumulator::blockOf(double t) const {
  return static_cast<long>(std::floor((t - start_) / (window_ * options_.block_windows)));
}

void PressureAccumulator::advanceTo(double t) {
  covered_ = std::max(covered_, std::min(t, end_));
  if (covered_ >= end_) {  // the last block is complete; nothing may reopen it
    closeBlock();
    block_ = std::numeric_limits<long>::max();
    return;
  }
  // Every block before the one containing covered_ is complete.
  const long current = blockOf(covered_);
  if (current > block_) {
    closeBlock();
    block_ = current;
  }
}

void PressureAccumulator::closeBlock() {
  if (block_touched_.empty()) return;
  // The block's co-rotating map is block_impulse_ (a common factor of window
  // duration and area does not move its maximum); lowest index wins ties.
  std::uint32_t best = block_touched_.front();
  for (std::uint32_t c : block_touched_)
    if (block_impulse_[c] > block_impulse_[best] ||
        (block_impulse_[c] == block_impulse_[best] && c < best))
      best = c;
  const int i = static_cast<int>(best % static_cast<std::uint32_t>(grid_.nx));
  const int j = static_cast<int>(best / static_cast<std::uint32_t>(grid_.nx));
  const double x = grid_.centreX(i), y = grid_.centreY(j);
  const double r = std::hypot(x, y);
  if (r > 0) {  // a maximum in a square centred on the pan centre has no azimuth
    bmax_c_ += x / r;
    bmax_s_ += y / r;
    ++bmax_n_;
  }
  for (std::uint32_t c : block_touched_) {
    block_impulse_[c] = 0;
    block_mark_[c] = 0;
  }
  block_touched_.clear();
}

ScalarField PressureAccumulator::map() const {
  ScalarField f;
  f.grid = grid_;
  f.value_name = std::string("pressure");
  f.count = hits_;
  const double norm = duration() * grid_.dx * grid_.dy;
  f.value.resize(grid_.size());
  for (std::size_t c = 0; c < grid_.size(); ++c) f.value[c] = norm > 0 ? impulse_[c] / norm : kNaN;
  return f;
}

PressurePeak PressureAccumulator::peak() const {
  PressurePeak p;
  std::ptrdiff_t best = -1;
  for (std::size_t c = 0; c < grid_.size(); ++c)
    if (hits_[c] > 0 && (best < 0 || impulse_[c] > impulse_[best]))
      best = static_cast<std::ptrdiff_t>(c);
  const double norm = duration() * grid_.dx * grid_.dy;
  if (best < 0 || !(norm > 0)) {
    p.azimuth = p.radius = p.value = kNaN;
  } else {
    const double x = grid_.centreX(static_cast<int>(best % grid_.nx));
    const double y = grid_.centreY(static_cast<int>(best / grid_.nx));
    p.azimuth = std::atan2(y, x);
    p.radius = std::hypot(x, y);
    p.value = impulse_[best] / norm;
  }
  p.block_maxima = statsFromSums(bmax_c_, bmax_s_, static_cast<double>(bmax_n_), bmax_n_);
  p.weighted_hits = statsFromSums(hit_c_, hit_s_, hit_w_, accepted_);
  return p;
}

CircularStats circularStats(std::span<const double> angles, std::span<const double> weights) {
  if (!weights.empty() && weights.size() != angles.size())
    throw Error("circularStats: " + std::to_string(angles.size()) + " angles but " +
                std::to_string(weights.size()) + " weights");
  double c = 0, s = 0, w = 0;
  for (std::size_t k = 0; k < angles.size(); ++k) {
    const double wk = weights.empty() ? 1.0 : weights[k];
    c += wk * std::cos(angles[k]);
    s += wk * std::sin(angles[k]);
    w += wk;
  }
  return statsFromSums(c, s, w, static_cast<long>(angles.size()));
}

std::vector<BottomArrowAnchor> bottomArrowAnchors(const VectorField& field,
                                                  const sim::PanKinematics& kinematics,
                                                  const sim::PanPose& pose, double sigma) {
  std::vector<BottomArrowAnchor> anchors;
  const double lift = kinematics.bottomOffset() + sigma;
  for (std::size_t c = 0; c < field.grid.size(); ++c) {
    if (field.count[c] == 0) continue;
    const double x = field.grid.centreX(static_cast<int>(c % field.grid.nx));
    const double y = field.grid.centreY(static_cast<int>(c / field.grid.nx));
    // Height of the plane n.r = d + sigma under (x, y).
    const double z = (lift - pose.normal.x() * x - pose.normal.y() * y) / pose.normal.z();
    anchors.push_back({c, Vec3(x, y, z)});
  }
  return anchors;
}

double bottomArrowLengthPerSpeed(const VectorField& field, const sim::PanKinematics& kinematics,
                                 const sim::PanParams& pan) {
  const double speed_scale = std::max(pan.orbit_radius * kinematics.omega(), 1e-3);
  return 2 * field.grid.dx / speed_scale;
}

}  // namespace panflow::analysis

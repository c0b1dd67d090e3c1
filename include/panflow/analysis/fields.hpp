// Fields of model.md M5, accumulated from frames (nothing flows back into the
// engine): mean velocity of the layer nearest the bottom seen from above, mean
// velocity in a vertical slab through the pan centre, and the contact-zone
// pressure in coordinates turning with the drive (direction theta = omega t
// along +x). Every field converts to a table of columns and rows (cell
// centres, values, sample counts) that the app writes with io::CsvWriter; this
// library does not depend on io.
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <span>
#include <string>
#include <vector>

#include "panflow/analysis/measures.hpp"
#include "panflow/sim/frame.hpp"
#include "panflow/sim/kinematics.hpp"
#include "panflow/sim/params.hpp"

namespace panflow::analysis {

// Default averaging of the velocity fields (M5): 400 snapshots 1 ms apart.
// The accumulators take whatever frames they are fed; these are for callers.
inline constexpr int kFieldSnapshots = 400;
inline constexpr double kFieldSnapshotInterval = 1e-3;  // [s]

// A regular grid of nx x ny rectangular cells; cell (i, j) spans
// [x0 + i dx, x0 + (i+1) dx) x [y0 + j dy, y0 + (j+1) dy). Cells are stored
// with i fastest: index = i + nx j.
struct FieldGrid {
  int nx = 0, ny = 0;
  double x0 = 0, y0 = 0;  // lower-left corner of cell (0, 0)
  double dx = 0, dy = 0;

  std::size_t size() const { return static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny); }
  double centreX(int i) const { return x0 + (i + 0.5) * dx; }
  double centreY(int j) const { return y0 + (j + 0.5) * dy; }
  // Index of the cell containing (x, y), or -1 outside the grid (or NaN).
  std::ptrdiff_t cellIndex(double x, double y) const;

  // Square cells of edge `cell` covering [-half_width, half_width] in both
  // directions, centred on the origin: n = ceil(2 half_width / cell) cells
  // per side. Throws panflow::Error unless cell > 0 and half_width > 0.
  static FieldGrid centred(double half_width, double cell);
};

// Mean of a two-component vector per cell: the mean over all samples
// (particle-frames) that fell in the cell, so a frame with more particles in
// the cell weighs more. Values are NaN where count == 0.
struct VectorField {
  FieldGrid grid;
  std::vector<double> u, v;         // mean components, index i + nx j
  std::vector<std::int64_t> count;  // samples (particle-frames) per cell
  long frames = 0;                  // frames in the average
  // Column names for tables: coordinates and components, e.g. x,y,vx,vy.
  std::string x_name = "x", y_name = "y", u_name = "u", v_name = "v";
};

// A scalar per cell. `count` is the number of samples (for the pressure: of
// bottom hits) behind each value.
struct ScalarField {
  FieldGrid grid;
  std::vector<double> value;
  std::vector<std::int64_t> count;
  std::string x_name = "x", y_name = "y", value_name = "value";
};

// Columns and rows of a field, ready for io::CsvWriter: one row per cell,
// i fastest (rows in index order), all cells including empty ones (NaN values,
// count 0). Vector fields: x, y, u, v, count; scalar fields: x, y, value,
// count (names from the field; the count column is "count").
struct FieldTable {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;
};
FieldTable toTable(const VectorField& field);
FieldTable toTable(const ScalarField& field);

// Per-cell sums of a two-component quantity over frames, with an optional
// trailing window of the last `window` frames (0: keep every frame). With a
// window each frame's contributions are kept in a ring and subtracted when
// they expire; the sums are rebuilt from the ring after every `window`
// expirations so round-off cannot drift (amortised cost O(samples per frame)),
// and a cell whose count falls to 0 has its sums reset to exactly 0.
class CellSums {
 public:
  struct Sample {
    std::uint32_t cell;
    double a, b;
  };
  CellSums(std::size_t cells, std::size_t window);

  void addFrame(std::vector<Sample> samples);
  void clear();

  std::size_t cells() const { return count_.size(); }
  std::size_t window() const { return window_; }
  long frames() const { return frames_; }  // frames currently in the sums
  double sumA(std::size_t c) const { return sum_a_[c]; }
  double sumB(std::size_t c) const { return sum_b_[c]; }
  std::int64_t count(std::size_t c) const { return count_[c]; }

 private:
  void rebuild();
  std::vector<double> sum_a_, sum_b_;
  std::vector<std::int64_t> count_;
  std::deque<std::vector<Sample>> ring_;
  std::size_t window_;
  std::size_t expired_ = 0;  // expirations since the last rebuild
  long frames_ = 0;
};

// ---------------------------------------------------------------------------
// (a) The layer nearest the bottom, seen from above (M5).

enum class PlanCoordinates {
  // Lab x, y of the particle centre on a grid centred on the lab z axis (the
  // pan centre at rest), mean lab velocity (vx, vy): the paper's figure.
  Lab,
  // Pan coordinates (toPan: origin at C(t), axes fixed to the pan, which does
  // not spin), lab velocity expressed on the pan axes.
  Pan,
};

// The bottom-layer arrows of a movie frame (render.overlay = "bottom-arrows"):
// one per occupied cell of `field`, its tail at the cell centre one sigma
// above the bottom plane of `pose` (on top of the bottom layer); a velocity
// v gives the arrow v * length_per_speed, two cells long at the pan's
// orbital speed A_c omega.
struct BottomArrowAnchor {
  std::size_t cell;
  Vec3 tail;
};
std::vector<BottomArrowAnchor> bottomArrowAnchors(const VectorField& field,
                                                  const sim::PanKinematics& kinematics,
                                                  const sim::PanPose& pose, double sigma);
double bottomArrowLengthPerSpeed(const VectorField& field, const sim::PanKinematics& kinematics,
                                 const sim::PanParams& pan);

struct BottomFieldOptions {
  double cell = 0.0115;        // column edge [m] (M5: sigma)
  double half_width = 0.1495;  // grid covers [-half_width, half_width]^2 [m] (R + A_c)
  // A particle is in the layer when its centre height above the bottom plane,
  // n . r - d (d = kinematics.bottomOffset()), is below this [m] (sigma: the
  // layer touching the bottom, whose centres sit at sigma/2).
  double layer_height = 0.0115;
  PlanCoordinates coordinates = PlanCoordinates::Lab;
  std::size_t window = 0;  // trailing window in frames, 0 = all frames

  // cell = layer_height = sigma; half_width = R + A_c (Lab: the pan orbits)
  // or R (Pan).
  static BottomFieldOptions forGeometry(const MeasureGeometry& geometry, const sim::PanParams& pan,
                                        PlanCoordinates coordinates = PlanCoordinates::Lab);
};

class BottomVelocityField {
 public:
  // Throws panflow::Error on a non-positive cell, half width or layer height.
  BottomVelocityField(const sim::PanKinematics& kinematics, const BottomFieldOptions& options);

  // One snapshot: every particle in the layer adds its velocity to its column.
  void add(const sim::Frame& frame);
  void clear() { sums_.clear(); }

  // Mean velocity per column; columns x, y, vx, vy, count.
  VectorField field() const;
  long frames() const { return sums_.frames(); }
  const FieldGrid& grid() const { return grid_; }
  const BottomFieldOptions& options() const { return options_; }

 private:
  sim::PanKinematics kin_;
  BottomFieldOptions options_;
  FieldGrid grid_;
  CellSums sums_;
};

// ---------------------------------------------------------------------------
// (b) A vertical slab through the pan centre (M5).

enum class SlabAzimuth {
  Fixed,         // direction s at lab azimuth `azimuth`
  FollowNormal,  // direction s at phi(t) + azimuth, phi = omega t - alpha the
                 // azimuth of the bottom normal's tilt (M1): with azimuth 0, s
                 // points to where the bottom is lowest
};

enum class SlabOrigin {
  PanCentre,  // the slab's vertical mid-plane contains C(t); s measured from C(t)
  LabAxis,    // the mid-plane contains the lab z axis; s measured from it
};

struct SlabFieldOptions {
  double cell = 0.0115;         // cell edge in s and z [m] (sigma)
  double thickness = 0.0115;    // slab thickness [m] (sigma), centred on the mid-plane
  double half_width = 0.14375;  // s covers [-half_width, half_width] [m] (R)
  double z_min = -0.0115;       // lab z range of the grid [m]; the bottom at C is z = 0
  double z_max = 0.138;         // (3 H for the paper's bed)
  SlabAzimuth mode = SlabAzimuth::Fixed;
  double azimuth = 0;  // [rad], see SlabAzimuth
  SlabOrigin origin = SlabOrigin::PanCentre;
  std::size_t window = 0;  // trailing window in frames, 0 = all frames

  // cell = thickness = sigma, half_width = R, z from -sigma to 3 H rounded up
  // to whole cells.
  static SlabFieldOptions forGeometry(const MeasureGeometry& geometry, const sim::PanParams& pan,
                                      SlabAzimuth mode = SlabAzimuth::Fixed, double azimuth = 0);
};

// Cells sigma x sigma in (s, z): s the signed horizontal coordinate along the
// slab direction s_hat = (cos psi, sin psi, 0) from the origin, z the lab height. A
// particle is in the slab when its centre's horizontal distance from the
// mid-plane is below thickness / 2. Values are the in-plane components of the
// lab velocity, (v . s_hat, v_z).
class SlabVelocityField {
 public:
  // Throws panflow::Error on a non-positive cell, thickness or width, or
  // z_max <= z_min.
  SlabVelocityField(const sim::PanKinematics& kinematics, const SlabFieldOptions& options);

  void add(const sim::Frame& frame);
  void clear() { sums_.clear(); }

  // Slab azimuth psi at lab time t.
  double azimuthAt(double time) const;
  // Mean in-plane velocity per cell; columns s, z, vs, vz, count.
  VectorField field() const;
  long frames() const { return sums_.frames(); }
  const FieldGrid& grid() const { return grid_; }
  const SlabFieldOptions& options() const { return options_; }

 private:
  sim::PanKinematics kin_;
  SlabFieldOptions options_;
  FieldGrid grid_;
  CellSums sums_;
};

// ---------------------------------------------------------------------------
// Contact-zone pressure (M5).

// Circular statistics of a set of angles (optionally weighted): mean
// direction in (-pi, pi], mean resultant length Rbar in [0, 1] and circular
// standard deviation sqrt(-2 ln Rbar) (infinite when Rbar = 0, NaN with no
// samples).
struct CircularStats {
  double mean = 0;
  double resultant = 0;
  double spread = 0;
  double weight = 0;  // total weight (the number of samples if unweighted)
  long samples = 0;
};

struct PressureOptions {
  double cell = 0.0115;           // square edge [m] (sigma)
  double half_width = 0.14375;    // grid covers [-half_width, half_width]^2 in pan coordinates [m]
  double window_fraction = 0.05;  // window length as a fraction of the pan period
  // Averaging length in pan revolutions from the start time: hits in
  // [start, start + revolutions T) are taken, later ones ignored, and
  // complete() turns true once the covered time reaches the end. 0: no end.
  double revolutions = 300;
  // Windows per block for the spread of the maximum's azimuth: each block's
  // co-rotating map gives one maximum azimuth. 1: per window (M5); larger
  // blocks are less dominated by counting noise when hits are sparse.
  int block_windows = 1;

  // cell = sigma, half_width = R (contact points lie within R - sigma/2).
  static PressureOptions forGeometry(const MeasureGeometry& geometry, const sim::PanParams& pan);
};

// The peak of the averaged co-rotating map and the spread of its azimuth.
struct PressurePeak {
  // The cell of the largest mean pressure in the averaged map: its centre's
  // azimuth relative to theta = omega t, in (-pi, pi], its radius and value.
  double azimuth = 0, radius = 0, value = 0;
  // Azimuths (relative to omega t) of the maximum cell of every block's map
  // (blocks of block_windows windows that received hits on the grid; a block
  // whose maximum is the square centred on the pan centre has no azimuth and
  // is left out). Ties go to the lowest cell index.
  CircularStats block_maxima;
  // Impulse-weighted azimuths of the individual co-rotated hits (all
  // accepted hits, on the grid or not). Its mean direction is that of the
  // first angular harmonic of the pressure; its spread includes the uniform
  // background, so it is wide even for a sharp peak.
  CircularStats weighted_hits;
};

// Bottom hits (sim::BottomHit, pan coordinates, impulse along the normal) are
// binned into squares of the pan bottom after rotating each hit's position
// about the pan centre by -theta(t_hit), theta = omega * drive time: the
// direction theta = omega t lies along +x at every instant, which is the
// per-window rotation of M5 done exactly for each hit instead of resampling
// whole window maps. Windows of window_fraction periods are counted from the
// start time. The averaged map is the time-mean pressure,
//   p = sum of impulses / (duration sigma^2),
// duration the time covered (start to the latest frame or advanceTo); over
// whole windows this equals the mean of the per-window maps
// (sum / window duration / sigma^2). Squares without hits have pressure 0.
class PressureAccumulator {
 public:
  // Averaging starts at lab time start_time; earlier hits are ignored.
  // Throws panflow::Error for a static pan (no co-rotating frame), a
  // non-positive cell, width or window fraction, or block_windows < 1.
  PressureAccumulator(const sim::PanKinematics& kinematics, const PressureOptions& options,
                      double start_time);

  // The frame's bottom hits (the hits since the previous frame), then the
  // covered time is advanced to frame.time.
  void add(const sim::Frame& frame);
  void addHits(std::span<const sim::BottomHit> hits);
  // One hit; extends the covered time to the hit's time if later. Hits are
  // expected in non-decreasing time; a hit earlier than the current block
  // still enters the map and the totals but not the block maxima.
  void addHit(const sim::BottomHit& hit);
  // Declares that every hit up to lab time t has been handed over.
  void advanceTo(double t);

  // Mean pressure per square [Pa]; columns x, y, pressure, count (hits).
  // NaN everywhere while no time is covered.
  ScalarField map() const;
  PressurePeak peak() const;

  double startTime() const { return start_; }
  double endTime() const { return end_; }  // infinity without an end
  double duration() const { return covered_ - start_; }
  double revolutions() const { return duration() / period_; }
  long windows() const;  // whole windows covered
  bool complete() const { return covered_ >= end_; }
  double windowLength() const { return window_; }
  // Momentum bookkeeping: everything accepted (time within [start, end)),
  // the part that landed on the grid, hits accepted and ignored.
  double totalImpulse() const { return total_impulse_; }
  double gridImpulse() const { return grid_impulse_; }
  long acceptedHits() const { return accepted_; }
  long ignoredHits() const { return ignored_; }
  const FieldGrid& grid() const { return grid_; }
  const PressureOptions& options() const { return options_; }

  // Angle theta = omega * drive time at lab time t, reduced to [0, 2 pi).
  double driveAngle(double t) const;

 private:
  void closeBlock();
  long blockOf(double t) const;
  sim::PanKinematics kin_;
  PressureOptions options_;
  FieldGrid grid_;
  double period_, window_, start_, end_, covered_;
  std::vector<double> impulse_;     // per cell, whole run
  std::vector<std::int64_t> hits_;  // per cell, whole run
  double total_impulse_ = 0, grid_impulse_ = 0;
  long accepted_ = 0, ignored_ = 0;
  // Current block.
  long block_ = -1;
  std::vector<double> block_impulse_;
  std::vector<std::uint32_t> block_touched_;
  std::vector<std::uint8_t> block_mark_;
  // Block maxima and weighted hit azimuth sums.
  double bmax_c_ = 0, bmax_s_ = 0;
  long bmax_n_ = 0;
  double hit_c_ = 0, hit_s_ = 0, hit_w_ = 0;
};

// Circular statistics of angles with weights (empty weights: all 1).
CircularStats circularStats(std::span<const double> angles, std::span<const double> weights = {});

}  // namespace panflow::analysis

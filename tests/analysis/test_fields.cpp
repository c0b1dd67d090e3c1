// Velocity fields, contact-zone pressure and contours (model.md M5) on
// synthetic frames whose answer is known.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <utility>

#include "panflow/analysis/contours.hpp"
#include "panflow/analysis/fields.hpp"
#include "panflow/core/error.hpp"

using namespace panflow;
using namespace panflow::analysis;
using sim::Frame;
using sim::PanKinematics;

namespace {

sim::SimConfig config() {
  sim::SimConfig c;  // the paper's defaults: sigma 11.5 mm, R 12.5 sigma, f 25.5 Hz, alpha 144 deg
  return c;
}

// Lab point at horizontal (x, y) whose centre is `h` above the bottom plane at time t.
Vec3 atHeight(const PanKinematics& kin, double t, double x, double y, double h) {
  const sim::PanPose p = kin.pose(t);
  const double z = (kin.bottomOffset() + h - p.normal.x() * x - p.normal.y() * y) / p.normal.z();
  return Vec3(x, y, z);
}

void push(Frame& f, const Vec3& r, const Vec3& v) {
  f.position.push_back(r);
  f.velocity.push_back(v);
  f.spin.push_back(Vec3::Zero());
}

std::size_t idx(const FieldGrid& g, int i, int j) {
  return static_cast<std::size_t>(i) + static_cast<std::size_t>(g.nx) * j;
}

// Frames of a horizontal flow v(r) in the bottom layer: every 1 ms, one
// particle at a random point of every column whose centre lies inside the pan
// (at sigma/2 above the bottom), plus a decoy above the layer moving the other
// way (it must not count).
template <class Flow>
BottomVelocityField bottomFieldOf(Flow flow, int frames, std::mt19937& rng) {
  const sim::SimConfig c = config();
  const PanKinematics kin(c.pan);
  const MeasureGeometry geo = MeasureGeometry::fromConfig(c);
  BottomVelocityField field(kin, BottomFieldOptions::forGeometry(geo, c.pan));
  const FieldGrid& g = field.grid();
  const double sigma = c.material.sigma;
  std::uniform_real_distribution<double> u(0, 1);
  for (int k = 0; k < frames; ++k) {
    Frame f;
    f.time = 2.0 + 1e-3 * k;
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) {
        if (std::hypot(g.centreX(i), g.centreY(j)) > c.pan.radius) continue;
        const double x = g.x0 + (i + u(rng)) * g.dx, y = g.y0 + (j + u(rng)) * g.dy;
        const Vec3 v = flow(x, y);
        push(f, atHeight(kin, f.time, x, y, 0.5 * sigma), v + Vec3(0, 0, 0.2));
        push(f, atHeight(kin, f.time, x, y, 1.5 * sigma), -5 * v);
      }
    field.add(f);
  }
  return field;
}

}  // namespace

TEST(FieldGrid, CentredGridCoversThePan) {
  const sim::SimConfig c = config();
  const double sigma = c.material.sigma;
  const FieldGrid g = FieldGrid::centred(c.pan.radius, sigma);  // 2R = 25 sigma exactly
  EXPECT_EQ(g.nx, 25);
  EXPECT_EQ(g.ny, 25);
  EXPECT_NEAR(g.x0, -12.5 * sigma, 1e-15);
  EXPECT_NEAR(g.centreX(12), 0.0, 1e-15);
  EXPECT_EQ(g.cellIndex(0, 0), static_cast<std::ptrdiff_t>(idx(g, 12, 12)));
  EXPECT_EQ(g.cellIndex(-12.4 * sigma, 12.4 * sigma), static_cast<std::ptrdiff_t>(idx(g, 0, 24)));
  EXPECT_EQ(g.cellIndex(12.6 * sigma, 0), -1);
  EXPECT_EQ(g.cellIndex(std::nan(""), 0), -1);
  EXPECT_THROW(FieldGrid::centred(1, 0), Error);
}

// Rigid rotation v = Omega z x r: every arrow tangential, counter-clockwise,
// magnitude Omega d (d the column centre's distance from the axis) within the
// sampling error; the decoys above the layer are excluded; columns outside the
// pan have no samples and NaN values.
TEST(BottomField, RigidRotationGivesTangentialCounterClockwiseArrows) {
  std::mt19937 rng(1);
  const double omega = 3.0;
  const int frames = 400;
  const BottomVelocityField bf = bottomFieldOf(
      [&](double x, double y) { return Vec3(-omega * y, omega * x, 0); }, frames, rng);
  const VectorField f = bf.field();
  const FieldGrid& g = f.grid;
  const double sigma = config().material.sigma, radius = config().pan.radius;
  EXPECT_EQ(f.frames, frames);
  EXPECT_EQ(f.u_name, "vx");
  int checked = 0, empty = 0;
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      const std::size_t c = idx(g, i, j);
      const double x = g.centreX(i), y = g.centreY(j), d = std::hypot(x, y);
      if (d > radius) {
        EXPECT_EQ(f.count[c], 0);
        EXPECT_TRUE(std::isnan(f.u[c]) && std::isnan(f.v[c]));
        ++empty;
        continue;
      }
      ASSERT_EQ(f.count[c], frames) << i << "," << j;  // one layer sample per frame
      // mean v = Omega z x (mean position); the mean position is within
      // ~0.02 sigma of the centre for 400 uniform samples.
      const double tol = 0.1 * omega * sigma;
      EXPECT_NEAR(f.u[c], -omega * y, tol);
      EXPECT_NEAR(f.v[c], omega * x, tol);
      if (d < sigma) continue;
      const double tangential = (-y * f.u[c] + x * f.v[c]) / d;
      const double radial = (x * f.u[c] + y * f.v[c]) / d;
      EXPECT_GT(tangential, 0);  // counter-clockwise
      EXPECT_NEAR(tangential, omega * d, tol);
      EXPECT_LT(std::abs(radial), tol);
      ++checked;
    }
  EXPECT_GT(checked, 400);
  EXPECT_GT(empty, 50);
}

TEST(BottomField, RadialOutflowPointsOutward) {
  std::mt19937 rng(2);
  const double speed = 0.1;
  const BottomVelocityField bf = bottomFieldOf(
      [&](double x, double y) {
        const double r = std::hypot(x, y);
        return r > 0 ? Vec3(speed * x / r, speed * y / r, 0) : Vec3::Zero();
      },
      100, rng);
  const VectorField f = bf.field();
  const FieldGrid& g = f.grid;
  const double sigma = config().material.sigma;
  int checked = 0;
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      const std::size_t c = idx(g, i, j);
      const double x = g.centreX(i), y = g.centreY(j), d = std::hypot(x, y);
      if (f.count[c] == 0 || d < 2 * sigma) continue;
      const double radial = (x * f.u[c] + y * f.v[c]) / d;
      const double tangential = (-y * f.u[c] + x * f.v[c]) / d;
      EXPECT_GT(radial, 0.9 * speed) << i << "," << j;
      EXPECT_LT(std::abs(tangential), 0.2 * speed) << i << "," << j;
      ++checked;
    }
  EXPECT_GT(checked, 300);
}

// Pan coordinates: a flow given in pan coordinates (positions toPan, lab
// velocity on the pan axes) comes back in the same coordinates.
TEST(BottomField, PanCoordinatesFollowThePan) {
  const sim::SimConfig c = config();
  const PanKinematics kin(c.pan);
  const MeasureGeometry geo = MeasureGeometry::fromConfig(c);
  BottomFieldOptions o = BottomFieldOptions::forGeometry(geo, c.pan, PlanCoordinates::Pan);
  EXPECT_DOUBLE_EQ(o.half_width, c.pan.radius);
  BottomVelocityField field(kin, o);
  const FieldGrid& g = field.grid();
  const double sigma = c.material.sigma;
  // A shear v = (a y, 0) in pan axes, sampled at one point of each cell,
  // offset from its centre by 0.35 sigma in x and y (lab binning, shifted by
  // C(t) of magnitude A_c = 0.5 sigma, would put many samples next door).
  const double a = 2.0, off = 0.35 * sigma;
  for (int k = 0; k < 50; ++k) {
    Frame f;
    f.time = 1.0 + 1.7e-3 * k;
    const sim::PanPose pose = kin.pose(f.time);
    const Eigen::Matrix3d q = kin.orientation(pose);
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) {
        const Vec3 p(g.centreX(i) + off, g.centreY(j) - off, 0.5 * sigma);
        if (std::hypot(p.x(), p.y()) > c.pan.radius - 0.5 * sigma) continue;
        push(f, kin.toLab(pose, p), q * Vec3(a * p.y(), 0, 0.3));
      }
    field.add(f);
  }
  const VectorField vf = field.field();
  int checked = 0;
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      const std::size_t cc = idx(g, i, j);
      if (vf.count[cc] == 0) continue;
      EXPECT_EQ(vf.count[cc], 50);
      EXPECT_NEAR(vf.u[cc], a * (g.centreY(j) - off), 1e-9);
      EXPECT_NEAR(vf.v[cc], 0.0, 1e-9);
      ++checked;
    }
  EXPECT_GT(checked, 400);
}

TEST(Fields, EmptyCellsAreNaNWithCountZeroAndTablesListEveryCell) {
  const sim::SimConfig c = config();
  const PanKinematics kin(c.pan);
  const MeasureGeometry geo = MeasureGeometry::fromConfig(c);
  BottomVelocityField bf(kin, BottomFieldOptions::forGeometry(geo, c.pan));
  Frame f;
  f.time = 1.0;
  push(f, atHeight(kin, f.time, 0.02, -0.03, 0.5 * c.material.sigma), Vec3(0.1, 0.2, 0));
  bf.add(f);
  const VectorField vf = bf.field();
  const std::ptrdiff_t hit = vf.grid.cellIndex(0.02, -0.03);
  ASSERT_GE(hit, 0);
  long nonempty = 0;
  for (std::size_t k = 0; k < vf.grid.size(); ++k) {
    if (static_cast<std::ptrdiff_t>(k) == hit) {
      EXPECT_EQ(vf.count[k], 1);
      EXPECT_DOUBLE_EQ(vf.u[k], 0.1);
      EXPECT_DOUBLE_EQ(vf.v[k], 0.2);
      ++nonempty;
    } else {
      EXPECT_EQ(vf.count[k], 0);
      EXPECT_TRUE(std::isnan(vf.u[k]) && std::isnan(vf.v[k]));
    }
  }
  EXPECT_EQ(nonempty, 1);

  const FieldTable t = toTable(vf);
  EXPECT_EQ(t.columns, (std::vector<std::string>{"x", "y", "vx", "vy", "count"}));
  ASSERT_EQ(t.rows.size(), vf.grid.size());
  const auto& row = t.rows[static_cast<std::size_t>(hit)];
  EXPECT_NEAR(row[0], vf.grid.centreX(static_cast<int>(hit % vf.grid.nx)), 1e-15);
  EXPECT_NEAR(row[1], vf.grid.centreY(static_cast<int>(hit / vf.grid.nx)), 1e-15);
  EXPECT_LT(std::abs(row[0] - 0.02), 0.5 * vf.grid.dx + 1e-15);
  EXPECT_LT(std::abs(row[1] + 0.03), 0.5 * vf.grid.dy + 1e-15);
  EXPECT_EQ(row[2], 0.1);
  EXPECT_EQ(row[4], 1.0);
  EXPECT_TRUE(std::isnan(t.rows[0][2]));
  EXPECT_EQ(t.rows[0][4], 0.0);

  // Slab and pressure tables have their own names.
  SlabVelocityField sf(kin, SlabFieldOptions::forGeometry(geo, c.pan));
  EXPECT_EQ(toTable(sf.field()).columns, (std::vector<std::string>{"s", "z", "vs", "vz", "count"}));
  PressureAccumulator pa(kin, PressureOptions::forGeometry(geo, c.pan), 1.0);
  const ScalarField pm = pa.map();
  EXPECT_EQ(toTable(pm).columns, (std::vector<std::string>{"x", "y", "pressure", "count"}));
  EXPECT_TRUE(std::isnan(pm.value[0]));  // no time covered yet
}

// Slab through the pan centre with v_z = +c for s > 0 and -c for s < 0, an
// in-plane horizontal component a and a large perpendicular one (not in-plane:
// must not show); decoys just outside the slab move the other way.
namespace {
void fillSlab(Frame& f, const PanKinematics& kin, double psi, std::mt19937& rng, double sigma,
              double radius, double a, double c) {
  const sim::PanPose pose = kin.pose(f.time);
  const Vec3 sh(std::cos(psi), std::sin(psi), 0), ph(-std::sin(psi), std::cos(psi), 0);
  std::uniform_real_distribution<double> us(-radius, radius), uq(-0.45 * sigma, 0.45 * sigma),
      uz(0.5 * sigma, 4 * sigma), uo(0.55 * sigma, 2 * sigma);
  const Vec3 o(pose.centre.x(), pose.centre.y(), 0);
  for (int k = 0; k < 200; ++k) {
    const double s = us(rng), z = uz(rng);
    const double sign = s > 0 ? 1 : -1;
    push(f, o + s * sh + uq(rng) * ph + Vec3(0, 0, z), a * sh + 5.0 * ph + Vec3(0, 0, sign * c));
    const double side = k % 2 ? 1 : -1;
    push(f, o + s * sh + side * uo(rng) * ph + Vec3(0, 0, z),
         -10 * sign * c * Vec3::UnitZ() - 3 * a * sh);
  }
}

void checkSlab(const VectorField& vf, double a, double c, double sigma, int* checked) {
  const FieldGrid& g = vf.grid;
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      const std::size_t k = idx(g, i, j);
      const double s = g.centreX(i);
      if (vf.count[k] == 0 || std::abs(s) < sigma) continue;
      EXPECT_NEAR(vf.v[k], s > 0 ? c : -c, 1e-9) << "s = " << s << " z = " << g.centreY(j);
      EXPECT_NEAR(vf.u[k], a, 1e-9);
      ++*checked;
    }
}
}  // namespace

TEST(SlabField, KnownFlowGivesTheRightSigns) {
  const sim::SimConfig cfg = config();
  const PanKinematics kin(cfg.pan);
  const MeasureGeometry geo = MeasureGeometry::fromConfig(cfg);
  const double sigma = cfg.material.sigma, psi = degToRad(30);
  SlabVelocityField sf(kin, SlabFieldOptions::forGeometry(geo, cfg.pan, SlabAzimuth::Fixed, psi));
  EXPECT_DOUBLE_EQ(sf.azimuthAt(3.0), psi);
  EXPECT_NEAR(sf.grid().y0, -sigma, 1e-15);
  EXPECT_GE(sf.grid().y0 + sf.grid().ny * sf.grid().dy, 3 * geo.bed_depth - 1e-12);
  std::mt19937 rng(4);
  const double a = 0.03, c = 0.25;
  for (int k = 0; k < 100; ++k) {
    Frame f;
    f.time = 2.0 + 1e-3 * k;
    fillSlab(f, kin, psi, rng, sigma, cfg.pan.radius, a, c);
    sf.add(f);
  }
  int checked = 0;
  checkSlab(sf.field(), a, c, sigma, &checked);
  EXPECT_GT(checked, 40);
}

// The slab turning with the normal's azimuth phi(t) = omega t - alpha: the flow
// is laid out along phi(t) at every frame, over a whole period; a slab fixed at
// the first frame's azimuth would mix directions.
TEST(SlabField, TurningSlabFollowsTheNormalAzimuth) {
  const sim::SimConfig cfg = config();
  const PanKinematics kin(cfg.pan);
  const MeasureGeometry geo = MeasureGeometry::fromConfig(cfg);
  const double sigma = cfg.material.sigma, offset = degToRad(-20);
  SlabVelocityField turning(
      kin, SlabFieldOptions::forGeometry(geo, cfg.pan, SlabAzimuth::FollowNormal, offset));
  SlabVelocityField fixed(kin, SlabFieldOptions::forGeometry(geo, cfg.pan, SlabAzimuth::Fixed,
                                                             kin.pose(2.0).phi + offset));
  std::mt19937 rng(5);
  const double a = -0.02, c = 0.4;
  const int frames = 40;
  for (int k = 0; k < frames; ++k) {
    Frame f;
    f.time = 2.0 + kin.period() * k / frames;
    EXPECT_NEAR(turning.azimuthAt(f.time), kin.pose(f.time).phi + offset, 1e-12);
    fillSlab(f, kin, turning.azimuthAt(f.time), rng, sigma, cfg.pan.radius, a, c);
    turning.add(f);
    fixed.add(f);
  }
  int checked = 0;
  checkSlab(turning.field(), a, c, sigma, &checked);
  EXPECT_GT(checked, 40);
  // The fixed slab sees the flow only near its own azimuth: no longer pure.
  const VectorField ff = fixed.field();
  double worst = 0;
  for (std::size_t k = 0; k < ff.grid.size(); ++k)
    if (ff.count[k] > 0) worst = std::max(worst, std::abs(std::abs(ff.v[k]) - c));
  EXPECT_GT(worst, 0.1 * c);
}

// Trailing window: the field is that of the last K frames only.
TEST(Fields, TrailingWindowForgetsOldFrames) {
  const sim::SimConfig c = config();
  const PanKinematics kin(c.pan);
  const MeasureGeometry geo = MeasureGeometry::fromConfig(c);
  const double sigma = c.material.sigma;
  BottomFieldOptions o = BottomFieldOptions::forGeometry(geo, c.pan);
  o.window = 3;
  BottomVelocityField windowed(kin, o);
  std::mt19937 rng(6);
  std::uniform_real_distribution<double> ur(-0.1, 0.1), uv(-1, 1);
  auto frameAt = [&](int k, bool old_region) {
    Frame f;
    f.time = 1.0 + 1e-3 * k;
    for (int p = 0; p < 300; ++p) {
      const double x = ur(rng), y = old_region ? -0.13 : ur(rng);
      push(f, atHeight(kin, f.time, x, y, 0.5 * sigma), Vec3(uv(rng), uv(rng), 0));
    }
    return f;
  };
  // Two old frames fill a strip at y = -0.13 that later frames never visit.
  windowed.add(frameAt(0, true));
  windowed.add(frameAt(1, true));
  std::vector<Frame> later;
  for (int k = 2; k < 40; ++k) {
    later.push_back(frameAt(k, false));
    windowed.add(later.back());
    EXPECT_EQ(windowed.frames(), std::min(k + 1, 3));
  }
  o.window = 0;
  BottomVelocityField fresh(kin, o);
  for (std::size_t k = later.size() - 3; k < later.size(); ++k) fresh.add(later[k]);
  const VectorField a = windowed.field(), b = fresh.field();
  EXPECT_EQ(a.frames, 3);
  const std::ptrdiff_t strip = a.grid.cellIndex(0.0, -0.13);
  ASSERT_GE(strip, 0);
  EXPECT_EQ(a.count[strip], 0);
  EXPECT_TRUE(std::isnan(a.u[strip]));
  for (std::size_t k = 0; k < a.grid.size(); ++k) {
    ASSERT_EQ(a.count[k], b.count[k]) << k;
    if (b.count[k] == 0) {
      EXPECT_TRUE(std::isnan(a.u[k]));
      continue;
    }
    EXPECT_NEAR(a.u[k], b.u[k], 1e-12);
    EXPECT_NEAR(a.v[k], b.v[k], 1e-12);
  }
}

// --- contact-zone pressure --------------------------------------------------

namespace {
// Random hits on the pan bottom (pan coordinates, within R - sigma/2).
sim::BottomHit randomHit(std::mt19937& rng, double t, double radius) {
  std::uniform_real_distribution<double> u(0, 1);
  const double r = radius * std::sqrt(u(rng)), a = 2 * kPi * u(rng);
  return {t, r * std::cos(a), r * std::sin(a), 1e-3 * (0.1 + u(rng))};
}
}  // namespace

TEST(Pressure, ConservesTheMomentumHandedToIt) {
  const sim::SimConfig c = config();
  const PanKinematics kin(c.pan);
  const MeasureGeometry geo = MeasureGeometry::fromConfig(c);
  PressureOptions o = PressureOptions::forGeometry(geo, c.pan);
  o.revolutions = 10;
  const double start = 1.0, period = kin.period(), sigma = c.material.sigma;
  PressureAccumulator full(kin, o, start);
  PressureOptions small_opts = o;
  small_opts.half_width = 5 * sigma;  // part of the bottom is off this grid
  PressureAccumulator small(kin, small_opts, start);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0, 1);
  double handed = 0;
  long handed_n = 0, before = 0;
  const int frames = static_cast<int>(std::ceil(12 * period / 1e-3));
  for (int k = 0; k < frames; ++k) {
    Frame f;
    f.time = start - 0.5 * period + 1e-3 * (k + 1);
    std::vector<double> times;
    for (int h = 0; h < 30; ++h) times.push_back(f.time - 1e-3 * u(rng));
    std::sort(times.begin(), times.end());
    for (double t : times) {
      f.bottom_hits.push_back(randomHit(rng, t, c.pan.radius - 0.5 * sigma));
      if (t >= start && t < start + 10 * period) {
        handed += f.bottom_hits.back().impulse;
        ++handed_n;
      } else if (t < start) {
        ++before;
      }
    }
    full.add(f);
    small.add(f);
  }
  EXPECT_GT(before, 0);
  EXPECT_TRUE(full.complete());
  EXPECT_NEAR(full.duration(), 10 * period, 1e-12);
  EXPECT_NEAR(full.revolutions(), 10.0, 1e-9);
  EXPECT_EQ(full.windows(), 200);
  EXPECT_EQ(full.acceptedHits(), handed_n);
  EXPECT_NEAR(full.totalImpulse(), handed, 1e-12 * handed);
  EXPECT_NEAR(full.gridImpulse(), handed, 1e-12 * handed);
  for (const PressureAccumulator* acc : {&full, &small}) {
    const ScalarField m = acc->map();
    double sum = 0;
    long hits = 0;
    for (std::size_t k = 0; k < m.grid.size(); ++k) {
      sum += m.value[k] * m.grid.dx * m.grid.dy * acc->duration();
      hits += m.count[k];
      EXPECT_GE(m.value[k], 0.0);
    }
    EXPECT_NEAR(sum, acc->gridImpulse(), 1e-10 * handed);
    EXPECT_EQ(acc->totalImpulse(), full.totalImpulse());
    if (acc == &full) {
      EXPECT_EQ(hits, handed_n);
    }
  }
  EXPECT_LT(small.gridImpulse(), 0.5 * handed);  // the small grid misses most hits
}

// A hot spot at azimuth theta0 relative to omega t: hits generated at
// pan-frame angle omega tau + theta0 (tau the drive time; the drive starts at
// 0.5 s so lab time would be wrong by half a turn) over many periods, on a
// uniform background. In the co-rotating map the maximum sits at +x rotated by
// theta0, and the reported azimuths are theta0 within a cell's angle.
TEST(Pressure, HotSpotEndsUpAtItsAzimuthInTheCoRotatingMap) {
  sim::SimConfig c = config();
  c.pan.drive_start = 0.5;
  const PanKinematics kin(c.pan);
  const MeasureGeometry geo = MeasureGeometry::fromConfig(c);
  const double sigma = c.material.sigma, period = kin.period(), w = kin.omega();
  const double theta0 = degToRad(130), r0 = 8 * sigma;
  const double start = 2.0;
  PressureOptions o = PressureOptions::forGeometry(geo, c.pan);
  o.revolutions = 60;
  PressureAccumulator acc(kin, o, start);
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> u(0, 1);
  std::normal_distribution<double> jitter(0, 0.25 * sigma);
  const int frames = static_cast<int>(std::ceil(60 * period / 1e-3)) + 2;
  for (int k = 0; k < frames; ++k) {
    Frame f;
    f.time = start + 1e-3 * (k + 1);
    std::vector<double> times;
    for (int h = 0; h < 40; ++h) times.push_back(f.time - 1e-3 * u(rng));
    std::sort(times.begin(), times.end());
    for (std::size_t h = 0; h < times.size(); ++h) {
      const double t = times[h];
      if (h % 4 == 0) {  // one hit in four on the hot spot
        const double a = w * (t - c.pan.drive_start) + theta0;
        f.bottom_hits.push_back({t, r0 * std::cos(a) + jitter(rng), r0 * std::sin(a) + jitter(rng),
                                 2e-3 * (0.5 + u(rng))});
      } else {
        f.bottom_hits.push_back(randomHit(rng, t, c.pan.radius - 0.5 * sigma));
      }
    }
    acc.add(f);
  }
  ASSERT_TRUE(acc.complete());
  const ScalarField m = acc.map();
  const PressurePeak p = acc.peak();
  const double cell_angle = sigma / r0;
  EXPECT_NEAR(p.azimuth, theta0, cell_angle);
  EXPECT_NEAR(p.radius, r0, sigma);
  // The maximum's cell is the one containing r0 (cos theta0, sin theta0).
  const std::ptrdiff_t spot = m.grid.cellIndex(r0 * std::cos(theta0), r0 * std::sin(theta0));
  ASSERT_GE(spot, 0);
  EXPECT_NEAR(p.value, m.value[spot], 0.3 * p.value);
  // Far from the spot (opposite side) the pressure is the background only.
  const std::ptrdiff_t opposite = m.grid.cellIndex(-r0 * std::cos(theta0), -r0 * std::sin(theta0));
  EXPECT_LT(m.value[opposite], 0.2 * p.value);
  // Spread of the maximum: per-window maxima and impulse-weighted hits.
  EXPECT_EQ(p.block_maxima.samples, acc.windows());
  EXPECT_NEAR(std::remainder(p.block_maxima.mean - theta0, 2 * kPi), 0.0, cell_angle);
  EXPECT_LT(p.block_maxima.spread, 0.5);
  EXPECT_NEAR(std::remainder(p.weighted_hits.mean - theta0, 2 * kPi), 0.0, cell_angle);
  EXPECT_GT(p.weighted_hits.spread, p.block_maxima.spread);  // the background widens it
}

TEST(Pressure, RejectsAStaticPanAndBadOptions) {
  sim::SimConfig c = config();
  const MeasureGeometry geo = MeasureGeometry::fromConfig(c);
  PressureOptions o = PressureOptions::forGeometry(geo, c.pan);
  c.pan.frequency = 0;
  EXPECT_THROW(PressureAccumulator(PanKinematics(c.pan), o, 0.0), Error);
  c.pan.frequency = 20;
  o.block_windows = 0;
  EXPECT_THROW(PressureAccumulator(PanKinematics(c.pan), o, 0.0), Error);
}

TEST(Circular, StatsOfKnownAngles) {
  const std::vector<double> a = {0.1, -0.1, 0.1, -0.1};
  const CircularStats s = circularStats(a);
  EXPECT_NEAR(s.mean, 0.0, 1e-15);
  EXPECT_NEAR(s.resultant, std::cos(0.1), 1e-15);
  EXPECT_NEAR(s.spread, std::sqrt(-2 * std::log(std::cos(0.1))), 1e-12);  // ~0.1 for small spread
  // Wraps correctly around +-pi.
  const std::vector<double> b = {kPi - 0.05, -kPi + 0.05};
  EXPECT_NEAR(std::abs(circularStats(b).mean), kPi, 1e-12);
  EXPECT_TRUE(std::isnan(circularStats({}).mean));
}

// --- contours ---------------------------------------------------------------

TEST(Contours, CircleEndpointsLieOnTheCircleAndChainExactly) {
  const double dx = 0.1, dy = 0.07, x0 = -2, y0 = -1.75, r = 1.3;
  const int nx = 41, ny = 51;
  std::vector<double> f(static_cast<std::size_t>(nx) * ny);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const double x = x0 + i * dx, y = y0 + j * dy;
      f[static_cast<std::size_t>(i) + static_cast<std::size_t>(nx) * j] = x * x + y * y;
    }
  const std::vector<Segment> segs = contourSegments(f, nx, ny, x0, y0, dx, dy, r * r);
  ASSERT_GT(segs.size(), 50u);
  std::map<std::pair<double, double>, int> uses;
  double length = 0;
  for (const Segment& s : segs) {
    for (const Point2& p : {s.a, s.b}) {
      EXPECT_LT(std::abs(std::hypot(p.x, p.y) - r), 0.5 * std::min(dx, dy)) << p.x << "," << p.y;
      ++uses[{p.x, p.y}];
    }
    length += std::hypot(s.b.x - s.a.x, s.b.y - s.a.y);
  }
  // A closed curve: every endpoint is shared by exactly two segments.
  for (const auto& [p, n] : uses) EXPECT_EQ(n, 2) << p.first << "," << p.second;
  EXPECT_NEAR(length, 2 * kPi * r, 0.01 * 2 * kPi * r);
}

TEST(Contours, LinearInterpolationOnEdges) {
  // f = x: the level-0.537 contour is the vertical line x = 0.537.
  const int nx = 5, ny = 4;
  std::vector<double> f;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) f.push_back(0.25 * i);
  const auto segs = contourSegments(f, nx, ny, 0, 0, 0.25, 1.0, 0.537);
  ASSERT_EQ(segs.size(), 3u);
  for (const Segment& s : segs) {
    EXPECT_NEAR(s.a.x, 0.537, 1e-12);
    EXPECT_NEAR(s.b.x, 0.537, 1e-12);
    EXPECT_NEAR(std::abs(s.b.y - s.a.y), 1.0, 1e-12);
  }
  EXPECT_TRUE(contourSegments(f, nx, ny, 0, 0, 0.25, 1.0, 5.0).empty());
  EXPECT_THROW(contourSegments(f, nx, ny + 1, 0, 0, 1, 1, 0.5), Error);
}

TEST(Contours, SaddlesAreResolvedByTheCentreValue) {
  // Corners (0,0) and (1,1) high, (1,0) and (0,1) low; centre value 0.5.
  const std::vector<double> f = {1, 0, 0, 1};
  auto nearest = [](const Segment& s) {  // corner nearest the segment's midpoint
    const double mx = 0.5 * (s.a.x + s.b.x), my = 0.5 * (s.a.y + s.b.y);
    return std::make_pair(std::round(mx), std::round(my));
  };
  // Level below the centre: the high corners are joined, the lows cut off.
  auto low = contourSegments(f, 2, 2, 0, 0, 1, 1, 0.4);
  ASSERT_EQ(low.size(), 2u);
  std::vector<std::pair<double, double>> got = {nearest(low[0]), nearest(low[1])};
  std::sort(got.begin(), got.end());
  EXPECT_EQ(got, (std::vector<std::pair<double, double>>{{0, 1}, {1, 0}}));
  // Level above the centre: the high corners are cut off.
  auto high = contourSegments(f, 2, 2, 0, 0, 1, 1, 0.6);
  ASSERT_EQ(high.size(), 2u);
  got = {nearest(high[0]), nearest(high[1])};
  std::sort(got.begin(), got.end());
  EXPECT_EQ(got, (std::vector<std::pair<double, double>>{{0, 0}, {1, 1}}));
  // The other diagonal, and NaN corners skip the square.
  EXPECT_EQ(contourSegments(std::vector<double>{0, 1, 1, 0}, 2, 2, 0, 0, 1, 1, 0.4).size(), 2u);
  EXPECT_TRUE(
      contourSegments(std::vector<double>{1, 0, std::nan(""), 1}, 2, 2, 0, 0, 1, 1, 0.4).empty());
}

TEST(Contours, NiceLevels) {
  EXPECT_EQ(contourLevels(0, 1, 5), (std::vector<double>{0.2, 0.4, 0.6, 0.8}));
  EXPECT_EQ(contourLevels(0, 1, 9),
            (std::vector<double>{0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9}));
  EXPECT_EQ(contourLevels(-3.7, 12.2, 6), (std::vector<double>{-2.5, 0, 2.5, 5, 7.5, 10}));
  EXPECT_EQ(contourLevels(120, 980, 4), (std::vector<double>{200, 400, 600, 800}));
  const auto tiny = contourLevels(1.5e-7, 9.5e-7, 8);
  ASSERT_FALSE(tiny.empty());
  EXPECT_LE(tiny.size(), 8u);
  for (double v : tiny) EXPECT_TRUE(v > 1.5e-7 && v < 9.5e-7);
  EXPECT_TRUE(contourLevels(1, 1, 5).empty());
  EXPECT_TRUE(contourLevels(0, 1, 0).empty());
  EXPECT_TRUE(contourLevels(0, std::nan(""), 3).empty());
}

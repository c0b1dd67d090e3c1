// Measures of model.md M5, computed from frames (nothing flows back into the
// engine): circulation rates omega_t and omega_r, energies, bed heights.
#pragma once

#include <optional>
#include <vector>

#include "panflow/sim/frame.hpp"
#include "panflow/sim/kinematics.hpp"
#include "panflow/sim/params.hpp"

namespace panflow::analysis {

// Geometry of the measures (M5): bed depth H from the volume fraction 0.58,
// the omega_r ring at r_o = 0.75 R, h_o = 0.75 H above the bottom.
struct MeasureGeometry {
  double sigma, mass;
  double pan_radius;
  double bed_depth;    // H
  double ring_radius;  // r_o
  double ring_height;  // h_o, lab z of the ring (bottom height on the axis + 0.75 H)
  static MeasureGeometry fromConfig(const sim::SimConfig& config);
};

struct InstantMeasures {
  double omega_t = 0, omega_r = 0;  // instantaneous lab-frame velocities [rad/s]
  double ke_trans = 0, ke_rot = 0;  // [J]
  double com_height = 0;            // mean centre height above the bottom plane [m]
  double max_height = 0;            // highest centre above the bottom plane [m]
};

// omega_t and omega_r of one set of velocities at positions (M5).
struct Circulation {
  double omega_t = 0, omega_r = 0;
};
Circulation circulation(const std::vector<Vec3>& position, const std::vector<Vec3>& velocity,
                        const MeasureGeometry& geometry);

InstantMeasures measure(const sim::Frame& frame, const MeasureGeometry& geometry,
                        const sim::PanKinematics& kinematics);

// Bed statistics of one frame (regimes over (f, alpha), docs/model.md M5); heights are
// centre heights above the bottom plane n(t).x = d.
struct BedStatistics {
  double com_height = 0;     // mean height [m]
  double height_spread = 0;  // standard deviation of the heights [m]
  // Fraction of particles with centre more than 2 H above the bottom (H the
  // bed depth of MeasureGeometry): the gas criterion of regime.hpp.
  double far_fraction = 0;
  // Granular temperature T = <|v_i - u_c|^2> / 3 [m^2/s^2]: u_c the mean
  // velocity of the particles in particle i's lab-frame cube of edge
  // 2 sigma at this instant, so collective motion (the pan's orbit, the
  // circulation) does not count as agitation. Particles alone in their cube
  // are left out (their fluctuation is undefined); 0 if none remain.
  double granular_temperature = 0;
};
BedStatistics bedStatistics(const sim::Frame& frame, const MeasureGeometry& geometry,
                            const sim::PanKinematics& kinematics);

// The period-averaged radial velocity field resolved in space: the mean
// radial velocity v . r_hat of the particles in six zones of the meridional
// plane, inner (distance from the z axis below R / sqrt 2: half the bottom's
// area) and outer, times the lower, middle and upper third of the particles
// by height above the bottom (thirds by rank, so they follow an expanded
// bed). One roll of either sense has opposite signs in the lower and upper
// thirds and one sign across both radii; two counter-rotating rolls change
// sign along the radius or twice along the height (regime.hpp). A zone
// without particles reads 0.
struct RadialZones {
  static constexpr int kLayers = 3, kRings = 2;
  double v[kLayers][kRings] = {};  // [lower, middle, upper][inner, outer] [m/s]
};
RadialZones radialZones(const std::vector<Vec3>& position, const std::vector<Vec3>& velocity,
                        const MeasureGeometry& geometry);

// Period-averaged circulation (M5): each particle's velocity replaced by its
// displacement over one whole pan period divided by the period, evaluated at
// the mid-point of the displacement. Feed it frames one period apart.
class PeriodAverager {
 public:
  explicit PeriodAverager(MeasureGeometry geometry) : geometry_(geometry) {}
  // Returns the circulation over the period ending at this frame, if a frame
  // one period earlier was fed.
  std::optional<Circulation> add(const sim::Frame& frame);
  // The radial field of the period that the last add() returned.
  const RadialZones& zones() const { return zones_; }

 private:
  MeasureGeometry geometry_;
  RadialZones zones_;
  std::vector<Vec3> previous_;
  double previous_time_ = 0;
};

}  // namespace panflow::analysis

// Time-stepped soft-sphere DEM: a second simulation method beside the
// event-driven engine (sim::Engine, model.md M3), with the same interface so
// that the app can drive either. Same pan (M1), same parameters (M4), same
// frames; the collision rules of M2 become spring-dashpot forces
// (contact.hpp). Velocity Verlet with a fixed step, a Verlet neighbour list
// built on a cell list, and failure detection that stops the run with a
// diagnosis (overlap, escape, NaN, energy blow-up). Single-threaded and
// deterministic: the same inputs give bit-identical frames.
#pragma once

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "panflow/core/failure_kind.hpp"
#include "panflow/core/types.hpp"
#include "panflow/dem/contact.hpp"
#include "panflow/sim/cell_grid.hpp"
#include "panflow/sim/frame.hpp"
#include "panflow/sim/kinematics.hpp"
#include "panflow/sim/params.hpp"

namespace panflow::dem {

class DemEngine {
 public:
  // The state is at time t0; the drive starts at config.pan.drive_start (the
  // pan rests before it, M1). Throws InputError for bad parameters and
  // PhysicsError for an initial state outside the pan or overlapping.
  DemEngine(const sim::SimConfig& config, const sim::ParticleState& initial, double t0 = 0,
            const DemParams& params = {});

  // Steps with the fixed dt up to time t, the last step shortened to land on
  // t exactly (so the trajectory depends slightly on the frame times).
  void advanceTo(double t);
  // State at the current time (velocities and spins at the full step), the
  // counts, and the bottom contacts since the last frame: one BottomHit per
  // contact and interval of at most DemParams::hit_interval, with the
  // momentum transferred along the bottom normal (sum of normal force x step)
  // and its impulse-weighted time and contact point in pan coordinates (M5).
  // Recorded only if config.engine.record_bottom_hits.
  //
  // counts.by_kind: Pair, Bottom, Wall, Lid count contacts begun (the
  // soft-sphere counterpart of collisions), Cell counts neighbour-list
  // rebuilds; Recheck stays 0. Time steps: steps().
  sim::Frame takeFrame();

  double time() const { return now_; }
  std::uint64_t steps() const { return steps_; }
  std::size_t size() const { return r_.size(); }
  const sim::EventCounts& counts() const { return counts_; }
  const sim::PanKinematics& kinematics() const { return kin_; }
  const ContactLaws& laws() const { return laws_; }
  double timeStep() const { return laws_.time_step; }
  // Deepest overlap with a particle or a wall so far, fraction of sigma.
  double maxOverlap() const { return max_overlap_seen_ / sigma_; }
  // Speed above which a particle counts as blown up [m/s]: speed_limit_factor
  // times the pan's maximum wall speed (at least sqrt(g sigma)), combined with
  // free fall from the lid height and twice the fastest initial speed:
  // v_lim^2 = (f V)^2 + 2 g H + 4 v0^2. Checked for every particle every step
  // (centre speed and surface speed sigma/2 |w|), so the total kinetic energy
  // never exceeds N m v_lim^2 / 2 either; the per-particle check also names
  // the particle. Also failures: overlap > max_overlap, a centre beyond the
  // bottom, side wall or lid surface (escape), NaN.
  double speedLimit() const { return std::sqrt(speed_limit2_); }

 private:
  struct BottomSegment {  // one bottom contact's accumulating BottomHit
    bool open = false;
    double start = 0, impulse = 0;
    double weight = 0, wt = 0, wx = 0, wy = 0;  // weighted by the repulsive impulse
    double steps = 0, t = 0, x = 0, y = 0;      // unweighted (fallback)
  };

  void step(double h);
  void computeForces(double h);
  void boundaryForces(std::uint32_t i, const sim::PanPose& pose, double h);
  void recordBottom(std::uint32_t i, const sim::PanPose& pose, const Vec3& contact, double impulse);
  void flushSegment(std::uint32_t i);
  void buildNeighbours();
  // partner: a particle, or -1 bottom, -2 side wall, -3 lid; approach: the
  // current rate, impact: the approach speed when the contact began.
  void checkOverlap(double overlap, std::uint32_t i, long partner, double approach, double impact);
  [[noreturn]] void fail(FailureKind kind, long particle, const std::string& what) const;
  std::string stepAdvice() const;

  sim::SimConfig config_;
  DemParams params_;
  ContactLaws laws_;
  sim::PanKinematics kin_;
  sim::CellGrid grid_;  // cells >= sigma (1 + skin)
  double sigma_, half_sigma_, mass_, inertia_;
  double now_;
  std::uint64_t steps_ = 0;
  double speed_limit2_ = 0;
  double hit_interval_ = 0;
  double max_overlap_seen_ = 0;
  double fastest_wall_speed_ = 0;  // bound on the pan's wall speed [m/s] (diagnosis)

  std::vector<Vec3> r_, v_, w_, force_, torque_;
  // Verlet list: neighbours j > i of i at nbr_begin_[i] .. nbr_begin_[i+1],
  // ascending j, with each pair's tangential spring and contact flag.
  std::vector<std::uint32_t> nbr_begin_, nbr_j_;
  std::vector<Vec3> nbr_spring_;
  std::vector<std::uint8_t> nbr_touch_;
  std::vector<double> nbr_impact_;  // approach speed when the contact began
  std::vector<Vec3> r_at_build_;
  // Rebuild scratch, kept between rebuilds (no allocation once grown): cell
  // of each particle, cell starts and fill pointers, particles by cell, and
  // the next list (swapped with the nbr_ arrays).
  std::vector<std::uint32_t> cell_of_, cell_begin_, cell_fill_, sorted_;
  std::vector<std::uint32_t> scratch_begin_, scratch_j_;
  std::vector<Vec3> scratch_spring_;
  std::vector<std::uint8_t> scratch_touch_;
  std::vector<double> scratch_impact_;
  // Boundary contacts: tangential springs of side wall and lid, flags.
  std::vector<Vec3> wall_spring_, lid_spring_;
  std::vector<std::uint8_t> boundary_touch_;  // bit 0 bottom, 1 wall, 2 lid
  std::vector<Vec3> boundary_impact_;         // approach speed when begun: bottom, wall, lid
  std::vector<BottomSegment> segments_;
  Eigen::Matrix3d pan_to_lab_;  // orientation at the current step (bottom hits)

  sim::EventCounts counts_;
  std::vector<sim::BottomHit> hits_;
};

}  // namespace panflow::dem

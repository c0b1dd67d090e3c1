// Results of state points over the forcing plane (f, alpha), as plain
// structs: what `panflow sweep` measures per point and what its figures draw.
#pragma once

#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "panflow/analysis/outcomes.hpp"
#include "panflow/core/failure_kind.hpp"

namespace panflow::analysis {

// One state point's measures after the transient (M4 protocol), with
// block-averaged standard errors (regime.hpp), and its classification (M5).
struct StatePointResult {
  double frequency = 0;                     // f [Hz]
  double alpha_deg = 0;                     // alpha [degrees]
  RunStatus status = RunStatus::Completed;  // Completed or Failed
  std::string failure;                      // the diagnosis when failed
  std::optional<FailureKind> failure_kind;  // set when failed

  // Classification (regime.hpp); none if failed or not classified.
  std::optional<Regime> regime;
  std::optional<Tangential> tangential;
  std::optional<Radial> radial;
  double confidence = 0;  // standard errors past the deciding threshold
  std::string reason;

  // Period-averaged circulation (M5) [rad/s]: mean and standard error.
  double omega_t = 0, omega_t_se = 0;
  double omega_r = 0, omega_r_se = 0;
  // Instantaneous lab-frame means (include the orbit; not for classifying).
  double omega_t_instant = 0, omega_r_instant = 0;
  // Bed height statistics [m above the bottom plane], per snapshot then
  // averaged: centre of mass, spread (standard deviation of the particle
  // heights), the fraction of particles with centre > 2 H above the bottom.
  double com_height = 0, com_height_se = 0;
  double height_spread = 0;
  double far_fraction = 0, far_fraction_se = 0;
  // Granular temperature T = <|v - u_cell|^2> / 3 [m^2/s^2], u_cell the mean
  // velocity of the particle's 2 sigma cube at that snapshot.
  double granular_temperature = 0, granular_temperature_se = 0;

  // Direction of the contact zone relative to omega t (M5) [degrees]: the
  // first angular harmonic of the co-rotated bottom impulses, and its
  // standard error from the per-period directions; NaN unless the run
  // recorded bottom hits (engine.record_bottom_hits).
  double contact_azimuth_deg = NAN, contact_azimuth_se_deg = NAN;

  // The classifier's tests (regime.hpp), margins in standard errors
  // (positive: passed), and the runs combined.
  double replicas = 1;
  double gas_margin = NAN, fluid_margin = NAN, radial_margin = NAN, two_roll_margin = NAN;
  // The seed-to-seed parts of the errors of omega_t, omega_r (sd of the
  // replicas' means / sqrt(replicas); 0 for one run).
  double omega_t_replica_se = 0, omega_r_replica_se = 0;
  // Granular temperature in units of g sigma, the classifier's fluidization
  // measure.
  double temperature_g_sigma = NAN, temperature_g_sigma_se = NAN;
  // The period-averaged radial velocity in six zones (measures.hpp
  // RadialZones) [m/s]: [lower, middle, upper third][inner, outer].
  double v_radial_lower_inner = NAN, v_radial_lower_inner_se = NAN;
  double v_radial_lower_outer = NAN, v_radial_lower_outer_se = NAN;
  double v_radial_middle_inner = NAN, v_radial_middle_inner_se = NAN;
  double v_radial_middle_outer = NAN, v_radial_middle_outer_se = NAN;
  double v_radial_upper_inner = NAN, v_radial_upper_inner_se = NAN;
  double v_radial_upper_outer = NAN, v_radial_upper_outer_se = NAN;

  // Cost.
  int periods = 0;  // pan periods averaged
  double simulated_time = 0, wall_seconds = 0;
  double events = 0;
  std::string thumbnail;  // file name of the stroboscopic thumbnail ("" none)
};

}  // namespace panflow::analysis

// Regime classification of model.md M5 (heap / toroidal / gas, and the
// two-roll and borderline calls) from the time series of one or more runs
// of a state point (replicas: the same point with other seeds), with
// block-averaged standard errors that include the seed-to-seed spread.
//
// Every measure is first block-averaged per run (blockAverage); the replicas'
// means are combined by combineReplicas: the mean of the run means, with
//   SE = max( sd(run means) / sqrt(K),  sqrt(sum SE_k^2) / K )
// (K runs; K = 1: the run's block SE). The first term is the seed-to-seed
// spread, the second the within-run error, so neither two replicas that
// agree by chance nor block errors that understate the spread near an onset
// make a call look surer than it is.
//
// Tests, each a margin in combined standard errors (positive: the test
// passes), and b = borderline_se (default 2):
//   gas:      c_gas = (mean filled fraction - gas_filled_fraction) / SE, the
//             filled fraction being the particles whose centre is more than
//             2 H above the bottom (H the bed depth at volume fraction 0.58);
//   fluid:    c_fluid = (T / (g sigma) - fluid_temperature) / SE, T the
//             granular temperature (measures.hpp): how agitated the bed is,
//             whatever its circulation does;
//   radial:   c_r = (|mean omega_r| - max(k SE, omega_r_min)) / SE with the
//             PERIOD-AVERAGED omega_r (M5) and k = k_se (default 3);
//   two-roll: the radial field (RadialZones) has significant zones
//             (|mean| > max(k SE, radial_velocity_min)) of opposite sign at
//             the two radii in the lower or the upper third, or a radius whose
//             lower and upper thirds share a sign the middle third opposes
//             (two rolls stacked); c_2 is the weakest deciding zone's margin
//             (|mean| - threshold) / SE.
// Decision (in this order):
//   1. gas        if c_gas > b;  borderline if |c_gas| <= b;
//   2. heap       if c_fluid < -b and c_r <= b (a solid-like bed without a
//                 clear roll); borderline if c_fluid < -b and c_r > b
//                 (a solid-like bed that circulates: the tests disagree);
//   3. borderline if |c_fluid| <= b;
//   4. two-roll   if the radial field changes sign (c_2 > b);
//   5. toroidal   if c_r > b;
//   6. borderline otherwise (a fluidized bed without a clear roll).
// Confidence: the deciding test's margin (heap: -c_fluid; gas: c_gas;
// toroidal: c_r; two-roll: c_2; borderline: the undecided test's margin, so
// |confidence| <= b there except when two tests disagree).
//
// Direction labels: tangential "none" if |mean omega_t| <= k SE(omega_t),
// else "with" the pan's rotation (mean > 0) or "against"; radial "none"
// unless c_r > 0, else "outward" along the top surface (omega_r > 0) or
// "inward".
#pragma once

#include <string>
#include <vector>

#include "panflow/analysis/measures.hpp"
#include "panflow/analysis/outcomes.hpp"

namespace panflow::analysis {

struct BlockStats {
  double mean = 0, standard_error = 0;
  int blocks = 0;
  int replicas = 1;       // runs combined (combineReplicas)
  double replica_se = 0;  // sd of the run means / sqrt(replicas); 0 for one run
};

// Splits the series into `blocks` equal contiguous blocks (the remainder is
// dropped from the start, i.e. the earliest samples), and returns the mean of
// the block means and SE = sample stddev of block means / sqrt(blocks).
// Throws InputError if blocks < 2 or the series has fewer than `blocks` samples.
BlockStats blockAverage(const std::vector<double>& series, int blocks = 10);

// The replicas' block statistics combined as in the header comment. Throws
// InputError for an empty list.
BlockStats combineReplicas(const std::vector<BlockStats>& runs);

// One run's series after the transient.
struct RunSeries {
  std::vector<double> omega_t, omega_r;      // period-averaged [rad/s], per pan period
  std::vector<RadialZones> radial_zones;     // per pan period; empty: no two-roll test
  std::vector<double> far_fraction;          // per bed sample
  std::vector<double> granular_temperature;  // [m^2/s^2], per bed sample
};

struct ClassifierOptions {
  double gas_far_fraction = 0.2;              // gas if the filled fraction exceeds this
  double fluid_temperature = 0.05;            // fluidized if T / (g sigma) exceeds this
  double temperature_scale = 9.81 * 11.5e-3;  // g sigma [m^2/s^2]
  double k_se = 3.0;                          // significance in standard errors
  double borderline_se = 2.0;                 // |margin| <= this: the test is undecided
  double omega_r_min = 0.05;                  // [rad/s] floor of the radial threshold
  double radial_velocity_min = 1e-3;          // [m/s] floor of a significant radial zone
  int blocks = 10;                            // blocks for blockAverage
  bool has_lid = true;                        // pan lid present (reported in the reason)
};

struct Classification {
  Regime regime = Regime::Heap;
  Tangential tangential = Tangential::None;
  Radial radial = Radial::None;
  double confidence = 0;                                        // see header comment
  BlockStats omega_t, omega_r, far_fraction, temperature;       // temperature in units of g sigma
  BlockStats zones[RadialZones::kLayers][RadialZones::kRings];  // [m/s]; blocks 0: not measured
  double gas_margin = 0, fluid_margin = 0, radial_margin = 0, two_roll_margin = 0;
  std::string reason;  // the measures and thresholds that decided it
};

// Classifies from one or more runs of one state point. Throws InputError if
// there is no run or a series is too short for the block count.
Classification classify(const std::vector<RunSeries>& runs, const ClassifierOptions& options = {});

}  // namespace panflow::analysis

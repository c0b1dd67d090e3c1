// Speed against accuracy (the chart) and where methods fail (the stability
// map), as plain records: what `panflow chart` and `panflow stability`
// measure and what their figures draw.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "panflow/analysis/outcomes.hpp"
#include "panflow/core/failure_kind.hpp"

namespace panflow::analysis {

// One (state point, setting) run compared with the state point's long exact
// event-driven reference.
struct ChartEntry {
  std::string point;  // state point label, e.g. "toroidal inward"
  double frequency = 0, alpha_deg = 0;
  std::string setting;  // e.g. "dem dt = tc/10", "event-driven root tol 1e-6"
  Method method = Method::EventDriven;
  bool is_reference = false;
  RunStatus status = RunStatus::Completed;  // Completed or Failed
  std::optional<FailureKind> failure_kind;  // set when failed
  // Cost: wall seconds per simulated second; events (event-driven) or time
  // steps (DEM) per wall second.
  double cost = 0, work_rate = 0;
  // Absolute errors against the reference (NaN where not measured): period-
  // averaged omega_t and omega_r [rad/s], mean bed height [m], azimuth of the
  // contact-zone pressure maximum relative to omega t [degrees].
  double error_omega_t = 0, error_omega_r = 0, error_com_height = 0, error_azimuth_deg = 0;
  // The reference's own standard errors of the same measures: an error
  // inside this band is as good as exact.
  double reference_se_omega_t = 0, reference_se_omega_r = 0, reference_se_com_height = 0,
         reference_se_azimuth_deg = 0;
  bool same_regime = true;  // the classification matches the reference's
};

// One cell of the stability map: a method setting at one frequency.
struct StabilityCell {
  double frequency = 0;
  std::string setting;  // row label, e.g. "event-driven, e_b = 0.5"
  Method method = Method::EventDriven;
  // Valid (completed, diagnostics quiet), Slow (completed, but the cost
  // exceeds the limit the run was given, e.g. event rates exploding),
  // Failed (stopped with a diagnosis).
  StabilityStatus status = StabilityStatus::Valid;
  std::optional<FailureKind> failure_kind;  // set when failed
  std::string note;                         // one line: the diagnosis or the cost
  double cost = 0;                          // wall seconds per simulated second
};

}  // namespace panflow::analysis

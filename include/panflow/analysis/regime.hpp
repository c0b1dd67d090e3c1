// Regime classification of model.md M5 (heap / toroidal / gas) from time
// series of the measures, with block-averaged standard errors.
//
// Criterion (applied in this order, to series taken after the transient):
//   1. gas      if mean(far_fraction) > gas_far_fraction (default 0.2), where
//               far_fraction is, per sample, the fraction of particles whose
//               centre is more than 2 H above the bottom (H the bed depth);
//   2. toroidal if |mean(omega_r)| > max(k * SE(omega_r), omega_r_min)
//               (defaults k = 3, omega_r_min = 0.05 rad/s), omega_r the
//               PERIOD-AVERAGED radial circulation (the instantaneous one
//               carries a spurious orbit contribution, M5);
//   3. heap     otherwise (omega_r indistinguishable from 0).
// Means and standard errors come from blockAverage (default 10 blocks), so
// correlated samples do not make the errors look too small.
//
// Direction labels:
//   tangential: "none" if |mean omega_t| <= k * SE(omega_t), else "with" the
//               pan's rotation (mean > 0) or "against" (mean < 0);
//   radial:     "none" if |mean omega_r| does not exceed the toroidal
//               threshold above, else "outward" along the top surface
//               (mean > 0) or "inward" (mean < 0).
// Confidence: the margin of the deciding measure past its threshold, in
// standard errors of that measure, signed so that positive means "on the side
// of the chosen regime":
//   gas:      (mean far - gas_far_fraction) / SE(far)
//   toroidal: (|mean omega_r| - threshold) / SE(omega_r)
//   heap:     (threshold - |mean omega_r|) / SE(omega_r)
// A value near 0 (say |confidence| < 2) means the call is borderline. With a
// zero standard error the confidence is +infinity (or 0 on the threshold).
#pragma once

#include <string>
#include <vector>

namespace panflow::analysis {

struct BlockStats {
  double mean = 0, standard_error = 0;
  int blocks = 0;
};

// Splits the series into `blocks` equal contiguous blocks (the remainder is
// dropped from the start, i.e. the earliest samples), and returns the mean of
// the block means and SE = sample stddev of block means / sqrt(blocks).
// Throws InputError if blocks < 2 or the series has fewer than `blocks` samples.
BlockStats blockAverage(const std::vector<double>& series, int blocks = 10);

struct ClassifierOptions {
  double gas_far_fraction = 0.2;  // gas if mean far-above fraction exceeds this
  double k_se = 3.0;              // significance in standard errors
  double omega_r_min = 0.05;      // [rad/s] floor of the toroidal threshold
  int blocks = 10;                // blocks for blockAverage
  bool has_lid = true;            // pan lid present (reported in the reason)
};

struct Classification {
  enum class Regime { Heap, Toroidal, Gas } regime = Regime::Heap;
  std::string tangential, radial;  // "with"/"against"/"none", "outward"/"inward"/"none"
  double confidence = 0;           // see header comment
  BlockStats omega_t, omega_r, far_fraction;
  std::string reason;              // the measures and thresholds that decided it
};

const char* regimeName(Classification::Regime regime);  // "heap", "toroidal", "gas"

// omega_t_period, omega_r_period: period-averaged circulation [rad/s] per pan
// period; far_fraction: fraction of particles with centre > 2 H above the
// bottom, per sample. Throws InputError if any series is too short for the
// block count.
Classification classify(const std::vector<double>& omega_t_period,
                        const std::vector<double>& omega_r_period,
                        const std::vector<double>& far_fraction,
                        const ClassifierOptions& options = {});

}  // namespace panflow::analysis

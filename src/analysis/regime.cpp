#include "panflow/analysis/regime.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "panflow/core/error.hpp"

namespace panflow::analysis {

BlockStats blockAverage(const std::vector<double>& series, int blocks) {
  if (blocks < 2)
    throw InputError("blockAverage: need at least 2 blocks, got " + std::to_string(blocks));
  const auto n = static_cast<long>(series.size());
  if (n < blocks)
    throw InputError("blockAverage: series of " + std::to_string(n) +
                     " samples is too short for " + std::to_string(blocks) +
                     " blocks (need at least one sample per block)");
  const long length = n / blocks;
  const long start = n - length * blocks;  // drop the remainder at the start
  std::vector<double> means(blocks, 0.0);
  for (int b = 0; b < blocks; ++b) {
    double sum = 0;
    for (long i = 0; i < length; ++i) sum += series[start + b * length + i];
    means[b] = sum / static_cast<double>(length);
  }
  double mean = 0;
  for (double m : means) mean += m;
  mean /= blocks;
  double var = 0;
  for (double m : means) var += (m - mean) * (m - mean);
  var /= (blocks - 1);
  return BlockStats{mean, std::sqrt(var) / std::sqrt(static_cast<double>(blocks)), blocks};
}

const char* regimeName(Classification::Regime regime) {
  switch (regime) {
    case Classification::Regime::Heap: return "heap";
    case Classification::Regime::Toroidal: return "toroidal";
    case Classification::Regime::Gas: return "gas";
  }
  return "unknown";
}

namespace {

double margin(double distance, double se) {
  if (se > 0) return distance / se;
  if (distance > 0) return std::numeric_limits<double>::infinity();
  if (distance < 0) return -std::numeric_limits<double>::infinity();
  return 0;
}

template <typename... Args>
std::string fmt(const char* format, Args... args) {
  char buffer[512];
  std::snprintf(buffer, sizeof buffer, format, args...);
  return buffer;
}

}  // namespace

Classification classify(const std::vector<double>& omega_t_period,
                        const std::vector<double>& omega_r_period,
                        const std::vector<double>& far_fraction,
                        const ClassifierOptions& options) {
  Classification c;
  c.omega_t = blockAverage(omega_t_period, options.blocks);
  c.omega_r = blockAverage(omega_r_period, options.blocks);
  c.far_fraction = blockAverage(far_fraction, options.blocks);

  const double k = options.k_se;
  const double wt = c.omega_t.mean, wr = c.omega_r.mean;
  const double r_threshold = std::max(k * c.omega_r.standard_error, options.omega_r_min);

  c.tangential = std::abs(wt) <= k * c.omega_t.standard_error ? "none" : (wt > 0 ? "with" : "against");
  c.radial = std::abs(wr) <= r_threshold ? "none" : (wr > 0 ? "outward" : "inward");

  const std::string lid = options.has_lid ? " (lid present)" : " (no lid)";
  const std::string far_text =
      fmt("mean far-above fraction %.4g +- %.2g (SE) vs gas threshold %.4g", c.far_fraction.mean,
          c.far_fraction.standard_error, options.gas_far_fraction);
  const std::string wr_text =
      fmt("|mean omega_r(period-averaged)| = %.4g +- %.2g rad/s vs threshold "
          "max(%.3g*SE, %.4g) = %.4g rad/s",
          std::abs(wr), c.omega_r.standard_error, k, options.omega_r_min, r_threshold);

  if (c.far_fraction.mean > options.gas_far_fraction) {
    c.regime = Classification::Regime::Gas;
    c.confidence = margin(c.far_fraction.mean - options.gas_far_fraction,
                          c.far_fraction.standard_error);
    c.reason = "gas: " + far_text + " exceeds it" + lid;
  } else if (std::abs(wr) > r_threshold) {
    c.regime = Classification::Regime::Toroidal;
    c.confidence = margin(std::abs(wr) - r_threshold, c.omega_r.standard_error);
    c.reason = "toroidal: " + far_text + " not exceeded" + lid + "; " + wr_text + " exceeded";
  } else {
    c.regime = Classification::Regime::Heap;
    c.confidence = margin(r_threshold - std::abs(wr), c.omega_r.standard_error);
    c.reason = "heap: " + far_text + " not exceeded" + lid + "; " + wr_text + " not exceeded";
  }
  c.reason += fmt("; mean omega_t = %.4g +- %.2g rad/s", wt, c.omega_t.standard_error) +
              " (tangential " + c.tangential + ", radial " + c.radial + ")";
  return c;
}

}  // namespace panflow::analysis

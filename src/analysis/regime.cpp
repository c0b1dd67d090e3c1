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
    throw InputError("blockAverage: series of " + std::to_string(n) + " samples is too short for " +
                     std::to_string(blocks) + " blocks (need at least one sample per block)");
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
  BlockStats out;
  out.mean = mean;
  out.standard_error = std::sqrt(var) / std::sqrt(static_cast<double>(blocks));
  out.blocks = blocks;
  return out;
}

BlockStats combineReplicas(const std::vector<BlockStats>& runs) {
  if (runs.empty()) throw InputError("combineReplicas: no runs");
  if (runs.size() == 1) return runs.front();
  const double k = static_cast<double>(runs.size());
  double mean = 0, within = 0;
  int blocks = 0;
  for (const BlockStats& r : runs) {
    mean += r.mean;
    within += r.standard_error * r.standard_error;
    blocks += r.blocks;
  }
  mean /= k;
  double var = 0;
  for (const BlockStats& r : runs) var += (r.mean - mean) * (r.mean - mean);
  var /= k - 1;
  BlockStats out;
  out.mean = mean;
  out.replica_se = std::sqrt(var / k);
  out.standard_error = std::max(out.replica_se, std::sqrt(within) / k);
  out.blocks = blocks;
  out.replicas = static_cast<int>(runs.size());
  return out;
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

// One measure over the runs: block-averaged per run, then combined.
template <typename Pick>
BlockStats over(const std::vector<RunSeries>& runs, int blocks, Pick pick) {
  std::vector<BlockStats> per_run;
  for (const RunSeries& r : runs) per_run.push_back(blockAverage(pick(r), blocks));
  return combineReplicas(per_run);
}

// Sign of a significant zone (+1, -1) or 0, and its margin past the threshold.
struct ZoneCall {
  int sign = 0;
  double margin = 0;
};
ZoneCall zoneCall(const BlockStats& z, const ClassifierOptions& o) {
  const double threshold = std::max(o.k_se * z.standard_error, o.radial_velocity_min);
  ZoneCall c;
  c.margin = margin(std::abs(z.mean) - threshold, z.standard_error);
  if (std::abs(z.mean) > threshold) c.sign = z.mean > 0 ? 1 : -1;
  return c;
}

// The two-roll pattern (header comment): the weakest deciding zone's margin,
// or -infinity without one, and which pattern.
double twoRollMargin(const Classification& c, const ClassifierOptions& o, std::string& pattern) {
  if (c.zones[0][0].blocks == 0) return -std::numeric_limits<double>::infinity();
  ZoneCall z[RadialZones::kLayers][RadialZones::kRings];
  for (int l = 0; l < RadialZones::kLayers; ++l)
    for (int k = 0; k < RadialZones::kRings; ++k) z[l][k] = zoneCall(c.zones[l][k], o);
  double best = -std::numeric_limits<double>::infinity();
  const char* layer_name[] = {"lower", "middle", "upper"};
  for (int l : {0, 2})  // along the radius, in the lower or the upper third
    if (z[l][0].sign * z[l][1].sign < 0) {
      const double m = std::min(z[l][0].margin, z[l][1].margin);
      if (m > best)
        best = m,
        pattern = fmt("radial flow changes sign with radius in the %s third", layer_name[l]);
    }
  const char* ring_name[] = {"inner", "outer"};
  for (int k = 0; k < RadialZones::kRings; ++k)  // along the height, twice
    if (z[0][k].sign != 0 && z[0][k].sign == z[2][k].sign && z[1][k].sign == -z[0][k].sign) {
      const double m = std::min({z[0][k].margin, z[1][k].margin, z[2][k].margin});
      if (m > best)
        best = m,
        pattern = fmt("radial flow changes sign twice with height at the %s radii", ring_name[k]);
    }
  return best;
}

}  // namespace

Classification classify(const std::vector<RunSeries>& runs, const ClassifierOptions& o) {
  if (runs.empty()) throw InputError("classify: no runs");
  Classification c;
  c.omega_t = over(runs, o.blocks, [](const RunSeries& r) { return r.omega_t; });
  c.omega_r = over(runs, o.blocks, [](const RunSeries& r) { return r.omega_r; });
  c.far_fraction = over(runs, o.blocks, [](const RunSeries& r) { return r.far_fraction; });
  c.temperature = over(runs, o.blocks, [&](const RunSeries& r) {
    std::vector<double> t = r.granular_temperature;
    for (double& x : t) x /= o.temperature_scale;
    return t;
  });
  const bool has_zones = std::all_of(runs.begin(), runs.end(),
                                     [](const RunSeries& r) { return !r.radial_zones.empty(); });
  if (has_zones)
    for (int l = 0; l < RadialZones::kLayers; ++l)
      for (int k = 0; k < RadialZones::kRings; ++k)
        c.zones[l][k] = over(runs, o.blocks, [&](const RunSeries& r) {
          std::vector<double> v;
          for (const RadialZones& z : r.radial_zones) v.push_back(z.v[l][k]);
          return v;
        });

  const double k = o.k_se, b = o.borderline_se;
  const double wt = c.omega_t.mean, wr = c.omega_r.mean;
  const double r_threshold = std::max(k * c.omega_r.standard_error, o.omega_r_min);
  c.gas_margin = margin(c.far_fraction.mean - o.gas_far_fraction, c.far_fraction.standard_error);
  c.fluid_margin = margin(c.temperature.mean - o.fluid_temperature, c.temperature.standard_error);
  c.radial_margin = margin(std::abs(wr) - r_threshold, c.omega_r.standard_error);
  std::string pattern;
  c.two_roll_margin = twoRollMargin(c, o, pattern);

  c.tangential = std::abs(wt) <= k * c.omega_t.standard_error
                     ? Tangential::None
                     : (wt > 0 ? Tangential::With : Tangential::Against);
  c.radial = c.radial_margin > 0 ? (wr > 0 ? Radial::Outward : Radial::Inward) : Radial::None;

  const std::string runs_text = runs.size() > 1
                                    ? fmt(" [%d replicas; errors include the seed-to-seed spread]",
                                          static_cast<int>(runs.size()))
                                    : std::string(" [1 run; errors from block averages only]");
  const std::string lid = o.has_lid ? " (lid present)" : " (no lid)";
  const std::string gas_text =
      fmt("far-above fraction %.4g +- %.2g vs %.4g (%+.2f SE)", c.far_fraction.mean,
          c.far_fraction.standard_error, o.gas_far_fraction, c.gas_margin);
  const std::string fluid_text =
      fmt("granular temperature %.4g +- %.2g g sigma vs %.4g (%+.2f SE)", c.temperature.mean,
          c.temperature.standard_error, o.fluid_temperature, c.fluid_margin);
  const std::string radial_text =
      fmt("|omega_r(period-averaged)| %.4g +- %.2g rad/s vs max(%.3g SE, %.4g) = %.4g (%+.2f SE)",
          std::abs(wr), c.omega_r.standard_error, k, o.omega_r_min, r_threshold, c.radial_margin);

  using R = Regime;
  std::string why;
  if (c.gas_margin > b) {
    c.regime = R::Gas, c.confidence = c.gas_margin;
    why = "gas: " + gas_text + lid;
  } else if (c.gas_margin >= -b) {
    c.regime = R::Borderline, c.confidence = c.gas_margin;
    why = "borderline: gas test undecided: " + gas_text + lid;
  } else if (c.fluid_margin < -b) {
    if (c.radial_margin <= b) {
      c.regime = R::Heap, c.confidence = -c.fluid_margin;
      why = "heap: solid-like bed, " + fluid_text + "; " + radial_text;
    } else {
      c.regime = R::Borderline, c.confidence = -std::min(-c.fluid_margin, c.radial_margin);
      why = "borderline: solid-like bed (" + fluid_text + ") but radial circulation (" +
            radial_text + ")";
    }
  } else if (c.fluid_margin <= b) {
    c.regime = R::Borderline, c.confidence = c.fluid_margin;
    why = "borderline: fluidization undecided: " + fluid_text + "; " + radial_text;
  } else if (c.two_roll_margin > b) {
    c.regime = R::TwoRoll, c.confidence = c.two_roll_margin;
    why = "two-roll: fluidized (" + fluid_text + "); " + pattern +
          fmt(" (%+.2f SE)", c.two_roll_margin) + "; " + radial_text;
  } else if (c.radial_margin > b) {
    c.regime = R::Toroidal, c.confidence = c.radial_margin;
    why = "toroidal: fluidized (" + fluid_text + "); " + radial_text;
  } else {
    c.regime = R::Borderline, c.confidence = c.radial_margin;
    why = "borderline: fluidized (" + fluid_text + ") without a clear radial roll: " + radial_text;
    if (c.two_roll_margin > -b)
      why += "; " + pattern + fmt(" (%+.2f SE, undecided)", c.two_roll_margin);
  }
  if (c.regime != R::Gas && c.regime != R::Borderline) why += "; not a gas: " + gas_text + lid;
  c.reason = why + fmt("; mean omega_t = %.4g +- %.2g rad/s", wt, c.omega_t.standard_error) +
             " (tangential " + std::string(nameOf(c.tangential)) + ", radial " +
             std::string(nameOf(c.radial)) + ")" + runs_text;
  return c;
}

}  // namespace panflow::analysis

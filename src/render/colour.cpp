// Per-particle colouring (see colour.hpp); the maps are analysis/colour_maps.
#include "panflow/render/colour.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <limits>

#include "panflow/core/error.hpp"

namespace panflow::render {
namespace {

// Linear-interpolated percentile (q in [0, 1]) of finite values; sorts v.
double percentile(std::vector<double>& v, double q) {
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const std::size_t i = static_cast<std::size_t>(pos);
  if (i + 1 >= v.size()) return v.back();
  return v[i] + (pos - static_cast<double>(i)) * (v[i + 1] - v[i]);
}

}  // namespace

bool isSignedMode(ColourMode mode) {
  return mode == ColourMode::Tangential || mode == ColourMode::Radial;
}

bool isTracerMode(ColourMode mode) {
  return mode == ColourMode::TracerRadius || mode == ColourMode::TracerHeight;
}

std::string colourModeLabel(ColourMode mode) {
  switch (mode) {
    case ColourMode::Uniform:
      return "";
    case ColourMode::Speed:
      return "speed |v| [m/s]";
    case ColourMode::Height:
      return "height above bottom [m]";
    case ColourMode::Tangential:
      return "tangential velocity [m/s]";
    case ColourMode::Radial:
      return "radial velocity [m/s]";
    case ColourMode::Spin:
      return "spin |\u03c9| [rad/s]";
    case ColourMode::TracerRadius:
      return "tracer bands: initial radius [m]";
    case ColourMode::TracerHeight:
      return "tracer bands: initial height [m]";
  }
  return "";
}

std::string defaultColourMap(ColourMode mode) {
  return isSignedMode(mode) ? "diverging" : "viridis";
}

ParticleColours::ParticleColours(const RenderConfig& config, const sim::PanKinematics& kinematics)
    : ParticleColours(config, kinematics, Options{}) {}

ParticleColours::ParticleColours(const RenderConfig& config, const sim::PanKinematics& kinematics,
                                 const Options& options)
    : mode_(config.colour),
      map_(config.colour_map.empty() ? defaultColourMap(config.colour) : config.colour_map),
      kinematics_(kinematics),
      options_(options) {
  analysis::colourMap(map_, 0);  // throws InputError for an unknown name
  if (options_.tracer_bands < 1) throw InputError("tracer bands must be at least 1");
  if (config.colour_min < config.colour_max) {
    config_range_ = fixed_ = true;
    min_ = config.colour_min;
    max_ = config.colour_max;
  } else if (isSignedMode(mode_)) {
    min_ = -1;
  }
}

void ParticleColours::setRange(double min, double max) {
  if (!(min < max)) throw InputError("colour range: min must be less than max");
  config_range_ = fixed_ = true;
  min_ = min;
  max_ = max;
}

void ParticleColours::reset() {
  bands_.clear();
  edges_.clear();
  if (!config_range_) {
    fixed_ = false;
    min_ = isSignedMode(mode_) ? -1 : 0;
    max_ = 1;
  }
}

bool ParticleColours::hasColourBar() const {
  return mode_ != ColourMode::Uniform && !isTracerMode(mode_);
}

double ParticleColours::value(const sim::Frame& frame, std::size_t i,
                              const sim::PanPose& pose) const {
  const Vec3& r = frame.position[i];
  auto vel = [&]() -> Vec3 { return i < frame.velocity.size() ? frame.velocity[i] : Vec3::Zero(); };
  switch (mode_) {
    case ColourMode::Uniform:
      return 0;
    case ColourMode::Speed:
      return vel().norm();
    case ColourMode::Height:
    case ColourMode::TracerHeight:
      return pose.normal.dot(r) - kinematics_.bottomOffset();
    case ColourMode::TracerRadius:
      return std::hypot(r.x(), r.y());
    case ColourMode::Tangential:
    case ColourMode::Radial: {
      const double d = std::hypot(r.x(), r.y());
      if (d < 1e-12) return 0;
      const Vec3 rhat(r.x() / d, r.y() / d, 0);
      const Vec3 that(-rhat.y(), rhat.x(), 0);  // z x r^
      return vel().dot(mode_ == ColourMode::Tangential ? that : rhat);
    }
    case ColourMode::Spin:
      return i < frame.spin.size() ? frame.spin[i].norm() : 0.0;
  }
  return 0;
}

std::vector<double> ParticleColours::values(const sim::Frame& frame) const {
  std::vector<double> v(frame.position.size(), 0.0);
  if (mode_ == ColourMode::Uniform) return v;
  const bool needs_pose = mode_ == ColourMode::Height || mode_ == ColourMode::TracerHeight;
  const sim::PanPose pose = needs_pose ? kinematics_.pose(frame.time) : sim::PanPose{};
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = value(frame, i, pose);
  return v;
}

void ParticleColours::autoRange(const std::vector<double>& values) {
  std::vector<double> v;
  v.reserve(values.size());
  for (double x : values)
    if (std::isfinite(x)) v.push_back(x);
  const bool non_negative = mode_ == ColourMode::Speed || mode_ == ColourMode::Spin;
  if (v.empty()) return;  // keep the provisional range
  const double lo = percentile(v, 0.02);
  const double hi = percentile(v, 0.98);
  if (isSignedMode(mode_)) {
    const double m = std::max(std::abs(lo), std::abs(hi));
    if (m > 0) {
      min_ = -m, max_ = m, fixed_ = true;
    } else {
      min_ = -1, max_ = 1;  // provisional: no motion yet
    }
    return;
  }
  if (hi > lo) {
    min_ = lo, max_ = hi, fixed_ = true;
    return;
  }
  // No spread (e.g. a bed at rest): provisional range around the common value.
  const double delta = lo != 0 ? 0.5 * std::abs(lo) : 1.0;
  min_ = non_negative ? std::max(0.0, lo - delta) : lo - delta;
  max_ = lo + delta;
}

void ParticleColours::assignBands(const std::vector<double>& v) {
  const std::size_t n = v.size();
  const int nb = options_.tracer_bands;
  fixed_ = true;
  bands_.assign(n, 0);
  edges_.assign(static_cast<std::size_t>(nb) + 1, 0.0);
  if (config_range_) {
    // Edges asked for: equal slices of the configured range.
    for (int b = 0; b <= nb; ++b) edges_[b] = min_ + (max_ - min_) * b / nb;
    for (std::size_t i = 0; i < n; ++i) {
      const double f = (v[i] - min_) / (max_ - min_);
      bands_[i] =
          std::isfinite(f) ? std::clamp(static_cast<int>(std::floor(f * nb)), 0, nb - 1) : 0;
    }
    return;
  }
  // Equal counts: band b holds the particles of rank [b n / nb, (b + 1) n / nb)
  // in the order of their values (ties by index, so the split is reproducible;
  // a value that is not finite ranks first).
  std::vector<std::size_t> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = i;
  auto key = [&](std::size_t i) { return std::isfinite(v[i]) ? v[i] : -INFINITY; };
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return key(a) < key(b); });
  for (std::size_t r = 0; r < n; ++r)
    bands_[order[r]] = static_cast<int>(r * static_cast<std::size_t>(nb) / n);
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (double x : v)
    if (std::isfinite(x)) lo = std::min(lo, x), hi = std::max(hi, x);
  if (!(lo <= hi)) lo = 0, hi = 1;
  if (hi == lo) hi = lo + 1;
  min_ = lo, max_ = hi;
  edges_.front() = lo, edges_.back() = hi;
  // Inner edges halfway between the last value of a band and the first of the next.
  for (int b = 1; b < nb; ++b) {
    // The first rank of band b: the smallest r with r nb / n >= b.
    const std::size_t r = (static_cast<std::size_t>(b) * n + static_cast<std::size_t>(nb) - 1) /
                          static_cast<std::size_t>(nb);
    if (r == 0 || r >= n) {
      edges_[b] = r == 0 ? lo : hi;
      continue;
    }
    const double below = key(order[r - 1]), above = key(order[r]);
    edges_[b] = std::isfinite(below) ? 0.5 * (below + above) : lo;
  }
}

std::vector<int> ParticleColours::bandCounts() const {
  std::vector<int> counts(static_cast<std::size_t>(options_.tracer_bands), 0);
  for (int b : bands_) ++counts[static_cast<std::size_t>(b)];
  return counts;
}

std::string ParticleColours::bandHeading() const {
  std::string h = equalCountBands() ? "tracer bands, equal counts: " : "tracer bands: ";
  h += mode_ == ColourMode::TracerRadius ? "initial radius" : "initial height above the bottom";
  return h;
}

std::vector<std::string> ParticleColours::bandLabels(double unit,
                                                     const std::string& unit_name) const {
  std::vector<std::string> labels;
  if (edges_.size() < 2 || !(unit > 0)) return labels;
  const bool radius = mode_ == ColourMode::TracerRadius;
  const std::size_t nb = edges_.size() - 1;
  for (std::size_t b = 0; b < nb; ++b) {
    char text[96];
    std::snprintf(text, sizeof text, "%.2f\u2013%.2f %s", edges_[b] / unit, edges_[b + 1] / unit,
                  unit_name.c_str());
    std::string l = text;
    // A true minus sign (heights below the bottom plane by rounding).
    for (std::size_t at; (at = l.find('-')) != std::string::npos;) l.replace(at, 1, "\u2212");
    if (b == 0) l += radius ? " (centre)" : " (bottom)";
    if (b + 1 == nb && nb > 1) l += radius ? " (rim)" : " (top)";
    labels.push_back(l);
  }
  return labels;
}

std::vector<Rgba> ParticleColours::colours(const sim::Frame& frame) {
  std::vector<Rgba> out;
  colours(frame, out);
  return out;
}

void ParticleColours::colours(const sim::Frame& frame, std::vector<Rgba>& out) {
  const std::size_t n = frame.position.size();
  out.assign(n, options_.uniform);
  if (mode_ == ColourMode::Uniform) return;

  if (isTracerMode(mode_)) {
    if (bands_.size() != n) assignBands(values(frame));
    for (std::size_t i = 0; i < n; ++i) out[i] = analysis::bandColour(bands_[i]);
    return;
  }

  const std::vector<double> v = values(frame);
  if (!fixed_) autoRange(v);
  const double span = max_ - min_;
  for (std::size_t i = 0; i < n; ++i) out[i] = analysis::colourMap(map_, (v[i] - min_) / span);
}

}  // namespace panflow::render

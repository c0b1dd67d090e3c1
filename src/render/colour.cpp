// Per-particle colouring (see colour.hpp); the maps are analysis/colour_maps.
#include "panflow/render/colour.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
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
    if (bands_.size() != n) {
      const std::vector<double> v = values(frame);
      if (!config_range_) {
        double lo = std::numeric_limits<double>::infinity(), hi = -lo;
        for (double x : v)
          if (std::isfinite(x)) lo = std::min(lo, x), hi = std::max(hi, x);
        if (!(lo <= hi)) lo = 0, hi = 1;
        if (hi == lo) hi = lo + 1;
        min_ = lo, max_ = hi;
      }
      fixed_ = true;
      const int nb = options_.tracer_bands;
      bands_.assign(n, 0);
      for (std::size_t i = 0; i < n; ++i) {
        const double f = (v[i] - min_) / (max_ - min_);
        bands_[i] =
            std::isfinite(f) ? std::clamp(static_cast<int>(std::floor(f * nb)), 0, nb - 1) : 0;
      }
    }
    for (std::size_t i = 0; i < n; ++i) out[i] = analysis::bandColour(bands_[i]);
    return;
  }

  const std::vector<double> v = values(frame);
  if (!fixed_) autoRange(v);
  const double span = max_ - min_;
  for (std::size_t i = 0; i < n; ++i) out[i] = analysis::colourMap(map_, (v[i] - min_) / span);
}

}  // namespace panflow::render

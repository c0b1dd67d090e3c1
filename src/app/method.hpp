// Either simulation method behind the one interface the run loop needs:
// the exact event-driven engine (sim, model.md M3) or the soft-sphere DEM
// (dem), chosen by the scene's engine.method. Both take the same config and
// initial state and hand out the same frames.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "panflow/io/scene.hpp"
#include "panflow/sim/frame.hpp"
#include "panflow/sim/params.hpp"

namespace panflow::app {

class SimulationMethod {
 public:
  virtual ~SimulationMethod() = default;
  virtual void advanceTo(double t) = 0;
  virtual double time() const = 0;
  virtual sim::Frame takeFrame() = 0;
  // Lines for summary.toml about the method's own work and settings.
  virtual std::string summary() const = 0;
  // Work units done so far: events (event-driven) or time steps (DEM).
  virtual std::uint64_t work() const = 0;

  static std::unique_ptr<SimulationMethod> make(const io::Scene& scene,
                                                const sim::SimConfig& config,
                                                const sim::ParticleState& state, double t0);
};

}  // namespace panflow::app

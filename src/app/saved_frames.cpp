#include "saved_frames.hpp"

#include <cstdio>

#include "panflow/core/error.hpp"
#include "panflow/sim/engine.hpp"
#include "run_budget.hpp"

namespace panflow::app {

namespace {

std::string vectorText(const Vec3& v) {
  char b[96];
  std::snprintf(b, sizeof b, "(%.6g, %.6g, %.6g)", v.x(), v.y(), v.z());
  return b;
}

}  // namespace

void checkFrameFitsScene(const sim::Frame& frame, const io::Scene& scene,
                         const std::string& where) {
  // The engines' lab grid covers every place a particle of this pan can be.
  const sim::CellGrid grid =
      sim::CellGrid::forPan(scene.sim.pan, scene.sim.material, scene.sim.engine.cell_factor);
  const auto tooFast = [](const Vec3& v) { return !(v.norm() <= kMaxLengthMetres); };  // NaN too
  for (std::size_t i = 0; i < frame.position.size(); ++i) {
    int cell[3];
    std::string what;
    if (!grid.locate(frame.position[i], cell))
      what = "position " + vectorText(frame.position[i]) + " m is outside this scene's pan";
    else if (i < frame.velocity.size() && tooFast(frame.velocity[i]))
      what = "velocity " + vectorText(frame.velocity[i]) + " m/s is not finite or above 1e+100 m/s";
    else if (i < frame.spin.size() && tooFast(frame.spin[i]))
      what = "spin " + vectorText(frame.spin[i]) + " rad/s is not finite or above 1e+100 rad/s";
    if (!what.empty())
      throw InputError(where + ": particle " + std::to_string(i) + ": " + what +
                       " (a damaged or foreign snapshot)");
  }
}

}  // namespace panflow::app

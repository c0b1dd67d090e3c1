// The `stability` job: where methods fail. Each method setting runs over a
// set of frequencies; each cell is valid, slow (the event-driven engine's
// event rate explodes: enduring contacts) or failed with the diagnosis the
// run stopped with (docs/stability.md).
#pragma once

#include <string>
#include <vector>

namespace panflow::app {

struct StabilityOptions {
  std::string scene;              // "" = built-in default
  std::vector<std::string> sets;  // overrides for every run
  std::string f_axis = "5,15,25,50,100";
  double duration = 1.5;  // driven time per run [s]
  // Event-driven runs with more events per particle per simulated second
  // than this are "slow" (the map's amber): a deterministic measure of cost.
  double slow_events = 3000;
  bool quick = false;     // tiny bed (300 particles, R = 6 sigma)
  bool validate = false;  // engine.validate for every run (overlaps after every event)
  int jobs = 0;
  std::string out_dir;               // default output/<scene>/stability
  std::vector<std::string> formats;  // --format: png, svg, pdf (empty: png)
  bool progress = true;
  std::string self;
};

int stability(const StabilityOptions& options);

}  // namespace panflow::app

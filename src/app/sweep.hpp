// The `sweep` job: many state points over the forcing plane (f, alpha), each
// simulated, measured and classified, then the combined CSV and the figures.
// Local runs spread the points over worker processes (`--jobs`); under
// mpirun the ranks share them (when built with MPI). A restarted sweep skips
// the points whose result file is already there (docs/sweep.md).
#pragma once

#include <string>
#include <vector>

#include "job_pool.hpp"

namespace panflow::app {

struct SweepOptions {
  std::string scene;                    // scene file; empty: the built-in default
  std::vector<std::string> sets;        // scene overrides, applied to every point
  std::string f_axis = "5:55:15";       // --f
  std::string alpha_axis = "0:360:24";  // --alpha
  int jobs = 0;                         // worker processes; 0: the number of cores
  std::string out_dir;                  // default output/<scene>/sweep
  bool progress = true;
  bool thumbnails = true;
  bool movies = false;               // --movies: a stroboscopic clip per point
  bool report = false;               // --report: index.html when the grid is complete
  bool retry_failed = false;         // re-run points whose result says "failed"
  std::vector<std::string> formats;  // --format: png, svg, pdf (empty: png)
  std::string self;                  // path of the panflow executable (workers)
};

// Returns the exit code: 0 all points completed, 2 some failed, 130
// interrupted. Throws InputError on bad input (before anything runs).
int sweep(const SweepOptions& options);

}  // namespace panflow::app

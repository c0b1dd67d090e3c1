// `panflow render`: re-render saved snapshots without simulating.
#pragma once

#include <string>
#include <vector>

namespace panflow::app {

struct RenderOptions {
  std::string snapshots;          // .pfs file
  std::string scene;              // "" = the scene embedded in the snapshot file
  std::vector<std::string> sets;  // --set overrides
  std::string out_dir;            // "" = the snapshot file's folder
  bool progress = true;
};

int renderSnapshots(const RenderOptions& options);

}  // namespace panflow::app

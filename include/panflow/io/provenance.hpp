// Where an output came from: panflow's version, the command line that made it
// and the hash of the resolved scene. Every file panflow writes carries this
// (docs/outputs.md says where in each format).
#pragma once

#include <string>
#include <string_view>

namespace panflow::io {

// The command line of this process, recorded once by main() (arguments that
// need it are quoted for a POSIX shell). Empty until set.
void setCommandLine(int argc, const char* const* argv);
const std::string& commandLine();

// Hash of a resolved scene's text (scene.resolved.toml, the text block of a
// .pfs): "fnv1a64:" and 16 hex digits of the 64-bit FNV-1a hash of its bytes.
// Two runs with the same hash ran the same scene.
std::string sceneHash(std::string_view resolved_scene_text);

// The hash of the scene this process runs, once it is resolved (simulate,
// render, figure: one scene per process; sweeps run each point in a process
// of its own). Outputs written afterwards carry it.
void setSceneHash(std::string scene_hash);

// One line: "panflow <version>; command: <command line>[; scene: <hash>]",
// with `scene_hash`, or else the one set by setSceneHash, if any.
std::string provenanceLine(const std::string& scene_hash = "");

}  // namespace panflow::io

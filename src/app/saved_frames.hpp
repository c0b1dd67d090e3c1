// Frames read back from a snapshot file are input: their checksums only say
// that the file is as it was written, not that it was written by a run of
// this scene.
#pragma once

#include <string>

#include "panflow/io/scene.hpp"
#include "panflow/sim/frame.hpp"

namespace panflow::app {

// Throws InputError "<where>: particle i: ..." (exit 1) for a particle
// outside the scene's pan, or a velocity or spin that is not finite or above
// 1e100 (beyond what the engine's double precision holds): a damaged or
// foreign file, which the engine would otherwise report as an escape or a
// NaN (a physics failure) and the figures would average.
void checkFrameFitsScene(const sim::Frame& frame, const io::Scene& scene, const std::string& where);

}  // namespace panflow::app

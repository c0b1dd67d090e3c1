// panflow's version: `git describe` of the source at build time, e.g.
// "0.1.0-g4e17682" (no release tag yet), "0.2.0-3-gabc1234-dirty", or the
// project version alone when built outside a git checkout.
#pragma once

namespace panflow {

const char* version();

}  // namespace panflow

// Long engine tests (label "slow", skipped by the sanitizer run): the root
// finder stressed on every drive, energy conservation over 10^6 events, and a
// validated driven run of the paper's default bed.
#include <gtest/gtest.h>

#include <iostream>

#include "helpers.hpp"
#include "panflow/sim/engine.hpp"
#include "panflow/sim/initial.hpp"

namespace panflow::sim {
namespace {

using namespace panflow::sim::testing;

class SlowRoots : public ::testing::TestWithParam<int> {};

// >= 3000 random flights per boundary on the default drive and on each
// stressed one (f = 55 Hz, tilt 10 deg, orbit 2 sigma, and all three at once),
// with 200 constructed grazes each.
TEST_P(SlowRoots, DefaultDrive) {
  const Boundary b = static_cast<Boundary>(GetParam());
  stressRoots(scenarios()[0], b, 3000, 200, 800 + GetParam());
}

TEST_P(SlowRoots, StressedDrives) {
  const Boundary b = static_cast<Boundary>(GetParam());
  const auto all = scenarios();
  for (std::size_t k = 1; k < all.size(); ++k)
    stressRoots(all[k], b, 3000, 200, 900 + 10 * k + GetParam());
}

INSTANTIATE_TEST_SUITE_P(Boundaries, SlowRoots, ::testing::Values(0, 1, 2),
                         [](const ::testing::TestParamInfo<int>& i) {
                           return std::string(boundaryName(static_cast<Boundary>(i.param)));
                         });

TEST(SlowExactLimits, ElasticSmoothSpheresOverAMillionEvents) {
  const ElasticRun run = runElasticGas(400, 8, 1000000, 61);
  std::cout << "[elastic] " << run.collisions << " collisions in " << run.simulated_time
            << " s: worst relative energy error " << run.worst_energy_error
            << ", worst relative spin change " << run.worst_spin_change << "\n";
  EXPECT_GE(run.collisions, 1000000u);
  EXPECT_LE(run.worst_energy_error, 1e-10) << "relative to the total energy";
  EXPECT_LE(run.worst_spin_change, 1e-9) << "relative to the spin scale (mu = 0)";
}

// The paper's default scene (SimConfig defaults, N = 2175, makeRandomBed seed
// 1 at fill 0.35, drive from 0.05 s) validated over a longer run, to 1 s.
TEST(SlowValidation, DefaultDrivenBedStaysValidForASecond) {
  SimConfig c;
  c.pan.drive_start = 0.05;
  c.engine.validate = true;
  expectValidRun(c, 1, 1.0, 0.01, 500000u, 100);
}

// The same at f = 55 Hz, alpha = 30 deg (vigorous driving).
TEST(SlowValidation, HighFrequencyBedStaysValid) {
  SimConfig c;
  c.pan.frequency = 55;
  c.pan.phase_shift = degToRad(30);
  c.pan.drive_start = 0.05;
  c.engine.validate = true;
  expectValidRun(c, 2, 0.5, 0.01, 100000u);
}

}  // namespace
}  // namespace panflow::sim

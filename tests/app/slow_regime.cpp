// The classifier (docs/sweep.md) on real runs of a small bed (300 particles
// in a pan of 6 sigma): a slowly shaken bed is solid-like whatever its
// omega_r says, a fast one is fluidized and never a heap.
#include <gtest/gtest.h>
#include <toml++/toml.h>

#include <string>

#include "cli_helpers.hpp"

using namespace cli_test;

namespace {

const std::string kSmallBed =
    " --set physics.particles=300 --set 'physics.pan_radius=\"6 sigma\"' --duration 1.5"
    " --set output.snapshots=false --set output.measures=false -q";

toml::table simulatePoint(double f, double alpha, const fs::path& out,
                          const std::string& extra = "") {
  const Result r = run(std::string(PANFLOW_BINARY) + " simulate" + kSmallBed +
                       " --set drive.frequency=" + std::to_string(f) +
                       " --set drive.phase_shift_deg=" + std::to_string(alpha) + extra + " --out " +
                       out.string());
  EXPECT_EQ(r.status, 0) << r.output;
  return toml::parse_file((out / "summary.toml").string());
}

}  // namespace

TEST(RegimeOnRealRuns, SlowlyShakenBedIsSolidLikeAndNeverToroidal) {
  const fs::path out = freshDir("regime_6hz");
  const toml::table s = simulatePoint(6, 144, out);
  const double fluid = s["classification"]["fluid_margin"].value_or(0.0);
  const std::string regime = s["classification"]["regime"].value_or("");
  EXPECT_LT(fluid, -2.0);
  // heap, or borderline when the small pan's omega_r says otherwise; never
  // the toroidal call that omega_r alone would make.
  EXPECT_TRUE(regime == "heap" || regime == "borderline") << regime;
  EXPECT_NE(s["classification"]["reason"].value_or(std::string()).find("solid-like"),
            std::string::npos);
  fs::remove_all(out);
}

TEST(RegimeOnRealRuns, FastShakenBedIsFluidizedAndNotAHeap) {
  const fs::path out = freshDir("regime_40hz");
  const toml::table s = simulatePoint(40, 0, out);
  const std::string regime = s["classification"]["regime"].value_or("");
  EXPECT_GT(s["classification"]["fluid_margin"].value_or(0.0), 2.0);
  EXPECT_NE(regime, "heap");
  EXPECT_NE(regime, "");
  fs::remove_all(out);
}

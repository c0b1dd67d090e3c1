// The two methods (event-driven reference, soft-sphere DEM) on the same short
// state points: the same signs of the circulation.
#include <gtest/gtest.h>
#include <toml++/toml.h>

#include "cli_helpers.hpp"

using namespace cli_test;

namespace {

struct Measured {
  double omega_t, omega_r;
  std::string method;
};

Measured simulate(const std::string& method, double f, double alpha) {
  const fs::path out = freshDir("method_" + method + std::to_string(static_cast<int>(f)));
  const Result r =
      run(std::string(PANFLOW_BINARY) + " simulate -q --set engine.method=" + method +
          " --set physics.particles=300 --set 'physics.pan_radius=\"6 sigma\"' --duration 2" +
          " --set drive.frequency=" + std::to_string(f) +
          " --set drive.phase_shift_deg=" + std::to_string(alpha) + " --out " + out.string());
  EXPECT_EQ(r.status, 0) << r.output;
  const toml::table t = toml::parse_file((out / "summary.toml").string());
  Measured m{t["measures"]["omega_t_period"].value_or(NAN),
             t["measures"]["omega_r_period"].value_or(NAN), t["method"].value_or(std::string())};
  fs::remove_all(out);
  return m;
}

}  // namespace

TEST(Methods, ToroidalPointHasTheSameSignsInBothMethods) {
  // f = 25 Hz, alpha = 144 deg: against the pan's rotation, inward along the top.
  const Measured exact = simulate("event-driven", 25, 144), dem = simulate("dem", 25, 144);
  EXPECT_EQ(exact.method, "event-driven");
  EXPECT_EQ(dem.method, "dem");
  EXPECT_LT(exact.omega_t, 0);
  EXPECT_LT(dem.omega_t, 0);
  EXPECT_LT(exact.omega_r, 0);
  EXPECT_LT(dem.omega_r, 0);
}

TEST(Methods, HeapPointTurnsTheSameWayInBothMethods) {
  // f = 10 Hz, alpha = 0: a heap turning with the pan (omega_r is near 0,
  // its sign is not a property of the point).
  const Measured exact = simulate("event-driven", 10, 0), dem = simulate("dem", 10, 0);
  EXPECT_GT(exact.omega_t, 0);
  EXPECT_GT(dem.omega_t, 0);
}

// --replicas: several seeds of one state point combined (docs/sweep.md,
// "Errors and replicas").
#include <gtest/gtest.h>
#include <toml++/toml.h>

#include <cmath>

#include "cli_helpers.hpp"
#include "panflow/io/sweep_io.hpp"

using namespace cli_test;

namespace {
const std::string kSmallBed =
    " --set physics.particles=300 --set 'physics.pan_radius=\"6 sigma\"' --duration 1.5"
    " --set drive.frequency=25 --set output.snapshots=false --set output.measures=false -q";
}  // namespace

TEST(Replicas, SimulateCombinesTheSeedsWithTheirSpread) {
  const fs::path out = freshDir("replicas_simulate");
  const Result r = run(std::string(PANFLOW_BINARY) + " simulate --replicas 2" + kSmallBed +
                       " --set run.seed=7 --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  const toml::table all = toml::parse_file((out / "summary.toml").string());
  const toml::table a = toml::parse_file((out / "replica-1" / "summary.toml").string());
  const toml::table b = toml::parse_file((out / "replica-2" / "summary.toml").string());
  EXPECT_EQ(all["replicas"].value_or(0), 2);
  // Each replica ran its own seed.
  EXPECT_NE(slurp(out / "replica-1" / "scene.resolved.toml").find("seed = 7"), std::string::npos);
  EXPECT_NE(slurp(out / "replica-2" / "scene.resolved.toml").find("seed = 8"), std::string::npos);
  for (const char* key : {"omega_t_period", "omega_r_period", "com_height"}) {
    const double x = a["measures"][key].value_or(std::nan("")),
                 y = b["measures"][key].value_or(std::nan(""));
    const double mean = all["measures"][key].value_or(std::nan(""));
    EXPECT_NEAR(mean, 0.5 * (x + y), 1e-8 * (1 + std::abs(mean))) << key;
  }
  // The error of the mean is at least the seed-to-seed one, |a - b| / 2: read
  // from the comment "+- SE" of the combined omega_r line.
  const std::string text = slurp(out / "summary.toml");
  const auto line = text.find("omega_r_period = ");
  ASSERT_NE(line, std::string::npos);
  const double se = std::stod(text.substr(text.find("+- ", line) + 3));
  const double ra = a["measures"]["omega_r_period"].value_or(std::nan(""));
  const double rb = b["measures"]["omega_r_period"].value_or(std::nan(""));
  EXPECT_GE(se, 0.5 * std::abs(ra - rb) * (1 - 1e-9));
  EXPECT_NE(all["classification"]["reason"].value_or(std::string()).find("2 replicas"),
            std::string::npos);
  fs::remove_all(out);
}

TEST(Replicas, SweepPointRecordsItsReplicasAndRerunsForAnotherCount) {
  const fs::path out = freshDir("replicas_sweep");
  const std::string sweep = std::string(PANFLOW_BINARY) + " sweep --no-thumbnails --f 25 " +
                            "--alpha 144 -j 1" + kSmallBed + " --out " + out.string();
  const Result r = run(sweep + " --replicas 2");
  ASSERT_EQ(r.status, 0) << r.output;
  const auto stored = panflow::io::readStatePointResult(
      (out / "points" / (panflow::io::statePointStem(25, 144) + ".toml")).string());
  ASSERT_TRUE(stored);
  EXPECT_EQ(stored->result.replicas, 2);
  EXPECT_TRUE(fs::exists(out / "points" / "f25_a144" / "replica-2" / "summary.toml"));
  EXPECT_NE(slurp(out / "sweep.csv").find(",replicas,"), std::string::npos);
  // One replica is another point: it runs again (not reused from the file).
  const Result once = run(sweep);
  ASSERT_EQ(once.status, 0) << once.output;
  const auto single = panflow::io::readStatePointResult(
      (out / "points" / (panflow::io::statePointStem(25, 144) + ".toml")).string());
  ASSERT_TRUE(single);
  EXPECT_EQ(single->result.replicas, 1);
  fs::remove_all(out);
}

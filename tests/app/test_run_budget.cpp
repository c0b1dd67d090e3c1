// The run budget's estimate of a bed at rest: a long settle or a static pan
// is counted (and warned about) before the run, not found out by its wall time.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "panflow/core/error.hpp"
#include "panflow/io/scene.hpp"
#include "run_budget.hpp"

using namespace panflow;

namespace {

double restEvents(const std::vector<std::string>& overrides) {
  return app::estimateRest(io::defaultScene(overrides)).events;
}

}  // namespace

TEST(RunBudget, TheDefaultSettleAddsNothingAndGetsNoWarning) {
  const io::Scene scene = io::defaultScene();
  EXPECT_EQ(app::estimateRest(scene).seconds, scene.run.settle_time);
  EXPECT_EQ(app::estimateRest(scene).events, 0);
  EXPECT_EQ(app::restWarning(scene), "");
}

TEST(RunBudget, ALongSettleIsCountedAsAtLeastTheMeasuredRestingCost) {
  // Measured on the default scene (docs/model-choices.md): 23.8 M events for
  // a 0.4 s settle, about 1.5e8 events per second of rest after it. The
  // estimate is a lower bound below those, but far above the free-fall count
  // (2175 particles x 29 landings/s = 6.3e4 per second).
  const double settle_04 = restEvents({"run.settle_time=0.4"});
  const double settle_10 = restEvents({"run.settle_time=1.0"});
  EXPECT_GT(settle_04, 1e7);
  EXPECT_LT(settle_04, 23.8e6);
  EXPECT_NEAR(settle_10 - settle_04, 2175 * 0.6 * 0.05 / 2e-6, 1);
  EXPECT_LT(settle_10 - settle_04, 0.6 * 1.5e8);

  const io::Scene scene = io::defaultScene({"run.settle_time=1.0"});
  const app::RunEstimate estimate = app::estimateRun(scene);
  EXPECT_GE(estimate.work, settle_10);
  EXPECT_NE(estimate.text.find("5 s simulated, 1 s of it with the pan at rest"), std::string::npos)
      << estimate.text;
  const std::string warning = app::restWarning(scene);
  EXPECT_NE(warning.find("the pan rests for 1 s (run.settle_time = 1 s)"), std::string::npos)
      << warning;
  EXPECT_NE(warning.find("docs/scenes.md"), std::string::npos) << warning;
}

TEST(RunBudget, AStaticPanRestsForTheWholeRun) {
  const app::RestEstimate rest =
      app::estimateRest(io::defaultScene({"drive.frequency=0", "run.duration=2"}));
  EXPECT_DOUBLE_EQ(rest.seconds, 2.1);
  EXPECT_NE(rest.what.find("drive.frequency = 0"), std::string::npos) << rest.what;
  EXPECT_GT(rest.events, 1e8);
  // A driven run rests for its settle only.
  EXPECT_DOUBLE_EQ(app::estimateRest(io::defaultScene({"run.duration=2"})).seconds, 0.1);
}

TEST(RunBudget, WithoutTheTcModelTheRestIsNotEstimated) {
  // The collapse then ends in an event storm, which stops the run itself.
  EXPECT_EQ(restEvents({"run.settle_time=1.0", "physics.tc_time=0"}), 0);
}

TEST(RunBudget, ARestBeyondTheBudgetIsRefusedNamingTheRest) {
  try {
    app::checkRunBudget(io::defaultScene({"drive.frequency=0", "run.duration=1e4"}));
    FAIL() << "a static pan resting for 1e4 s was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("the pan rests for 1e+04 s (drive.frequency = 0"),
              std::string::npos)
        << e.what();
  }
}

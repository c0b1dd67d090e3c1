// A movie frame that cannot be drawn or encoded, in a run of the engine: the
// run stops at once (the engine does not simulate on to the end), nothing
// waits for ever, the error names the frame and says what failed, the exit
// status is that of an output not written, and neither movie.mp4 nor
// poster.png is left (the movie's temp file is removed). The failure is made
// by the movie's stage hooks, on the stage's own thread.
#include <gtest/gtest.h>

#include <chrono>
#include <future>
#include <stdexcept>
#include <string>

#include "cli_helpers.hpp"
#include "movie.hpp"
#include "panflow/io/scene.hpp"
#include "simulate.hpp"

using namespace cli_test;
using namespace panflow;

namespace {

// 300 particles, a movie window of the first 0.1 s of drive (31 frames of
// 320x240), then 99.9 s more of drive that the movie does not take part in
// (about 10 s of wall time; the engine simulates a few seconds while the
// renderer compiles its shaders).
constexpr double kDuration = 100;
constexpr long kFailingFrame = 3;  // from 0: the fourth frame

io::Scene faultScene() {
  return io::defaultScene({io::setting("physics.particles", 300),
                           io::setting("physics.pan_radius", std::string_view("6 sigma")),
                           io::setting("run.duration", kDuration),
                           io::setting("run.settle_time", 0.05), io::setting("render.start", 0.0),
                           io::setting("render.length", 0.1), io::setting("render.width", 320),
                           io::setting("render.height", 240), io::setting("output.measures", false),
                           io::setting("output.snapshots", false)});
}

struct FaultyRun {
  app::RunOutcome outcome;
  std::string user_sees;  // stderr
};

// A run of `panflow run` with these hooks, in this process; fails the test
// instead of hanging if the run does not return.
FaultyRun runWithHooks(const io::Scene& scene, const fs::path& out, app::MovieStageHooks hooks) {
  testing::internal::CaptureStderr();
  auto done = std::async(std::launch::async, [&] {
    app::RunPlan plan = app::planRun(scene, out.string());
    app::FrameSinks sinks;
    sinks.push_back(app::makeMovieSink(scene, plan.config, plan.out_dir.string(), plan.t0,
                                       plan.t_end, app::MovieThreading::Pipelined, hooks));
    app::RunOptions options;
    options.progress = false;
    return app::runPlanned(plan, std::move(sinks), options);
  });
  if (done.wait_for(std::chrono::minutes(2)) != std::future_status::ready) {
    ADD_FAILURE() << "the run did not return after a stage failed";
    std::abort();  // the run's threads cannot be left behind
  }
  FaultyRun r;
  r.outcome = done.get();
  r.user_sees = testing::internal::GetCapturedStderr();
  return r;
}

void expectNoMovieLeft(const fs::path& out) {
  EXPECT_FALSE(fs::exists(out / "movie.mp4"));
  EXPECT_FALSE(fs::exists(out / "poster.png"));
  for (const auto& e : fs::directory_iterator(out))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos)
        << "left behind: " << e.path();
  // The run is recorded as failed, with the diagnosis.
  const std::string summary = slurp(out / "summary.toml");
  EXPECT_NE(summary.find("status = \"failed\""), std::string::npos) << summary;
  EXPECT_NE(summary.find("could not be"), std::string::npos) << summary;
}

void expectStoppedPromptly(const FaultyRun& r) {
  EXPECT_EQ(r.outcome.exit_code, 1) << "an output that could not be written (README)";
  EXPECT_EQ(r.outcome.status, analysis::RunStatus::Failed);
  // The engine stops at its first frame after the failure, instead of
  // simulating to the end.
  EXPECT_LT(r.outcome.point.simulated_time, kDuration / 5)
      << "the engine ran on after the movie failed\n"
      << r.user_sees;
}

TEST(MovieFaults, AFrameThatCannotBeDrawnStopsTheRun) {
  const io::Scene scene = faultScene();
  const fs::path out = freshDir("movie_draw_fault");
  app::MovieStageHooks hooks;
  hooks.before_draw = [](long frame) {
    if (frame == kFailingFrame) throw std::runtime_error("the renderer ran out of buffers");
  };
  const FaultyRun r = runWithHooks(scene, out, hooks);
  expectStoppedPromptly(r);
  EXPECT_NE(r.user_sees.find("movie frame 4 of 31"), std::string::npos) << r.user_sees;
  EXPECT_NE(r.user_sees.find("could not be drawn: the renderer ran out of buffers"),
            std::string::npos)
      << r.user_sees;
  expectNoMovieLeft(out);
  fs::remove_all(out);
}

TEST(MovieFaults, AFrameThatCannotBeEncodedStopsTheRun) {
  const io::Scene scene = faultScene();
  const fs::path out = freshDir("movie_encode_fault");
  app::MovieStageHooks hooks;
  hooks.before_encode = [](long frame) {
    if (frame == kFailingFrame) throw std::runtime_error("no space left for the video");
  };
  const FaultyRun r = runWithHooks(scene, out, hooks);
  expectStoppedPromptly(r);
  EXPECT_NE(r.user_sees.find("movie frame 4 of 31"), std::string::npos) << r.user_sees;
  EXPECT_NE(r.user_sees.find("could not be encoded: no space left for the video"),
            std::string::npos)
      << r.user_sees;
  expectNoMovieLeft(out);
  fs::remove_all(out);
}

}  // namespace

// What users and clusters do to panflow: absurd but valid scenes, command-line
// slips, signals while the engine is deep in a computation, links planted in
// shared folders, foreign files in --out, scene names that are paths.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>

#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <thread>
#include <vector>

#include "cli_helpers.hpp"

using namespace cli_test;

namespace {

Result panflow(const std::string& args) {
  return run(std::string(PANFLOW_BINARY) + " " + args);
}

// A small bed whose engine spends seconds between frames (1 s frames, a pan
// at 0.5 Hz and a strong gravity): the stop flag cannot be seen at a frame.
const std::string kDeafRun =
    "--set physics.particles=200 --set 'physics.pan_radius=\"6 sigma\"' --set drive.frequency=0.5 "
    "--set physics.gravity=9.81e5 --set run.snapshot_interval=2 --duration 4";

bool anyTempFile(const fs::path& dir) {
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.path().filename().string().find(".tmp.") != std::string::npos) return true;
  return false;
}

// A bed small enough for a run of a few hundredths of a second to be quick.
const std::string kSmallBed = " --set physics.particles=50 --set 'physics.pan_radius=\"4 sigma\"'";

// A short simulate with one more --set that should be refused up front.
Result simulateSetting(const std::string& set, const fs::path& out) {
  return panflow("simulate -q --duration 0.05 --set " + set + " --out " + out.string());
}

// What a stopped or refused run leaves: no measures, no snapshots, no
// half-written temp files.
void expectNoRunOutputs(const fs::path& out) {
  EXPECT_FALSE(fs::exists(out / "measures.csv"));
  EXPECT_FALSE(fs::exists(out / "snapshots.pfs"));
  EXPECT_FALSE(anyTempFile(out));
}

// Processes whose command line mentions `text` (other than this test).
int processesMentioning(const std::string& text) {
  int n = 0;
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string name = e.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::string cmd = slurp(e.path() / "cmdline");
    for (char& c : cmd)
      if (c == '\0') c = ' ';
    if (cmd.find("sweep-point") != std::string::npos && cmd.find(text) != std::string::npos) ++n;
  }
  return n;
}

// CRC-32 of zlib and PNG (docs/snapshot-format.md), bit by bit.
std::uint32_t crc32(const char* data, std::size_t n) {
  std::uint32_t c = 0xFFFFFFFFu;
  for (std::size_t i = 0; i < n; ++i) {
    c ^= static_cast<unsigned char>(data[i]);
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
  }
  return c ^ 0xFFFFFFFFu;
}

}  // namespace

TEST(Robust, AbsurdButValidScenesAreRefusedUpFrontWithTheEstimate) {
  const fs::path out = freshDir("budget");
  struct Case {
    const char* set;
    const char* named;
  };
  for (const Case& c :
       {Case{"drive.frequency=1e9", "drive.frequency = 1e+09 Hz needs at least"},
        Case{"physics.gravity=1e300", "physics.gravity = 1e+300"},
        Case{"physics.pan_radius=1e6", "physics.pan_radius = 1e+06 m"},
        Case{"physics.orbit_radius=1e6", "physics.orbit_radius = 1e+06 m"},
        Case{"run.snapshot_interval=1e-300", "run.snapshot_interval = 1e-300 s over"}}) {
    const Result r = simulateSetting(c.set, out);
    EXPECT_EQ(r.status, 1) << c.set << ": " << r.output;
    EXPECT_NE(r.output.find(c.named), std::string::npos) << r.output;
  }
  fs::remove_all(out);
}

// Values the ranges accept but the engine cannot honour are refused with the
// range that this scene allows, naming the key the user gave (not a storm
// blamed on the bottom, a grazing contact or gravity).
TEST(Robust, ScaleBreakingValuesAreRefusedWithTheRangeThisSceneAllows) {
  const fs::path out = freshDir("scales");
  struct Case {
    const char* set;
    std::vector<const char*> named;
  };
  for (const Case& c :
       {// The pan is 20 sigma at its largest (the lid): sigma <= 1e100 m / 20.
        Case{"physics.sigma=1e300", {"physics.sigma = 1e+300 m", "physics.sigma <= 5e+98 m"}},
        Case{"physics.sigma=1e-300", {"physics.sigma = 1e-300 m", "1e-100 m <= physics.sigma"}},
        // (neighbour_shell - 1) / 2 with the default shell of 1.5.
        Case{"engine.root_tolerance=1e300",
             {"engine.root_tolerance = 1e+300", "0 < engine.root_tolerance < 0.25"}},
        Case{"physics.sigma=1e-30", {"physics.sigma = 1e-30 m", "landings/s"}},
        Case{"run.settle_time=1e8", {"run.settle_time + run.duration = 1e+08 s"}},
        Case{"'physics.lid_height=\"1999 sigma\"' --set 'physics.pan_radius=\"1999 sigma\"'",
             {"physics.pan_radius = 1999 sigma", "cells (at most 5e+08)", "engine.cell_factor"}},
        Case{"run.fill_fraction=1e-300",
             {"fill fraction 0.05 (run.fill_fraction = 1e-300 raised"}}}) {
    const Result r = simulateSetting(c.set, out);
    EXPECT_EQ(r.status, 1) << c.set << ": " << r.output;
    for (const char* text : c.named)
      EXPECT_NE(r.output.find(text), std::string::npos) << c.set << ": " << r.output;
    EXPECT_EQ(r.output.find("storm"), std::string::npos) << r.output;
  }
  // Inside the ranges they still run: the largest sigma the message allows
  // (the default pan's lid is 20 sigma), and the loose tolerance of the
  // stability map.
  for (const char* set : {"physics.sigma=4e98", "engine.root_tolerance=0.05"}) {
    const Result r = panflow(
        "simulate -q --duration 0.02 --set run.settle_time=0.01 --set physics.particles=50 "
        "--set output.snapshots=false --set " +
        std::string(set) + " --out " + out.string());
    EXPECT_EQ(r.status, 0) << set << ": " << r.output;
  }
  fs::remove_all(out);
}

// engine.storm_events beyond what the engine's counts hold is a scene
// error (exit 1, the valid range named, nothing written), not a failed run
// blamed on the output; the largest value it names runs.
TEST(Robust, StormEventsBeyondTheEngineCountsAreRefusedUpFront) {
  const fs::path out = freshDir("storm_events");
  const Result r = simulateSetting("engine.storm_events=1000000000", out);
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_EQ(r.output.find("[output]"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out / "summary.toml"));
  // The scene's key table holds the engine's limit: the key, the value and
  // the valid range are named before anything runs.
  EXPECT_NE(r.output.find("engine.storm_events = 1000000000"), std::string::npos) << r.output;
  const std::string valid = "must be in [1, ";
  const std::size_t at = r.output.find(valid);
  ASSERT_NE(at, std::string::npos) << r.output;
  const long largest = std::atol(r.output.c_str() + at + valid.size());
  ASSERT_GT(largest, 20000) << r.output;  // the default is allowed
  const Result inside = panflow(
      "simulate -q --duration 0.02 --set run.settle_time=0.01 --set physics.particles=50 "
      "--set output.snapshots=false --set engine.storm_events=" +
      std::to_string(largest) + " --out " + out.string());
  EXPECT_EQ(inside.status, 0) << inside.output;
  const Result beyond = simulateSetting("engine.storm_events=" + std::to_string(largest + 1), out);
  EXPECT_EQ(beyond.status, 1) << beyond.output;
  fs::remove_all(out);
}

// Without the TC model a storm at the bottom with epsilon_b = 0.8 is not
// blamed on epsilon_b: the message names the TC model as the remedy.
TEST(Robust, AStormWithoutTheTcModelNamesIt) {
  const fs::path out = freshDir("storm_tc");
  const Result r = panflow(
      "simulate -q --duration 0.3 --set physics.particles=300 --set 'physics.pan_radius=\"6 "
      "sigma\"' --set physics.tc_time=0 --set physics.velocity_dependent_restitution=false "
      "--set output.snapshots=false --out " +
      out.string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("event storm"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("set physics.tc_time"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("Raise physics.bottom_restitution"), std::string::npos) << r.output;
  fs::remove_all(out);
}

TEST(Robust, TinyDemStepsAreRefusedWithTheStepCount) {
  const fs::path out = freshDir("dem_budget");
  const Result dem = panflow(
      "simulate -q --duration 0.05 --set engine.method=dem --set dem.time_step=1e-300 --out " +
      out.string());
  EXPECT_EQ(dem.status, 1);
  EXPECT_NE(dem.output.find("dem.time_step = 1e-300 s needs"), std::string::npos) << dem.output;
  fs::remove_all(out);
}

TEST(Robust, CommandLineErrorsExitWithTheBadInputCode) {
  for (const char* args : {"simulate --bogus", "simulate a.toml b.toml", "simulate --duration nan",
                           "simulate --duration 0", "simulate --duration abc",
                           "simulate --duration 1e-310", "sweep --jobs -3", "frobnicate"}) {
    const Result r = panflow(args);
    EXPECT_EQ(r.status, 1) << args << ": " << r.output;
  }
  const Result nan = panflow("simulate --duration nan");
  EXPECT_NE(nan.output.find("'nan' must be a finite number > 0"), std::string::npos) << nan.output;
  EXPECT_EQ(panflow("--help").status, 0);
  EXPECT_EQ(panflow("simulate --help").status, 0);
}

TEST(Robust, DurationReachesTheSceneExactly) {
  const fs::path out = freshDir("duration");
  const Result r = panflow(
      "simulate -q --duration 1.2345678901234567e-3 --set run.settle_time=0.001 --set "
      "physics.particles=20 "
      "--set 'physics.pan_radius=\"4 sigma\"' --set output.snapshots=false --out " +
      out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  // Six decimals (std::to_string) would have made it 0.001235.
  EXPECT_NE(slurp(out / "scene.resolved.toml").find("0.001234567890"), std::string::npos)
      << slurp(out / "scene.resolved.toml");
  fs::remove_all(out);
}

// A run past its wall-time limit stops with a diagnosis naming the limit and
// the scene's estimate: at a frame (the loop's own check), and from outside
// when the engine cannot reach a frame (the watchdog, after a 5 s grace).
// The 1 s limit is far below what either run needs (60 s of a 300-particle
// bed; the deaf run's first frame), so the test does not depend on speed.
TEST(Robust, ARunPastItsWallLimitStopsWithTheEstimate) {
  const fs::path out = freshDir("wall_limit");
  const Result r = panflow(
      "simulate -q --wall-limit 1 --duration 60 --set physics.particles=300 "
      "--set 'physics.pan_radius=\"6 sigma\"' --out " +
      out.string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("[budget] wall time"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("--wall-limit 1 s"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("the scene's estimate is at least"), std::string::npos) << r.output;
  std::string summary = slurp(out / "summary.toml");
  EXPECT_NE(summary.find("status = \"failed\""), std::string::npos) << summary;
  EXPECT_NE(summary.find("[budget] wall time"), std::string::npos) << summary;
  expectNoRunOutputs(out);

  const pid_t pid =
      spawnShell("exec " + std::string(PANFLOW_BINARY) + " simulate -q --wall-limit 1 " + kDeafRun +
                 " --out " + out.string() + " > /dev/null 2>&1");
  ASSERT_GT(pid, 0);
  EXPECT_EQ(waitBounded(pid, std::chrono::seconds(60)), 2);
  summary = slurp(out / "summary.toml");
  EXPECT_NE(summary.find("status = \"failed\""), std::string::npos) << summary;
  EXPECT_NE(summary.find("still between two frames"), std::string::npos) << summary;
  expectNoRunOutputs(out);
  fs::remove_all(out);
}

// The limit holds while the movie draws the frames it queued after the
// engine stopped: a diagnosis of the loop (exit 2), not the watchdog's. The
// engine's part takes well under the 2 s limit (50 particles for 0.12 s);
// the movie's 900 multisampled 720p frames take many times the limit.
TEST(Robust, AMovieDrawnPastTheWallLimitStopsWithADiagnosis) {
  const fs::path out = freshDir("wall_limit_movie");
  const Result r = panflow(
      "run -q --wall-limit 2 --duration 0.1 --set run.settle_time=0.02 "
      "--set physics.particles=50 --set 'physics.pan_radius=\"5 sigma\"' --set render.start=0 "
      "--set render.length=0.1 --set render.slow_motion=300 --set render.samples=4 "
      "--set output.measures=false --out " +
      out.string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("the movie still drawing its queued frames"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("--wall-limit 2 s"), std::string::npos) << r.output;
  const std::string summary = slurp(out / "summary.toml");
  EXPECT_NE(summary.find("status = \"failed\""), std::string::npos) << summary;
  EXPECT_EQ(summary.find("between two frames"), std::string::npos) << summary;
  EXPECT_FALSE(fs::exists(out / "movie.mp4"));
  EXPECT_FALSE(fs::exists(out / "poster.png"));
  fs::remove_all(out);
}

// A saved state with a particle far outside the pan, or a speed beyond what
// double precision holds (checksums valid: an edited, not a damaged file), is
// bad input naming the file, frame and particle (exit 1), not an escape; and
// render and figure refuse to draw it.
TEST(Robust, AnImpossibleSavedStateIsBadInput) {
  const fs::path dir = freshDir("initial_state");
  const std::string small =
      " --set physics.particles=40 --set 'physics.pan_radius=\"4 sigma\"' --out ";
  const Result made = panflow("simulate -q --duration 0.03 --set run.settle_time=0.01" + small +
                              (dir / "src").string());
  ASSERT_EQ(made.status, 0) << made.output;
  const std::string good = slurp(dir / "src" / "snapshots.pfs");
  const std::size_t text =
      static_cast<unsigned char>(good[84]) | static_cast<unsigned char>(good[85]) << 8;
  const std::size_t header = 92 + text, n = 40, frame = 40 + 72 * n;
  const std::size_t last = header + ((good.size() - header) / frame - 1) * frame;
  struct Case {
    std::size_t offset;  // in the last frame
    const char* named;
  };
  for (const Case& c : {Case{36, "position (1e+300"}, Case{36 + 24 * n, "velocity (1e+300"}}) {
    std::string bad = good;
    const double huge = 1e300;
    std::memcpy(bad.data() + last + c.offset, &huge, 8);
    const std::uint32_t crc = crc32(bad.data() + last, frame - 4);
    std::memcpy(bad.data() + last + frame - 4, &crc, 4);
    const fs::path file = dir / "edited.pfs";
    { std::ofstream(file, std::ios::binary) << bad; }
    const Result r = panflow("simulate -q --duration 0.01 --set run.initial=" + file.string() +
                             small + (dir / "out").string());
    EXPECT_EQ(r.status, 1) << r.output;
    EXPECT_NE(r.output.find("run.initial = \"" + file.string() + "\""), std::string::npos)
        << r.output;
    EXPECT_NE(r.output.find("particle 0: " + std::string(c.named)), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find("escape"), std::string::npos) << r.output;
    // Drawing it is refused the same way, and nothing is written.
    for (const std::string& draw :
         {"render -q " + file.string() + " --set render.width=64 --set render.height=48",
          "figure -q --kind velocity-bottom --from " + file.string()}) {
      const Result d = panflow(draw + " --out " + (dir / "drawn").string());
      EXPECT_EQ(d.status, 1) << draw << ": " << d.output;
      EXPECT_NE(d.output.find("particle 0: " + std::string(c.named)), std::string::npos)
          << d.output;
      EXPECT_FALSE(fs::exists(dir / "drawn" / "movie.mp4"));
      EXPECT_FALSE(fs::exists(dir / "drawn" / "velocity-bottom.png"));
    }
  }
  fs::remove_all(dir);
}

// Rendering writes nothing outside --out: no shader cache (Mesa keeps one in
// $XDG_CACHE_HOME, else in the user's ~/.cache, unless told not to).
TEST(Robust, RenderingWritesNothingOutsideTheOutputFolder) {
  const fs::path cache = freshDir("cache_home"), out = freshDir("cache_home_out");
  fs::create_directories(cache);
  const Result r = run("env -u MESA_SHADER_CACHE_DISABLE XDG_CACHE_HOME=" + cache.string() + " " +
                       std::string(PANFLOW_BINARY) +
                       " run -q --duration 0.02 --set run.settle_time=0.01 --set "
                       "physics.particles=40 --set 'physics.pan_radius=\"4 sigma\"' --set "
                       "render.width=64 --set render.height=48 --set render.start=0 --out " +
                       out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(fs::exists(out / "movie.mp4"));
  EXPECT_TRUE(fs::is_empty(cache)) << "something was written into XDG_CACHE_HOME";
  fs::remove_all(cache);
  fs::remove_all(out);
}

// The first SIGINT ends a run whose engine cannot reach a frame soon: the
// watchdog removes the temp files and leaves a summary saying "interrupted".
TEST(Robust, FirstSignalEndsARunDeepInTheEngine) {
  const fs::path out = freshDir("deaf");
  const pid_t pid = spawnShell("exec " + std::string(PANFLOW_BINARY) + " simulate -q " + kDeafRun +
                               " --out " + out.string() + " > /dev/null 2>&1");
  ASSERT_GT(pid, 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  kill(pid, SIGINT);
  EXPECT_EQ(waitBounded(pid, std::chrono::seconds(30)), 130);
  const std::string summary = slurp(out / "summary.toml");
  EXPECT_NE(summary.find("status = \"interrupted\""), std::string::npos) << summary;
  expectNoRunOutputs(out);
  fs::remove_all(out);
}

// A sweep killed with SIGKILL takes its workers with it, even a worker deep in
// the engine; one SIGINT stops a sweep whose worker is deep in the engine.
TEST(Robust, SweepWorkersDieWithTheSweep) {
  const fs::path out = freshDir("orphans");
  const std::string sweep = "exec " + std::string(PANFLOW_BINARY) +
                            " sweep -q --jobs 1 --f 0.5 --alpha 0 " + kDeafRun +
                            " --no-thumbnails --out " + out.string() + " > /dev/null 2>&1";
  pid_t pid = spawnShell(sweep);
  std::this_thread::sleep_for(std::chrono::milliseconds(2000));
  EXPECT_EQ(processesMentioning(out.string()), 1);  // the worker runs
  kill(pid, SIGKILL);
  waitpid(pid, nullptr, 0);
  for (int i = 0; i < 100 && processesMentioning(out.string()) > 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_EQ(processesMentioning(out.string()), 0) << "an orphan worker outlived the sweep";

  pid = spawnShell(sweep);
  std::this_thread::sleep_for(std::chrono::milliseconds(2000));
  kill(pid, SIGINT);
  EXPECT_EQ(waitBounded(pid, std::chrono::seconds(30)), 130);
  EXPECT_EQ(processesMentioning(out.string()), 0);
  EXPECT_FALSE(fs::exists(out / "sweep.csv"));
  fs::remove_all(out);
}

TEST(Robust, PlantedLinksInASharedSweepFolderAreNotFollowed) {
  const fs::path out = freshDir("planted"), victim = freshDir("victim");
  fs::create_directories(out / "points" / "f20_a0");
  { std::ofstream(victim) << "precious"; }
  fs::create_symlink(victim, out / "points" / "f20_a0" / "log.txt");
  const Result r = panflow("sweep -q --jobs 1 --f 20 --alpha 0 --duration 0.05 --no-thumbnails" +
                           kSmallBed + " --out " + out.string());
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(slurp(victim), "precious");
  EXPECT_FALSE(fs::is_symlink(out / "points" / "f20_a0" / "log.txt"));
  fs::remove_all(out), fs::remove(victim);
}

TEST(Robust, ForeignFilesInTheOutputFolderAreNeverReplaced) {
  const fs::path out = freshDir("foreign");
  fs::create_directories(out);
  { std::ofstream(out / "poster.png") << "my own picture"; }
  const Result r = panflow("simulate -q --duration 0.05" + kSmallBed + " --out " + out.string());
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("poster.png, which panflow did not write"), std::string::npos)
      << r.output;
  EXPECT_EQ(slurp(out / "poster.png"), "my own picture");
  EXPECT_FALSE(fs::exists(out / "summary.toml"));
  fs::remove_all(out);
}

// A rerun that fails keeps the earlier complete outputs (never deleted up
// front) and its summary says which files are from before.
TEST(Robust, AFailedRerunKeepsTheEarlierRunAndSaysSo) {
  const fs::path out = freshDir("rerun");
  const std::string base = "simulate -q" + kSmallBed + " --out " + out.string();
  ASSERT_EQ(panflow(base + " --duration 0.05").status, 0);
  const std::string earlier = slurp(out / "measures.csv");
  ASSERT_FALSE(earlier.empty());
  const Result failed =
      panflow(base +
              " --duration 0.5 --set run.settle_time=0.05 --set physics.bottom_restitution=0.3 "
              "--set physics.tc_time=0 --set engine.storm_events=3000");
  ASSERT_EQ(failed.status, 2) << failed.output;
  EXPECT_NE(failed.output.find("physics.tc_time = 0 turns the TC model off"), std::string::npos)
      << failed.output;
  EXPECT_EQ(slurp(out / "measures.csv"), earlier);
  const std::string summary = slurp(out / "summary.toml");
  EXPECT_NE(summary.find("status = \"failed\""), std::string::npos) << summary;
  EXPECT_NE(summary.find("outputs_from_an_earlier_run = [\"measures.csv\""), std::string::npos)
      << summary;
  EXPECT_NE(summary.find("outputs_written = [\"scene.resolved.toml\"]"), std::string::npos)
      << summary;
  fs::remove_all(out);
}

TEST(Robust, SceneNamesThatArePathsStayInsideOutput) {
  const fs::path dir = freshDir("dots");
  fs::create_directories(dir);
  fs::copy_file(fs::path(PANFLOW_SOURCE_DIR) / "scenes" / "default.toml", dir / "...toml");
  const Result r =
      run("cd " + dir.string() + " && " + std::string(PANFLOW_BINARY) +
          " simulate -q ...toml --duration 0.05" + kSmallBed + " --set output.snapshots=false");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(fs::exists(dir / "output" / "scene.." / "summary.toml"));
  EXPECT_FALSE(fs::exists(dir / "summary.toml"));
  EXPECT_FALSE(fs::exists(dir / "output" / "summary.toml"));
  fs::remove_all(dir);
}

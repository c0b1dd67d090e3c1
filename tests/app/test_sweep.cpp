// panflow sweep end to end: files, CSV, figures, resume after a kill.
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>

#include <chrono>
#include <thread>

#include "cli_helpers.hpp"
#include "panflow/io/csv.hpp"
#include "panflow/io/png.hpp"
#include "panflow/io/sweep_io.hpp"

using namespace cli_test;
extern char** environ;

namespace {

std::size_t resultFiles(const fs::path& points) {
  std::size_t n = 0;
  if (!fs::exists(points)) return 0;
  for (const auto& e : fs::directory_iterator(points))
    if (e.path().extension() == ".toml") ++n;
  return n;
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

}  // namespace

TEST(Sweep, TinyGridWritesEveryPointCsvAndFigures) {
  const fs::path out = freshDir("tiny");
  const Result r = run(std::string(PANFLOW_BINARY) + " sweep " + tinySweepArgs() + " -j 2 --out " +
                       out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(resultFiles(out / "points"), 4u);
  // One CSV row per point, sorted by f then alpha, matching its result file.
  const auto rows = lines(csvTable(out / "sweep.csv"));
  ASSERT_EQ(rows.size(), 5u);
  const double expected[4][2] = {{10, 0}, {10, 144}, {25, 0}, {25, 144}};
  for (int i = 0; i < 4; ++i) {
    const auto stored = panflow::io::readStatePointResult(
        (out / "points" / (panflow::io::statePointStem(expected[i][0], expected[i][1]) + ".toml"))
            .string());
    ASSERT_TRUE(stored);
    const auto& p = stored->result;
    EXPECT_EQ(p.status, panflow::analysis::RunStatus::Completed);
    ASSERT_TRUE(p.regime.has_value());
    EXPECT_FALSE(p.reason.empty());
    EXPECT_GT(p.periods, 3);
    EXPECT_GT(p.omega_t_se, 0);
    EXPECT_GT(p.com_height, 0);
    std::string prefix = panflow::io::formatCsvNumber(expected[i][0]);
    prefix += ",";
    prefix += panflow::io::formatCsvNumber(expected[i][1]);
    prefix += ",completed,";
    prefix += panflow::analysis::nameOf(p.regime);
    prefix += ",";
    EXPECT_EQ(rows[i + 1].rfind(prefix, 0), 0u) << rows[i + 1];
    EXPECT_NE(rows[i + 1].find(panflow::io::formatCsvNumber(p.omega_t)), std::string::npos);
    // The thumbnail: top view beside the section.
    const panflow::Image thumb = panflow::io::readPng((out / "points" / p.thumbnail).string());
    EXPECT_EQ(thumb.width, 2 * 192 + 4);
    EXPECT_EQ(thumb.height, 192);
  }
  for (const char* figure : {"circulation.png", "phase_diagram.png", "atlas.png"})
    EXPECT_TRUE(fs::exists(out / figure)) << figure;
  EXPECT_TRUE(fs::exists(out / "timings.csv"));
  fs::remove_all(out);
}

// alpha = 15 deg is 0.2617993877991494 rad in the scene, which converts back
// to 14.999999999999998 deg: the table must say 15, as the point's name does,
// or the report page does not find the point.
TEST(Sweep, AnglesInTheTableAreThoseOfThePointNames) {
  const fs::path out = freshDir("angles");
  const Result r =
      run(std::string(PANFLOW_BINARY) +
          " sweep --set physics.particles=300 --set 'physics.pan_radius=\"6 sigma\"' "
          "--duration 0.3 --f 25 --alpha 15,30 -q --no-thumbnails --report -j 2 --out " +
          out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  const auto rows = lines(csvTable(out / "sweep.csv"));
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[1].rfind("25,15,", 0), 0u) << rows[1];
  EXPECT_EQ(rows[2].rfind("25,30,", 0), 0u) << rows[2];
  EXPECT_TRUE(fs::exists(out / "index.html"));
  fs::remove_all(out);
}

TEST(Sweep, KilledAndRestartedGivesTheSameCsv) {
  const std::string args = tinySweepArgs() + " -j 1";
  const fs::path whole = freshDir("whole");
  ASSERT_EQ(run(std::string(PANFLOW_BINARY) + " sweep " + args + " --out " + whole.string()).status,
            0);

  const fs::path cut = freshDir("cut");
  const std::string command = "exec " + std::string(PANFLOW_BINARY) + " sweep " + args + " --out " +
                              cut.string() + " >/dev/null 2>&1";
  pid_t pid = 0;
  const char* argv[] = {"/bin/sh", "-c", command.c_str(), nullptr};
  ASSERT_EQ(posix_spawn(&pid, "/bin/sh", nullptr, nullptr, const_cast<char**>(argv), environ), 0);
  // Kill it (no chance to clean up) once the first point is done.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (resultFiles(cut / "points") < 1 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // the worker dies with it
  const std::size_t done = resultFiles(cut / "points");
  ASSERT_GE(done, 1u);
  ASSERT_LT(done, 4u) << "the sweep finished before it could be killed";
  EXPECT_FALSE(fs::exists(cut / "sweep.csv"));

  const Result again = run(std::string(PANFLOW_BINARY) + " sweep " + tinySweepArgs() +
                           " -j 1 --out " + cut.string());
  ASSERT_EQ(again.status, 0) << again.output;
  EXPECT_EQ(resultFiles(cut / "points"), 4u);
  EXPECT_EQ(csvTable(cut / "sweep.csv"), csvTable(whole / "sweep.csv"));
  fs::remove_all(whole);
  fs::remove_all(cut);
}

TEST(Sweep, ChangedSceneRunsThePointsAgain) {
  const fs::path out = freshDir("changed");
  const std::string base =
      std::string(PANFLOW_BINARY) +
      " sweep --set physics.particles=200 "
      "--set 'physics.pan_radius=\"5 sigma\"' --duration 0.6 --f 25 --alpha 144 --out " +
      out.string();
  ASSERT_EQ(run(base).status, 0);
  const Result same = run(base);
  EXPECT_NE(same.output.find("1 already done, 0 to run"), std::string::npos) << same.output;
  const Result other = run(base + " --set run.seed=99");
  EXPECT_NE(other.output.find("0 already done, 1 to run"), std::string::npos) << other.output;
  fs::remove_all(out);
}

TEST(Sweep, BadAxisNamesTheOptionAndExits1) {
  const Result r = run(std::string(PANFLOW_BINARY) + " sweep --f 5:55 --alpha 0:360:24 -q");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.output.find("--f 5:55"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("start:stop:count"), std::string::npos) << r.output;
}

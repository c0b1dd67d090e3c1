// panflow sweep end to end: files, CSV, figures, resume after a kill.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <sstream>
#include <thread>

#include "cli_helpers.hpp"
#include "panflow/io/atomic_file.hpp"
#include "panflow/io/csv.hpp"
#include "panflow/io/png.hpp"
#include "panflow/io/sweep_io.hpp"

using namespace cli_test;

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

// A one-point sweep on one worker: every count in its messages is singular.
TEST(Sweep, MessagesCountOnePointInTheSingular) {
  const fs::path out = freshDir("one_point");
  const Result r = run(std::string(PANFLOW_BINARY) +
                       " sweep --set physics.particles=300 --set 'physics.pan_radius=\"6 sigma\"' "
                       "--duration 0.3 --f 25 --alpha 144 --no-thumbnails -j 1 --out " +
                       out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("sweep: 1 point (1 f x 1 alpha) in "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("to run on 1 worker process\n"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("sweep: 1 point (0 failed"), std::string::npos) << r.output;
  // 0.3 s of drive: too short to classify, which the lines say (not "failed").
  EXPECT_NE(r.output.find("alpha = 144 deg: not classified: "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("(0 failed, 1 not classified: too short"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("1 points"), std::string::npos) << r.output;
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
  const pid_t pid = spawnShell(command);
  ASSERT_GT(pid, 0);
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

namespace {

// panflow in the background (with the variables `env`, "NAME=value ..."),
// its output in `log`; its process id (the shell execs env, which execs
// panflow, so it is panflow's).
pid_t spawnPanflow(const std::string& args, const fs::path& log, const std::string& env = "") {
  const std::string command = "exec env " + env + " " + std::string(PANFLOW_BINARY) + " " + args +
                              " >" + log.string() + " 2>&1";
  return spawnShell(command);
}

// True once no SIGINT waits for `pid` (its handler has taken it).
bool interruptTaken(pid_t pid) {
  for (int i = 0; i < 1000; ++i) {
    std::istringstream status(slurp("/proc/" + std::to_string(pid) + "/status"));
    bool pending = false;
    for (std::string line; std::getline(status, line);)
      if (line.rfind("ShdPnd:", 0) == 0 || line.rfind("SigPnd:", 0) == 0)
        pending = pending || (std::stoull(line.substr(7), nullptr, 16) & (1ull << (SIGINT - 1)));
    if (!pending) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return false;
}

const char* const kCombinedOutputs[] = {"sweep.csv",         "timings.csv", "circulation.png",
                                        "phase_diagram.png", "atlas.png",   "index.html"};

}  // namespace

// A stop while a finished grid's combined outputs are written. The writing is
// held at the atlas by a thumbnail that is a named pipe (reading it waits for
// a writer): the earlier sweep.csv is gone by then (it marks a finished sweep
// and is written after the figures); a stop seen between two outputs removes
// them all, says so and exits 130; one that cannot be seen (the read waits)
// ends in the forced exit, without sweep.csv. A rerun writes them all.
TEST(Sweep, StopWhileWritingTheOutputsLeavesNoneAndARerunWritesThem) {
  const fs::path out = freshDir("stop_outputs");
  const std::string args = tinySweepArgs(false) + " -j 2 --report --out " + out.string();
  ASSERT_EQ(run(std::string(PANFLOW_BINARY) + " sweep " + args).status, 0);
  for (const char* name : kCombinedOutputs) ASSERT_TRUE(fs::exists(out / name)) << name;
  const fs::path thumbnail = out / "points" / "f10_a0" / "thumbnail.png";
  const std::string png = replaceByPipe(thumbnail);
  ASSERT_FALSE(png.empty());
  ASSERT_TRUE(fs::is_fifo(thumbnail));
  const fs::path log = out.string() + ".log";

  // Seen: the thumbnail goes through the pipe once the signal is taken.
  pid_t pid = spawnPanflow("sweep " + args, log);
  int pipe_end = openPipeOnceRead(thumbnail);
  ASSERT_GE(pipe_end, 0) << slurp(log);
  EXPECT_FALSE(fs::exists(out / "sweep.csv"));
  EXPECT_TRUE(fs::exists(out / "timings.csv"));
  kill(pid, SIGINT);
  EXPECT_TRUE(interruptTaken(pid));
  EXPECT_EQ(write(pipe_end, png.data(), png.size()), static_cast<ssize_t>(png.size()));
  close(pipe_end);
  EXPECT_EQ(waitBounded(pid, std::chrono::seconds(60)), 130);
  std::string said = slurp(log);
  EXPECT_NE(said.find("sweep: interrupted while writing the combined outputs"), std::string::npos)
      << said;
  EXPECT_EQ(said.find("forced"), std::string::npos) << said;
  for (const char* name : kCombinedOutputs) EXPECT_FALSE(fs::exists(out / name)) << name;

  // Not seen: the sweep waits on the pipe until its watchdog ends it. The
  // outputs of a finished sweep are there before it starts: the earlier page
  // and atlas must not stay beside the new figures.
  fs::remove(thumbnail);
  { std::ofstream(thumbnail, std::ios::binary) << png; }
  ASSERT_EQ(run(std::string(PANFLOW_BINARY) + " sweep " + args).status, 0);
  for (const char* name : kCombinedOutputs) ASSERT_TRUE(fs::exists(out / name)) << name;
  fs::remove(thumbnail);
  ASSERT_EQ(mkfifo(thumbnail.c_str(), 0600), 0);
  pid = spawnPanflow("sweep " + args, log);
  pipe_end = openPipeOnceRead(thumbnail);
  ASSERT_GE(pipe_end, 0) << slurp(log);
  kill(pid, SIGINT);
  EXPECT_EQ(waitBounded(pid, std::chrono::seconds(60)), 130);
  close(pipe_end);
  said = slurp(log);
  EXPECT_NE(said.find("panflow: interrupted (no loop saw the request in time; forced)"),
            std::string::npos)
      << said;
  for (const char* name : {"sweep.csv", "atlas.png", "index.html"})
    EXPECT_FALSE(fs::exists(out / name)) << name << " of the earlier sweep is left";
  for (const auto& e : fs::recursive_directory_iterator(out))
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();

  fs::remove(thumbnail);
  { std::ofstream(thumbnail, std::ios::binary) << png; }
  const Result again = run(std::string(PANFLOW_BINARY) + " sweep " + args);
  ASSERT_EQ(again.status, 0) << again.output;
  EXPECT_NE(again.output.find("4 already done, 0 to run"), std::string::npos) << again.output;
  for (const char* name : kCombinedOutputs) EXPECT_TRUE(fs::exists(out / name)) << name;
  fs::remove_all(out);
  fs::remove(log);
}

// Under an MPI launcher a forced exit ends the process at the moment every
// rank leaves, 0.7 s after the signal, with status 130, even if the main
// thread gets to the end of main first. `report` is held in the check of a
// folder without panflow's marker that holds an index.html: it reads the
// first line of summary.toml, here a named pipe. Its watchdog forces the stop
// (at 0.3 s); the line then goes through the pipe, and the main thread writes
// the page and returns from main before that moment: it must wait for the
// forced exit instead of ending the process with its own status, 0.
TEST(Sweep, AForcedExitUnderMpiEndsTheProcessEvenIfMainReturnsFirst) {
  const fs::path out = freshDir("forced_report");
  ASSERT_EQ(run(std::string(PANFLOW_BINARY) + " sweep " + tinySweepArgs() +
                " -j 2 --no-thumbnails --report --out " + out.string())
                .status,
            0);
  ASSERT_TRUE(fs::exists(out / "index.html"));
  fs::remove(out / panflow::io::kOutputMarker);
  const fs::path summary = out / "summary.toml";
  ASSERT_EQ(mkfifo(summary.c_str(), 0600), 0);
  const fs::path log = out.string() + ".log";
  // OpenMPI's variable is what makes panflow take the MPI deadlines.
  const pid_t pid = spawnPanflow("report " + out.string(), log, "OMPI_COMM_WORLD_SIZE=1");
  const int pipe_end = openPipeOnceRead(summary);
  ASSERT_GE(pipe_end, 0) << slurp(log);
  kill(pid, SIGINT);
  for (int i = 0; i < 6000 && slurp(log).find("; forced)") == std::string::npos; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  const std::string line = "# panflow run summary (an earlier version's)\n";
  EXPECT_EQ(write(pipe_end, line.data(), line.size()), static_cast<ssize_t>(line.size()));
  close(pipe_end);
  EXPECT_EQ(waitBounded(pid, std::chrono::seconds(60)), 130) << slurp(log);
  const std::string said = slurp(log);
  EXPECT_NE(said.find("panflow: interrupted (no loop saw the request in time; forced)"),
            std::string::npos)
      << said;
  for (const auto& e : fs::recursive_directory_iterator(out))
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();
  fs::remove_all(out);
  fs::remove(log);
}

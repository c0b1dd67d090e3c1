// A sweep under MPI with 2 ranks gives the same CSV as the local run, and an
// interrupted one stops every rank cleanly.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "cli_helpers.hpp"

using namespace cli_test;

namespace {

// How many times `text` says `what`.
int occurrences(const std::string& text, const std::string& what) {
  int count = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1))
    ++count;
  return count;
}

// Processes whose command line names the sweep folder `out` (mpirun's ranks).
int processesNaming(const fs::path& out) {
  int count = 0;
  for (const auto& e : fs::directory_iterator("/proc")) {
    std::string cmd = slurp(e.path() / "cmdline");
    for (char& c : cmd)
      if (c == '\0') c = ' ';
    if (cmd.find("sweep") != std::string::npos && cmd.find(out.string()) != std::string::npos)
      ++count;
  }
  return count;
}

// What every interrupted MPI sweep must leave: each point's summary says
// "interrupted", no point has a result file, no temp file stays, no rank
// outlives mpirun.
void expectCleanlyInterrupted(const fs::path& out, const std::vector<std::string>& points) {
  for (const std::string& point : points) {
    const std::string summary = slurp(out / "points" / point / "summary.toml");
    EXPECT_NE(summary.find("status = \"interrupted\""), std::string::npos) << point << summary;
    EXPECT_FALSE(fs::exists(out / "points" / (point + ".toml")));
  }
  EXPECT_FALSE(fs::exists(out / "sweep.csv"));
  for (const auto& e : fs::recursive_directory_iterator(out))
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();
  EXPECT_EQ(processesNaming(out), 0);
}

const std::string kMpirun = "env OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 " +
#ifdef PANFLOW_MPIEXEC
                            std::string(PANFLOW_MPIEXEC) +
#else
                            std::string("mpirun") +
#endif
                            " -n 2 --oversubscribe ";

}  // namespace

TEST(SweepMpi, TwoRanksGiveTheSameCsvAsWorkerProcesses) {
#ifndef PANFLOW_MPIEXEC
  GTEST_SKIP() << "panflow was built without MPI (install libopenmpi-dev and reconfigure)";
#else
  const fs::path local = freshDir("local"), mpi = freshDir("mpi");
  const std::string sweep =
      std::string(PANFLOW_BINARY) + " sweep " + tinySweepArgs(false) + " --no-thumbnails";
  ASSERT_EQ(run(sweep + " -j 2 --out " + local.string()).status, 0);
  // Root in containers and CI needs OpenMPI's explicit consent; --oversubscribe
  // lets 2 ranks start whatever the detected slot count.
  const Result r = run("OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 " +
                       std::string(PANFLOW_MPIEXEC) + " -n 2 --oversubscribe " + sweep + " --out " +
                       mpi.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("on 2 MPI ranks"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("[rank 1/2]"), std::string::npos) << r.output;
  EXPECT_EQ(csvTable(mpi / "sweep.csv"), csvTable(local / "sweep.csv"));
  fs::remove_all(local);
  fs::remove_all(mpi);
#endif
}

// Rank 0 fails writing the combined outputs (sweep.csv is a folder in the
// way) while rank 1 waits for its exit code: rank 0 says why and leaves, and
// mpirun ends the job (rank 0 waiting in MPI_Finalize for rank 1, which
// waited for it, hung until the hang guard).
TEST(SweepMpi, RankZeroFailingAfterThePointsEndsTheJob) {
#ifndef PANFLOW_MPIEXEC
  GTEST_SKIP() << "panflow was built without MPI (install libopenmpi-dev and reconfigure)";
#else
  const fs::path out = freshDir("mpi_root_fails");
  const std::string mpirun = kMpirun + std::string(PANFLOW_BINARY) + " sweep " + tinySweepArgs() +
                             " --no-thumbnails --out " + out.string();
  ASSERT_EQ(run(mpirun).status, 0);
  fs::remove(out / "sweep.csv");
  fs::create_directories(out / "sweep.csv" / "in_the_way");
  const Result r = run("timeout -k 5 60 " + mpirun);
  EXPECT_NE(r.status, 124) << r.output;
  EXPECT_NE(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("sweep.csv"), std::string::npos) << r.output;
  EXPECT_EQ(processesNaming(out), 0);
  fs::remove_all(out);
#endif
}

// Ctrl-C to mpirun while every rank is deep in the engine (one frame takes
// longer than mpirun's one second from SIGTERM to SIGKILL): both ranks are
// stopped by their watchdogs at about the same moment, and mpirun kills the
// other ranks as soon as one exits, so each must wait for the others' clean-up
// before it exits. The ranks leave their point summaries saying
// "interrupted", each says it stopped, no rank outlives mpirun and nothing
// looks complete.
TEST(SweepMpi, InterruptStopsEveryRankAndSaysSo) {
#ifndef PANFLOW_MPIEXEC
  GTEST_SKIP() << "panflow was built without MPI (install libopenmpi-dev and reconfigure)";
#else
  const fs::path out = freshDir("mpi_interrupt");
  // 200 particles in a pan of 6 sigma (0.069 m), g = 1e5 g, 2 s between
  // frames: seconds per frame at 0.5 Hz.
  const std::string deaf =
      "--set physics.particles=200 --set physics.pan_radius=0.069 --set physics.gravity=9.81e5 "
      "--set run.snapshot_interval=2 --duration 4";
  // mpirun in the background, interrupted 1 s after both points have started
  // (their summaries' temp files exist: a busy machine can take seconds to
  // start the ranks); the hang guard (timeout) would show up as status 124.
  const std::string mpirun = kMpirun + std::string(PANFLOW_BINARY) +
                             " sweep --f 0.5,0.6 --alpha 0 " + deaf + " --no-thumbnails --out " +
                             out.string();
  const std::string points = (out / "points").string();
  const std::string both_started = "ls " + points + "/f0.5_a0/summary.toml.tmp.* " + points +
                                   "/f0.6_a0/summary.toml.tmp.* >/dev/null 2>&1";
  const Result r = run("timeout -k 5 60 sh -c '(exec " + mpirun + ") & pid=$!; until " +
                       both_started + "; do sleep 0.1; done; sleep 1; kill -INT $pid; wait $pid'");
  EXPECT_NE(r.status, 124) << r.output;
  EXPECT_NE(r.output.find("sweep: interrupted"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("sweep [rank 1/2]: interrupted"), std::string::npos) << r.output;
  // Once each: the rank's own line, or its forced exit's.
  EXPECT_EQ(occurrences(r.output, "sweep: interrupted"), 1) << r.output;
  EXPECT_EQ(occurrences(r.output, "sweep [rank 1/2]: interrupted"), 1) << r.output;
  expectCleanlyInterrupted(out, {"f0.5_a0", "f0.6_a0"});
  fs::remove_all(out);
#endif
}

// SIGTERM to rank 0 alone while both ranks run points that stop at their next
// frame: rank 0 stops and must not wait in a collective for rank 1, which has
// seen no signal and runs a point of minutes. Once rank 0 has left, mpirun
// stops rank 1 too.
TEST(SweepMpi, RankStoppedAloneDoesNotWaitForTheOthers) {
#ifndef PANFLOW_MPIEXEC
  GTEST_SKIP() << "panflow was built without MPI (install libopenmpi-dev and reconfigure)";
#else
  const fs::path out = freshDir("mpi_rank_stop");
  // 300 particles in a pan of 6 sigma: a frame every few milliseconds of
  // wall time, and minutes per point.
  const std::string mpirun = kMpirun + std::string(PANFLOW_BINARY) +
                             " sweep --f 10,25 --alpha 0 --set physics.particles=300 --set "
                             "physics.pan_radius=0.069 --duration 1000 --no-thumbnails --out " +
                             out.string();
  // Rank 0 (the process with OMPI_COMM_WORLD_RANK=0 naming the folder) is
  // signalled once its point (f10_a0, the first) has started.
  const std::string signal_rank_0 =
      "while [ ! -e " + (out / "points" / "f10_a0" / "scene.resolved.toml").string() +
      " ]; do sleep 0.1; done; sleep 0.5; "
      "for d in /proc/[0-9]*; do "
      "if tr \"\\0\" \" \" 2>/dev/null < $d/cmdline | grep -q -- \"--out " +
      out.string() +
      "\" && tr \"\\0\" \"\\n\" 2>/dev/null < $d/environ | grep -qx OMPI_COMM_WORLD_RANK=0; "
      "then kill -TERM ${d#/proc/}; fi; done; ";
  const Result r =
      run("timeout -k 5 30 sh -c '(exec " + mpirun + ") & pid=$!; " + signal_rank_0 + "wait $pid'");
  EXPECT_NE(r.status, 124) << r.output;
  EXPECT_NE(r.output.find("sweep: interrupted"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("sweep [rank 1/2]: interrupted"), std::string::npos) << r.output;
  // Once each: the rank's own line, or its forced exit's.
  EXPECT_EQ(occurrences(r.output, "sweep: interrupted"), 1) << r.output;
  EXPECT_EQ(occurrences(r.output, "sweep [rank 1/2]: interrupted"), 1) << r.output;
  // Both stopped at a frame and cleaned up in time: no watchdog forced the
  // stop (rank 0 waiting in a collective would be forced 0.6 s after the signal).
  EXPECT_EQ(r.output.find("; forced)"), std::string::npos) << r.output;
  expectCleanlyInterrupted(out, {"f10_a0", "f25_a0"});
  fs::remove_all(out);
#endif
}

// mpirun interrupted while rank 0 writes the combined outputs of a finished
// grid (rank 1 waits for its exit code), held at the atlas by a thumbnail
// that is a named pipe: rank 0 cannot see the stop, and its watchdog forces
// it (0.3 s after the signal). The thumbnail then goes through the pipe, and
// rank 0's main thread gets to the end of the outputs before the common exit
// moment: it must neither say "interrupted" a second time nor write
// sweep.csv, and no rank outlives mpirun. A rerun writes the outputs.
TEST(SweepMpi, InterruptWhileRankZeroWritesTheOutputsLeavesNoSweepCsv) {
#ifndef PANFLOW_MPIEXEC
  GTEST_SKIP() << "panflow was built without MPI (install libopenmpi-dev and reconfigure)";
#else
  std::signal(SIGPIPE, SIG_IGN);  // a write to the pipe after rank 0 left fails instead
  const fs::path out = freshDir("mpi_outputs_stop");
  const std::string mpirun = kMpirun + std::string(PANFLOW_BINARY) + " sweep " +
                             tinySweepArgs(false) + " --out " + out.string();
  ASSERT_EQ(run(mpirun).status, 0);
  ASSERT_TRUE(fs::exists(out / "sweep.csv"));
  const fs::path thumbnail = out / "points" / "f10_a0" / "thumbnail.png";
  const std::string png = replaceByPipe(thumbnail);
  ASSERT_FALSE(png.empty());
  ASSERT_TRUE(fs::is_fifo(thumbnail));

  const fs::path log = out.string() + ".log";
  const std::string command = "exec " + mpirun + " >" + log.string() + " 2>&1";
  const pid_t pid = spawnShell(command);
  ASSERT_GT(pid, 0);
  // The write end opens once rank 0 waits to read the thumbnail.
  const int pipe_end = openPipeOnceRead(thumbnail);
  ASSERT_GE(pipe_end, 0) << slurp(log);
  // A sweep.csv put there now is removed by rank 0's forced exit (its lines
  // reach the log through mpirun too late to tell when it came).
  { std::ofstream(out / "sweep.csv") << "not finished\n"; }
  kill(pid, SIGINT);
  for (int i = 0; i < 6000 && fs::exists(out / "sweep.csv"); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  EXPECT_FALSE(fs::exists(out / "sweep.csv"));
  // (The write fails if rank 0 has left already: a slow machine.)
  (void)!write(pipe_end, png.data(), png.size());
  close(pipe_end);
  int status = 0;
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (waitpid(pid, &status, WNOHANG) != pid) {
    if (std::chrono::steady_clock::now() > until) {  // the hang guard
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      FAIL() << "mpirun hung\n" << slurp(log);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  const std::string said = slurp(log);
  EXPECT_EQ(occurrences(said, "sweep: interrupted"), 1) << said;
  EXPECT_LE(occurrences(said, "sweep [rank 1/2]: interrupted"), 1) << said;
  EXPECT_EQ(said.find("outputs in"), std::string::npos) << said;
  EXPECT_FALSE(fs::exists(out / "sweep.csv"));
  for (const auto& e : fs::recursive_directory_iterator(out))
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();
  EXPECT_EQ(processesNaming(out), 0);

  fs::remove(thumbnail);
  { std::ofstream(thumbnail, std::ios::binary) << png; }
  const Result again = run(mpirun);
  ASSERT_EQ(again.status, 0) << again.output;
  EXPECT_NE(again.output.find("4 already done, 0 to run"), std::string::npos) << again.output;
  for (const char* name :
       {"sweep.csv", "timings.csv", "circulation.png", "phase_diagram.png", "atlas.png"})
    EXPECT_TRUE(fs::exists(out / name)) << name;
  fs::remove_all(out);
  fs::remove(log);
#endif
}

// A sweep under MPI with 2 ranks gives the same CSV as the local run.
#include <gtest/gtest.h>

#include "cli_helpers.hpp"

using namespace cli_test;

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

// Ctrl-C to mpirun while every rank is deep in the engine (one frame takes
// longer than mpirun's one second from SIGTERM to SIGKILL): the ranks leave
// their point summaries saying "interrupted", the sweep says so, no rank
// outlives mpirun and nothing looks complete.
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
  // mpirun in the background, interrupted after 3 s; the hang guard
  // (timeout) would show up as status 124.
  const std::string mpirun = "env OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 " +
                             std::string(PANFLOW_MPIEXEC) + " -n 2 --oversubscribe " +
                             std::string(PANFLOW_BINARY) + " sweep --f 0.5,0.6 --alpha 0 " + deaf +
                             " --no-thumbnails --out " + out.string();
  const Result r = run("timeout -k 5 60 sh -c '(exec " + mpirun +
                       ") & pid=$!; sleep 3; kill -INT $pid; wait $pid'");
  EXPECT_NE(r.status, 124) << r.output;
  EXPECT_NE(r.output.find("sweep: interrupted"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out / "sweep.csv"));
  for (const char* point : {"f0.5_a0", "f0.6_a0"}) {
    const std::string summary = slurp(out / "points" / point / "summary.toml");
    EXPECT_NE(summary.find("status = \"interrupted\""), std::string::npos) << point << summary;
    EXPECT_FALSE(fs::exists(out / "points" / (std::string(point) + ".toml")));
  }
  for (const auto& e : fs::recursive_directory_iterator(out))
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();
  // No rank outlives mpirun.
  int ranks_left = 0;
  for (const auto& e : fs::directory_iterator("/proc")) {
    std::string cmd = slurp(e.path() / "cmdline");
    for (char& c : cmd)
      if (c == '\0') c = ' ';
    if (cmd.find("sweep") != std::string::npos && cmd.find(out.string()) != std::string::npos)
      ++ranks_left;
  }
  EXPECT_EQ(ranks_left, 0);
  fs::remove_all(out);
#endif
}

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

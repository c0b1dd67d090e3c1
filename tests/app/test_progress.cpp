// The progress line's share done and ETA (progress.hpp), and when a log gets a line.
#include <gtest/gtest.h>

#include <cmath>

#include "progress.hpp"

namespace {

using panflow::app::estimateProgress;
using panflow::app::FrameSink;
using panflow::app::ProgressLogSchedule;

TEST(Progress, NothingDoneYetIsZeroWithAnUnknownEta) {
  // The first update of a run: no rate yet, so no ETA (it was 0, and the
  // share wall / (wall + ETA) read 100%).
  const auto start = estimateProgress(0.3, 0, {});
  EXPECT_EQ(start.fraction, 0);
  EXPECT_TRUE(std::isnan(start.eta));
}

TEST(Progress, EngineRateGivesTheEta) {
  // A quarter done in 10 s: 30 s to go, a quarter of the whole.
  const auto e = estimateProgress(10, 0.25, {});
  EXPECT_DOUBLE_EQ(e.eta, 30);
  EXPECT_DOUBLE_EQ(e.fraction, 0.25);
}

TEST(Progress, SlowerMovieSetsTheEta) {
  FrameSink::Backlog movie;
  movie.total = 100, movie.done = 50, movie.seconds_per_item = 0.4;
  // The engine has finished after 10 s; 50 frames at 0.4 s each remain.
  const auto e = estimateProgress(10, 1, movie);
  EXPECT_DOUBLE_EQ(e.eta, 20);
  EXPECT_DOUBLE_EQ(e.fraction, 10.0 / 30.0);
  movie.done = 100;
  EXPECT_EQ(estimateProgress(12, 1, movie).fraction, 1);
  // Before a frame's cost is known: the share of the frames done.
  FrameSink::Backlog unknown;
  unknown.total = 10, unknown.done = 2;
  EXPECT_DOUBLE_EQ(estimateProgress(5, 0.5, unknown).fraction, 0.2);
}

TEST(Progress, LogGetsALineEachTenthEachMinuteAndAtTheEnd) {
  ProgressLogSchedule log;
  EXPECT_FALSE(log.due(0, 0.1, false));
  EXPECT_FALSE(log.due(0.05, 30, false));
  EXPECT_TRUE(log.due(0.06, 61, false));  // a minute without a line
  EXPECT_FALSE(log.due(0.07, 62, false));
  EXPECT_TRUE(log.due(0.1, 63, false));
  EXPECT_FALSE(log.due(0.15, 64, false));
  EXPECT_TRUE(log.due(0.35, 65, false));  // a jump past several tenths: one line
  EXPECT_FALSE(log.due(0.39, 66, false));
  EXPECT_TRUE(log.due(0.4, 67, false));
  EXPECT_TRUE(log.due(1, 70, true));
  EXPECT_FALSE(log.due(1, 71, true));  // the end once
}

}  // namespace

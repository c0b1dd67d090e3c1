// The contact zone's azimuth in summary.toml (ContactZoneSink): the direction
// of the bottom hits' impulse in the frame turning with omega t, averaged
// over the pan's periods, and its standard error from the spread of the
// periods' directions (docs/model.md M5).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "panflow/core/types.hpp"
#include "sinks.hpp"

namespace {

using panflow::kPi;
using panflow::app::ContactZoneSink;

constexpr double kOmega = 2 * kPi;  // a period of 1 s
constexpr double kDegree = kPi / 180;

// A hit at lab time t whose direction in the turning frame is `azimuth_deg`.
panflow::sim::BottomHit hitAt(double t, double azimuth_deg, double impulse) {
  const double lab_angle = azimuth_deg * kDegree + kOmega * t;
  return {t, 0.1 * std::cos(lab_angle), 0.1 * std::sin(lab_angle), impulse};
}

void feed(ContactZoneSink& sink, std::vector<panflow::sim::BottomHit> hits) {
  panflow::sim::Frame frame;
  frame.bottom_hits = std::move(hits);
  sink.consume(frame);
}

TEST(ContactZone, TheAzimuthIsTheMeanDirectionInTheTurningFrame) {
  ContactZoneSink sink(/*drive_start=*/0.0, kOmega, /*start_time=*/0.0);
  // Period 0 points at 10 degrees, period 1 at 30, each with equal impulse;
  // the lab directions differ because the hits come at different phases.
  feed(sink, {hitAt(0.1, 10, 1.0), hitAt(0.6, 10, 1.0)});
  feed(sink, {hitAt(1.3, 30, 2.0)});
  EXPECT_EQ(sink.periods(), 2);
  EXPECT_NEAR(sink.azimuthDeg(), 20.0, 1e-9);
  // Two unit directions 20 degrees apart: resultant cos(10 deg).
  const double spread = std::sqrt(-2 * std::log(std::cos(10 * kDegree)));
  EXPECT_NEAR(sink.azimuthSeDeg(), spread / std::sqrt(2.0) / kDegree, 1e-9);
}

TEST(ContactZone, PeriodsWeighByTheirImpulse) {
  ContactZoneSink sink(0.0, kOmega, 0.0);
  feed(sink, {hitAt(0.2, 0, 3.0), hitAt(1.2, 90, 1.0)});
  EXPECT_NEAR(sink.azimuthDeg(), std::atan2(1.0, 3.0) / kDegree, 1e-9);
  // The standard error counts each period once, whatever its impulse.
  EXPECT_NEAR(sink.azimuthSeDeg(),
              std::sqrt(-2 * std::log(std::cos(45 * kDegree))) / std::sqrt(2.0) / kDegree, 1e-9);
}

TEST(ContactZone, HitsBeforeTheStartDoNotCountAndTooFewPeriodsGiveNaN) {
  ContactZoneSink sink(0.0, kOmega, /*start_time=*/2.0);
  EXPECT_TRUE(std::isnan(sink.azimuthDeg()));
  feed(sink, {hitAt(1.5, 170, 5.0)});  // before the averaging starts
  EXPECT_TRUE(std::isnan(sink.azimuthDeg()));
  feed(sink, {hitAt(2.5, -40, 1.0)});
  EXPECT_NEAR(sink.azimuthDeg(), -40.0, 1e-9);
  EXPECT_TRUE(std::isnan(sink.azimuthSeDeg()));  // one period
}

}  // namespace

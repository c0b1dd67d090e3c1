// Time mapping of video frames to simulated instants.
#include <gtest/gtest.h>

#include <cmath>

#include "panflow/render/timemap.hpp"
#include "panflow/sim/kinematics.hpp"

using panflow::render::RenderConfig;
using panflow::render::TimeMap;
using panflow::render::TimeMapping;

TEST(TimeMap, RealSlowAndLapseSpacing) {
  RenderConfig c;
  c.fps = 30;
  c.time_mapping = TimeMapping::RealTime;
  EXPECT_NEAR(TimeMap(c, 1.0, 2.0, 0.1, 0.04).time(3) - 1.0, 3.0 / 30, 1e-15);
  c.time_mapping = TimeMapping::SlowMotion;
  c.slow_motion = 10;
  EXPECT_NEAR(TimeMap(c, 1.0, 2.0, 0.1, 0.04).time(3) - 1.0, 3.0 / 300, 1e-15);
  c.time_mapping = TimeMapping::TimeLapse;
  c.time_lapse = 4;
  EXPECT_NEAR(TimeMap(c, 1.0, 2.0, 0.1, 0.04).time(3) - 1.0, 12.0 / 30, 1e-15);
  // Past the end: no more frames.
  EXPECT_TRUE(std::isinf(TimeMap(c, 1.0, 2.0, 0.1, 0.04).time(8)));
}

TEST(TimeMap, StroboscopicFramesFallAtTheRequestedPanPhase) {
  panflow::sim::PanParams pan;
  pan.frequency = 25.5;
  pan.drive_start = 0.1;
  const panflow::sim::PanKinematics kin(pan);
  RenderConfig c;
  c.time_mapping = TimeMapping::Stroboscopic;
  for (double phase_deg : {0.0, 90.0, 250.0}) {
    c.strobe_phase_deg = phase_deg;
    const TimeMap map(c, 0.0, 2.0, pan.drive_start, kin.period());
    long frames = 0;
    for (long k = 0; std::isfinite(map.time(k)); ++k, ++frames) {
      const double t = map.time(k);
      EXPECT_GE(t, 0.0);
      EXPECT_LE(t, 2.0 + 1e-9);
      // The pan phase at each frame is the requested one (the first frame
      // with phase 0 is the drive start itself).
      const double phase = kin.phase(t);
      const double want = phase_deg * panflow::kPi / 180;
      EXPECT_NEAR(std::remainder(phase - want, 2 * panflow::kPi), 0.0, 1e-9) << "frame " << k;
      if (k > 0) {
        EXPECT_NEAR(t - map.time(k - 1), kin.period(), 1e-12);
      }
    }
    // One frame per period over the 1.9 s of drive.
    EXPECT_NEAR(frames, 1.9 * 25.5, 1.01);
  }
}

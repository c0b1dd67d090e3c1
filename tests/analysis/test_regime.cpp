// Regime classification (model.md M5) and block averaging on synthetic,
// seeded series whose answer is known.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "panflow/analysis/regime.hpp"
#include "panflow/core/error.hpp"

using namespace panflow;
using namespace panflow::analysis;

namespace {

std::vector<double> noisy(double mean, double sd, int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(mean, sd);
  std::vector<double> v(n);
  for (auto& x : v) x = sd > 0 ? noise(rng) : mean;
  return v;
}

// One run's block statistics of a measure (10 blocks), as blockAverage
// reports them.
BlockStats blockStats(double mean, double standard_error) {
  BlockStats b;
  b.mean = mean, b.standard_error = standard_error, b.blocks = 10;
  return b;
}

}  // namespace

TEST(RegimeBlockAverage, ConstantSeriesHasZeroError) {
  const auto s = std::vector<double>(1003, 2.5);
  const auto b = blockAverage(s, 10);
  EXPECT_DOUBLE_EQ(b.mean, 2.5);
  EXPECT_DOUBLE_EQ(b.standard_error, 0.0);
  EXPECT_EQ(b.blocks, 10);
}

TEST(RegimeBlockAverage, AlternatingSeriesHasZeroMean) {
  std::vector<double> s(200);
  for (std::size_t i = 0; i < s.size(); ++i) s[i] = i % 2 ? -1.0 : 1.0;
  const auto b = blockAverage(s, 10);  // blocks of 20 samples
  EXPECT_NEAR(b.mean, 0.0, 1e-15);
  EXPECT_NEAR(b.standard_error, 0.0, 1e-15);
}

TEST(RegimeBlockAverage, DropsRemainderAtStartAndComputesSE) {
  // 2 junk samples at the start, then blocks of means 1,2,3,4.
  std::vector<double> s = {100, 100, 1, 1, 2, 2, 3, 3, 4, 4};
  const auto b = blockAverage(s, 4);
  EXPECT_DOUBLE_EQ(b.mean, 2.5);
  // sample sd of {1,2,3,4} = sqrt(5/3); SE = that / 2
  EXPECT_NEAR(b.standard_error, std::sqrt(5.0 / 3.0) / 2.0, 1e-12);
}

TEST(RegimeBlockAverage, TooShortThrows) {
  EXPECT_THROW(blockAverage(std::vector<double>(5, 1.0), 10), InputError);
  EXPECT_THROW(blockAverage(std::vector<double>(50, 1.0), 1), InputError);
}

TEST(RegimeReplicas, SpreadBetweenSeedsDominatesTightBlockErrors) {
  // Two runs whose block errors are tiny but whose means differ: the error of
  // the mean is the seed-to-seed one, sd(1, 3) / sqrt(2) = 1.
  const BlockStats c = combineReplicas({blockStats(1, 0.1), blockStats(3, 0.1)});
  EXPECT_DOUBLE_EQ(c.mean, 2.0);
  EXPECT_NEAR(c.replica_se, 1.0, 1e-12);
  EXPECT_NEAR(c.standard_error, 1.0, 1e-12);
  EXPECT_EQ(c.replicas, 2);
}

TEST(RegimeReplicas, AgreeingSeedsKeepTheWithinRunError) {
  // Two runs that agree by chance: the error is not smaller than the
  // within-run one, sqrt(0.3^2 + 0.4^2) / 2 = 0.25.
  const BlockStats c = combineReplicas({blockStats(1, 0.3), blockStats(1, 0.4)});
  EXPECT_DOUBLE_EQ(c.replica_se, 0.0);
  EXPECT_NEAR(c.standard_error, 0.25, 1e-12);
  EXPECT_THROW(combineReplicas({}), InputError);
}

namespace {

// g sigma of the default scene, the classifier's temperature unit.
constexpr double kGSigma = 9.81 * 11.5e-3;

// A synthetic run: omega_t, omega_r per period; T / (g sigma) and the far
// fraction per bed sample; optional radial zones (m/s, [layer][ring]).
RunSeries run(double wt, double wr, double temperature, double far, unsigned seed,
              double noise = 0.1, const double (*zones)[2] = nullptr) {
  RunSeries r;
  r.omega_t = noisy(wt, noise, 200, seed);
  r.omega_r = noisy(wr, noise, 200, seed + 1);
  r.granular_temperature =
      noisy(temperature * kGSigma, 0.01 * temperature * kGSigma, 200, seed + 2);
  r.far_fraction = noisy(far, far > 0 ? 0.05 * far : 0.0, 200, seed + 3);
  if (zones) {
    std::vector<std::vector<double>> z(6);
    for (int l = 0; l < 3; ++l)
      for (int k = 0; k < 2; ++k)
        z[2 * l + k] = noisy(zones[l][k], 0.002, 200, seed + 10 + 2 * l + k);
    for (int i = 0; i < 200; ++i) {
      RadialZones rz;
      for (int l = 0; l < 3; ++l)
        for (int k = 0; k < 2; ++k) rz.v[l][k] = z[2 * l + k][i];
      r.radial_zones.push_back(rz);
    }
  }
  return r;
}

}  // namespace

TEST(RegimeClassify, SolidBedWithoutRollIsHeap) {
  const auto c = classify({run(0.5, 0.0, 0.005, 0.0, 1)});
  EXPECT_EQ(c.regime, Regime::Heap);
  EXPECT_EQ(nameOf(c.regime), "heap");
  EXPECT_EQ(c.tangential, Tangential::With);
  EXPECT_EQ(c.radial, Radial::None);
  EXPECT_GT(c.confidence, 2.0);
  EXPECT_LT(c.fluid_margin, -2.0);
  EXPECT_NE(c.reason.find("solid-like"), std::string::npos);
}

TEST(RegimeClassify, FluidizedBedWithRollIsToroidal) {
  const auto c = classify({run(-0.3, -1.0, 0.3, 0.01, 3)});
  EXPECT_EQ(c.regime, Regime::Toroidal);
  EXPECT_EQ(nameOf(c.regime), "toroidal");
  EXPECT_EQ(c.radial, Radial::Inward);
  EXPECT_EQ(c.tangential, Tangential::Against);
  EXPECT_GT(c.confidence, 2.0);
  EXPECT_NE(c.reason.find("fluidized"), std::string::npos);
}

TEST(RegimeClassify, FluidizedBedWithoutNetRollIsNotAHeap) {
  // 40 Hz / 0 deg: omega_r ~ 0 while the bed is agitated.
  const auto c = classify({run(-3.0, 0.0, 0.35, 0.03, 5)});
  EXPECT_EQ(c.regime, Regime::Borderline);
  EXPECT_NE(c.reason.find("without a clear radial roll"), std::string::npos);
}

TEST(RegimeClassify, SolidBedThatCirculatesIsBorderline) {
  const auto c = classify({run(0.5, 1.0, 0.005, 0.0, 7)});
  EXPECT_EQ(c.regime, Regime::Borderline);
  EXPECT_NE(c.reason.find("solid-like bed"), std::string::npos);
}

TEST(RegimeClassify, RadialRateAtTheFloorIsBorderlineNotACoinToss) {
  // 8 Hz / 144 deg seed 1: omega_r 0.052 +- 0.007 against the 0.05 floor,
  // in a fluidized bed: the radial test is undecided.
  RunSeries r = run(0.0, 0.052, 0.3, 0.0, 9, 0.007 * std::sqrt(200.0));
  double mean = 0;
  for (double x : r.omega_r) mean += x / r.omega_r.size();
  for (double& x : r.omega_r) x += 0.052 - mean;  // exactly at 0.052
  const auto c = classify({r});
  EXPECT_NEAR(c.omega_r.mean, 0.052, 1e-12);
  EXPECT_GT(c.omega_r.standard_error, 0.003);
  EXPECT_EQ(c.regime, Regime::Borderline);
  EXPECT_LE(std::abs(c.confidence), 2.0);
}

TEST(RegimeClassify, FluidizationAtItsThresholdIsBorderline) {
  ClassifierOptions o;
  const auto c = classify({run(0.0, 1.0, o.fluid_temperature, 0.0, 11, 0.1)}, o);
  EXPECT_EQ(c.regime, Regime::Borderline);
  EXPECT_LE(std::abs(c.fluid_margin), 2.0);
  EXPECT_NE(c.reason.find("fluidization undecided"), std::string::npos);
}

TEST(RegimeClassify, GasAndItsThreshold) {
  const auto c = classify({run(0.0, 0.0, 2.0, 0.5, 13)});
  EXPECT_EQ(c.regime, Regime::Gas);
  EXPECT_EQ(nameOf(c.regime), "gas");
  EXPECT_GT(c.confidence, 2.0);
  ClassifierOptions o;
  o.gas_far_fraction = 0.7;
  EXPECT_NE(classify({run(0.0, 0.0, 2.0, 0.5, 13)}, o).regime, Regime::Gas);
}

TEST(RegimeClassify, OneRollIsNotTwoRolls) {
  // omega_r > 0: outward in the upper third, inward in the lower, at both radii.
  const double zones[3][2] = {{-0.02, -0.03}, {0.0, 0.001}, {0.02, 0.03}};
  const auto c = classify({run(0.0, 1.0, 0.3, 0.0, 15, 0.1, zones)});
  EXPECT_EQ(c.regime, Regime::Toroidal);
  EXPECT_EQ(c.radial, Radial::Outward);
  EXPECT_LT(c.two_roll_margin, 0.0);
}

TEST(RegimeClassify, RollsSideBySideAreTwoRolls) {
  // Upper third outward over the inner roll, inward over the outer one.
  const double zones[3][2] = {{-0.02, 0.02}, {0.0, 0.0}, {0.02, -0.02}};
  const auto c = classify({run(0.0, 0.0, 0.3, 0.0, 17, 0.1, zones)});
  EXPECT_EQ(c.regime, Regime::TwoRoll);
  EXPECT_EQ(nameOf(c.regime), "two-roll");
  EXPECT_GT(c.confidence, 0.0);
  EXPECT_NE(c.reason.find("with radius"), std::string::npos);
}

TEST(RegimeClassify, StackedRollsAreTwoRolls) {
  const double zones[3][2] = {{-0.02, -0.02}, {0.02, 0.02}, {-0.02, -0.02}};
  const auto c = classify({run(0.0, 0.0, 0.3, 0.0, 19, 0.1, zones)});
  EXPECT_EQ(c.regime, Regime::TwoRoll);
  EXPECT_NE(c.reason.find("twice with height"), std::string::npos);
}

TEST(RegimeClassify, ReplicasThatDisagreeMakeABorderlineCall) {
  // Each seed alone is decided (the second a clear roll, the first none);
  // together the seed-to-seed spread leaves the radial test undecided.
  const RunSeries a = run(0.0, 0.02, 0.3, 0.0, 21, 0.01);
  const RunSeries b = run(0.0, 0.12, 0.3, 0.0, 23, 0.01);
  EXPECT_EQ(classify({b}).regime, Regime::Toroidal);
  const auto c = classify({a, b});
  EXPECT_EQ(c.omega_r.replicas, 2);
  EXPECT_NEAR(c.omega_r.standard_error, 0.05, 0.005);
  EXPECT_EQ(c.regime, Regime::Borderline);
  EXPECT_NE(c.reason.find("2 replicas"), std::string::npos);
}

TEST(RegimeClassify, TangentialNoneWhenIndistinguishable) {
  const auto c = classify({run(0.0, 0.0, 0.005, 0.0, 25)});
  EXPECT_EQ(c.tangential, Tangential::None);
}

TEST(RegimeClassify, NoRunsThrows) {
  EXPECT_THROW(classify({}), InputError);
}

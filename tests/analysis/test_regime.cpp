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
using Regime = Classification::Regime;

namespace {

std::vector<double> noisy(double mean, double sd, int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(mean, sd);
  std::vector<double> v(n);
  for (auto& x : v) x = sd > 0 ? noise(rng) : mean;
  return v;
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

TEST(RegimeClassify, HeapLike) {
  const auto c = classify(noisy(0.5, 0.1, 1000, 1), noisy(0.0, 0.1, 1000, 2),
                          std::vector<double>(1000, 0.0));
  EXPECT_EQ(c.regime, Regime::Heap);
  EXPECT_STREQ(regimeName(c.regime), "heap");
  EXPECT_EQ(c.tangential, "with");
  EXPECT_EQ(c.radial, "none");
  EXPECT_GT(c.confidence, 3.0);
  EXPECT_NE(c.reason.find("heap"), std::string::npos);
  EXPECT_NE(c.reason.find("omega_r"), std::string::npos);
}

TEST(RegimeClassify, ToroidalLikeInward) {
  const auto c = classify(noisy(-0.3, 0.1, 1000, 3), noisy(-1.0, 0.2, 1000, 4),
                          noisy(0.01, 0.005, 1000, 5));
  EXPECT_EQ(c.regime, Regime::Toroidal);
  EXPECT_STREQ(regimeName(c.regime), "toroidal");
  EXPECT_EQ(c.radial, "inward");
  EXPECT_EQ(c.tangential, "against");
  EXPECT_GT(c.confidence, 3.0);
  EXPECT_NE(c.reason.find("toroidal"), std::string::npos);
}

TEST(RegimeClassify, GasLike) {
  const auto c = classify(noisy(0.0, 0.5, 1000, 6), noisy(0.0, 0.5, 1000, 7),
                          noisy(0.5, 0.05, 1000, 8));
  EXPECT_EQ(c.regime, Regime::Gas);
  EXPECT_STREQ(regimeName(c.regime), "gas");
  EXPECT_GT(c.confidence, 3.0);
  EXPECT_NE(c.reason.find("gas"), std::string::npos);
}

TEST(RegimeClassify, GasThresholdIsAParameter) {
  ClassifierOptions options;
  options.gas_far_fraction = 0.6;
  const auto c = classify(noisy(0.0, 0.1, 1000, 6), noisy(0.0, 0.1, 1000, 7),
                          noisy(0.5, 0.05, 1000, 8), options);
  EXPECT_NE(c.regime, Regime::Gas);
}

TEST(RegimeClassify, BorderlineHasSmallConfidence) {
  // mean omega_r at the 0.05 rad/s floor, noise 10x the mean: SE ~ 0.016,
  // so k*SE < floor and the margin is within a couple of standard errors.
  const auto c = classify(noisy(0.0, 0.5, 1000, 9), noisy(0.05, 0.5, 1000, 10),
                          std::vector<double>(1000, 0.0));
  EXPECT_LT(std::abs(c.confidence), 2.0);
  EXPECT_NE(c.regime, Regime::Gas);
}

TEST(RegimeClassify, TangentialNoneWhenIndistinguishable) {
  const auto c = classify(noisy(0.0, 0.1, 1000, 11), noisy(0.0, 0.1, 1000, 12),
                          std::vector<double>(1000, 0.0));
  EXPECT_EQ(c.tangential, "none");
}

TEST(RegimeClassify, OutwardRadial) {
  const auto c = classify(noisy(0.2, 0.1, 1000, 13), noisy(0.8, 0.2, 1000, 14),
                          std::vector<double>(1000, 0.0));
  EXPECT_EQ(c.regime, Regime::Toroidal);
  EXPECT_EQ(c.radial, "outward");
}

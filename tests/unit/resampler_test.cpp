// Unit tests for core/resampler.
#include "core/resampler.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

using namespace pdr;

namespace {

struct Collector {
  std::vector<GridSample> out;
  Resampler::Step push(Resampler& r, double t, const Eigen::Vector3d& v) {
    return r.push(t, v, [this](const GridSample& g) { out.push_back(g); });
  }
};

Eigen::Vector3d linear(double t) { return {1 + 2 * t, -3 * t, 0.5}; }

}  // namespace

TEST(ResamplerTest, LinearSignalIsExactOnTheGrid) {
  Resampler r(100, 0.2);
  Collector c;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> interval(0.002, 0.008);  // ~200 Hz with heavy jitter
  double t = 12.3456;
  EXPECT_EQ(c.push(r, t, linear(t)), Resampler::Step::Started);
  for (int i = 0; i < 1000; ++i) {
    t += interval(rng);
    EXPECT_EQ(c.push(r, t, linear(t)), Resampler::Step::Continued);
  }
  ASSERT_GT(c.out.size(), 400u);
  EXPECT_EQ(c.out.front().index, 1235);  // first grid point after 12.3456 s
  for (std::size_t i = 0; i < c.out.size(); ++i) {
    EXPECT_EQ(c.out[i].index, c.out.front().index + static_cast<std::int64_t>(i));
    EXPECT_NEAR((c.out[i].value - linear(r.grid_time_s(c.out[i].index))).norm(), 0, 1e-9);
  }
  EXPECT_LE(r.grid_time_s(c.out.back().index), t);
}

TEST(ResamplerTest, SampleOnAGridPointIsEmittedAtOnce) {
  Resampler r(100, 0.2);
  Collector c;
  c.push(r, 0.5, {1, 2, 3});
  ASSERT_EQ(c.out.size(), 1u);
  EXPECT_EQ(c.out[0].index, 50);
  EXPECT_EQ(c.out[0].value, Eigen::Vector3d(1, 2, 3));
}

TEST(ResamplerTest, GapIsReportedAndNotInterpolatedAcross) {
  Resampler r(100, 0.2);
  Collector c;
  for (int i = 0; i <= 50; ++i) c.push(r, i * 0.02, linear(i * 0.02));  // 0 .. 1 s
  const std::size_t before = c.out.size();
  EXPECT_EQ(c.out.back().index, 100);
  EXPECT_EQ(r.classify(1.5), Resampler::Step::AfterGap);
  EXPECT_EQ(c.push(r, 1.5, linear(1.5)), Resampler::Step::AfterGap);
  EXPECT_EQ(c.push(r, 1.52, linear(1.52)), Resampler::Step::Continued);
  ASSERT_EQ(c.out.size(), before + 3);  // 150, 151, 152
  EXPECT_EQ(c.out[before].index, 150);
  EXPECT_NEAR((c.out[before + 1].value - linear(1.51)).norm(), 0, 1e-9);
  EXPECT_EQ(r.classify(1.71), Resampler::Step::Continued);
  EXPECT_EQ(r.classify(1.73), Resampler::Step::AfterGap);
}

TEST(ResamplerTest, OutOfOrderDuplicateAndNonFiniteSamplesAreRejected) {
  Resampler r(100, 0.2);
  Collector c;
  c.push(r, 1.0, linear(1.0));
  c.push(r, 1.05, linear(1.05));
  const std::size_t before = c.out.size();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(c.push(r, 1.03, {100, 100, 100}), Resampler::Step::Rejected);  // backwards
  EXPECT_EQ(c.push(r, 1.05, {100, 100, 100}), Resampler::Step::Rejected);  // duplicate
  EXPECT_EQ(c.push(r, nan, {0, 0, 0}), Resampler::Step::Rejected);
  EXPECT_EQ(c.push(r, 1.06, {nan, 0, 0}), Resampler::Step::Rejected);
  EXPECT_EQ(c.push(r, 2e10, {0, 0, 0}), Resampler::Step::Rejected);  // corrupt clock
  EXPECT_EQ(c.out.size(), before);
  EXPECT_EQ(*r.last_time_s(), 1.05);
  // The stream carries on from the last good sample, untouched by the rejected ones.
  EXPECT_EQ(c.push(r, 1.1, linear(1.1)), Resampler::Step::Continued);
  for (std::size_t i = 0; i < c.out.size(); ++i) {
    EXPECT_NEAR((c.out[i].value - linear(r.grid_time_s(c.out[i].index))).norm(), 0, 1e-9);
  }
}

TEST(ResamplerTest, RejectsImpossibleSettings) {
  EXPECT_THROW(Resampler(0, 0.2), std::invalid_argument);
  EXPECT_THROW(Resampler(100, -1), std::invalid_argument);
  EXPECT_THROW(Resampler(1e7, 0.2), std::invalid_argument);
}

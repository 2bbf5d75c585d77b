#include "core/track_alignment.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace pdr;

TEST(TrackAlignmentTest, InterpolatesAndClamps) {
  const std::vector<TimedPoint> track{{0, {0, 0}}, {2, {2, 4}}, {3, {2, 5}}};
  EXPECT_TRUE(position_at(track, 1).isApprox(Eigen::Vector2d(1, 2)));
  EXPECT_TRUE(position_at(track, 2.5).isApprox(Eigen::Vector2d(2, 4.5)));
  EXPECT_TRUE(position_at(track, -1).isApprox(Eigen::Vector2d(0, 0)));
  EXPECT_TRUE(position_at(track, 9).isApprox(Eigen::Vector2d(2, 5)));
}

TEST(TrackAlignmentTest, RecoversAKnownRotationDespiteNoise) {
  const double angle = 0.7;
  std::vector<Eigen::Vector2d> from, to;
  for (int i = 0; i < 50; ++i) {
    Eigen::Vector2d p(std::cos(0.3 * i) * i, std::sin(0.2 * i) * 3.0 + i);
    from.push_back(p);
    const double noise = (i % 2 ? 0.05 : -0.05);
    to.push_back(rotate(p, angle) + Eigen::Vector2d(noise, -noise));
  }
  EXPECT_NEAR(fit_rotation(from, to), angle, 1e-3);
  EXPECT_NEAR(fit_rotation(to, from), -angle, 1e-3);
  EXPECT_EQ(fit_rotation({}, {}), 0.0);
}

TEST(TrackAlignmentTest, RotatesCounterClockwise) {
  EXPECT_TRUE(rotate({1, 0}, M_PI / 2).isApprox(Eigen::Vector2d(0, 1), 1e-12));
}

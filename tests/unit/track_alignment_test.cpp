#include "core/offline/track_alignment.hpp"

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

TEST(TrackAlignmentTest, ComparesWithACaptureFromTheLaterStartWithinItsSpan) {
  // The capture starts at 1 s at (10, 0) and walks east 1 m/s until 4 s; the track starts at 0 s.
  const std::vector<TimedPoint> capture{{1, {10, 0}}, {4, {13, 0}}};
  const std::vector<TimedPoint> track{{0, {0, 0}}, {1, {0, 1}}, {2, {0, 2}}, {3, {0, 3}}, {5, {0, 5}}};
  const TrackComparison c = compare_with_capture(track, capture);
  EXPECT_TRUE(c.estimated_start.isApprox(Eigen::Vector2d(0, 1)));
  EXPECT_TRUE(c.truth_start.isApprox(Eigen::Vector2d(10, 0)));
  ASSERT_EQ(c.estimated.size(), 2u);  // the points at 2 and 3 s: 1 s is the start, 5 s is past the capture
  EXPECT_TRUE(c.estimated[1].isApprox(Eigen::Vector2d(0, 2)));
  EXPECT_TRUE(c.truth[1].isApprox(Eigen::Vector2d(2, 0)));
  EXPECT_NEAR(c.distance_m, 2, 1e-12);
  EXPECT_NEAR(fit_rotation(c.estimated, c.truth), -M_PI / 2, 1e-12);  // north onto east
}

TEST(TrackAlignmentTest, AlignedErrorsAreTheDistancesAfterTheRotation) {
  TrackComparison c;
  c.estimated = {{0, 2}, {0, 4}};  // walked north
  c.truth = {{-2, 0}, {-4, 1}};    // the truth went west, the second point 1 m off
  const auto unrotated = aligned_errors_m(c, 0);
  ASSERT_EQ(unrotated.size(), 2u);
  EXPECT_NEAR(unrotated[0], std::hypot(2, 2), 1e-12);
  const auto rotated = aligned_errors_m(c, M_PI / 2);  // north turned counter-clockwise is west
  EXPECT_NEAR(rotated[0], 0, 1e-12);
  EXPECT_NEAR(rotated[1], 1, 1e-12);
  EXPECT_TRUE(aligned_errors_m(TrackComparison{}, 1).empty());
}

#include "core/local_frame.hpp"

#include <gtest/gtest.h>

using namespace pdr;

TEST(LocalFrameTest, MatchesKnownDistancesNearNuremberg) {
  const GeoPoint origin{49.4613, 11.1110};
  // One arc-second of latitude is about 30.9 m here; of longitude, about 20.1 m.
  const Eigen::Vector2d north = to_local(origin, {origin.lat_deg + 1.0 / 3600, origin.lon_deg});
  const Eigen::Vector2d east = to_local(origin, {origin.lat_deg, origin.lon_deg + 1.0 / 3600});
  EXPECT_NEAR(north.y(), 30.90, 0.05);
  EXPECT_NEAR(north.x(), 0.0, 1e-9);
  EXPECT_NEAR(east.x(), 20.13, 0.05);
}

TEST(LocalFrameTest, RoundTripsWithinMillimetres) {
  const GeoPoint origin{49.4613, 11.1110};
  const Eigen::Vector2d en(-123.4, 56.7);
  const GeoPoint g = to_geographic(origin, en);
  EXPECT_TRUE(to_local(origin, g).isApprox(en, 1e-6));
}

#include "core/gravity_sign.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <random>

using namespace pdr;

namespace {

// A phone turned every which way in a field of `dip_deg` (positive: pointing below the
// horizon, the northern magnetic hemisphere), its gravity read as up times `reads`.
GravitySign readings(double dip_deg, double reads, int n, unsigned seed = 7) {
  const double dip = dip_deg * std::numbers::pi / 180;
  const Eigen::Vector3d up_world{0, 0, 9.81};
  const Eigen::Vector3d field_world{0, 48 * std::cos(dip), -48 * std::sin(dip)};
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0, 1);
  GravitySign vote;
  for (int i = 0; i < n; ++i) {
    const Eigen::Quaterniond q(Eigen::Vector4d(noise(rng), noise(rng), noise(rng), noise(rng)).normalized());
    const Eigen::Matrix3d world_to_phone = q.toRotationMatrix();
    const Eigen::Vector3d field = world_to_phone * field_world + Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    vote.add(reads * (world_to_phone * up_world), field);
  }
  return vote;
}

}  // namespace

TEST(GravitySignTest, TheDipTellsGravityUpFromGravityDown) {
  EXPECT_EQ(readings(65, +1, 100).sign(true), 1);    // Europe, Android's frame
  EXPECT_EQ(readings(65, -1, 100).sign(true), -1);   // Europe, iOS's
  EXPECT_EQ(readings(-55, +1, 100).sign(false), 1);  // Australia
  EXPECT_EQ(readings(-55, -1, 100).sign(false), -1);
  EXPECT_NEAR(readings(65, +1, 100).mean_cosine(), -std::sin(65 * std::numbers::pi / 180), 0.02);
}

TEST(GravitySignTest, ALevelFieldTooFewReadingsOrNoEarthsFieldGiveNoVerdict) {
  EXPECT_EQ(readings(5, -1, 1000).sign(true), 0);   // near the magnetic equator
  EXPECT_EQ(readings(25, -1, 1000).sign(true), 0);  // a dip under 30 degrees
  EXPECT_EQ(readings(65, -1, 19).sign(true), 0);
  GravitySign vote;
  for (int i = 0; i < 100; ++i) vote.add({0, 0, 0}, {10, 20, 30});  // skipped, as are NaNs
  vote.add({0, 0, NAN}, {10, 20, 30});
  vote.add({0, 0, 9.8}, {0, 0, -300});  // a magnet's field, or a raw one's offset
  vote.add({0, 0, 9.8}, {0, 0, -15});
  EXPECT_EQ(vote.pairs(), 0u);
  vote.merge(readings(65, -1, 60));
  EXPECT_EQ(vote.pairs(), 60u);
  EXPECT_EQ(vote.sign(true), -1);
}

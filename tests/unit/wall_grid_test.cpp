#include "core/wall_grid.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <random>

using namespace pdr;

TEST(WallGridTest, SegmentsIntersectWhereTheyCrossOrTouchOnly) {
  EXPECT_TRUE(segments_intersect({0, 0}, {2, 2}, {0, 2}, {2, 0}));   // an X
  EXPECT_TRUE(segments_intersect({0, 0}, {1, 0}, {1, 0}, {1, 5}));   // an end on the other
  EXPECT_TRUE(segments_intersect({0, 0}, {3, 0}, {1, 0}, {5, 0}));   // collinear, overlapping
  EXPECT_FALSE(segments_intersect({0, 0}, {1, 0}, {2, 0}, {5, 0}));  // collinear, apart
  EXPECT_FALSE(segments_intersect({0, 0}, {2, 0}, {0, 1}, {2, 1}));  // parallel
  EXPECT_FALSE(segments_intersect({0, 0}, {1, 1}, {2, 0}, {3, -5}));
}

TEST(WallGridTest, ReportsTheStrongestWallCrossed) {
  const WallGrid grid({{{5, -10}, {5, 10}, WallKind::room}, {{8, -10}, {8, 10}, WallKind::outline}});
  EXPECT_EQ(grid.crossing({0, 0}, {4, 0}), WallKind::none);
  EXPECT_EQ(grid.crossing({4, 0}, {6, 0}), WallKind::room);
  EXPECT_EQ(grid.crossing({4, 0}, {9, 0}), WallKind::outline);
  EXPECT_EQ(grid.crossing({-50, 0}, {-40, 0}), WallKind::none);  // outside the grid
  EXPECT_EQ(grid.crossing({4, 0}, {std::numeric_limits<double>::quiet_NaN(), 0}), WallKind::none);
}

// The grid must answer as testing every wall would, whatever the segments' sizes and the strides'.
TEST(WallGridTest, AgreesWithTestingEveryWall) {
  std::mt19937 random(7);
  std::uniform_real_distribution<double> where(0, 100), step(-3, 3);
  std::vector<WallSegment> walls;
  for (int i = 0; i < 300; ++i) {
    const Eigen::Vector2d a(where(random), where(random));
    const Eigen::Vector2d b = a + Eigen::Vector2d(step(random), step(random)) * (i % 10 == 0 ? 20 : 1);
    walls.push_back({a, b, i % 3 == 0 ? WallKind::outline : WallKind::room});
  }
  const WallGrid grid(walls);
  int crossings = 0;
  for (int k = 0; k < 5000; ++k) {
    const Eigen::Vector2d from(where(random), where(random));
    const Eigen::Vector2d to = from + Eigen::Vector2d(step(random), step(random));
    WallKind brute = WallKind::none;
    for (const auto& w : walls) {
      if (segments_intersect(from, to, w.a, w.b)) brute = std::max(brute, w.kind);
    }
    ASSERT_EQ(grid.crossing(from, to), brute) << "stride " << k;
    crossings += brute != WallKind::none;
  }
  EXPECT_GT(crossings, 500);  // the check met walls often enough to mean something
}

TEST(WallGridTest, LeavesOutWallsThatAreNotOnEarth) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const WallGrid grid({{{0, -1}, {0, 1}, WallKind::outline},
                       {{nan, 0}, {1, 1}, WallKind::outline},
                       {{1e300, 0}, {1, 1}, WallKind::outline}});
  EXPECT_EQ(grid.size(), 1u);
  EXPECT_EQ(grid.crossing({-1, 0}, {1, 0}), WallKind::outline);
  EXPECT_EQ(WallGrid({}).crossing({-1, 0}, {1, 0}), WallKind::none);
}

// A stray vertex far away makes the cells larger, not the grid too large to allocate.
TEST(WallGridTest, AFarVertexGivesLargerCellsNotAHugeGrid) {
  const WallGrid grid({{{0, -1}, {0, 1}, WallKind::outline}, {{1.9e7, 1.9e7}, {1.9e7, 1.9e7 + 1}, WallKind::room}});
  EXPECT_EQ(grid.crossing({-1, 0}, {1, 0}), WallKind::outline);
  EXPECT_EQ(grid.crossing({1.9e7 - 1, 1.9e7 + 0.5}, {1.9e7 + 1, 1.9e7 + 0.5}), WallKind::room);
}

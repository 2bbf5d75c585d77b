#pragma once
// A floor plan's walls, found fast: a uniform grid over the plan's extent in which every cell
// lists the wall segments that pass through it. A mall floor has over a thousand edges and
// every stride of every particle of every user asks whether it crosses one; with the grid a
// stride tests only the few edges of the cells it passes, not all of them.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace pdr {

/// What a wall is to a walker: the building's outline is never crossed; a room's (a shop's)
/// wall is crossed only at a door, which floor plans often leave out.
enum class WallKind : std::uint8_t { none = 0, room = 1, outline = 2 };

struct WallSegment {
  Eigen::Vector2d a{0, 0}, b{0, 0};  // metres, local east/north
  WallKind kind = WallKind::outline;
};

struct WallGridSettings {
  double cell_m = 2.0;  // metres: about a stride, so a stride spans at most a few cells
};
inline constexpr WallGridSettings kDefaultWallGridSettings{};

class WallGrid {
 public:
  /// Walls with a coordinate that is not finite or lies beyond 20,000 km are left out.
  explicit WallGrid(std::vector<WallSegment> walls, const WallGridSettings& settings = kDefaultWallGridSettings);

  /// The strongest kind of wall that the segment from `from` to `to` crosses or touches
  /// (outline over room over none).
  WallKind crossing(const Eigen::Vector2d& from, const Eigen::Vector2d& to) const;

  std::size_t size() const { return walls_.size(); }
  const Eigen::Vector2d& min_corner() const { return min_; }
  const Eigen::Vector2d& max_corner() const { return max_; }

 private:
  int cell_x(double x) const;
  int cell_y(double y) const;

  std::vector<WallSegment> walls_;
  double cell_m_;
  Eigen::Vector2d min_{0, 0}, max_{0, 0};
  int columns_ = 0, rows_ = 0;
  // Cell c's wall indices are cell_walls_[cell_start_[c] .. cell_start_[c + 1]).
  std::vector<std::uint32_t> cell_start_;
  std::vector<std::uint32_t> cell_walls_;
};

/// Whether the closed segments p1-p2 and q1-q2 share a point.
bool segments_intersect(const Eigen::Vector2d& p1, const Eigen::Vector2d& p2, const Eigen::Vector2d& q1,
                        const Eigen::Vector2d& q2);

}  // namespace pdr

#pragma once
// One floor of a building as a walker meets it: the outline that bounds where anyone can be,
// and rooms (shops) inside it, each a closed polygon that a walker enters only through a door.
// Coordinates are metres in a local east/north frame (core/local_frame), so the plan and the
// tracks share one frame.

#include <Eigen/Core>
#include <vector>

#include "core/wall_grid.hpp"

namespace pdr {

/// A closed ring of vertices; the last connects back to the first.
using Ring = std::vector<Eigen::Vector2d>;

/// Whether p is inside an odd number of `rings` (a polygon with holes, or several).
bool inside_rings(const std::vector<Ring>& rings, const Eigen::Vector2d& p);

class FloorPlan {
 public:
  /// `outline`: the floor's boundary rings (several for a multipolygon, holes included);
  /// `rooms`: one polygon (its rings) per room.
  FloorPlan(std::vector<Ring> outline, std::vector<std::vector<Ring>> rooms,
            const WallGridSettings& grid = kDefaultWallGridSettings);

  /// Inside the outline and in no room: a corridor, where walkers are found.
  bool in_corridor(const Eigen::Vector2d& p) const;
  bool inside_outline(const Eigen::Vector2d& p) const { return inside_rings(outline_, p); }

  /// The strongest wall the straight move from `from` to `to` crosses.
  WallKind crossing(const Eigen::Vector2d& from, const Eigen::Vector2d& to) const { return walls_.crossing(from, to); }

  const std::vector<Ring>& outline() const { return outline_; }
  const std::vector<std::vector<Ring>>& rooms() const { return rooms_; }
  const WallGrid& walls() const { return walls_; }

 private:
  std::vector<Ring> outline_;
  std::vector<std::vector<Ring>> rooms_;
  WallGrid walls_;
};

}  // namespace pdr

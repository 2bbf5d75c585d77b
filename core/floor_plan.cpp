#include "core/floor_plan.hpp"

#include <algorithm>

namespace pdr {

namespace {

void add_ring_walls(const Ring& ring, WallKind kind, std::vector<WallSegment>& walls) {
  for (std::size_t i = 0; i < ring.size(); ++i) {
    const auto& a = ring[i];
    const auto& b = ring[(i + 1) % ring.size()];
    if (a != b) walls.push_back({a, b, kind});
  }
}

std::vector<WallSegment> walls_of(const std::vector<Ring>& outline, const std::vector<std::vector<Ring>>& rooms) {
  std::vector<WallSegment> walls;
  for (const auto& ring : outline) add_ring_walls(ring, WallKind::outline, walls);
  for (const auto& room : rooms) {
    for (const auto& ring : room) add_ring_walls(ring, WallKind::room, walls);
  }
  return walls;
}

// Even-odd rule: a ray to +x crosses the ring's edges an odd number of times from inside.
bool inside_ring(const Ring& ring, const Eigen::Vector2d& p) {
  bool inside = false;
  for (std::size_t i = 0, j = ring.size() - 1; i < ring.size(); j = i++) {
    const auto& a = ring[i];
    const auto& b = ring[j];
    if ((a.y() > p.y()) != (b.y() > p.y()) && p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x()) {
      inside = !inside;
    }
  }
  return inside;
}

}  // namespace

bool inside_rings(const std::vector<Ring>& rings, const Eigen::Vector2d& p) {
  bool inside = false;
  for (const auto& ring : rings) {
    if (!ring.empty() && inside_ring(ring, p)) inside = !inside;
  }
  return inside;
}

FloorPlan::FloorPlan(std::vector<Ring> outline, std::vector<std::vector<Ring>> rooms, const WallGridSettings& grid)
    : outline_(std::move(outline)), rooms_(std::move(rooms)), walls_(walls_of(outline_, rooms_), grid) {}

bool FloorPlan::in_corridor(const Eigen::Vector2d& p) const {
  return inside_outline(p) && std::none_of(rooms_.begin(), rooms_.end(),
                                           [&](const std::vector<Ring>& room) { return inside_rings(room, p); });
}

}  // namespace pdr

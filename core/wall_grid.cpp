#include "core/wall_grid.hpp"

#include <algorithm>
#include <cmath>

namespace pdr {

namespace {

// Enough cells for a campus two kilometres across at a stride's resolution; a plan that spans
// more (a stray vertex far away) gets larger cells rather than an allocation it cannot afford.
constexpr double kMaxCells = 1.0e6;
// Metres: a wall further than this from the frame's origin is not on Earth's surface.
constexpr double kMaxCoordinate_m = 2.0e7;

bool usable(const WallSegment& w) {
  return w.a.allFinite() && w.b.allFinite() && w.a.cwiseAbs().maxCoeff() <= kMaxCoordinate_m &&
         w.b.cwiseAbs().maxCoeff() <= kMaxCoordinate_m;
}

double cross(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

int sign(double v) { return (v > 0) - (v < 0); }

// q on segment p1-p2, given that the three are collinear.
bool within_box(const Eigen::Vector2d& p1, const Eigen::Vector2d& p2, const Eigen::Vector2d& q) {
  return q.x() >= std::min(p1.x(), p2.x()) && q.x() <= std::max(p1.x(), p2.x()) && q.y() >= std::min(p1.y(), p2.y()) &&
         q.y() <= std::max(p1.y(), p2.y());
}

// Whether the segment touches the axis-aligned box: the boxes overlap and the box's corners are
// not all on one side of the segment's line.
bool segment_touches_box(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& lo,
                         const Eigen::Vector2d& hi) {
  if (std::max(a.x(), b.x()) < lo.x() || std::min(a.x(), b.x()) > hi.x() || std::max(a.y(), b.y()) < lo.y() ||
      std::min(a.y(), b.y()) > hi.y()) {
    return false;
  }
  const int s0 = sign(cross(a, b, lo));
  const int s1 = sign(cross(a, b, {hi.x(), lo.y()}));
  const int s2 = sign(cross(a, b, hi));
  const int s3 = sign(cross(a, b, {lo.x(), hi.y()}));
  return !((s0 > 0 && s1 > 0 && s2 > 0 && s3 > 0) || (s0 < 0 && s1 < 0 && s2 < 0 && s3 < 0));
}

}  // namespace

bool segments_intersect(const Eigen::Vector2d& p1, const Eigen::Vector2d& p2, const Eigen::Vector2d& q1,
                        const Eigen::Vector2d& q2) {
  const int d1 = sign(cross(q1, q2, p1));
  const int d2 = sign(cross(q1, q2, p2));
  const int d3 = sign(cross(p1, p2, q1));
  const int d4 = sign(cross(p1, p2, q2));
  if (d1 * d2 < 0 && d3 * d4 < 0) return true;
  return (d1 == 0 && within_box(q1, q2, p1)) || (d2 == 0 && within_box(q1, q2, p2)) ||
         (d3 == 0 && within_box(p1, p2, q1)) || (d4 == 0 && within_box(p1, p2, q2));
}

WallGrid::WallGrid(std::vector<WallSegment> walls, const WallGridSettings& settings)
    : walls_(std::move(walls)), cell_m_(settings.cell_m) {
  std::erase_if(walls_, [](const WallSegment& w) { return !usable(w); });
  if (walls_.empty()) return;
  min_ = max_ = walls_.front().a;
  for (const auto& w : walls_) {
    min_ = min_.cwiseMin(w.a).cwiseMin(w.b);
    max_ = max_.cwiseMax(w.a).cwiseMax(w.b);
  }
  const Eigen::Vector2d extent = max_ - min_;
  if (!(cell_m_ > 0)) cell_m_ = kDefaultWallGridSettings.cell_m;
  cell_m_ = std::max(cell_m_, std::sqrt((extent.x() + cell_m_) * (extent.y() + cell_m_) / kMaxCells));
  columns_ = static_cast<int>(extent.x() / cell_m_) + 1;
  rows_ = static_cast<int>(extent.y() / cell_m_) + 1;

  // Two passes, counting then filling, so the lists are one flat array.
  std::vector<std::vector<std::uint32_t>> per_cell(static_cast<std::size_t>(columns_) * rows_);
  for (std::uint32_t i = 0; i < walls_.size(); ++i) {
    const auto& w = walls_[i];
    for (int cy = cell_y(std::min(w.a.y(), w.b.y())); cy <= cell_y(std::max(w.a.y(), w.b.y())); ++cy) {
      for (int cx = cell_x(std::min(w.a.x(), w.b.x())); cx <= cell_x(std::max(w.a.x(), w.b.x())); ++cx) {
        const Eigen::Vector2d lo = min_ + cell_m_ * Eigen::Vector2d(cx, cy);
        if (segment_touches_box(w.a, w.b, lo, lo + Eigen::Vector2d::Constant(cell_m_))) {
          per_cell[static_cast<std::size_t>(cy) * columns_ + cx].push_back(i);
        }
      }
    }
  }
  cell_start_.reserve(per_cell.size() + 1);
  cell_start_.push_back(0);
  for (const auto& cell : per_cell) {
    cell_walls_.insert(cell_walls_.end(), cell.begin(), cell.end());
    cell_start_.push_back(static_cast<std::uint32_t>(cell_walls_.size()));
  }
}

int WallGrid::cell_x(double x) const {
  return std::clamp(static_cast<int>(std::floor((x - min_.x()) / cell_m_)), 0, columns_ - 1);
}

int WallGrid::cell_y(double y) const {
  return std::clamp(static_cast<int>(std::floor((y - min_.y()) / cell_m_)), 0, rows_ - 1);
}

WallKind WallGrid::crossing(const Eigen::Vector2d& from, const Eigen::Vector2d& to) const {
  if (walls_.empty() || !from.allFinite() || !to.allFinite()) return WallKind::none;
  const Eigen::Vector2d lo = from.cwiseMin(to), hi = from.cwiseMax(to);
  if (hi.x() < min_.x() || hi.y() < min_.y() || lo.x() > max_.x() || lo.y() > max_.y()) return WallKind::none;
  WallKind worst = WallKind::none;
  for (int cy = cell_y(lo.y()); cy <= cell_y(hi.y()); ++cy) {
    for (int cx = cell_x(lo.x()); cx <= cell_x(hi.x()); ++cx) {
      const std::size_t c = static_cast<std::size_t>(cy) * columns_ + cx;
      for (std::uint32_t k = cell_start_[c]; k < cell_start_[c + 1]; ++k) {
        const WallSegment& w = walls_[cell_walls_[k]];
        if (w.kind <= worst || !segments_intersect(from, to, w.a, w.b)) continue;
        worst = w.kind;
        if (worst == WallKind::outline) return worst;
      }
    }
  }
  return worst;
}

}  // namespace pdr

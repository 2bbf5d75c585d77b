#include "core/offline/track_alignment.hpp"

#include <algorithm>
#include <cmath>

namespace pdr {

Eigen::Vector2d position_at(const std::vector<TimedPoint>& track, double t_s) {
  if (t_s <= track.front().t_s) return track.front().xy;
  if (t_s >= track.back().t_s) return track.back().xy;
  auto hi = std::upper_bound(track.begin(), track.end(), t_s, [](double t, const TimedPoint& p) { return t < p.t_s; });
  auto lo = hi - 1;
  const double span = hi->t_s - lo->t_s;
  const double frac = span > 0 ? (t_s - lo->t_s) / span : 0.0;
  return lo->xy + frac * (hi->xy - lo->xy);
}

double fit_rotation(const std::vector<Eigen::Vector2d>& from, const std::vector<Eigen::Vector2d>& to) {
  // Orthogonal Procrustes in 2-D: maximise sum(to . R from) -> angle = atan2(sum cross, sum dot).
  double dot = 0, cross = 0;
  const std::size_t n = std::min(from.size(), to.size());
  for (std::size_t i = 0; i < n; ++i) {
    dot += from[i].dot(to[i]);
    cross += from[i].x() * to[i].y() - from[i].y() * to[i].x();
  }
  return (dot == 0 && cross == 0) ? 0.0 : std::atan2(cross, dot);
}

Eigen::Vector2d rotate(const Eigen::Vector2d& v, double angle_rad) {
  const double c = std::cos(angle_rad), s = std::sin(angle_rad);
  return {c * v.x() - s * v.y(), s * v.x() + c * v.y()};
}

TrackComparison compare_at_landmarks(const std::vector<TimedPoint>& track, std::span<const Landmark> landmarks,
                                     double landmark_minus_track_s) {
  TrackComparison out;
  if (landmarks.size() < 2) return out;
  const auto at = [&](const Landmark& l) { return position_at(track, l.t_s - landmark_minus_track_s); };
  const auto where = [](const Landmark& l) { return Eigen::Vector2d(l.east_m, l.north_m); };
  out.estimated_start = at(landmarks.front());
  out.truth_start = where(landmarks.front());
  for (std::size_t k = 1; k < landmarks.size(); ++k) {
    out.estimated.push_back(at(landmarks[k]) - out.estimated_start);
    out.truth.push_back(where(landmarks[k]) - out.truth_start);
    out.distance_m += (where(landmarks[k]) - where(landmarks[k - 1])).norm();
  }
  return out;
}

TrackComparison compare_with_capture(const std::vector<TimedPoint>& track, const std::vector<TimedPoint>& capture) {
  TrackComparison out;
  const double t_start = std::max(track.front().t_s, capture.front().t_s);
  out.estimated_start = position_at(track, t_start);
  out.truth_start = position_at(capture, t_start);
  Eigen::Vector2d previous = out.truth_start;
  for (const auto& p : track) {
    if (p.t_s <= t_start || p.t_s > capture.back().t_s) continue;
    const Eigen::Vector2d t = position_at(capture, p.t_s);
    out.estimated.push_back(p.xy - out.estimated_start);
    out.truth.push_back(t - out.truth_start);
    out.distance_m += (t - previous).norm();
    previous = t;
  }
  return out;
}

std::vector<double> aligned_errors_m(const TrackComparison& c, double angle_rad) {
  std::vector<double> errors;
  errors.reserve(c.estimated.size());
  for (std::size_t i = 0; i < c.estimated.size(); ++i) {
    errors.push_back((rotate(c.estimated[i], angle_rad) - c.truth[i]).norm());
  }
  return errors;
}

}  // namespace pdr

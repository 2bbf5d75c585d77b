#include "clients/pdr/ahrs_baseline.hpp"

#include <algorithm>
#include <cmath>

#include "core/conditioning.hpp"
#include "core/step_detector.hpp"

namespace pdr::cli {

namespace {

// The orientation nearest in time to t_s (the samples are in time order).
const OrientationSample& orientation_at(const std::vector<OrientationSample>& samples, double t_s) {
  auto it = std::lower_bound(samples.begin(), samples.end(), t_s,
                             [](const OrientationSample& s, double t) { return s.t_s < t; });
  if (it == samples.end()) return samples.back();
  if (it != samples.begin() && t_s - std::prev(it)->t_s < it->t_s - t_s) --it;
  return *it;
}

}  // namespace

std::vector<TimedPoint> ahrs_baseline_track(const Recording& recording) {
  const std::vector<ImuFrame> frames = condition_recording(recording);
  std::vector<TimedPoint> track;
  track.push_back({frames.empty() ? 0.0 : frames.front().t_s, {0, 0}});
  if (frames.empty() || recording.orientation.empty()) return track;
  StepDetector detector;
  detector.set_mode(MotionMode{MovementState::Walking, Pose::Holding});
  std::vector<StepEvent> steps;
  for (const auto& f : frames) {
    if (auto s = detector.update(f)) steps.push_back(*s);
  }
  for (const auto& s : detector.finish()) steps.push_back(s);
  Eigen::Vector2d position(0, 0);
  std::size_t first = 0;
  for (const StepEvent& step : steps) {
    double low = INFINITY, high = -INFINITY;
    while (first < frames.size() && frames[first].t_s < step.t_s - step.period_s) ++first;
    for (std::size_t i = first; i < frames.size() && frames[i].t_s <= step.t_s; ++i) {
      const double a = frames[i].acc.norm();
      low = std::min(low, a);
      high = std::max(high, a);
    }
    if (!(high > low)) continue;
    const double length_m = step.steps * kWeinbergK * std::pow(high - low, 0.25);
    const Eigen::Vector3d top =
        orientation_at(recording.orientation, step.t_s).device_to_world * Eigen::Vector3d::UnitY();
    if (std::hypot(top.x(), top.y()) < 1e-6) continue;
    const double heading = std::atan2(top.x(), top.y());
    position += length_m * Eigen::Vector2d(std::sin(heading), std::cos(heading));
    track.push_back({step.t_s, position});
  }
  return track;
}

}  // namespace pdr::cli

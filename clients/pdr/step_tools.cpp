#include "clients/pdr/step_tools.hpp"

#include <algorithm>
#include <cmath>
#include <regex>
#include <utility>

#include "clients/io/dataset_names.hpp"
#include "clients/io/files.hpp"
#include "core/conditioning.hpp"
#include "core/stream_stats.hpp"

namespace pdr::cli {

namespace {

constexpr double kWindow_s = 6;
constexpr double kMocapRate_hz = 60;
constexpr double kMocapMaxGap_s = 0.1;
constexpr double kMinPathSpeed_mps = 0.3;
constexpr double kMinStridePeriod_s = 0.9, kMaxStridePeriod_s = 1.8;
constexpr double kMinAutocorrelation = 0.2;
constexpr double kSegment_s = 10;  // motion-capture segments for the stride fit

// Captured position at t (linear between samples); nullopt in a capture gap.
std::optional<Eigen::Vector3d> mocap_position(const std::vector<MocapPose>& mocap, double t_s) {
  const auto hi =
      std::lower_bound(mocap.begin(), mocap.end(), t_s, [](const MocapPose& p, double t) { return p.t_s < t; });
  if (hi == mocap.begin() || hi == mocap.end()) return std::nullopt;
  const auto lo = hi - 1;
  if (hi->t_s - lo->t_s > kMocapMaxGap_s) return std::nullopt;
  const double w = (t_s - lo->t_s) / (hi->t_s - lo->t_s);
  return lo->position_m * (1 - w) + hi->position_m * w;
}

}  // namespace

Pose recording_pose(const Recording& recording, std::optional<Pose> forced) {
  if (forced) return *forced;
  if (auto tyrex = io::parse_tyrex_name(recording.name); tyrex && tyrex->mode) return tyrex->mode->pose;
  if (auto oxford = io::parse_oxford_name(recording.name); oxford && oxford->pose) return *oxford->pose;
  return Pose::Holding;
}

std::vector<StepEvent> detect_recording_steps(const Recording& recording, Pose pose,
                                              const StepDetectorSettings& settings) {
  const std::vector<ImuFrame> frames = condition_recording(recording);
  StepDetector detector(settings);
  detector.set_mode({MovementState::Walking, pose});
  std::vector<StepEvent> events;
  for (const ImuFrame& f : frames) {
    if (auto e = detector.update(f)) events.push_back(*e);
  }
  for (const StepEvent& e : detector.finish()) events.push_back(e);
  const double rate_hz = stream_stats(recording.accelerometer).rate_hz;
  const double delay_s = rate_hz > 0 ? conditioning_delay_s(kDefaultConditioningSettings, rate_hz) : 0;
  for (StepEvent& e : events) e.t_s -= delay_s;
  return events;
}

int total_steps(const std::vector<StepEvent>& events) {
  int n = 0;
  for (const StepEvent& e : events) n += e.steps;
  return n;
}

MocapStepReference mocap_step_reference(const Recording& recording) {
  MocapStepReference ref;
  const auto& mocap = recording.mocap;
  if (mocap.size() < 2) return ref;
  const int samples = static_cast<int>(kWindow_s * kMocapRate_hz);
  const int min_lag = static_cast<int>(std::lround(kMinStridePeriod_s * kMocapRate_hz));
  const int max_lag = static_cast<int>(std::lround(kMaxStridePeriod_s * kMocapRate_hz));
  for (double t0 = mocap.front().t_s; t0 + kWindow_s <= mocap.back().t_s; t0 += kWindow_s) {
    std::vector<Eigen::Vector3d> p;
    for (int i = 0; i <= samples; ++i) {
      const auto x = mocap_position(mocap, t0 + i / kMocapRate_hz);
      if (!x) break;
      p.push_back(*x);
    }
    if (static_cast<int>(p.size()) <= samples) continue;  // a capture gap
    double path_m = 0;
    for (int i = 6; i <= samples; i += 6) path_m += (p[i] - p[i - 6]).head<2>().norm();
    if (path_m / kWindow_s < kMinPathSpeed_mps) continue;
    std::vector<Eigen::Vector3d> v;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (int i = 1; i <= samples; ++i) v.push_back((p[i] - p[i - 1]) * kMocapRate_hz);
    for (const auto& x : v) mean += x;
    mean /= static_cast<double>(v.size());
    for (auto& x : v) x -= mean;
    auto autocorrelation = [&](int lag) {
      double c = 0;
      for (std::size_t i = lag; i < v.size(); ++i) c += v[i].dot(v[i - lag]);
      return c / static_cast<double>(v.size() - lag);
    };
    const double c0 = autocorrelation(0);
    if (!(c0 > 0)) continue;
    double best = -1;
    int best_lag = 0;
    for (int lag = min_lag; lag <= max_lag; ++lag) {
      const double c = autocorrelation(lag);
      if (c > best && c >= autocorrelation(lag - 1) && c >= autocorrelation(lag + 1)) {
        best = c;
        best_lag = lag;
      }
    }
    if (best_lag == 0 || best / c0 < kMinAutocorrelation) continue;
    ref.steps += 2 * kWindow_s / (best_lag / kMocapRate_hz);
    ref.covered_s += kWindow_s;
    ref.windows_s.emplace_back(t0, t0 + kWindow_s);
  }
  return ref;
}

int steps_in_windows(const std::vector<StepEvent>& events, const MocapStepReference& reference) {
  int n = 0;
  for (const StepEvent& e : events) {
    for (const auto& [start, end] : reference.windows_s) {
      if (e.t_s >= start && e.t_s < end) n += e.steps;
    }
  }
  return n;
}

std::vector<WalkSegment> truth_segments(const Recording& recording, const std::vector<StepEvent>& events) {
  std::vector<WalkSegment> segments;
  if (!recording.mocap.empty()) {
    WalkSegment current;
    double start_s = 0;
    for (const StepEvent& e : events) {
      const auto a = mocap_position(recording.mocap, e.t_s - e.period_s);
      const auto b = mocap_position(recording.mocap, e.t_s);
      if (!a || !b) continue;
      if (current.events.empty()) start_s = e.t_s;
      current.events.push_back(e);
      current.distance_m += (*b - *a).head<2>().norm();
      if (e.t_s - start_s >= kSegment_s) segments.push_back(std::exchange(current, {}));
    }
    if (!current.events.empty()) segments.push_back(current);
    return segments;
  }
  const auto& marks = recording.landmarks;
  for (std::size_t i = 1; i < marks.size(); ++i) {
    WalkSegment s;
    s.distance_m = std::hypot(marks[i].east_m - marks[i - 1].east_m, marks[i].north_m - marks[i - 1].north_m);
    for (const StepEvent& e : events) {
      const double t = e.t_s + recording.common_minus_sensor_s;
      if (t > marks[i - 1].t_s && t <= marks[i].t_s) s.events.push_back(e);
    }
    if (!s.events.empty()) segments.push_back(s);
  }
  return segments;
}

std::optional<Pose> pose_option(const Args& args) {
  const auto name = args.option("pose");
  if (!name) return std::nullopt;
  const auto pose = parse_pose(*name);
  if (!pose) throw UsageError("--pose must be Holding, Calling, Swinging or Pocket, not '" + *name + "'");
  return pose;
}

StrideModel stride_model_option(const Args& args) {
  StrideModel model;
  if (const auto file = args.option("stride-params")) {
    nlohmann::json json;
    try {
      json = nlohmann::json::parse(io::read_file(*file));
    } catch (const nlohmann::json::exception& e) {
      throw std::runtime_error(*file + ": not JSON: " + e.what());
    }
    model.apply_json(json);
  }
  return model;
}

std::string recording_user(const Recording& recording) {
  if (auto tyrex = io::parse_tyrex_name(recording.name)) return tyrex->user;
  if (auto oxford = io::parse_oxford_name(recording.name)) return oxford->user;
  // IPIN logs name the trial, repeated by the same walker: the trial stands for the user.
  static const std::regex trial("(Trial[0-9]+)");
  std::smatch m;
  if (std::regex_search(recording.name, m, trial)) return m[1];
  return "";
}

}  // namespace pdr::cli

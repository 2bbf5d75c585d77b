#include "clients/pdr/mode_dataset.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <stdexcept>

#include "clients/io/dataset_names.hpp"
#include "clients/io/datasets.hpp"
#include "clients/io/files.hpp"
#include "clients/io/load_recording.hpp"
#include "core/angle.hpp"
#include "core/conditioning.hpp"

namespace pdr::cli {

namespace {

namespace fs = std::filesystem;
using protocol::ModeLabelSpan;

const std::size_t kAccNormLogVar = *mode_feature_index("acc_norm_log_var");

const ModeLabelSpan* span_covering(const std::vector<ModeLabelSpan>& spans, double start_s, double end_s) {
  for (const auto& s : spans) {
    if (s.start_s <= start_s && end_s <= s.end_s) return &s;
  }
  return nullptr;
}

std::vector<fs::path> sorted_folders(const fs::path& dir) {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(dir)) out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

std::optional<MotionMode> tyrex_mode(const std::string& folder) {
  const auto name = io::parse_tyrex_name(folder);
  return name ? name->mode : std::nullopt;
}

// Slope of pressure (hPa/s) by least squares over samples within half_span_s of t_s
// (sensor clock); nullopt with fewer than 5 samples there.
std::optional<double> pressure_slope(const std::vector<ScalarSample>& pressure, double t_s, double half_span_s) {
  double n = 0, st = 0, sp = 0, stt = 0, stp = 0;
  const auto first = std::lower_bound(pressure.begin(), pressure.end(), t_s - half_span_s,
                                      [](const ScalarSample& s, double t) { return s.t_s < t; });
  for (auto it = first; it != pressure.end() && it->t_s <= t_s + half_span_s; ++it) {
    const double dt = it->t_s - t_s;
    n += 1;
    st += dt;
    sp += it->value;
    stt += dt * dt;
    stp += dt * it->value;
  }
  const double denom = n * stt - st * st;
  if (n < 5 || denom <= 0) return std::nullopt;
  return (n * stp - st * sp) / denom;
}

// Walking/Holding between the first and last POSI, split into stairs wherever the pressure
// slope says so (one label per second of the sensor clock, merged into spans).
std::vector<ModeLabelSpan> ipin_labels(const Recording& r) {
  if (r.landmarks.size() < 2) return {};
  const double begin = r.landmarks.front().t_s, end = r.landmarks.back().t_s;
  std::vector<ModeLabelSpan> spans;
  constexpr double kStepS = 1.0;
  for (double t = begin; t + kStepS <= end; t += kStepS) {
    MovementState state = MovementState::Walking;
    const auto slope = pressure_slope(r.pressure, t + kStepS / 2 - r.common_minus_sensor_s, kStairsSlopeSpanS / 2);
    if (slope && *slope > kStairsMinSlopeHpaPerS) state = MovementState::Downstairs;  // pressure rises going down
    if (slope && *slope < -kStairsMinSlopeHpaPerS) state = MovementState::Upstairs;
    if (!spans.empty() && spans.back().state == state && spans.back().end_s == t) {
      spans.back().end_s = t + kStepS;
    } else {
      spans.push_back({t, t + kStepS, state, Pose::Holding});
    }
  }
  return spans;
}

std::vector<ModeLabelSpan> whole_recording(const Recording& r, MovementState state, std::optional<Pose> pose) {
  if (r.accelerometer.empty()) return {};
  return {{r.accelerometer.front().t_s + r.common_minus_sensor_s, r.accelerometer.back().t_s + r.common_minus_sensor_s,
           state, pose}};
}

std::string subject_of(const Recording& r, const std::string& folder) {
  if (r.format == "tyrex-attitude") {
    if (const auto name = io::parse_tyrex_name(folder)) return name->user;
  }
  if (r.format == "oxford-steps") {
    if (const auto name = io::parse_oxford_name(folder)) return name->user;
  }
  return folder;  // IPIN walkers are not named: each log is its own group
}

}  // namespace

std::vector<Eigen::Matrix3d> pose_rotations(Pose pose) {
  auto about = [](double angle, const Eigen::Vector3d& axis) {
    return Eigen::AngleAxisd(angle, axis).toRotationMatrix();
  };
  const Eigen::Vector3d x = Eigen::Vector3d::UnitX(), y = Eigen::Vector3d::UnitY(), z = Eigen::Vector3d::UnitZ();
  switch (pose) {
    case Pose::Holding:  // screen up, tilted towards the face more or less
      return {about(deg_to_rad(-15), x), about(deg_to_rad(15), x), about(deg_to_rad(30), x), about(deg_to_rad(-15), y),
              about(deg_to_rad(15), y)};
    case Pose::Calling:  // the other ear, and the phone more or less upright
      return {about(deg_to_rad(180), y), about(deg_to_rad(-20), z), about(deg_to_rad(20), z)};
    case Pose::Pocket:  // upside down, screen towards or away from the leg
      return {about(deg_to_rad(180), x), about(deg_to_rad(180), y), about(deg_to_rad(180), z)};
    case Pose::Swinging:
      // The hanging hand holds the phone flat against the palm, face parallel to the thigh:
      // the screen normal (z) stays across the body, and the phone's top may point down the arm,
      // forwards, backwards (tyrex has both x and y down) or up, screen in or out. Turning z
      // down would make it a phone lying flat, which is Holding's signature.
      return {about(deg_to_rad(90), z), about(deg_to_rad(180), z), about(deg_to_rad(270), z), about(deg_to_rad(180), x),
              about(deg_to_rad(180), y)};
  }
  return {};
}

std::vector<LabelledWindow> labelled_windows(const Recording& recording, const std::vector<ModeLabelSpan>& spans,
                                             const std::string& subject, bool detect_still, bool augment) {
  std::vector<LabelledWindow> out;
  if (spans.empty()) return out;
  const auto frames = condition_recording(recording);
  const double period = 1.0 / kModeSampleRateHz;
  std::size_t run_start = 0;
  for (std::size_t i = 1; i <= frames.size(); ++i) {
    const bool run_ends = i == frames.size() || frames[i].t_s - frames[i - 1].t_s > 1.5 * period;
    if (!run_ends) continue;
    for (std::size_t w = run_start; w + kModeWindowFrames <= i; w += kModeWindowHopFrames) {
      const std::span<const ImuFrame> window(frames.data() + w, kModeWindowFrames);
      const double start = window.front().t_s + recording.common_minus_sensor_s;
      const double end = window.back().t_s + recording.common_minus_sensor_s;
      const ModeLabelSpan* span = span_covering(spans, start, end);
      if (!span) continue;
      LabelledWindow lw;
      lw.features = compute_mode_features(window);
      if (!mode_features_finite(lw.features)) continue;
      lw.has_gyro = std::all_of(window.begin(), window.end(), [](const ImuFrame& f) { return f.has_gyro; });
      lw.state = span->state;
      lw.pose = span->pose;
      if (detect_still && (span->state == MovementState::Walking || span->state == MovementState::Running)) {
        const double acc_std = std::sqrt(std::pow(10.0, lw.features[kAccNormLogVar]));
        if (acc_std < kStillMaxAccStdMps2) {
          lw.state = MovementState::Still;
        } else if (acc_std < kMovingMinAccStdMps2) {
          continue;
        }
      }
      lw.subject = subject;
      lw.source = recording.format + "/" + recording.name;
      lw.t_s = end;
      out.push_back(lw);
      if (!augment || !lw.pose) continue;
      for (const Eigen::Matrix3d& rotation : pose_rotations(*lw.pose)) {
        std::vector<ImuFrame> turned(window.begin(), window.end());
        for (auto& f : turned) {
          f.acc = rotation * f.acc;
          f.gyro = rotation * f.gyro;
        }
        LabelledWindow copy = lw;
        copy.features = compute_mode_features(turned);
        copy.augmented = true;
        out.push_back(std::move(copy));
      }
    }
    run_start = i;
  }
  return out;
}

std::vector<LabelledWindow> labelled_windows_from_files(const fs::path& recording_path, const fs::path& labels_path,
                                                        const std::string& subject) {
  const Recording recording = io::load_recording(recording_path);
  const auto spans = protocol::parse_mode_labels(io::read_file(labels_path), labels_path.string());
  // A user's own labels say exactly what was done: no Still relabelling.
  return labelled_windows(recording, spans, subject, false, true);
}

fs::path default_mode_model_path() { return io::source_dir() / "deploy" / "models" / "modes-default.json"; }

ModeModel load_mode_model(const fs::path& path) {
  const std::string text = io::read_file(path);
  try {
    return parse_mode_model(text);
  } catch (const ModeModelError& e) {
    throw ModeModelError(path.string() + ": " + e.what());
  }
}

std::vector<ModeLabelSpan> shared_dataset_labels(const Recording& r, const std::string& folder) {
  if (r.format == "tyrex-attitude") {
    const auto mode = tyrex_mode(folder);
    if (!mode) return {};
    return whole_recording(r, mode->state, mode->pose);
  }
  if (r.format == "oxford-steps") {
    const auto name = io::parse_oxford_name(folder);
    return whole_recording(r, MovementState::Walking, name ? name->pose : std::nullopt);
  }
  if (r.format == "ipin-logfile") return ipin_labels(r);
  return {};
}

std::vector<LabelledWindow> shared_dataset_windows(const fs::path& datasets_dir, const SharedDatasets& which) {
  std::vector<LabelledWindow> out;
  auto add = [&](const fs::path& path) {
    const std::string name = path.filename().string();
    const Recording r = io::load_recording(path);
    const auto spans = shared_dataset_labels(r, name);
    auto windows = labelled_windows(r, spans, subject_of(r, name), true, which.augment);
    out.insert(out.end(), std::make_move_iterator(windows.begin()), std::make_move_iterator(windows.end()));
  };
  if (which.tyrex) {
    for (const auto& p : sorted_folders(datasets_dir / "tyrex-attitude")) {
      if (fs::is_directory(p) && tyrex_mode(p.filename().string())) add(p);
    }
  }
  if (which.oxford) {
    for (const auto& p : sorted_folders(datasets_dir / "oxford-steps")) {
      if (fs::is_directory(p)) add(p);
    }
  }
  if (which.ipin) {
    for (const auto& p : sorted_folders(datasets_dir / "ipin2023-track3")) {
      if (p.extension() == ".txt") add(p);
    }
  }
  return out;
}

}  // namespace pdr::cli

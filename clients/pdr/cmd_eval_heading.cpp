// pdr eval heading: every heading method against the motion capture of tyrex-attitude.
//
// Per recording: condition the streams, calibrate the magnetometer, segment strides with the
// step detector (mode forced from the folder name) and run HeadingEstimator once per stride.
// Truth: the direction of the motion-captured phone's horizontal displacement over the same
// stride (shifted by the conditioning delay). One constant rotation per recording links the
// capture room to magnetic north, the same for every method: the circular mean of the
// calibrated field's horizontal direction seen in the room frame through the captured phone
// orientation (samples more than 30 degrees off the first mean left out). The metric
// instead fits that rotation in hindsight per recording and method (see evaluate_recording).
//
// The "captured" column is no method but the floor under the offset method: one fixed device
// direction, chosen in hindsight per recording (the mean of the true walking direction in device
// axes), headed with the captured orientation instead of the magnetometer and the accelerometer.
// What it misses is the walker's own: the phone does not point where the walker goes (a turn, a
// glance at the screen, an arm swing that is not symmetric). It has no lever arm: a phone held in
// front moves towards the turn from where it points, which the pipeline adds (core/lever_arm) and
// which can take it under this floor on the Texting walks.
//
// The "pipeline" method is not composed here: it is the heading of every position the real
// streaming Pipeline (what pdrd and `pdr eval track` run) emits for the recording, with the same
// forced mode and magnetometer calibration, scored at the same step events. Its truth is the
// same definition over its own stride (see pipeline_truth_window): the pipeline heads each
// position over the frames since the previous one, not over this eval's hindsight-length stride.
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <limits>
#include <map>
#include <sstream>

#include "clients/io/dataset_names.hpp"
#include "clients/io/datasets.hpp"
#include "clients/io/files.hpp"
#include "clients/io/load_recording.hpp"
#include "clients/io/svg_plot.hpp"
#include "clients/pdr/args.hpp"
#include "clients/pdr/commands.hpp"
#include "clients/pdr/eval_heading.hpp"
#include "clients/pdr/pipeline_positions.hpp"
#include "core/angle.hpp"
#include "core/conditioning.hpp"
#include "core/error_stats.hpp"
#include "core/gyro_hard_iron.hpp"
#include "core/magnetometer_calibration.hpp"
#include "core/step_detector.hpp"
#include "protocol/magnetometer_calibration_json.hpp"

namespace pdr::cli {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

enum Method { kOffset, kPca, kPcaGa, kSwingAxis, kRobust, kPipeline, kCaptured, kMethods };
constexpr const char* kMethodNames[kMethods] = {"offset", "PCA",      "PCA-GA",  "swing axis",
                                                "robust", "pipeline", "captured"};

constexpr double kMocapMaxGap_s = 0.05;  // a stride end needs capture this close
// A pipeline position belongs to a step event this close: both come from the same conditioner
// and step detector, so their times are equal up to rounding.
constexpr double kSameEvent_s = 1e-6;
constexpr double kMinStrideDisplacement_m = 0.3;  // shorter: standing, no direction
// Strides whose true heading turns faster than this are "turning" in the turn-rate split: a
// heading that lags the walk by a fraction of a stride shows up there first.
constexpr double kTurningRate_rad_s = 0.5;  // about 30 degrees per second

struct StrideResult {
  // Estimate minus truth, NaN where the method had none: against the recording's hindsight
  // rotation for that method (the metric) and against the field-derived one.
  double error_rad[kMethods];
  double field_north_error_rad[kMethods];
  bool disturbed_flag = false;
  bool ambiguity_ok = false;  // PCA-GA's forward (up x right) within 90 degrees of the truth
  double uncertainty_rad = 0;
  // The stride's up against the captured phone's (both averaged in device axes): from the plain
  // mean acceleration (eq. 5) and from the gyro-stabilised mean.
  double tilt_error_rad = 0;
  double gyro_stabilised_tilt_error_rad = 0;
  double turn_rate_rad_s = 0;  // |change of the true heading| since the previous stride per second
  // For the captured floor: the captured device-to-room rotation averaged over the stride (zero
  // where the capture has none) and the true walking direction, room frame.
  Eigen::Matrix3d captured_device_to_room = Eigen::Matrix3d::Zero();
  Eigen::Vector3d true_direction_room = Eigen::Vector3d::Zero();
};

// The captured floor's error per stride (see the file comment), room frame; NaN where the
// capture missed the stride.
void add_captured_floor(std::vector<StrideResult>& strides) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const auto& s : strides) sum += s.captured_device_to_room.transpose() * s.true_direction_room;
  if (!(sum.norm() > 0)) return;
  const Eigen::Vector3d forward_device = sum.normalized();
  for (auto& s : strides) {
    const Eigen::Vector3d v = s.captured_device_to_room * forward_device;
    if (std::hypot(v.x(), v.y()) < 1e-6) continue;
    s.field_north_error_rad[kCaptured] =
        wrap_angle(std::atan2(v.x(), v.y()) - std::atan2(s.true_direction_room.x(), s.true_direction_room.y()));
  }
}

// Magnetometer calibration per recording: the walking recordings turn the phone about the
// vertical only, too little for a fit of their own (most are rejected or settle on a 25-42
// microtesla "field" in a room where every calibration session finds 47), so the candidates are
// the dataset's own calibration sessions (calib_mag_*: the phone rotated in all directions)
// and the recording's own fit when it passes the gates. The hard iron moves by up to 20
// microtesla between sessions, so each recording takes the candidate that makes its own field
// strength the most constant: no ground truth involved.
std::vector<MagCalibration> session_calibrations(const fs::path& dataset_dir) {
  std::vector<MagCalibration> out;
  for (const auto& entry : fs::directory_iterator(dataset_dir)) {
    if (!entry.is_directory() || !entry.path().filename().string().starts_with("calib_mag_")) continue;
    const Recording r = io::load_recording(entry.path());
    std::vector<Eigen::Vector3d> raw;
    for (const auto& m : r.magnetometer) raw.push_back(m.value);
    if (const MagCalibration c = fit_mag_calibration(raw); c.model != MagModel::None) out.push_back(c);
  }
  return out;
}

MagCalibration choose_calibration(const Recording& recording, std::vector<MagCalibration> candidates) {
  std::vector<Eigen::Vector3d> raw;
  for (const auto& m : recording.magnetometer) raw.push_back(m.value);
  if (const MagCalibration own = fit_mag_calibration(raw); own.model != MagModel::None) candidates.push_back(own);
  MagCalibration best;
  double best_cv = std::numeric_limits<double>::infinity();
  std::vector<Eigen::Vector3d> calibrated(raw.size());
  for (const auto& c : candidates) {
    std::transform(raw.begin(), raw.end(), calibrated.begin(), [&](const Eigen::Vector3d& m) { return apply(c, m); });
    if (const double cv = magnitude_cv(calibrated); cv < best_cv) {
      best_cv = cv;
      best = c;
    }
  }
  return best;
}

// The capture at t: linear position, nearest rotation; nullopt in a capture gap.
std::optional<MocapPose> mocap_at(const std::vector<MocapPose>& mocap, double t_s) {
  const auto hi =
      std::lower_bound(mocap.begin(), mocap.end(), t_s, [](const MocapPose& p, double t) { return p.t_s < t; });
  if (hi == mocap.begin() || hi == mocap.end()) return std::nullopt;
  const auto lo = hi - 1;
  if (t_s - lo->t_s > kMocapMaxGap_s || hi->t_s - t_s > kMocapMaxGap_s) return std::nullopt;
  const double w = (t_s - lo->t_s) / (hi->t_s - lo->t_s);
  MocapPose p = w < 0.5 ? *lo : *hi;
  p.t_s = t_s;
  p.position_m = lo->position_m + w * (hi->position_m - lo->position_m);
  return p;
}

// The exported rotation maps room axes to device axes: its third column is up in device axes.
Eigen::Vector3d true_up_device(const MocapPose& p) { return p.rotation.col(2); }

std::span<const ImuFrame> frames_between(const std::vector<ImuFrame>& frames, double t0_s, double t1_s) {
  const auto first =
      std::lower_bound(frames.begin(), frames.end(), t0_s, [](const ImuFrame& f, double t) { return f.t_s < t; });
  const auto last = std::upper_bound(first, frames.end(), t1_s, [](double t, const ImuFrame& f) { return t < f.t_s; });
  return {first, last};
}

// Heading of magnetic north in the room frame (clockwise from room +y).
double fit_room_north(const std::vector<ImuFrame>& frames, const std::vector<MocapPose>& mocap) {
  std::vector<double> azimuths;
  for (const auto& f : frames) {
    if (!f.has_mag) continue;
    const auto p = mocap_at(mocap, f.t_s);
    if (!p) continue;
    const Eigen::Vector3d m_room = p->rotation.transpose() * f.mag;
    azimuths.push_back(std::atan2(m_room.x(), m_room.y()));
  }
  const auto circular_mean = [&](double centre, double window) {
    CircularMean mean;
    for (double a : azimuths) {
      if (std::abs(wrap_angle(a - centre)) <= window) mean.add(a);
    }
    return mean.value();
  };
  const double first = circular_mean(0, 4);  // every sample
  return circular_mean(first, deg_to_rad(30));
}

// Stride segmentation: the step detector's events mark the strides' ends; one stride lasts the
// lag, between 1.5 and 2.5 median step intervals, that maximises the autocorrelation of the
// 3-axis angular rate (arm and thigh swing and trunk sway repeat once per stride). An event of
// two steps (Swinging and Pocket, where one |acc| peak is a stride) counts its interval per
// step: counted per event, the lag spanned two strides there (2.1-3.4 s on tyrex-attitude).
double stride_period_s(const std::vector<ImuFrame>& frames, const std::vector<StepEvent>& events) {
  std::vector<double> intervals;
  for (std::size_t i = 1; i < events.size(); ++i) {
    if (const double d = events[i].t_s - events[i - 1].t_s; d < 2) intervals.push_back(d / events[i].steps);
  }
  const double median = intervals.empty() ? 0.6 : percentile(intervals, 50);
  if (frames.size() < 2) return 2 * median;
  const double dt = frames[1].t_s - frames[0].t_s;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& f : frames) mean += f.gyro;
  mean /= static_cast<double>(frames.size());
  double best = -std::numeric_limits<double>::infinity(), best_lag_s = 2 * median;
  for (auto lag = static_cast<std::size_t>(1.5 * median / dt); lag * dt <= 2.5 * median; ++lag) {
    double sum = 0;
    for (std::size_t i = 0; i + lag < frames.size(); ++i)
      sum += (frames[i].gyro - mean).dot(frames[i + lag].gyro - mean);
    if (sum > best) {
      best = sum;
      best_lag_s = static_cast<double>(lag) * dt;
    }
  }
  return best_lag_s;
}

// The captured phone's horizontal displacement between two conditioned-frame times (shifted
// back by the conditioning delay); nullopt in a capture gap or when it moved too little to have
// a direction.
std::optional<Eigen::Vector3d> true_displacement(const std::vector<MocapPose>& mocap, double t0_s, double t1_s,
                                                 double delay_s) {
  const auto start = mocap_at(mocap, t0_s - delay_s);
  const auto end = mocap_at(mocap, t1_s - delay_s);
  if (!start || !end) return std::nullopt;
  const Eigen::Vector3d d = end->position_m - start->position_m;
  if (std::hypot(d.x(), d.y()) < kMinStrideDisplacement_m) return std::nullopt;
  return d;
}

// The index of the pipeline position emitted at t_s; nullopt when it emitted none there.
std::optional<std::size_t> position_index_at(const std::vector<PositionEvent>& positions, double t_s) {
  const auto p = std::lower_bound(positions.begin(), positions.end(), t_s - kSameEvent_s,
                                  [](const PositionEvent& e, double t) { return e.t_s < t; });
  if (p == positions.end() || p->t_s > t_s + kSameEvent_s) return std::nullopt;
  return static_cast<std::size_t>(p - positions.begin());
}

// Median seconds per step between the pipeline's positions (a position is one step or a stride
// of two); pauses of 2 s or more left out. 0.6 s when there is no interval.
double median_step_interval_s(const std::vector<PositionEvent>& positions) {
  std::vector<double> intervals;
  for (std::size_t i = 1; i < positions.size(); ++i) {
    if (const double d = positions[i].t_s - positions[i - 1].t_s; d < 2) intervals.push_back(d / positions[i].steps);
  }
  return intervals.empty() ? 0.6 : percentile(intervals, 50);
}

// The truth window of a pipeline position: the pipeline heads it over the frames since the
// previous position (Pipeline::on_step; one step period back after a pause), so its walking
// direction is the displacement over one stride (two steps: the phone sways within a stride)
// centred on the middle of those frames.
std::pair<double, double> pipeline_truth_window(const std::vector<PositionEvent>& positions, std::size_t i,
                                                double step_interval_s) {
  const PositionEvent& p = positions[i];
  const double fallback_t0 = p.t_s - p.steps * step_interval_s;
  const double t0 = i == 0 ? fallback_t0 : std::max(positions[i - 1].t_s, fallback_t0);
  const double middle = (t0 + p.t_s) / 2;
  return {middle - step_interval_s, middle + step_interval_s};
}

struct RecordingResult {
  std::string name;
  io::TyrexName tyrex;
  std::vector<StrideResult> strides;
  std::size_t step_events = 0;
  std::size_t pipeline_positions = 0;
  std::size_t pipeline_positions_at_events = 0;  // the others cannot be scored against a stride
  double pipeline_step_interval_s = 0;
  double stride_period_s = 0;
  double room_north_rad = 0;
  double fitted_rotation_rad[kMethods] = {};  // per method: hindsight minus field-derived north
  MagCalibration calibration;
};

RecordingResult evaluate_recording(const fs::path& dir, const io::TyrexName& tyrex,
                                   const HeadingEstimatorSettings& base_settings,
                                   const std::vector<MagCalibration>& sessions, bool phone_calibration) {
  const Recording recording = io::load_recording(dir);
  RecordingResult r;
  r.name = dir.filename().string();
  r.tyrex = tyrex;
  const Pose pose = tyrex.mode ? tyrex.mode->pose : Pose::Holding;  // AR: held in front

  std::vector<ImuFrame> frames = condition_recording(recording);
  nlohmann::json pipeline_calibration;
  if (phone_calibration) {
    r.calibration = choose_calibration(recording, sessions);
    for (auto& f : frames) f.mag = apply(r.calibration, f.mag);
    pipeline_calibration["magnetometer"] = r.calibration;
  } else {
    GyroHardIron gyro_iron;
    for (auto& f : frames) {
      gyro_iron.update(f);
      if (gyro_iron.converged()) f.mag = gyro_iron.apply(f.mag);
    }
    r.calibration.offset_ut = gyro_iron.state().offset_ut;  // for the report; model None
  }

  HeadingEstimatorSettings settings = base_settings;
  r.room_north_rad = fit_room_north(frames, recording.mocap);

  PipelineSettings pipeline_settings;
  pipeline_settings.forced_mode = MotionMode{MovementState::Walking, pose};
  pipeline_settings.heading.check_compass = base_settings.check_compass;
  const std::vector<PositionEvent> positions = pipeline_positions(recording, pipeline_settings, pipeline_calibration);
  r.pipeline_positions = positions.size();
  r.pipeline_step_interval_s = median_step_interval_s(positions);

  StepDetector detector;
  detector.set_mode(MotionMode{MovementState::Walking, pose});
  std::vector<StepEvent> events;
  for (const auto& f : frames) {
    if (auto e = detector.update(f)) events.push_back(*e);
  }
  for (const auto& e : detector.finish()) events.push_back(e);
  r.step_events = events.size();
  r.stride_period_s = stride_period_s(frames, events);

  const double delay_s = conditioning_delay_s(kDefaultConditioningSettings, 200);
  HeadingEstimator estimator(settings);
  double previous_truth = std::numeric_limits<double>::quiet_NaN(), previous_t_s = 0;
  for (const StepEvent& e : events) {
    const auto position = position_index_at(positions, e.t_s);
    r.pipeline_positions_at_events += position.has_value();
    const auto stride = frames_between(frames, e.t_s - r.stride_period_s, e.t_s);
    if (stride.empty()) continue;
    const HeadingEstimate h = estimator.update(stride, pose);

    const auto displacement = true_displacement(recording.mocap, stride.front().t_s, stride.back().t_s, delay_s);
    if (!displacement) continue;
    const Eigen::Vector3d d = *displacement;
    const double truth = wrap_angle(std::atan2(d.x(), d.y()) - r.room_north_rad);

    StrideResult s;
    if (std::isfinite(previous_truth) && e.t_s > previous_t_s) {
      s.turn_rate_rad_s = std::abs(wrap_angle(truth - previous_truth)) / (e.t_s - previous_t_s);
    }
    previous_truth = truth;
    previous_t_s = e.t_s;
    // The composed methods against this stride's truth; the pipeline against its own stride's (below).
    const double estimates[kPipeline] = {h.offset_rad, h.pca_rad, h.pca_ga_rad, h.swing_axis_rad, h.heading_rad};
    for (int m = 0; m < kPipeline; ++m) s.field_north_error_rad[m] = wrap_angle(estimates[m] - truth);
    s.field_north_error_rad[kPipeline] = std::numeric_limits<double>::quiet_NaN();
    s.field_north_error_rad[kCaptured] = std::numeric_limits<double>::quiet_NaN();
    if (position) {
      const auto [t0_s, t1_s] = pipeline_truth_window(positions, *position, r.pipeline_step_interval_s);
      const double heading_rad = deg_to_rad(positions[*position].heading_deg);
      if (const auto pd = true_displacement(recording.mocap, t0_s, t1_s, delay_s)) {
        const double pipeline_truth = wrap_angle(std::atan2(pd->x(), pd->y()) - r.room_north_rad);
        s.field_north_error_rad[kPipeline] = wrap_angle(heading_rad - pipeline_truth);
      }
    }
    s.disturbed_flag = h.magnetically_disturbed;
    const auto middle = mocap_at(recording.mocap, (stride.front().t_s + stride.back().t_s) / 2 - delay_s);
    if (h.pca_ga && middle) {
      // In device axes, against the capture: independent of the magnetometer and of any fit.
      const Eigen::Vector3d forward = true_up_device(*middle).cross(h.pca_ga->right);
      s.ambiguity_ok = forward.dot(middle->rotation * d) > 0;
    }
    s.uncertainty_rad = h.uncertainty_rad;
    Eigen::Vector3d true_up = Eigen::Vector3d::Zero();
    int captured = 0;
    for (const auto& f : stride) {
      if (const auto p = mocap_at(recording.mocap, f.t_s - delay_s)) {
        true_up += true_up_device(*p);
        s.captured_device_to_room += p->rotation.transpose();
        ++captured;
      }
    }
    if (captured > 0) s.captured_device_to_room /= captured;
    s.true_direction_room = Eigen::Vector3d(d.x(), d.y(), 0).normalized();
    const auto tilt_error_rad = [&](const std::optional<Eigen::Vector3d>& up) {
      return up && true_up.norm() > 0 ? std::acos(std::clamp(up->dot(true_up.normalized()), -1.0, 1.0))
                                      : std::numeric_limits<double>::quiet_NaN();
    };
    s.tilt_error_rad = tilt_error_rad(up_from_mean_acc(stride));
    s.gyro_stabilised_tilt_error_rad = tilt_error_rad(up_from_gyro_stabilised_mean(stride));
    r.strides.push_back(s);
  }
  add_captured_floor(r.strides);
  for (int m = 0; m < kMethods; ++m) {
    std::vector<double> errors;
    for (const auto& s : r.strides) {
      if (std::isfinite(s.field_north_error_rad[m])) errors.push_back(s.field_north_error_rad[m]);
    }
    r.fitted_rotation_rad[m] = circular_median(errors);
    for (auto& s : r.strides) s.error_rad[m] = wrap_angle(s.field_north_error_rad[m] - r.fitted_rotation_rad[m]);
  }
  return r;
}

using MethodErrors = double[kMethods];

json method_stats_json(const std::vector<const StrideResult*>& strides, MethodErrors StrideResult::*errors) {
  json out = json::object();
  for (int m = 0; m < kMethods; ++m) {
    std::vector<double> errors_deg;
    for (const auto* s : strides) {
      if (const double e = (s->*errors)[m]; std::isfinite(e)) errors_deg.push_back(rad_to_deg(e));
    }
    const ErrorStats st = error_stats(errors_deg);
    out[kMethodNames[m]] = {
        {"n", st.count}, {"p50_deg", st.p50}, {"p75_deg", st.p75}, {"p95_deg", st.p95}, {"mean_deg", st.mean}};
  }
  return out;
}

json stats_json(const std::vector<const StrideResult*>& strides) {
  json out = json::object();
  out["strides"] = strides.size();
  out["methods"] = method_stats_json(strides, &StrideResult::error_rad);
  out["methods_field_north"] = method_stats_json(strides, &StrideResult::field_north_error_rad);
  std::size_t ok = 0, flagged = 0, pca_ga = 0;
  std::vector<double> tilt_deg, gyro_stabilised_tilt_deg, sigma_deg;
  for (const auto* s : strides) {
    if (std::isfinite(s->error_rad[kPcaGa])) {
      ++pca_ga;
      ok += s->ambiguity_ok;
    }
    flagged += s->disturbed_flag;
    if (std::isfinite(s->tilt_error_rad)) tilt_deg.push_back(rad_to_deg(s->tilt_error_rad));
    if (std::isfinite(s->gyro_stabilised_tilt_error_rad)) {
      gyro_stabilised_tilt_deg.push_back(rad_to_deg(s->gyro_stabilised_tilt_error_rad));
    }
    if (std::isfinite(s->uncertainty_rad)) sigma_deg.push_back(rad_to_deg(s->uncertainty_rad));
  }
  out["ambiguity_correct"] = pca_ga ? static_cast<double>(ok) / static_cast<double>(pca_ga) : 0.0;
  out["disturbed_fraction"] =
      strides.empty() ? 0.0 : static_cast<double>(flagged) / static_cast<double>(strides.size());
  out["gravity_tilt_error_p50_deg"] = percentile(tilt_deg, 50);
  out["gyro_stabilised_tilt_error_p50_deg"] = percentile(gyro_stabilised_tilt_deg, 50);
  out["robust_sigma_p50_deg"] = percentile(sigma_deg, 50);
  return out;
}

std::vector<double> sorted_abs_errors_deg(const std::vector<const StrideResult*>& strides, int method) {
  std::vector<double> e;
  for (const auto* s : strides) {
    if (std::isfinite(s->error_rad[method])) e.push_back(std::abs(rad_to_deg(s->error_rad[method])));
  }
  std::sort(e.begin(), e.end());
  return e;
}

const char* gravity_name(GravitySource source) {
  switch (source) {
    case GravitySource::StrideMean: return "stride mean (eq. 5)";
    case GravitySource::GyroStabilisedMean: return "gyro-stabilised stride mean";
    case GravitySource::Filter: return "attitude filter";
  }
  return "";
}

bool is_walking_target(const io::TyrexName& t) {
  return t.motion == "Texting" || t.motion == "Phoning" || t.motion == "Swinging" || t.motion == "FrontPocket" ||
         t.motion == "BackPocket";
}

}  // namespace

json run_heading_eval(const EvalHeadingOptions& options) {
  std::vector<fs::path> dirs;
  for (const auto& entry : fs::directory_iterator(options.dataset_dir)) {
    if (entry.is_directory()) dirs.push_back(entry.path());
  }
  std::sort(dirs.begin(), dirs.end());
  const std::vector<MagCalibration> sessions =
      options.phone_calibration ? session_calibrations(options.dataset_dir) : std::vector<MagCalibration>{};
  std::vector<RecordingResult> results;
  for (const auto& dir : dirs) {
    const std::string name = dir.filename().string();
    const auto tyrex = io::parse_tyrex_name(name);
    if (!tyrex || name.find(options.only) == std::string::npos) continue;
    if (!(is_walking_target(*tyrex) || tyrex->motion == "AR")) continue;
    results.push_back(evaluate_recording(dir, *tyrex, options.settings, sessions, options.phone_calibration));
  }
  if (results.empty()) throw std::runtime_error("no walking recordings in " + options.dataset_dir.string());

  json out;
  out["truth"] = "direction of the captured phone's horizontal displacement over each stride";
  out["captured"] =
      "not a method: one fixed device direction chosen in hindsight per recording, headed with the captured "
      "orientation (no magnetometer, no accelerometer): the floor under the offset method";
  out["swing_axis"] = "Swinging only: the horizontal part of the gyroscope's principal axis over the stride";
  out["pipeline_truth"] =
      "the same over one stride (two steps at the walk's median step interval) centred on the frames the "
      "pipeline headed the position over (since its previous position)";
  out["north_fit"] =
      "methods: one rotation per recording and method fitted in hindsight (circular median of the signed "
      "error); methods_field_north: one rotation per recording from the calibrated field's direction in the "
      "room frame, the same for every method";
  out["magnetometer_calibration"] =
      options.phone_calibration
          ? "core MagnetometerCalibration: of the dataset's calibration sessions and the recording's own fit, the "
            "one that makes the recording's field strength the most constant"
          : "none given: what the stream teaches (the pipeline's online learning; the methods' frames get "
            "core/gyro_hard_iron's offset once it has converged)";
  out["gravity"] = gravity_name(options.settings.gravity);
  std::map<std::string, std::vector<const StrideResult*>> groups;
  for (const auto& r : results) {
    std::vector<const StrideResult*> mine;
    for (const auto& s : r.strides) mine.push_back(&s);
    json j = stats_json(mine);
    j["name"] = r.name;
    j["step_events"] = r.step_events;
    j["pipeline_positions"] = r.pipeline_positions;
    j["pipeline_positions_at_step_events"] = r.pipeline_positions_at_events;
    j["pipeline_step_interval_s"] = r.pipeline_step_interval_s;
    j["stride_period_s"] = r.stride_period_s;
    j["room_north_deg"] = rad_to_deg(r.room_north_rad);
    for (int m = 0; m < kMethods; ++m) j["fitted_rotation_deg"][kMethodNames[m]] = rad_to_deg(r.fitted_rotation_rad[m]);
    j["calibration_offset_ut"] = {r.calibration.offset_ut.x(), r.calibration.offset_ut.y(),
                                  r.calibration.offset_ut.z()};
    j["calibration_model"] = std::string(to_string(r.calibration.model));
    j["walking"] = is_walking_target(r.tyrex);
    out["recordings"].push_back(j);
    const std::string condition = r.tyrex.disturbed ? "Dist" : "NoDist";
    auto& by_motion = groups[condition + " " + r.tyrex.motion];
    by_motion.insert(by_motion.end(), mine.begin(), mine.end());
    if (is_walking_target(r.tyrex)) {
      // The paper's pose Pocket is both pockets: its PCA-GA against PCA claim is about the pose.
      if (r.tyrex.motion.ends_with("Pocket")) {
        auto& pocket = groups[condition + " Pocket, front and back"];
        pocket.insert(pocket.end(), mine.begin(), mine.end());
      }
      auto& pooled = groups[condition + " walking"];
      pooled.insert(pooled.end(), mine.begin(), mine.end());
      for (const auto* s : mine) {
        groups[condition + (s->turn_rate_rad_s < kTurningRate_rad_s ? " walking, straight" : " walking, turning")]
            .push_back(s);
      }
    }
  }
  for (const auto& [name, strides] : groups) {
    json j = stats_json(strides);
    j["name"] = name;
    if (name.ends_with(" walking")) {
      for (int m = 0; m < kMethods; ++m)
        j["sorted_abs_errors_deg"][kMethodNames[m]] = sorted_abs_errors_deg(strides, m);
      out["pooled"].push_back(j);
    } else if (name.find(" walking, ") != std::string::npos) {
      out["by_turn_rate"].push_back(j);
    } else {
      out["by_motion"].push_back(j);
    }
  }
  return out;
}

std::string heading_error_plot_svg(const json& result) {
  io::Plot plot;
  plot.title = "Cumulative heading error, walking (solid: NoDist, dashed: Dist)";
  plot.x_label = "absolute heading error (deg)";
  plot.y_label = "fraction of strides";
  for (const auto& group : result.at("pooled")) {
    const bool dist = group.at("name").get<std::string>().starts_with("Dist");
    for (int m = 0; m < kMethods; ++m) {
      const auto errors = group.at("sorted_abs_errors_deg").at(kMethodNames[m]).get<std::vector<double>>();
      io::PlotSeries series;
      series.name = std::string(kMethodNames[m]) + (dist ? " Dist" : " NoDist");
      series.color = io::series_color(static_cast<std::size_t>(m));
      series.dashed = dist;
      const std::size_t stride = std::max<std::size_t>(1, errors.size() / 200);
      for (std::size_t i = 0; i < errors.size(); i += stride) {
        if (errors[i] > 90) break;  // the plot shows 0-90 degrees, like Fig. 19's useful range
        series.points.emplace_back(errors[i], static_cast<double>(i + 1) / static_cast<double>(errors.size()));
      }
      plot.series.push_back(series);
    }
  }
  return io::render_svg(plot);
}

namespace {

void print_table(const json& rows, const std::string& title, const std::string& methods_key = "methods") {
  std::cout << "\n" << title << ": absolute heading error p50 / p75 / p95 (deg), PCA-GA ambiguity resolved\n";
  std::cout << std::left << std::setw(36) << "" << std::right << std::setw(6) << "n";
  for (const char* m : kMethodNames) std::cout << std::setw(22) << m;
  std::cout << std::setw(8) << "ambig" << std::setw(7) << "dist"
            << "\n";
  for (const auto& r : rows) {
    std::cout << std::left << std::setw(36) << r.at("name").get<std::string>() << std::right << std::setw(6)
              << r.at("strides").get<int>();
    for (const char* m : kMethodNames) {
      const auto& s = r.at(methods_key).at(m);
      std::ostringstream cell;
      cell << std::fixed << std::setprecision(1) << s.at("p50_deg").get<double>() << " / "
           << s.at("p75_deg").get<double>() << " / " << s.at("p95_deg").get<double>();
      std::cout << std::setw(22) << cell.str();
    }
    std::cout << std::fixed << std::setprecision(0) << std::setw(7) << 100 * r.at("ambiguity_correct").get<double>()
              << "%" << std::setw(6) << 100 * r.at("disturbed_fraction").get<double>() << "%\n";
  }
}

// The metric fits one rotation per recording and method in hindsight, which hides a
// walk headed backwards all along (a 180-degree ambiguity resolved the wrong way at the start
// and kept). The rotation it fits against the field-derived north shows it.
void print_backwards(const json& recordings) {
  constexpr const char* kShown[] = {"offset", "PCA-GA", "robust", "pipeline"};
  std::cout << "\nwalking recordings: the rotation fitted in hindsight, against the field-derived north (deg); "
               "beyond 90 the method heads the walk backwards\n";
  std::cout << std::left << std::setw(36) << "" << std::right;
  for (const char* m : kShown) std::cout << std::setw(10) << m;
  std::cout << "\n";
  std::map<std::string, int> backwards;
  int walks = 0;
  for (const auto& r : recordings) {
    if (!r.at("walking").get<bool>()) continue;
    ++walks;
    std::cout << std::left << std::setw(36) << r.at("name").get<std::string>() << std::right << std::fixed
              << std::setprecision(0);
    for (const char* m : kShown) {
      const double rotation_deg = r.at("fitted_rotation_deg").at(m).get<double>();
      std::cout << std::setw(10) << rotation_deg;
      backwards[m] += std::abs(rotation_deg) > 90;
    }
    std::cout << "\n";
  }
  std::cout << std::left << std::setw(36) << "headed backwards, of " + std::to_string(walks) << std::right;
  for (const char* m : kShown) std::cout << std::setw(10) << backwards[m];
  std::cout << "\n";
}

}  // namespace

int eval_heading(const Words& words) {
  Args args(words, {{"only", "TEXT", "only the tyrex recordings whose name holds TEXT"},
                    {"gravity", "gyro|mean|filter", "where the vertical comes from (default: the pipeline's)"},
                    {"phone-calibration", "", "calibrate the magnetometer from the dataset's calib_mag sessions"},
                    {"no-compass-check", "", "use the compass even when it does not turn with the gyroscope"},
                    {"plot", "OUT.svg", "write the heading errors' plot there"},
                    {"json", "", "print JSON instead of text"}});
  args.expect_positionals(0, 0,
                          "pdr eval heading [--only TEXT] [--gravity gyro|mean|filter] [--phone-calibration] "
                          "[--no-compass-check] [--plot OUT.svg] "
                          "[--json]");
  if (const auto plot = args.option("plot")) io::check_writable(*plot);
  const auto datasets = io::datasets_dir();
  if (!datasets) throw std::runtime_error("no datasets folder (set PDR_DATASETS)");
  EvalHeadingOptions options;
  options.dataset_dir = *datasets / "tyrex-attitude";
  options.only = args.option_or("only", "");
  options.phone_calibration = args.flag("phone-calibration");
  options.settings.check_compass = !args.flag("no-compass-check");
  if (const auto gravity = args.option("gravity")) {
    if (*gravity == "gyro")
      options.settings.gravity = GravitySource::GyroStabilisedMean;
    else if (*gravity == "mean")
      options.settings.gravity = GravitySource::StrideMean;
    else if (*gravity == "filter")
      options.settings.gravity = GravitySource::Filter;
    else
      throw UsageError("--gravity takes gyro, mean or filter");
  }
  json result = run_heading_eval(options);
  if (const auto plot = args.option("plot")) io::write_file(*plot, heading_error_plot_svg(result));

  if (args.flag("json")) {
    std::cout << result.dump(2) << "\n";
    return 0;
  }
  std::cout << result.at("north_fit").get<std::string>()
            << "; magnetometer: " << result.at("magnetometer_calibration").get<std::string>() << "\n";
  print_table(result.at("recordings"), "per recording");
  print_table(result.at("by_motion"), "per motion");
  print_table(result.at("pooled"), "pooled walking (Texting, Phoning, Swinging, FrontPocket, BackPocket)");
  print_table(result.at("by_turn_rate"), "pooled walking by true turn rate (turning: over 30 deg/s)");
  print_table(result.at("by_motion"), "per motion, field-derived north (one rotation for all methods)",
              "methods_field_north");
  print_table(result.at("pooled"), "pooled walking, field-derived north", "methods_field_north");
  print_backwards(result.at("recordings"));
  return 0;
}

}  // namespace pdr::cli

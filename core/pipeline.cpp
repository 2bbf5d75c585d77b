#include "core/pipeline.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "core/angle.hpp"
#include "core/state_archive.hpp"

namespace pdr {

namespace {

// The frames of a step the detector gives out late: a walk's first steps come out when the
// recognizer has seen the walk, up to the detector's history after their peaks (6.3 s at
// most on the shared recordings).
constexpr std::size_t kRecentFrames = StepDetector::kHistory;
constexpr double kLengthSigmaFraction = 0.05;  // 1-sigma stride length error, fraction of L
// A sample this far behind the newest one is not a late packet but a clock that jumped back
// (a phone reboot, a new sensor clock): the signal stages restart, the walk goes on.
constexpr double kClockJumpBack_s = 2.0;
// Phone magnetometers measure up to about 5,000 microtesla: a larger hard iron in a snapshot is
// not one a phone could have.
constexpr double kMaxLearntHardIron_ut = 5000;

// A floor changes by stairs when a step was taken this recently; else by lift. Steps come out
// of the detector a little after the pressure that goes with them, and a lift moves only once
// its doors have closed behind the last step.
constexpr double kStairsStepWithin_s = 3.0;
// Climbing or going down stairs moves a walker 0.15-0.3 m up or down a second; a walk on one
// floor, with the phone's own bobbing and the barometer's noise, stays well under this.
constexpr double kStairsRate_m_s = 0.1;

}  // namespace

Pipeline::Pipeline(const PipelineSettings& settings)
    : settings_(settings),
      conditioner_(settings.conditioning),
      gyro_iron_(settings.gyro_iron),
      hard_iron_(settings.hard_iron),
      step_detector_(settings.steps),
      step_sway_(settings.step_sway),
      floors_(settings.floors),
      recent_frames_(kRecentFrames) {
  stride_scratch_.reserve(kRecentFrames);
  restart_stages();
}

void Pipeline::restart_stages() {
  conditioner_.reset();
  online_mag_.reset();
  gyro_iron_.reset();
  gyro_iron_in_use_ = gyro_iron_announced_ = false;
  hard_iron_.reset(calibration_.magnetometer ? calibration_.magnetometer->field_ut : 0);
  recognizer_.reset();
  if (settings_.mode_model && !settings_.forced_mode) recognizer_.emplace(settings_.mode_model);
  mode_ = settings_.forced_mode.value_or(settings_.initial_mode);
  step_detector_.reset();
  step_detector_.set_mode(mode_);
  restart_heading();
  step_sway_.reset();
  recent_frames_.clear();
  newest_t_s_.reset();
  last_step_t_s_.reset();
  disturbed_ = false;
  compass_trusted_ = true;
  gyro_missing_since_s_.reset();
  mag_missing_since_s_.reset();
  gyro_notice_sent_ = mag_notice_sent_ = false;
}

void Pipeline::push(const RawSample& s) {
  ++counters_.samples_in;
  if (!std::isfinite(s.t_s) || !s.value.allFinite()) {
    ++counters_.samples_dropped;
    return;
  }
  if (newest_t_s_ && s.t_s < *newest_t_s_ - kClockJumpBack_s) {
    ++counters_.clock_jumps;
    notice(s.t_s, "clock_jump",
           "sensor clock jumped back by " + std::to_string(*newest_t_s_ - s.t_s) + " s: signal stages restarted");
    restart_stages();
  }
  newest_t_s_ = newest_t_s_ ? std::max(*newest_t_s_, s.t_s) : s.t_s;
  switch (s.sensor) {
    case SensorType::Accelerometer: conditioner_.push_accelerometer(s.t_s, s.value); break;
    case SensorType::Gyroscope: conditioner_.push_gyroscope(s.t_s, s.value); break;
    case SensorType::Magnetometer: conditioner_.push_magnetometer(s.t_s, s.value); break;
    case SensorType::Pressure:
      if (!FloorTracker::plausible(s.value.x())) {
        ++counters_.samples_dropped;
      } else if (const auto change = floors_.push(s.t_s, s.value.x())) {
        on_floor_change(*change);
      }
      return;
  }
  drain_conditioner();
}

void Pipeline::finish() {
  conditioner_.finish();
  drain_conditioner();
  for (const StepEvent& step : step_detector_.finish()) on_step(step);
}

void Pipeline::drain_conditioner() {
  Gap gap;
  while (conditioner_.pop_gap(gap)) {
    notice(gap.end_s, "gap",
           std::string(to_string(gap.stream)) + " stream had no samples for " +
               std::to_string(gap.end_s - gap.start_s) + " s");
  }
  ImuFrame frame;
  while (conditioner_.pop(frame)) on_frame(frame);
}

void Pipeline::on_frame(ImuFrame frame) {
  ++counters_.frames;
  counters_.has_gyro = frame.has_gyro;
  counters_.has_mag = frame.has_mag;
  watch_sensors(frame);
  if (frame.has_mag) calibrate_magnetometer(frame);
  if (recognizer_) {
    if (auto decision = recognizer_->update(frame)) set_mode(frame.t_s, with_barometer(frame.t_s, decision->smoothed));
  }
  recent_frames_.push_back(frame);
  heading_.feed(frame);
  if (auto step = step_detector_.update(frame)) on_step(*step);
}

// Missing sensors: say so once, after a while, and again when they come back.
void Pipeline::watch_sensors(const ImuFrame& frame) {
  auto track_missing = [&](bool present, std::optional<double>& since, bool& sent, const char* code, const char* what) {
    if (present) {
      if (sent) notice(frame.t_s, std::string(code) + "_back", std::string(what) + " is streaming again");
      since.reset();
      sent = false;
      return;
    }
    if (!since) since = frame.t_s;
    if (!sent && frame.t_s - *since >= settings_.missing_sensor_notice_s) {
      sent = true;
      notice(frame.t_s, code,
             std::string("no ") + what + ": " +
                 (std::string(what) == "gyroscope" ? "heading changes come from the magnetometer alone"
                                                   : "heading is relative, from the gyroscope"));
    }
  };
  track_missing(frame.has_gyro, gyro_missing_since_s_, gyro_notice_sent_, "no_gyroscope", "gyroscope");
  track_missing(frame.has_mag, mag_missing_since_s_, mag_notice_sent_, "no_magnetometer", "magnetometer");
}

// The user's calibration where there is one; else the ellipsoid fit learnt online once the
// phone has turned through enough directions, and before that the hard iron the gyroscope's
// turns reveal. Then the hard iron a calibration leaves over, followed from the walk's turns.
void Pipeline::calibrate_magnetometer(ImuFrame& frame) {
  if (calibration_.magnetometer) {
    frame.mag = apply(*calibration_.magnetometer, frame.mag);
  } else {
    const Eigen::Vector3d raw = frame.mag;
    if (online_mag_.update(raw)) {
      const MagCalibration& c = online_mag_.calibration();
      notice(frame.t_s, "mag_calibrated",
             std::string(to_string(c.model)) + " fit, field " + std::to_string(c.field_ut) + " uT, coverage " +
                 std::to_string(c.coverage));
      hard_iron_.reset(c.field_ut);          // a new fit leaves something else over
      heading_.forget_magnetic_reference();  // the field's strength and dip change with the fit
    }
    const bool fitted = online_mag_.calibration().model != MagModel::None;
    if (settings_.gyro_hard_iron && !fitted) {
      gyro_iron_.update(frame);
      if (gyro_iron_.converged() != gyro_iron_in_use_) {
        gyro_iron_in_use_ = gyro_iron_.converged();
        heading_.forget_magnetic_reference();
      }
      if (gyro_iron_in_use_ && !gyro_iron_announced_) {
        gyro_iron_announced_ = true;
        const auto& s = gyro_iron_.state();
        notice(frame.t_s, "mag_calibrated",
               "hard iron from the gyroscope's turns: offset " + std::to_string(s.offset_ut.norm()) + " uT after " +
                   std::to_string(s.rotation_seen_deg) + " degrees of rotation");
      }
    }
    frame.mag = fitted ? apply(online_mag_.calibration(), raw) : gyro_iron_in_use_ ? gyro_iron_.apply(raw) : raw;
  }
  const bool calibrated = calibration_.magnetometer || online_mag_.calibration().model != MagModel::None;
  if (settings_.refine_hard_iron && calibrated) {
    hard_iron_.update(frame.mag);
    frame.mag = hard_iron_.apply(frame.mag);
  }
}

// Walking, upstairs or downstairs, where a barometer streams: the height's slope says which,
// as long as steps go with it (else it is a lift, and the recogniser's state stands). Still
// and Running are the recogniser's alone.
MotionMode Pipeline::with_barometer(double t_s, MotionMode mode) const {
  const MovementState s = mode.state;
  const bool walking = s == MovementState::Walking || s == MovementState::Upstairs || s == MovementState::Downstairs;
  if (!walking || !floors_.has_pressure() || !last_step_t_s_ || t_s - *last_step_t_s_ > kStairsStepWithin_s) {
    return mode;
  }
  const double rate = floors_.vertical_rate_m_s();
  mode.state = rate > kStairsRate_m_s    ? MovementState::Upstairs
               : rate < -kStairsRate_m_s ? MovementState::Downstairs
                                         : MovementState::Walking;
  return mode;
}

void Pipeline::set_mode(double t_s, MotionMode mode) {
  if (mode == mode_) return;
  pending_.push_back(ModeChangeEvent{t_s, mode_, mode});
  mode_ = mode;
  step_detector_.set_mode(mode);
}

// One step or stride, as the method takes it: its frames, its heading, its length, and the
// position one stride further.
void Pipeline::on_step(const StepEvent& step) {
  const std::size_t stride_frames = collect_stride_frames(step);
  const std::span<const ImuFrame> since_start(stride_scratch_);
  const HeadingEstimate h = heading_.update(since_start.first(stride_frames), mode_.pose);
  const double heading_deg = walk_heading_deg(h);
  announce_heading_source(step.t_s, h);
  const double length_m = calibration_.stride.event_length_m(mode_.pose, step);
  advance(step, length_m, stride_direction_deg(step, heading_deg, length_m, since_start), h);
}

// The frames of this step or stride, into the scratch: from the previous event (or one period
// back) to the event, then on to the newest frame, which the detector gives the event out
// after. Returns how many of them are the stride's own.
std::size_t Pipeline::collect_stride_frames(const StepEvent& step) {
  const double t0 = last_step_t_s_ ? std::max(*last_step_t_s_, step.t_s - step.period_s) : step.t_s - step.period_s;
  last_step_t_s_ = step.t_s;
  stride_scratch_.clear();
  std::size_t stride_frames = 0;
  for (std::size_t i = 0; i < recent_frames_.size(); ++i) {
    const ImuFrame& f = recent_frames_[i];
    if (f.t_s <= t0) continue;
    stride_scratch_.push_back(f);
    if (f.t_s <= step.t_s) stride_frames = stride_scratch_.size();
  }
  return stride_frames;
}

// The walk's heading in degrees: the estimator's, turned so that the walk starts at the start
// heading. Where the estimator has none (no magnetometer yet, too few frames), the last one.
double Pipeline::walk_heading_deg(const HeadingEstimate& h) {
  double heading_deg = std::isfinite(h.heading_rad) ? rad_to_deg(h.heading_rad) : NAN;
  if (std::isfinite(heading_deg) && heading_offset_pending_) {
    heading_offset_rad_ = deg_to_rad(start_.heading_deg - heading_deg);
    heading_offset_pending_ = false;
  }
  heading_deg =
      std::isfinite(heading_deg) ? wrap_degrees(heading_deg + rad_to_deg(heading_offset_rad_)) : last_heading_deg_;
  last_heading_deg_ = heading_deg;
  return heading_deg;
}

// Says when the heading's source changes: a disturbed field, or a compass that does not turn
// with the gyroscope, leaves the heading to the gyroscope.
void Pipeline::announce_heading_source(double t_s, const HeadingEstimate& h) {
  if (h.magnetically_disturbed != disturbed_) {
    disturbed_ = h.magnetically_disturbed;
    notice(t_s, disturbed_ ? "mag_disturbed" : "mag_clean",
           disturbed_ ? "magnetic field disturbed: heading carried by the gyroscope"
                      : "magnetic field clean again: heading pulled back to magnetic");
  }
  if (h.compass_trusted != compass_trusted_) {
    compass_trusted_ = h.compass_trusted;
    notice(t_s, compass_trusted_ ? "compass_trusted" : "compass_untrusted",
           compass_trusted_ ? "the compass turns with the gyroscope again: heading pulled back to magnetic"
                            : "the compass does not turn with the gyroscope: heading carried by the gyroscope alone");
  }
}

// The direction the walker moved in the stride, in degrees: the heading, plus the lead of a
// phone held ahead of the body in a turn (lever arm; the turn rate from the event's start to
// the newest frame), less the trunk's sway over the stride.
double Pipeline::stride_direction_deg(const StepEvent& step, double heading_deg, double length_m,
                                      std::span<const ImuFrame> since_start) {
  const double forward_m = settings_.lever_arm.forward_m[static_cast<std::size_t>(mode_.pose)];
  const auto turn_rate = forward_m != 0 ? turn_rate_rad_s(since_start) : std::nullopt;
  const double lead_rad = turn_rate ? lever_arm_lead_rad(forward_m, *turn_rate, length_m / step.period_s) : 0.0;
  return wrap_degrees(step_sway_.filter(step.t_s, heading_deg + rad_to_deg(lead_rad), step.steps));
}

// Dead reckoning: east += L sin(psi), north += L cos(psi); the position's variance grows by the
// stride's share of the heading and length errors.
void Pipeline::advance(const StepEvent& step, double length_m, double direction_deg, const HeadingEstimate& h) {
  const double psi = deg_to_rad(direction_deg);
  east_m_ += length_m * std::sin(psi);
  north_m_ += length_m * std::cos(psi);
  const double heading_sigma = std::isfinite(h.uncertainty_rad) ? h.uncertainty_rad : M_PI;
  position_variance_m2_ +=
      std::pow(length_m * std::min(heading_sigma, 1.0), 2) + std::pow(kLengthSigmaFraction * length_m, 2);
  last_heading_sigma_deg_ = rad_to_deg(heading_sigma);
  PositionEvent e = position_now(step.t_s, direction_deg);
  e.length_m = length_m;
  e.steps = step.steps;
  counters_.steps += static_cast<std::size_t>(step.steps);
  counters_.distance_m += length_m;
  pending_.push_back(e);
}

FixOutcome Pipeline::apply_fix(const PositionFix& fix) {
  FixOutcome out = fuse_fix({east_m_, north_m_}, position_variance_m2_, fix, settings_.fixes);
  if (!placed_) {  // the walk's own origin is no position to weigh a fix against
    out.east_north_m = fix.east_north_m;
    out.variance_m2 = fix.sigma_m * fix.sigma_m;
    out.inconsistent = false;
    out.taken = true;
  }
  const double t_s = newest_t_s_.value_or(0);
  char text[160];
  std::snprintf(text, sizeof text, "fix %.1f m from the walk (sigma %.1f m): %s", out.distance_m, fix.sigma_m,
                !placed_           ? "the walk placed on it"
                : !out.taken       ? "beyond both uncertainties, left"
                : out.inconsistent ? "beyond both uncertainties, taken"
                                   : "weighed in");
  notice(t_s, out.inconsistent ? "fix_inconsistent" : "fix", text);
  if (!out.taken) return out;
  placed_ = true;
  east_m_ = out.east_north_m.x();
  north_m_ = out.east_north_m.y();
  position_variance_m2_ = out.variance_m2;
  if (fix.floor) floors_.reset(*fix.floor);
  pending_.push_back(position_now(t_s, last_heading_deg_));
  return out;
}

// A position event where the walk is now, counted; a step's caller adds its length and steps.
PositionEvent Pipeline::position_now(double t_s, double heading_deg) {
  PositionEvent e;
  e.t_s = t_s;
  e.east_m = east_m_;
  e.north_m = north_m_;
  e.heading_deg = heading_deg;
  e.mode = mode_;
  e.position_sigma_m = std::sqrt(position_variance_m2_);
  e.heading_sigma_deg = last_heading_sigma_deg_;
  e.height_m = floors_.height_m();
  e.floor = floors_.floor();
  ++counters_.positions_out;
  return e;
}

void Pipeline::on_floor_change(const FloorChange& change) {
  ++counters_.floor_changes;
  const bool stairs = last_step_t_s_ && change.t_s - *last_step_t_s_ < kStairsStepWithin_s;
  notice(change.t_s, "floor_change",
         "floor " + std::to_string(change.from) + " to " + std::to_string(change.to) +
             (stairs ? " by stairs" : " by lift"));
}

void Pipeline::notice(double t_s, std::string code, std::string text) {
  pending_.push_back(NoticeEvent{t_s, std::move(code), std::move(text)});
}

void Pipeline::poll(std::vector<PipelineEvent>& out) {
  out.insert(out.end(), std::make_move_iterator(pending_.begin()), std::make_move_iterator(pending_.end()));
  pending_.clear();
}

void Pipeline::apply_calibration(const UserCalibration& calibration) {
  const bool declination_changed = calibration.declination_deg != calibration_.declination_deg;
  calibration_ = calibration;
  // What it learnt was left over by the previous calibration.
  hard_iron_.reset(calibration_.magnetometer ? calibration_.magnetometer->field_ut : 0);
  heading_.forget_magnetic_reference();
  if (declination_changed) restart_heading();
}

void Pipeline::restart_heading() {
  HeadingEstimator::Settings heading_settings = settings_.heading;
  heading_settings.declination_rad = deg_to_rad(calibration_.declination_deg);
  heading_ = HeadingEstimator(heading_settings);
}

void Pipeline::reset(const StartState& start) {
  start_ = start;
  east_m_ = start.east_m;
  north_m_ = start.north_m;
  position_variance_m2_ = 0;
  heading_offset_rad_ = 0;
  heading_offset_pending_ = start.heading_known;
  last_heading_deg_ = start.heading_deg;
  floors_.reset(start.floor);
  placed_ = start.position_known;
  last_heading_sigma_deg_ = 180;
  pending_.clear();
  restart_stages();
}

Pipeline::Diagnostics Pipeline::diagnostics() const {
  Diagnostics d = counters_;
  const ConditionerDiagnostics c = conditioner_.diagnostics();
  for (const StreamDiagnostics* s : {&c.accelerometer, &c.gyroscope, &c.magnetometer}) {
    d.samples_dropped += s->invalid_dropped + s->out_of_order_dropped;
  }
  d.mode = mode_;
  d.mag_model = calibration_.magnetometer ? calibration_.magnetometer->model : online_mag_.calibration().model;
  d.mag_refinement_ut = hard_iron_.offset_ut().norm();
  d.mag_source = calibration_.magnetometer                           ? "uploaded"
                 : online_mag_.calibration().model != MagModel::None ? "online fit"
                 : gyro_iron_in_use_                                 ? "gyroscope"
                                                                     : "none";
  d.gyro_iron = gyro_iron_.state();
  d.compass_trusted = compass_trusted_;
  d.floor = floors_.floor();
  d.floor_source = floors_.has_pressure() ? "barometer" : "start";
  return d;
}

PipelineSnapshot Pipeline::snapshot() const {
  return {start_,
          east_m_,
          north_m_,
          position_variance_m2_,
          heading_offset_rad_,
          heading_offset_pending_,
          last_heading_deg_,
          mode_,
          counters_.positions_out,
          counters_.steps,
          counters_.distance_m,
          calibration_,
          learnt_hard_iron(),
          floors_.floor(),
          placed_};
}

std::optional<Eigen::Vector3d> Pipeline::learnt_hard_iron() const {
  if (gyro_iron_.state().pinned_directions < 2) return std::nullopt;
  return gyro_iron_.state().offset_ut;
}

void Pipeline::switch_phone(const std::optional<Eigen::Vector3d>& learnt_ut) {
  if (learnt_ut && !(learnt_ut->norm() <= kMaxLearntHardIron_ut)) {
    throw std::invalid_argument("learnt hard iron: beyond a magnetometer's range");
  }
  gyro_iron_.reset();
  if (gyro_iron_in_use_) heading_.forget_magnetic_reference();
  gyro_iron_in_use_ = false;
  if (learnt_ut) gyro_iron_.seed(*learnt_ut);
}

void Pipeline::restore(const PipelineSnapshot& snapshot) {
  if (snapshot.learnt_hard_iron_ut && !(snapshot.learnt_hard_iron_ut->norm() <= kMaxLearntHardIron_ut)) {
    throw std::invalid_argument("snapshot: learnt_hard_iron_ut: beyond a magnetometer's range");
  }
  calibration_ = snapshot.calibration;
  reset(snapshot.start);
  floors_.reset(snapshot.floor);
  placed_ = snapshot.placed;
  east_m_ = snapshot.east_m;
  north_m_ = snapshot.north_m;
  position_variance_m2_ = snapshot.position_variance_m2;
  heading_offset_rad_ = snapshot.heading_offset_rad;
  heading_offset_pending_ = snapshot.heading_offset_pending;
  last_heading_deg_ = snapshot.last_heading_deg;
  counters_.positions_out = snapshot.positions;
  counters_.steps = snapshot.steps;
  counters_.distance_m = snapshot.distance_m;
  if (!settings_.forced_mode) mode_ = snapshot.mode;
  step_detector_.set_mode(mode_);
  if (snapshot.learnt_hard_iron_ut) gyro_iron_.seed(*snapshot.learnt_hard_iron_ut);
}

// Every member that changes; the settings, the calibration and the scratch buffers are what
// the pipeline is made and given, not state.
template <class A>
void Pipeline::visit_state(A& a) {
  bool recognising = recognizer_.has_value();
  a(recognising);
  if (recognising != recognizer_.has_value())
    throw std::invalid_argument("pipeline state of another mode model setting");
  if (recognizer_) a(*recognizer_);
  a(start_, conditioner_, online_mag_, gyro_iron_, gyro_iron_in_use_, gyro_iron_announced_, hard_iron_, step_detector_,
    heading_, step_sway_, recent_frames_, mode_, east_m_, north_m_, position_variance_m2_, heading_offset_rad_,
    heading_offset_pending_, last_heading_deg_, last_heading_sigma_deg_, placed_, newest_t_s_, last_step_t_s_,
    disturbed_, compass_trusted_, floors_, gyro_missing_since_s_, mag_missing_since_s_, gyro_notice_sent_,
    mag_notice_sent_, counters_);
}

std::string Pipeline::state() const {
  StateWriter writer;
  const_cast<Pipeline*>(this)->visit_state(writer);  // the writer only reads
  return writer.take();
}

void Pipeline::resume(std::string_view state) {
  Pipeline next = *this;
  StateReader reader(state);
  next.visit_state(reader);
  reader.finish();
  next.pending_.clear();
  *this = std::move(next);
}

}  // namespace pdr

#include "core/step_detector.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace pdr {

namespace {

bool positive_finite(double x) { return std::isfinite(x) && x > 0; }

}  // namespace

StepDetector::StepDetector(const StepDetectorSettings& settings) { set_settings(settings); }

void StepDetector::set_settings(const StepDetectorSettings& settings) {
  const double all[] = {settings.sample_rate_hz,      settings.smoothing_window_s, settings.stats_time_constant_s,
                        settings.min_step_interval_s, settings.max_step_period_s,  settings.nominal_step_period_s,
                        settings.max_frame_gap_s};
  for (double x : all) {
    if (!positive_finite(x)) throw std::invalid_argument("step detector settings must be positive");
  }
  if (!(settings.threshold_deviations >= 0) || !(settings.min_peak_rise_mps2 >= 0) ||
      !std::isfinite(settings.threshold_deviations) || !std::isfinite(settings.min_peak_rise_mps2)) {
    throw std::invalid_argument("step detector thresholds must be finite and not negative");
  }
  if (settings.min_walk_peaks < 1 || settings.min_walk_peaks > kMaxHeldPeaks) {
    throw std::invalid_argument("step detector min_walk_peaks must be 1 to " + std::to_string(kMaxHeldPeaks));
  }
  if (!(settings.max_interval_ratio >= 1) || !std::isfinite(settings.max_interval_ratio)) {
    throw std::invalid_argument("step detector max_interval_ratio must be finite and at least 1");
  }
  if (!(settings.min_stride_correlation >= -1 && settings.min_stride_correlation <= 1)) {
    throw std::invalid_argument("step detector min_stride_correlation must be -1 to 1");
  }
  // A stride's variance window (two maximal step periods), and the walk gate's row (its
  // peaks wait one adjacent-peak window each), must fit in the history.
  const double history_s = static_cast<double>(kHistory) / settings.sample_rate_hz;
  const double row_s = std::max(2, settings.min_walk_peaks - 1) * settings.max_step_period_s;
  if (row_s + settings.smoothing_window_s + 4 * settings.min_step_interval_s > history_s) {
    throw std::invalid_argument("step detector windows exceed its history at this sample rate");
  }
  GyroStridePeriodSettings stride;
  stride.sample_rate_hz = settings.sample_rate_hz;
  stride.max_period_s = 2 * settings.max_step_period_s;
  gyro_stride_ = GyroStridePeriod(stride);
  settings_ = settings;
  const auto samples = static_cast<std::size_t>(std::lround(settings.smoothing_window_s * settings.sample_rate_hz));
  window_samples_ = std::max<std::size_t>(1, samples | 1);  // odd, so the centre is a sample
  reset();
}

void StepDetector::set_mode(MotionMode mode) {
  if (mode.state == MovementState::Still) {
    walking_ = false;
    flush_half_stride();
  }
  mode_ = mode;
}

void StepDetector::reset() {
  restart_signal();
  last_peak_t_s_.reset();
  last_step_period_s_.reset();
  walking_ = false;
  provisional_count_ = 0;
  half_stride_.reset();
  out_head_ = out_count_ = 0;
}

void StepDetector::restart_signal() {
  history_start_ = count_;
  last_frame_t_s_.reset();
  stats_count_ = 0;
  mean_ = variance_ = 0;
  smoothed_count_ = 0;
  previous_ = before_previous_ = previous_t_s_ = 0;
  armed_ = true;
  gyro_stride_.reset();
  pending_.reset();
  // Sample indices restart with the history, so the last peak's index is no longer valid.
  last_peak_index_.reset();
}

StepDetector::InternalState StepDetector::internal_state() const {
  return {mean_, std::sqrt(variance_), threshold(), walking_, rejected_frames_};
}

double StepDetector::threshold() const {
  return mean_ + std::max(settings_.threshold_deviations * std::sqrt(variance_), settings_.min_peak_rise_mps2);
}

int StepDetector::steps_of(const Peak& peak) const {
  return peak.stride_pose && settings_.stride_rule == StrideRule::PeakIsStride ? 2 : 1;
}

bool StepDetector::gap_is_one_stride(const Peak& peak, double gap_s) const {
  if (steps_of(peak) != 1 || !peak.stride_pose || gap_s > 2 * settings_.max_step_period_s) return false;
  const auto stride_s = gyro_stride_.period_s();
  return stride_s && keeps_cadence(gap_s, *stride_s);
}

double StepDetector::interval_for(const Peak& peak) const { return settings_.min_step_interval_s * steps_of(peak); }

void StepDetector::confirm(const Peak& peak) {
  Piece piece;
  piece.stride_pose = peak.stride_pose;
  piece.index = peak.index;
  StepEvent& event = piece.event;
  event.t_s = peak.t_s;
  event.steps = steps_of(peak);
  bool after_pause = !last_peak_t_s_ || peak.t_s - *last_peak_t_s_ > settings_.max_step_period_s * event.steps;
  if (after_pause && last_peak_t_s_ && gap_is_one_stride(peak, peak.t_s - *last_peak_t_s_)) {
    event.steps = 2;
    after_pause = false;
  }
  if (after_pause) {
    event.period_s = last_step_period_s_.value_or(settings_.nominal_step_period_s) * event.steps;
  } else {
    event.period_s = peak.t_s - *last_peak_t_s_;
    last_step_period_s_ = event.period_s / event.steps;
  }
  // Statistics over the samples this event covers: after the previous peak, at most one
  // period back, and only what the history still holds.
  const auto period_samples = static_cast<std::size_t>(std::lround(event.period_s * settings_.sample_rate_hz));
  std::size_t first = peak.index >= period_samples ? peak.index - period_samples + 1 : 0;
  if (last_peak_index_ && !after_pause) first = std::max(first, *last_peak_index_ + 1);
  first = std::min(std::max(first, oldest_sample()), peak.index);
  double sum = 0, squares = 0;
  for (std::size_t i = first; i <= peak.index; ++i) sum += magnitude_[i % kHistory];
  piece.samples = static_cast<double>(peak.index - first + 1);
  piece.acc_mean = sum / piece.samples;
  for (std::size_t i = first; i <= peak.index; ++i) squares += std::pow(magnitude_[i % kHistory] - piece.acc_mean, 2);
  event.acc_variance = squares / piece.samples;
  last_peak_t_s_ = peak.t_s;
  last_peak_index_ = peak.index;

  // Walk gate: after a pause, only a regular row of peaks is a walk.
  if (after_pause) {
    walking_ = false;
    provisional_count_ = 0;
  }
  if (walking_) {
    give_out(piece);
    return;
  }
  if (provisional_count_ == kMaxHeldPeaks) {  // the oldest held peak can no longer start a walk
    std::copy(provisional_.begin() + 1, provisional_.end(), provisional_.begin());
    --provisional_count_;
  }
  provisional_[provisional_count_++] = piece;
  // While Still the peaks are only held: a recogniser's window ends seconds after the walk
  // began, and the row that then opens the gate gives out the first steps from among them.
  if (mode_.state == MovementState::Still) return;
  if (provisional_count_ < settings_.min_walk_peaks || !held_row_is_walk()) return;
  // The walk started where the held peaks first kept the row's cadence: earlier ones (the
  // phone handled just before the walk) are dropped, the walk's first steps are not.
  const int row_start = provisional_count_ - settings_.min_walk_peaks;
  const double span_s = 2 * (provisional_[provisional_count_ - 1].event.t_s - provisional_[row_start].event.t_s) /
                        std::max(1, settings_.min_walk_peaks - 1);
  int walk_start = row_start;
  // Only as far back as the history reaches: a consumer keeping kHistory frames finds the frames
  // of every event.
  while (walk_start > 0 && walk_start + 1 < provisional_count_ &&
         provisional_[walk_start - 1].index >= oldest_sample() &&
         keeps_cadence(provisional_[walk_start + 1].event.t_s - provisional_[walk_start - 1].event.t_s, span_s)) {
    --walk_start;
  }
  walking_ = true;
  for (int i = walk_start; i < provisional_count_; ++i) give_out(provisional_[i]);
  provisional_count_ = 0;
}

bool StepDetector::held_row_is_walk() const {
  const int n = settings_.min_walk_peaks;
  if (n < 2) return true;
  const Piece* row = provisional_.data() + provisional_count_ - n;
  const double mean_s = (row[n - 1].event.t_s - row[0].event.t_s) / (n - 1);
  for (int i = 2; i < n; ++i) {
    const double interval_s = row[i].event.t_s - row[i - 2].event.t_s;
    if (!keeps_cadence(interval_s, 2 * mean_s)) {
      return false;
    }
  }
  // The shape repeats every stride: two peaks apart, or one where a peak is a stride.
  const double stride_s = mean_s * 2 / row[n - 1].event.steps;
  const auto lag = static_cast<std::size_t>(std::lround(stride_s * settings_.sample_rate_hz));
  return correlation(row[0].index, row[n - 1].index, lag) >= settings_.min_stride_correlation;
}

bool StepDetector::keeps_cadence(double span_s, double mean_span_s) const {
  return span_s <= mean_span_s * settings_.max_interval_ratio && span_s >= mean_span_s / settings_.max_interval_ratio;
}

double StepDetector::correlation(std::size_t first, std::size_t last, std::size_t lag) const {
  // Smoothed values exist from half a window after the restart to half a window before now.
  const std::size_t half = window_samples_ / 2;
  if (first < oldest_sample() + half || last + half + 1 > count_ || lag == 0 || last < first + lag + 1) return -1;
  const auto n = static_cast<double>(last - first - lag + 1);
  double sx = 0, sy = 0;
  for (std::size_t i = first; i + lag <= last; ++i) {
    sx += smoothed_[i % kHistory];
    sy += smoothed_[(i + lag) % kHistory];
  }
  const double mx = sx / n, my = sy / n;
  double sxy = 0, sxx = 0, syy = 0;
  for (std::size_t i = first; i + lag <= last; ++i) {
    const double x = smoothed_[i % kHistory] - mx, y = smoothed_[(i + lag) % kHistory] - my;
    sxy += x * y;
    sxx += x * x;
    syy += y * y;
  }
  return sxx > 0 && syy > 0 ? sxy / std::sqrt(sxx * syy) : -1;
}

std::size_t StepDetector::oldest_sample() const {
  return std::max(history_start_, count_ > kHistory ? count_ - kHistory : std::size_t{0});
}

void StepDetector::give_out(const Piece& piece) {
  const bool pairs = piece.stride_pose && settings_.stride_rule == StrideRule::PairStepPeaks && piece.event.steps == 1;
  if (!pairs) {
    flush_half_stride();
    queue(piece.event);
    return;
  }
  if (half_stride_ && piece.event.t_s - half_stride_->event.t_s <= settings_.max_step_period_s) {
    // Two steps make the stride: pooled variance over both periods.
    const Piece& a = *half_stride_;
    const double n = a.samples + piece.samples;
    const double mean = (a.samples * a.acc_mean + piece.samples * piece.acc_mean) / n;
    StepEvent stride = piece.event;
    stride.period_s = a.event.period_s + piece.event.period_s;
    // Where the gyroscope measures the stride, two peaks closer than three quarters of it are
    // a step and a swing's second |acc| peak (a slow swinging walk: the two come well under
    // half a stride apart): one step.
    const auto gyro_stride_s = gyro_stride_.period_s();
    stride.steps = gyro_stride_s && stride.period_s < 0.75 * *gyro_stride_s ? 1 : 2;
    stride.acc_variance = (a.samples * (a.event.acc_variance + std::pow(a.acc_mean - mean, 2)) +
                           piece.samples * (piece.event.acc_variance + std::pow(piece.acc_mean - mean, 2))) /
                          n;
    half_stride_.reset();
    queue(stride);
    return;
  }
  flush_half_stride();
  half_stride_ = piece;
}

void StepDetector::flush_half_stride() {
  if (half_stride_) queue(half_stride_->event);  // a walk's odd last step is still one step
  half_stride_.reset();
}

void StepDetector::queue(const StepEvent& event) {
  // Cannot overflow: at most kMaxHeldPeaks + 1 arrive at once, and one leaves per frame.
  out_[(out_head_ + out_count_) % out_.size()] = event;
  ++out_count_;
}

std::optional<StepEvent> StepDetector::next_out() {
  if (out_count_ == 0) return std::nullopt;
  const StepEvent event = out_[out_head_];
  out_head_ = (out_head_ + 1) % out_.size();
  --out_count_;
  return event;
}

std::vector<StepEvent> StepDetector::finish() {
  if (pending_) confirm(*pending_);
  pending_.reset();
  flush_half_stride();
  std::vector<StepEvent> events;
  while (auto e = next_out()) events.push_back(*e);
  walking_ = false;
  provisional_count_ = 0;
  return events;
}

std::optional<StepEvent> StepDetector::update(const ImuFrame& frame) {
  if (!std::isfinite(frame.t_s) || !frame.acc.allFinite()) {
    ++rejected_frames_;
    return std::nullopt;
  }
  // A gap breaks the signal history: the peak waiting for its window is confirmed, then the
  // history restarts (the walk gate goes on: a short gap inside a walk is no pause).
  if (last_frame_t_s_ && (frame.t_s <= *last_frame_t_s_ || frame.t_s - *last_frame_t_s_ > settings_.max_frame_gap_s)) {
    if (pending_) confirm(*pending_);
    restart_signal();
  }
  last_frame_t_s_ = frame.t_s;
  if (frame.has_gyro) {
    gyro_stride_.update(frame.gyro);
  } else {
    gyro_stride_.reset();
  }
  magnitude_[count_ % kHistory] = frame.acc.norm();
  time_s_[count_ % kHistory] = frame.t_s;
  ++count_;
  // A half stride whose second step is overdue was the walk's last step.
  if (half_stride_ &&
      frame.t_s - half_stride_->event.t_s > settings_.max_step_period_s + settings_.smoothing_window_s) {
    flush_half_stride();
  }
  if (count_ - history_start_ < window_samples_) return next_out();

  // Centred moving average: the smoothed value belongs to the window's middle sample.
  double sum = 0;
  for (std::size_t i = count_ - window_samples_; i < count_; ++i) sum += magnitude_[i % kHistory];
  const double smoothed = sum / static_cast<double>(window_samples_);
  const std::size_t centre = count_ - 1 - window_samples_ / 2;
  const double centre_t_s = time_s_[centre % kHistory];
  smoothed_[centre % kHistory] = smoothed;

  // Running mean and variance; 1/n weights until the time constant is reached, so that the
  // start-up uses every sample seen rather than a zero-initialised average.
  ++stats_count_;
  const double alpha = std::max(1.0 / static_cast<double>(stats_count_),
                                1.0 / (settings_.stats_time_constant_s * settings_.sample_rate_hz));
  const double delta = smoothed - mean_;
  mean_ += alpha * delta;
  variance_ = (1 - alpha) * (variance_ + alpha * delta * delta);

  if (pending_ && centre_t_s - pending_->t_s >= interval_for(*pending_)) {
    confirm(*pending_);
    pending_.reset();
  }

  // Is the previous smoothed sample a local maximum?
  ++smoothed_count_;
  if (smoothed_count_ >= 3 && previous_ > before_previous_ && previous_ >= smoothed) {
    const Peak candidate{previous_t_s_, previous_, centre - 1, peak_is_stride(mode_.pose)};
    if (pending_ && candidate.t_s - pending_->t_s < interval_for(*pending_)) {
      if (candidate.value_mps2 > pending_->value_mps2) pending_ = candidate;  // keep the larger
    } else if (armed_ && candidate.value_mps2 > threshold() &&
               (!last_peak_t_s_ || candidate.t_s - *last_peak_t_s_ >= interval_for(candidate))) {
      pending_ = candidate;
      armed_ = false;
    }
  }
  if (smoothed < mean_) armed_ = true;  // a valley between steps
  before_previous_ = previous_;
  previous_ = smoothed;
  previous_t_s_ = centre_t_s;
  return next_out();
}

}  // namespace pdr

#include "core/conditioning.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "core/recording_replay.hpp"

namespace pdr {

namespace {

// No phone sensor reads a million m/s^2, rad/s or microtesla: such a value is corrupt, and
// it would wreck the filter state for a long time.
constexpr double kMaxAbsValue = 1e6;
// The low-pass is skipped below 2.2 x cutoff: a stream that slow has (almost) nothing above
// the cutoff left to remove, and the design would sit on the Nyquist frequency.
constexpr double kMinRatePerCutoff = 2.2;
constexpr std::size_t kMaxQueuedGaps = 64;
constexpr double kOutputQueue_s = 10;  // seconds of frames kept for a consumer that is late

bool positive_finite(double x) { return std::isfinite(x) && x > 0; }

std::size_t samples_in(double seconds, double rate_hz) {
  return static_cast<std::size_t>(std::ceil(seconds * rate_hz));
}

// Grid values a stream holds while the others catch up: twice the longest wait, plus a
// gap's worth that one sample may complete at once.
std::size_t join_capacity(const ConditioningSettings& s) {
  return 2 * samples_in(s.stream_wait_s + s.max_gap_s, s.output_rate_hz) + 8;
}

}  // namespace

std::string_view to_string(ImuStream stream) {
  switch (stream) {
    case ImuStream::Accelerometer: return "accelerometer";
    case ImuStream::Gyroscope: return "gyroscope";
    case ImuStream::Magnetometer: return "magnetometer";
  }
  return "?";
}

double conditioning_delay_s(const ConditioningSettings& settings, double input_rate_hz) {
  double delay_s = (settings.moving_average_samples - 1) / 2.0 / settings.output_rate_hz;
  if (input_rate_hz >= kMinRatePerCutoff * settings.lowpass_cutoff_hz) {
    delay_s += LowpassFilter({input_rate_hz, settings.lowpass_cutoff_hz, settings.lowpass_order}).group_delay_s();
  }
  return delay_s;
}

// --- Stream ---------------------------------------------------------------------------

Conditioner::Stream::Stream(ImuStream kind, bool filtered, const ConditioningSettings& settings, std::size_t capacity)
    : kind_(kind),
      filtered_(filtered),
      settings_(settings),
      smoother_(settings.moving_average_samples),
      resampler_(settings.output_rate_hz, settings.max_gap_s),
      values_(capacity) {}

double Conditioner::Stream::mean_rate_hz() const { return static_cast<double>(intervals_s_.size()) / interval_sum_s_; }

void Conditioner::Stream::add_interval(double dt_s) {
  if (intervals_s_.full()) interval_sum_s_ -= intervals_s_.front();
  intervals_s_.push_back(dt_s);
  interval_sum_s_ += dt_s;
}

void Conditioner::Stream::clear_intervals() {
  intervals_s_.clear();
  interval_sum_s_ = 0;
}

void Conditioner::Stream::follow_rate() {
  if (!designed_rate_hz_) {
    if (intervals_s_.size() >= kWarmupIntervals) design_lowpass(diagnostics_.rate_hz);
    return;
  }
  if (!intervals_s_.full()) return;
  const double change = std::abs(diagnostics_.rate_hz - *designed_rate_hz_) / *designed_rate_hz_;
  if (intervals_since_design_) {
    intervals_since_design_ = false;
    if (change > kRefineTolerance) design_lowpass(diagnostics_.rate_hz);
  } else if (change > kRateChangeTolerance) {
    // The window mixes the old rate and the new: measure the new one alone first.
    ++diagnostics_.rate_changes;
    clear_intervals();
    intervals_since_design_ = true;
  }
}

void Conditioner::Stream::design_lowpass(double rate_hz) {
  designed_rate_hz_ = rate_hz;
  clear_intervals();
  intervals_since_design_ = true;
  lowpass_active_ = rate_hz >= kMinRatePerCutoff * settings_.lowpass_cutoff_hz;
  diagnostics_.lowpass_bypassed = !lowpass_active_;
  if (!lowpass_active_) return;
  lowpass_.set_settings({rate_hz, settings_.lowpass_cutoff_hz, settings_.lowpass_order});
  // Continue from where the old design left the signal rather than ringing from a new start.
  if (last_lowpassed_) lowpass_.prime(*last_lowpassed_);
}

std::optional<Gap> Conditioner::Stream::push(double t_s, const Eigen::Vector3d& value) {
  if (!std::isfinite(t_s) || std::abs(t_s) > Resampler::kMaxAbsTime_s || !value.allFinite() ||
      value.cwiseAbs().maxCoeff() > kMaxAbsValue) {
    ++diagnostics_.invalid_dropped;
    return std::nullopt;
  }
  if (last_t_s_ && !(t_s > *last_t_s_)) {
    ++diagnostics_.out_of_order_dropped;
    return std::nullopt;
  }
  if (last_t_s_ && t_s - *last_t_s_ <= settings_.max_gap_s) add_interval(t_s - *last_t_s_);
  last_t_s_ = t_s;
  ++diagnostics_.accepted;
  if (!intervals_s_.empty()) diagnostics_.rate_hz = mean_rate_hz();
  if (filtered_) {
    follow_rate();
    if (!designed_rate_hz_) {
      ++diagnostics_.warmup_dropped;
      return std::nullopt;
    }
  }

  std::optional<Gap> gap;
  if (resampler_.classify(t_s) == Resampler::Step::AfterGap) {
    gap = Gap{kind_, *resampler_.last_time_s(), t_s};
    ++diagnostics_.gaps;
    lowpass_.reset();
    last_lowpassed_.reset();
    smoother_.reset();
  }
  Eigen::Vector3d input = value;
  if (filtered_ && lowpass_active_) {
    input = lowpass_.update(value);
    last_lowpassed_ = input;
  }
  resampler_.push(t_s, input, [this](GridSample g) {
    if (filtered_) g.value = smoother_.update(g.value);
    if (!values_.push_back(g)) ++values_dropped_;
  });
  return gap;
}

double Conditioner::Stream::frontier_s() const {
  return resampler_.last_time_s().value_or(-std::numeric_limits<double>::infinity());
}

// --- Conditioner ----------------------------------------------------------------------

Conditioner::Conditioner(const ConditioningSettings& settings) { set_settings(settings); }

void Conditioner::set_settings(const ConditioningSettings& settings) {
  const double all[] = {settings.output_rate_hz, settings.lowpass_cutoff_hz, settings.max_gap_s,
                        settings.stream_wait_s};
  for (double x : all) {
    if (!positive_finite(x)) throw std::invalid_argument("conditioning rates and times must be positive and finite");
  }
  if (settings.output_rate_hz > Resampler::kMaxRate_hz) {
    throw std::invalid_argument("conditioning output rate must be at most 1 MHz");
  }
  if (!(settings.lowpass_cutoff_hz < settings.output_rate_hz / 2)) {
    throw std::invalid_argument("conditioning low-pass cutoff must lie below half the output rate");
  }
  if (settings.lowpass_order < 1 || settings.lowpass_order > LowpassFilter::kMaxOrder) {
    throw std::invalid_argument("conditioning low-pass order must be 1 to 8");
  }
  if (settings.moving_average_samples < 1 || settings.moving_average_samples > MovingAverage::kMaxSamples) {
    throw std::invalid_argument("conditioning moving average must be 1 to 1000 samples");
  }
  if (settings.max_gap_s + settings.stream_wait_s > 10) {
    throw std::invalid_argument("conditioning gap and wait must add up to at most 10 s");
  }
  settings_ = settings;
  reset();
}

void Conditioner::reset() {
  const std::size_t capacity = join_capacity(settings_);
  streams_.clear();
  streams_.emplace_back(ImuStream::Accelerometer, true, settings_, capacity);
  streams_.emplace_back(ImuStream::Gyroscope, true, settings_, capacity);
  streams_.emplace_back(ImuStream::Magnetometer, false, settings_, capacity);
  pending_ = RingBuffer<GridSample>(capacity);
  output_ = RingBuffer<ImuFrame>(samples_in(kOutputQueue_s, settings_.output_rate_hz));
  gaps_ = RingBuffer<Gap>(kMaxQueuedGaps);
  counters_ = ConditionerDiagnostics{};
}

void Conditioner::push_accelerometer(double t_s, const Eigen::Vector3d& acc_mps2) {
  push(streams_[static_cast<int>(ImuStream::Accelerometer)], t_s, acc_mps2);
}

void Conditioner::push_gyroscope(double t_s, const Eigen::Vector3d& gyro_radps) {
  push(streams_[static_cast<int>(ImuStream::Gyroscope)], t_s, gyro_radps);
}

void Conditioner::push_magnetometer(double t_s, const Eigen::Vector3d& mag_ut) {
  push(streams_[static_cast<int>(ImuStream::Magnetometer)], t_s, mag_ut);
}

void Conditioner::push(Stream& stream, double t_s, const Eigen::Vector3d& value) {
  if (auto gap = stream.push(t_s, value)) {
    if (!gaps_.push_back(*gap)) ++counters_.gaps_dropped;
  }
  RingBuffer<GridSample>& acc = streams_[static_cast<int>(ImuStream::Accelerometer)].values();
  for (; !acc.empty(); acc.pop_front()) {
    if (pending_.full()) release_oldest(true);  // not reached with join_capacity(); stays bounded
    pending_.push_back(acc.front());
  }
  while (!pending_.empty() && release_oldest(false)) {
  }
}

bool Conditioner::release_oldest(bool force) {
  const GridSample& acc = pending_.front();
  ImuFrame frame;
  frame.t_s = static_cast<double>(acc.index) / settings_.output_rate_hz;
  frame.acc = acc.value;
  force =
      force || streams_[static_cast<int>(ImuStream::Accelerometer)].frontier_s() > frame.t_s + settings_.stream_wait_s;
  // Another stream is settled for this grid point when it has its value, has moved past it
  // (a gap in it), or the wait is over.
  for (ImuStream kind : {ImuStream::Gyroscope, ImuStream::Magnetometer}) {
    Stream& s = streams_[static_cast<int>(kind)];
    RingBuffer<GridSample>& values = s.values();
    while (!values.empty() && values.front().index < acc.index) values.pop_front();  // no frame there
    if (values.empty() && s.frontier_s() < frame.t_s && !force) return false;
  }
  for (ImuStream kind : {ImuStream::Gyroscope, ImuStream::Magnetometer}) {
    RingBuffer<GridSample>& values = streams_[static_cast<int>(kind)].values();
    const bool has_value = !values.empty() && values.front().index == acc.index;
    if (kind == ImuStream::Gyroscope) {
      frame.has_gyro = has_value;
      if (has_value) frame.gyro = values.front().value;
    } else {
      frame.has_mag = has_value;
      if (has_value) frame.mag = values.front().value;
    }
    if (has_value) values.pop_front();
  }
  ++counters_.frames;
  if (!frame.has_gyro) ++counters_.frames_without_gyro;
  if (!frame.has_mag) ++counters_.frames_without_mag;
  if (!output_.push_back(frame)) ++counters_.frames_dropped;
  pending_.pop_front();
  return true;
}

void Conditioner::finish() {
  while (!pending_.empty()) release_oldest(true);
}

bool Conditioner::pop(ImuFrame& frame) {
  if (output_.empty()) return false;
  frame = output_.front();
  output_.pop_front();
  return true;
}

bool Conditioner::pop_gap(Gap& gap) {
  if (gaps_.empty()) return false;
  gap = gaps_.front();
  gaps_.pop_front();
  return true;
}

ConditionerDiagnostics Conditioner::diagnostics() const {
  ConditionerDiagnostics d = counters_;
  d.accelerometer = streams_[static_cast<int>(ImuStream::Accelerometer)].diagnostics();
  d.gyroscope = streams_[static_cast<int>(ImuStream::Gyroscope)].diagnostics();
  d.magnetometer = streams_[static_cast<int>(ImuStream::Magnetometer)].diagnostics();
  d.stream_values_dropped = streams_[static_cast<int>(ImuStream::Gyroscope)].values_dropped() +
                            streams_[static_cast<int>(ImuStream::Magnetometer)].values_dropped();
  return d;
}

std::vector<ImuFrame> condition_recording(const Recording& recording, const ConditioningSettings& settings) {
  Conditioner conditioner(settings);
  std::vector<ImuFrame> frames;
  ImuFrame frame;
  const auto drain = [&] {
    while (conditioner.pop(frame)) frames.push_back(frame);
  };
  for (const RawSample& s : interleave_samples(recording)) {
    switch (s.sensor) {
      case SensorType::Accelerometer: conditioner.push_accelerometer(s.t_s, s.value); break;
      case SensorType::Gyroscope: conditioner.push_gyroscope(s.t_s, s.value); break;
      case SensorType::Magnetometer: conditioner.push_magnetometer(s.t_s, s.value); break;
      case SensorType::Pressure: continue;
    }
    drain();
  }
  conditioner.finish();
  drain();
  return frames;
}

}  // namespace pdr

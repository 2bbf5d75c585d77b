#pragma once
// Signal conditioning: raw, irregular and possibly hostile sensor samples in, ImuFrames on one
// fixed-rate grid out. Streaming (one sample in, whatever output is ready out), causal and
// bounded in memory, because the daemon runs it live; offline tools feed it a whole
// recording in time order through condition_recording(), so offline = live.
//
// Per stream: drop invalid and out-of-order samples -> measure the stream's own rate (mean of
// recent intervals: unbiased whatever the jitter) -> Butterworth low-pass designed for that rate (accelerometer and
// gyroscope; re-designed when the rate moves) -> linear interpolation onto the grid
// k / output_rate_hz on the sensor clock -> moving average on the grid (accelerometer and
// gyroscope). The magnetometer is only resampled: ImuFrame::mag stays as measured, and it is
// calibrated downstream.
//
// Delay (group delay at low frequencies, checked by the ConditioningTest suite): with the
// defaults, the accelerometer and gyroscope lag the true signal by the Butterworth's 25.6 ms
// (input at 100 Hz) to 27.6 ms (400 Hz), 27.2 ms for tyrex's 200 Hz, plus the moving
// average's 20 ms (5 samples at 100 Hz): 46-48 ms, about 5 grid samples. The magnetometer is
// not delayed. conditioning_delay_s() gives the figure for any settings and input rate; step
// timing can subtract it.
//
// Frames are driven by the accelerometer: a grid point gets a frame when the accelerometer
// covers it. The gyroscope and magnetometer values join it by grid index; a frame waits at
// most stream_wait_s (on the sensor clock, measured by the accelerometer's progress) for a
// lagging stream, then goes out with has_gyro / has_mag false, so a missing stream never
// blocks. After a gap, frames resume at the first grid point after it: a consumer sees a
// jump of more than one grid period in ImuFrame::t_s, and pop_gap() says which stream and when.

#include <Eigen/Core>
#include <cstddef>
#include <optional>
#include <string_view>
#include <vector>

#include "core/imu_frame.hpp"
#include "core/lowpass_filter.hpp"
#include "core/moving_average.hpp"
#include "core/recording.hpp"
#include "core/resampler.hpp"
#include "core/ring_buffer.hpp"

namespace pdr {

struct ConditioningSettings {
  double output_rate_hz = 100;     // Hz: the grid; frame times are integer multiples of 1/rate
  double lowpass_cutoff_hz = 15;   // Hz: -3 dB point of the Butterworth low-pass (the paper's)
  int lowpass_order = 4;           // 1..8; 4 = two biquads, 24 dB per octave
  int moving_average_samples = 5;  // grid samples of the smoother (50 ms at 100 Hz; its first
                                   // null is at 20 Hz, it keeps 98% of a 2 Hz step rhythm)
  double max_gap_s = 0.2;          // seconds: a longer interval between two samples of a
                                   // stream is a gap, never interpolated across
  double stream_wait_s = 0.5;      // seconds of sensor clock a frame waits for a lagging
                                   // gyroscope or magnetometer (a phone may deliver each sensor
                                   // in its own batch) before it goes out without it
};

inline constexpr ConditioningSettings kDefaultConditioningSettings{};

enum class ImuStream { Accelerometer, Gyroscope, Magnetometer };
std::string_view to_string(ImuStream stream);

/// An interval of one stream with no samples for longer than max_gap_s.
struct Gap {
  ImuStream stream = ImuStream::Accelerometer;
  double start_s = 0;  // sensor clock: the last sample before the gap
  double end_s = 0;    // sensor clock: the first sample after it (the stream restarts there)

  template <class A>
  void visit_state(A& a) {
    a(stream, start_s, end_s);
  }
};

struct StreamDiagnostics {
  std::size_t accepted = 0;              // samples used
  std::size_t invalid_dropped = 0;       // non-finite or absurd time or value
  std::size_t out_of_order_dropped = 0;  // time not after the previous sample's (duplicates too)
  std::size_t warmup_dropped = 0;        // the stream's first samples, spent measuring its rate
  std::size_t gaps = 0;
  std::size_t rate_changes = 0;   // times the measured rate moved by over 15% (each
                                  // re-designs the low-pass once re-measured)
  double rate_hz = 0;             // from the mean of recent intervals; 0 until measured
  bool lowpass_bypassed = false;  // rate below 2.2 x cutoff: nothing left to remove

  template <class A>
  void visit_state(A& a) {
    a(accepted, invalid_dropped, out_of_order_dropped, warmup_dropped, gaps, rate_changes, rate_hz, lowpass_bypassed);
  }
};

struct ConditionerDiagnostics {
  StreamDiagnostics accelerometer, gyroscope, magnetometer;
  std::size_t frames = 0;  // frames made
  std::size_t frames_without_gyro = 0;
  std::size_t frames_without_mag = 0;
  std::size_t frames_dropped = 0;         // output queue full: nobody pops
  std::size_t gaps_dropped = 0;           // gap queue full: nobody pops
  std::size_t stream_values_dropped = 0;  // gyroscope or magnetometer values that ran too far

  template <class A>
  void visit_state(A& a) {
    a(accelerometer, gyroscope, magnetometer, frames, frames_without_gyro, frames_without_mag, frames_dropped,
      gaps_dropped, stream_values_dropped);
  }
  // ahead of the accelerometer
};

/// The conditioning delay of a slowly varying accelerometer or gyroscope signal, seconds,
/// for a stream arriving at input_rate_hz (Butterworth group delay at that rate plus the
/// moving average's on the grid).
double conditioning_delay_s(const ConditioningSettings& settings, double input_rate_hz);

class Conditioner {
 public:
  explicit Conditioner(const ConditioningSettings& settings = kDefaultConditioningSettings);

  /// Checks, derives the internal form and restarts. Throws std::invalid_argument unless
  /// every rate and time is positive and finite, the cutoff lies below half the output rate
  /// (the smoothed grid would alias otherwise), the order is 1..8 and the moving average
  /// 1..1000 samples.
  void set_settings(const ConditioningSettings& settings);
  const ConditioningSettings& settings() const { return settings_; }

  /// Forgets every sample, queued output and counter.
  void reset();

  /// One sample in: sensor clock seconds, device axes. Never throws; invalid samples are
  /// dropped and counted.
  void push_accelerometer(double t_s, const Eigen::Vector3d& acc_mps2);  // m/s^2 with gravity
  void push_gyroscope(double t_s, const Eigen::Vector3d& gyro_radps);    // rad/s
  void push_magnetometer(double t_s, const Eigen::Vector3d& mag_ut);     // microtesla

  /// The end of the input: frames still waiting for a stream go out without it.
  void finish();

  /// The next frame, in time order; false when none is ready.
  bool pop(ImuFrame& frame);
  /// The next gap notice, in the order found; false when none.
  bool pop_gap(Gap& gap);

  ConditionerDiagnostics diagnostics() const;

  /// Every member that changes, for core/state_archive.
  template <class A>
  void visit_state(A& a) {
    a(streams_, pending_, output_, gaps_, counters_);
  }

 private:
  // One sensor's chain, from raw samples to smoothed values on the grid.
  class Stream {
   public:
    Stream(ImuStream kind, bool filtered, const ConditioningSettings& settings, std::size_t capacity);
    /// A gap when this sample ends one.
    std::optional<Gap> push(double t_s, const Eigen::Vector3d& value);
    /// Grid values made and not yet joined, oldest first.
    RingBuffer<GridSample>& values() { return values_; }
    /// Grid points up to this time have been made (or never will be); -inf before any.
    double frontier_s() const;
    const StreamDiagnostics& diagnostics() const { return diagnostics_; }
    std::size_t values_dropped() const { return values_dropped_; }

    template <class A>
    void visit_state(A& a) {
      a(last_t_s_, intervals_s_, interval_sum_s_, designed_rate_hz_, intervals_since_design_, lowpass_active_, lowpass_,
        last_lowpassed_, smoother_, resampler_, values_, values_dropped_, diagnostics_);
    }

   private:
    // The rate is the mean of up to kRateWindow intervals (gaps excluded), which timestamp
    // jitter cannot bias (phones batch samples: oxford-steps intervals spread 1-8 ms). The
    // low-pass is designed from the first kWarmupIntervals, then refined from kRateWindow
    // intervals measured since (when off by kRefineTolerance). When the sliding mean moves
    // by kRateChangeTolerance, the new rate is measured afresh over kRateWindow intervals
    // before the redesign, so one change is one redesign.
    static constexpr std::size_t kRateWindow = 256;
    static constexpr std::size_t kWarmupIntervals = 8;
    static constexpr double kRefineTolerance = 0.02;
    static constexpr double kRateChangeTolerance = 0.15;

    void design_lowpass(double rate_hz);
    void follow_rate();
    double mean_rate_hz() const;
    void add_interval(double dt_s);
    void clear_intervals();

    ImuStream kind_;
    bool filtered_;  // low-pass and moving average (accelerometer, gyroscope)
    ConditioningSettings settings_;
    std::optional<double> last_t_s_;
    RingBuffer<double> intervals_s_{kRateWindow};
    double interval_sum_s_ = 0;  // of intervals_s_, kept as they come and go (per sample: O(1))
    std::optional<double> designed_rate_hz_;
    bool intervals_since_design_ = false;  // intervals_s_ holds only intervals after the design
    bool lowpass_active_ = false;
    LowpassFilter lowpass_;
    std::optional<Eigen::Vector3d> last_lowpassed_;
    MovingAverage smoother_;
    Resampler resampler_;
    RingBuffer<GridSample> values_;
    std::size_t values_dropped_ = 0;
    StreamDiagnostics diagnostics_;
  };

  void push(Stream& stream, double t_s, const Eigen::Vector3d& value);
  // Joins the oldest pending grid point with the other streams and queues the frame; false
  // when it must still wait for one of them (never when `force`).
  bool release_oldest(bool force);

  ConditioningSettings settings_;
  std::vector<Stream> streams_;     // indexed by ImuStream
  RingBuffer<GridSample> pending_;  // accelerometer grid values waiting for the other streams
  RingBuffer<ImuFrame> output_;
  RingBuffer<Gap> gaps_;
  ConditionerDiagnostics counters_;  // frame counters; stream counters live in the streams
};

/// Conditions a whole recording through the streaming Conditioner, samples fed in time order.
std::vector<ImuFrame> condition_recording(const Recording& recording,
                                          const ConditioningSettings& settings = kDefaultConditioningSettings);

}  // namespace pdr

#pragma once
// Streaming step detector: peaks of the conditioned acceleration magnitude, driven by the
// current motion mode. The paper's three modules (candidate peaks above an adaptive
// threshold, adjacent-peak selection, interval check) plus a walk gate: after a pause, only
// a regular row of peaks whose shape repeats stride after stride starts a walk, so a phone
// being taken out or put away is not counted. The gate holds the peaks since the pause and
// slides over them; when a row qualifies, it and the held peaks just before it that keep its
// cadence (the walk's first steps) are given out, the handling before them is not.
//
// One frame in, at most one event out. Causal, with a latency of half the smoothing window
// plus one minimum interval (more for the first peaks of a walk, which wait for the gate);
// bounded memory, no heap after construction.
//
// Peaks per step or per stride: in every placement measured (oxford-steps: hand, front and
// back pocket, purse, neck pouch, arm band; tyrex-attitude: texting, phoning, swinging, front
// and back pocket) the smoothed |acc| peaks once per step: each heel strike shakes the whole
// body, and a swinging hand passes the bottom of its arc twice per stride. Taking one peak as
// a stride (the paper's rule for Swinging and Pocket) double counts there (`pdr eval steps`
// measures both rules). So by default peaks are steps and, in Swinging and Pocket, two of them
// make one stride event of two steps; StrideRule::PeakIsStride keeps the paper's rule. Where
// the gyroscope measures the stride (core/gyro_stride_period) it corrects both ways: a gap
// that matches it is one stride whose |acc| peaked once (a slow swinging walk), not a pause;
// two peaks closer than three quarters of it are one step (a swing's second peak).

#include <array>
#include <cstddef>
#include <optional>
#include <vector>

#include "core/gyro_stride_period.hpp"
#include "core/imu_frame.hpp"
#include "core/motion_mode.hpp"

namespace pdr {

/// One detected step, or one stride of two steps (Swinging, Pocket: see peak_is_stride).
struct StepEvent {
  double t_s = 0;           // sensor clock, seconds: time of the (last) acceleration peak,
                            // as seen in the conditioned frames (their delay is not removed)
  int steps = 1;            // 1, or 2 for a stride
  double period_s = 0;      // seconds this event covers: the time since the previous peak(s),
                            // or a fallback after a pause (see StepDetectorSettings)
  double acc_variance = 0;  // (m/s^2)^2: variance of |acc| over the period

  template <class A>
  void visit_state(A& a) {
    a(t_s, steps, period_s, acc_variance);
  }
};

enum class StrideRule {
  PairStepPeaks,  // peaks are steps; in stride poses two consecutive ones make a stride event
  PeakIsStride,   // the paper: in stride poses one peak is a stride, minimum interval doubled
};

struct StepDetectorSettings {
  double sample_rate_hz = 100;          // Hz: the conditioned grid (core/conditioning)
  double smoothing_window_s = 0.2;      // seconds: centred moving average of |acc| before the peak
                                        // search (compensated in t_s). Its first null is at 5 Hz,
                                        // the fastest steps: it merges a heel strike's sub-peaks
  double stats_time_constant_s = 1.0;   // seconds: running mean and deviation of the smoothed
                                        // |acc|; short enough to follow a pose change
  double threshold_deviations = 0.5;    // a peak must rise this many running deviations above
                                        // the running mean ...
  double min_peak_rise_mps2 = 0.3;      // m/s^2: ... and at least this much (sensor noise of a
                                        // phone at rest is below 0.05 after conditioning)
  double min_step_interval_s = 0.2;     // seconds: steps are below 5 Hz. Also the adjacent-peak
                                        // window: of two peaks closer than this keep the larger
  double max_step_period_s = 1.2;       // seconds per step: a longer gap between peaks is a pause,
                                        // and the period falls back to the last one (or nominal)
  double nominal_step_period_s = 0.55;  // seconds per step: period of a walk's first step
  double max_frame_gap_s = 0.5;         // seconds: a longer gap in the frames, or time going
                                        // backwards, restarts the signal history
  int min_walk_peaks = 5;               // a walk (re)starts only after this many peaks in a
                                        // regular row (1 = off); the row's peaks, and the held ones
                                        // before it that keep its cadence, are then all given out
  double max_interval_ratio = 1.3;      // "regular": every interval spanning two peaks (one
                                        // stride) is within this factor of the row's mean. Single
                                        // intervals are not compared: a phone in a back pocket
                                        // peaks early in one step and late in the other (a short
                                        // interval, then a long one)
  double min_stride_correlation = 0.5;  // ... and the smoothed |acc| over the row repeats itself
                                        // one stride (two steps) later: normalised correlation at
                                        // least this (-1 = off). oxford-steps: rows of walking
                                        // measure close to 1, hardly ever below this; a walk's
                                        // first row may; a phone being handled (taken out,
                                        // pocketed) has bursts at step-like intervals but no
                                        // repeating shape: around 0, well below this. A first
                                        // row below it is not lost: the gate slides on
  StrideRule stride_rule = StrideRule::PairStepPeaks;
};

inline constexpr StepDetectorSettings kDefaultStepDetectorSettings{};

class StepDetector {
 public:
  /// Internals by value, for diagnostics and tests.
  struct InternalState {
    double mean_mps2 = 0;             // running mean of the smoothed |acc|
    double deviation_mps2 = 0;        // running standard deviation of the smoothed |acc|
    double threshold_mps2 = 0;        // a candidate peak must exceed this
    bool walking = false;             // the walk gate is open
    std::size_t rejected_frames = 0;  // frames with non-finite time or acceleration
  };

  explicit StepDetector(const StepDetectorSettings& settings = kDefaultStepDetectorSettings);

  /// Derives the internal form and restarts (the mode is kept). Throws std::invalid_argument
  /// for settings that are not positive and finite, or whose windows exceed the history.
  void set_settings(const StepDetectorSettings& settings);

  /// The mode from the recognizer or forced. No steps while Still: its peaks are held, and
  /// once the mode moves they are given out if the walk gate finds them the walk's first
  /// steps (a recognizer sees a walk a window late). In Swinging and Pocket
  /// events are strides of two steps. The running statistics carry on through a pose change:
  /// restarting them in the middle of the handling transient (where a recognizer switches)
  /// measured worse than letting them follow within a time constant.
  void set_mode(MotionMode mode);
  MotionMode mode() const { return mode_; }

  /// Frames must come in time order on a fixed grid (sample_rate_hz). Frames with a
  /// non-finite time or acceleration are skipped and counted. When a walk is confirmed its
  /// first peaks come out one per frame, each with its own (earlier) time.
  std::optional<StepEvent> update(const ImuFrame& frame);

  /// The end of the stream: every event not given out yet, including the peak still waiting
  /// for its adjacent-peak window. Peaks of an unconfirmed walk are dropped.
  std::vector<StepEvent> finish();

  /// Forgets the signal history and the walk (the mode and the rejected-frame count are kept).
  void reset();

  InternalState internal_state() const;

  // Ring buffers of |acc| and its smoothed value (m/s^2) and frame times; enough for a
  // stride's variance, and for a regular row of min_walk_peaks slow steps, at 100 Hz. No event
  // is given out later than this many frames after its peak (the walk gate's row must lie in
  // the history, and the held peaks before it are given out only as far back as it reaches).
  static constexpr std::size_t kHistory = 1024;

  /// Every member that changes, for core/state_archive.
  template <class A>
  void visit_state(A& a) {
    a(mode_, magnitude_, smoothed_, time_s_, gyro_stride_, count_, history_start_, last_frame_t_s_, stats_count_, mean_,
      variance_, smoothed_count_, previous_, before_previous_, previous_t_s_, armed_, pending_, last_peak_t_s_,
      last_peak_index_, last_step_period_s_, walking_, provisional_, provisional_count_, half_stride_, out_, out_head_,
      out_count_, rejected_frames_);
  }

 private:
  static constexpr int kMaxHeldPeaks = 12;  // peaks held by the walk gate; bounds min_walk_peaks

  struct Peak {
    double t_s = 0;
    double value_mps2 = 0;
    std::size_t index = 0;     // sample index of the peak in the ring buffer's numbering
    bool stride_pose = false;  // the pose at the peak makes events strides

    template <class A>
    void visit_state(A& a) {
      a(t_s, value_mps2, index, stride_pose);
    }
  };
  // An event with what merging two of them into a stride needs.
  struct Piece {
    StepEvent event;
    bool stride_pose = false;
    double acc_mean = 0;  // m/s^2 over the period
    double samples = 0;
    std::size_t index = 0;  // of the peak, as in Peak

    template <class A>
    void visit_state(A& a) {
      a(event, stride_pose, acc_mean, samples, index);
    }
  };

  double threshold() const;
  double interval_for(const Peak& peak) const;
  int steps_of(const Peak& peak) const;
  // In Swinging and Pocket, a gap of up to two maximal step periods after the previous peak
  // that the gyroscope's stride period matches: the peak is a whole stride (one |acc| hump per
  // stride), not the first step after a pause.
  bool gap_is_one_stride(const Peak& peak, double gap_s) const;
  // The adjacent-peak window of `peak` has passed: it becomes an event, through the walk gate.
  void confirm(const Peak& peak);
  // Walk gate: the last min_walk_peaks held peaks are a regular row of steps.
  bool held_row_is_walk() const;
  bool keeps_cadence(double span_s, double mean_span_s) const;
  // Normalised correlation of the smoothed |acc| over samples [first, last] with itself `lag`
  // samples later; -1 when the history does not hold them.
  double correlation(std::size_t first, std::size_t last, std::size_t lag) const;
  std::size_t oldest_sample() const;  // the oldest index the history still holds
  // Out of the gate: pairing into strides where the pose asks for it, then the output queue.
  void give_out(const Piece& piece);
  void flush_half_stride();
  void queue(const StepEvent& event);
  std::optional<StepEvent> next_out();
  void restart_signal();  // the signal history only (after a gap in the frames)

  StepDetectorSettings settings_;
  MotionMode mode_;
  std::size_t window_samples_ = 1;  // odd

  std::array<double, kHistory> magnitude_{};
  std::array<double, kHistory> smoothed_{};  // at the index of the smoothing window's centre
  std::array<double, kHistory> time_s_{};
  GyroStridePeriod gyro_stride_;  // restarts with the signal history, and without a gyroscope
  // Sample indices run on through restarts of the signal history, so that a held peak's
  // index never points at samples of a later signal.
  std::size_t count_ = 0;          // samples pushed
  std::size_t history_start_ = 0;  // index of the first sample since the last restart
  std::optional<double> last_frame_t_s_;

  // Running statistics of the smoothed magnitude.
  std::size_t stats_count_ = 0;
  double mean_ = 0;
  double variance_ = 0;

  // The last two smoothed samples, to spot a local maximum one sample late.
  std::size_t smoothed_count_ = 0;
  double previous_ = 0, before_previous_ = 0;
  double previous_t_s_ = 0;
  bool armed_ = true;  // the signal fell below the mean since the last accepted peak

  std::optional<Peak> pending_;
  std::optional<double> last_peak_t_s_;
  std::optional<std::size_t> last_peak_index_;
  std::optional<double> last_step_period_s_;  // per step, of the last event not after a pause

  // Walk gate: peaks since the last pause, of a walk not yet confirmed (the oldest first).
  bool walking_ = false;
  std::array<Piece, kMaxHeldPeaks> provisional_{};
  int provisional_count_ = 0;

  std::optional<Piece> half_stride_;                // the first step of a stride being paired
  std::array<StepEvent, kMaxHeldPeaks + 2> out_{};  // ring of events ready to give out
  std::size_t out_head_ = 0, out_count_ = 0;

  std::size_t rejected_frames_ = 0;
};

}  // namespace pdr

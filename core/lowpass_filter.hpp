#pragma once
// Butterworth low-pass filter for three-axis samples, designed for the rate it actually runs
// at: the analogue prototype is mapped with the bilinear transform, pre-warped so that the
// -3 dB point lands exactly on cutoff_hz. Realised as second-order sections (biquads,
// transposed direct form II) plus one first-order section for an odd order.
//
// Causal. The delay it adds is group_delay_s() at low frequencies: 2.61 / (2 pi cutoff) for
// the analogue 4th order, 27.7 ms at 15 Hz; after the bilinear transform 25.6 ms when it runs
// at 100 Hz, 27.2 ms at 200 Hz, 27.6 ms at 400 Hz.

#include <Eigen/Core>
#include <array>

namespace pdr {

struct LowpassSettings {
  double sample_rate_hz = 100;  // Hz: rate of the samples given to update()
  double cutoff_hz = 15;        // Hz: -3 dB point; must lie below sample_rate_hz / 2
  int order = 4;                // 1..kMaxOrder; order 4 = two biquads, 24 dB per octave

  template <class A>
  void visit_state(A& a) {
    a(sample_rate_hz, cutoff_hz, order);
  }
};

inline constexpr LowpassSettings kDefaultLowpassSettings{};

class LowpassFilter {
 public:
  static constexpr int kMaxOrder = 8;

  explicit LowpassFilter(const LowpassSettings& settings = kDefaultLowpassSettings);

  /// Designs the sections and restarts. Throws std::invalid_argument unless the rate and
  /// cutoff are positive and finite, the cutoff is below half the rate and the order is 1..8.
  void set_settings(const LowpassSettings& settings);
  const LowpassSettings& settings() const { return settings_; }

  /// Forgets the signal: the next update() starts the filter at rest on that sample.
  void reset() { primed_ = false; }

  /// Puts every section in the steady state of a constant input `value`, so that the
  /// output starts there instead of ringing up from zero (gravity is 9.8 m/s^2 from t = 0).
  void prime(const Eigen::Vector3d& value);

  /// One sample in (unit of the stream), the filtered sample out.
  Eigen::Vector3d update(const Eigen::Vector3d& x);

  /// |H| at `frequency_hz`, from the designed coefficients.
  double gain_at(double frequency_hz) const;

  /// Group delay at DC, seconds: the lag of a slowly varying signal.
  double group_delay_s() const;

  /// Every member that changes, for core/state_archive.
  template <class A>
  void visit_state(A& a) {
    a(settings_, sections_, section_count_, state_, primed_);
  }

 private:
  struct Section {  // y = (b0 + b1 z^-1 + b2 z^-2) / (1 + a1 z^-1 + a2 z^-2) x
    double b0 = 1, b1 = 0, b2 = 0, a1 = 0, a2 = 0;
    template <class A>
    void visit_state(A& a) {
      a(b0, b1, b2, a1, a2);
    }
  };
  static constexpr int kMaxSections = (kMaxOrder + 1) / 2;

  LowpassSettings settings_;
  std::array<Section, kMaxSections> sections_{};
  int section_count_ = 0;
  std::array<std::array<Eigen::Vector3d, 2>, kMaxSections> state_{};  // s1, s2 per section
  bool primed_ = false;
};

}  // namespace pdr

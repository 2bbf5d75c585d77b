#pragma once
// UTC for a phone's sensor clock. Phones stamp samples with a clock of their own (Android's
// since boot, most apps'), or with UTC (Sensor Logger's, HyperIMU's timestamps). A batch reaches
// pdrd after its newest sample was taken, never before, so receive time minus sensor time
// over-estimates the clock's offset by the batch's latency: the smallest difference seen is
// the best estimate. A difference within kPhoneUtc_s of zero is a phone that sends UTC, and its
// own clock is taken as it is. A difference that grows by more than kJump_s is a clock that
// jumped back or restarted: the mapping starts again from it.

#include <optional>

namespace pdr::server {

class StreamClock {
 public:
  static constexpr double kPhoneUtc_s = 300;  // a phone clock this near UTC sends UTC
  static constexpr double kJump_s = 30;       // far beyond any batch's latency

  /// A batch whose newest sample is at `sensor_t_s` was received at `received_unix_s`.
  /// Non-finite times are ignored.
  void on_batch(double sensor_t_s, double received_unix_s);
  /// UTC seconds of a sensor time; nullopt before the first batch.
  std::optional<double> unix_s(double sensor_t_s) const;
  /// A new phone session: its clock may be another.
  void reset() { offset_s_.reset(); }

 private:
  std::optional<double> offset_s_;  // UTC minus sensor clock
};

}  // namespace pdr::server

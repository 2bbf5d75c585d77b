#include "server/stream_clock.hpp"

#include <cmath>

namespace pdr::server {

void StreamClock::on_batch(double sensor_t_s, double received_unix_s) {
  if (!std::isfinite(sensor_t_s) || !std::isfinite(received_unix_s)) return;
  double offset = received_unix_s - sensor_t_s;
  if (std::abs(offset) <= kPhoneUtc_s) offset = 0;
  if (!offset_s_ || offset < *offset_s_ || offset > *offset_s_ + kJump_s) offset_s_ = offset;
}

std::optional<double> StreamClock::unix_s(double sensor_t_s) const {
  if (!offset_s_ || !std::isfinite(sensor_t_s)) return std::nullopt;
  return sensor_t_s + *offset_s_;
}

}  // namespace pdr::server

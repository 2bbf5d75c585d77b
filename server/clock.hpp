#pragma once
// Time helpers the daemon's files share. Settings give durations in seconds (a double);
// timers and deadlines take steady_clock durations; users and the store see wall-clock time.

#include <chrono>

namespace pdr::server {

/// `s` seconds as a steady_clock duration.
inline std::chrono::steady_clock::duration seconds(double s) {
  return std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(s));
}

/// Now, in seconds since the Unix epoch.
inline double unix_now_s() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

}  // namespace pdr::server

#pragma once
// HyperIMU (Android; ianovir) streams CSV over TCP or UDP: one line per sampling tick,
// the values of the sensors the user ticked, in the app's order, optionally after a
// timestamp (ms since the epoch); lines end with CRLF or '#'. The app sends no names, so
// the order is configuration (pdrd's hyperimu-format). Pure parsing.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "protocol/sample_assembler.hpp"

namespace pdr::protocol {

/// What one line holds, in order.
struct HyperImuFormat {
  struct Sensor {
    std::optional<SensorType> sensor;  // nullopt: a sensor pdrd does not use, skipped
    std::size_t values = 3;
  };
  // The app's optional leading fields, "at the very beginning of the packet" in the app's own
  // description, which does not say in which order: as the format lists them.
  bool timestamp = false;  // ms since the epoch
  bool mac = false;        // the phone's MAC address, passed over
  bool mac_first = false;  // the MAC address comes before the timestamp
  std::vector<Sensor> sensors;
  std::size_t fields() const;
};

/// "timestamp,accelerometer,gyroscope,magnetometer": comma-separated; `timestamp` and `mac`
/// only before the sensors; sensors: accelerometer (acc), gyroscope (gyr), magnetometer (mag,
/// magnetic_field), pressure (pre, barometer), skipN (N values of a sensor pdrd does not use).
/// The app sends three values of every sensor (the pressure in the first, two zeros after
/// it), so a sensor pdrd does not use is skip3. Throws std::invalid_argument naming the bad word.
HyperImuFormat parse_hyperimu_format(std::string_view text);
std::string to_string(const HyperImuFormat& format);

/// One line (without its terminator) -> its readings, all at the line's time: the
/// timestamp (ms -> ns) or, without one, `time_ns_if_untimed`. False, with nothing
/// appended, for a line with the wrong number of fields or a field that is not a finite
/// number (a blank line is not a line: the caller skips it).
bool parse_hyperimu_line(std::string_view line, const HyperImuFormat& format, std::int64_t time_ns_if_untimed,
                         std::vector<AppReading>& out);

/// Why parse_hyperimu_line refused `line`, in words for the log: its count of values against
/// the format's (with the app's option that added values, where the fields show which), or
/// that a value is not a number.
std::string hyperimu_line_problem(std::string_view line, const HyperImuFormat& format);

/// Cuts a byte stream (TCP reads, UDP datagrams) into lines ending in '\n' (an optional
/// '\r' before it) or '#', whatever the read boundaries. A line longer than max_line_bytes
/// is dropped up to its end and counted, so memory stays bounded.
class LineSplitter {
 public:
  static constexpr std::size_t kMaxLineBytes = 4096;

  /// Calls on_line(std::string_view) for each complete non-blank line in order.
  template <class OnLine>
  void feed(std::string_view bytes, OnLine&& on_line) {
    for (char c : bytes) {
      if (c == '\n' || c == '#') {
        if (!discarding_) {
          std::string_view line(partial_);
          while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.remove_suffix(1);
          if (!line.empty()) on_line(line);
        }
        partial_.clear();
        discarding_ = false;
      } else if (!discarding_) {
        if (partial_.size() == kMaxLineBytes) {
          discarding_ = true;
          partial_.clear();
          ++overlong_;
        } else {
          partial_ += c;
        }
      }
    }
  }
  std::size_t overlong() const { return overlong_; }

 private:
  std::string partial_;
  bool discarding_ = false;
  std::size_t overlong_ = 0;
};

}  // namespace pdr::protocol

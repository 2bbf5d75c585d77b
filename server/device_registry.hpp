#pragma once
// What each phone's stream brought and what of it was refused, and why, per device: GET
// /v1/devices shows a person setting up an app "13 values per line, hyperimu-format ...
// expects 11" where otherwise the user would just never appear. Any thread; one mutex, taken
// once per push, line chunk, message or batch, never per sample.

#include <cstddef>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <vector>

namespace pdr::server {

enum class Transport;

struct DeviceReport {
  std::string device;
  std::string user;  // where its readings go
  std::string transport;
  double last_seen_unix_s = 0;
  std::uint64_t accepted = 0;  // samples (apps: readings) taken
  std::uint64_t refused = 0;   // samples, readings, lines or messages refused
  std::string last_error;      // why the last refusal, in words; empty when none
  double last_error_unix_s = 0;
  std::string frames;  // how its axes were read, where the app does not say (Sensor Logger on iOS)
};

/// How often a device's refusals are logged, at most: the first at once, then the count since
/// with the last reason. A phone in the wrong format sends a hundred lines a second.
inline constexpr double kRefusalLogIntervalS = 60;

class DeviceRegistry {
 public:
  /// Devices kept; a new one beyond this replaces the one seen longest ago.
  static constexpr std::size_t kMaxDevices = 10000;

  void accepted(const std::string& device, const std::string& user, Transport transport, std::uint64_t count);
  void refused(const std::string& device, const std::string& user, Transport transport, std::uint64_t count,
               std::string why);
  /// How the device's axes are read, in words.
  void frames(const std::string& device, const std::string& user, Transport transport, std::string how);
  /// Every device, by id.
  std::vector<DeviceReport> reports() const;
  /// pdrd_device_accepted_total and pdrd_device_refused_total, one series per device, in the
  /// Prometheus exposition text.
  std::string render_metrics() const;

 private:
  struct Entry {
    DeviceReport report;
    std::uint64_t refused_unlogged = 0;
    double last_logged_unix_s = -kRefusalLogIntervalS;
  };
  Entry& entry(const std::string& device, const std::string& user, Transport transport, double now);

  mutable std::mutex mutex_;
  std::map<std::string, Entry> devices_;
};

}  // namespace pdr::server

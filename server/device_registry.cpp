#include "server/device_registry.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>

#include "server/clock.hpp"
#include "server/user_session.hpp"

namespace pdr::server {

namespace {

// A label value as the exposition format quotes it.
std::string label_value(const std::string& raw) {
  std::string out;
  for (const char c : raw) {
    if (c == '\\' || c == '"') out += '\\';
    out += c == '\n' ? std::string("\\n") : std::string(1, c);
  }
  return out;
}

}  // namespace

DeviceRegistry::Entry& DeviceRegistry::entry(const std::string& device, const std::string& user, Transport transport,
                                             double now) {
  auto it = devices_.find(device);
  if (it == devices_.end()) {
    if (devices_.size() >= kMaxDevices) {
      devices_.erase(std::min_element(devices_.begin(), devices_.end(), [](const auto& a, const auto& b) {
        return a.second.report.last_seen_unix_s < b.second.report.last_seen_unix_s;
      }));
    }
    it = devices_.emplace(device, Entry{}).first;
    it->second.report.device = device;
  }
  DeviceReport& d = it->second.report;
  d.user = user;
  d.transport = std::string(to_string(transport));
  d.last_seen_unix_s = now;
  return it->second;
}

void DeviceRegistry::accepted(const std::string& device, const std::string& user, Transport transport,
                              std::uint64_t count) {
  const double now = unix_now_s();
  std::lock_guard lock(mutex_);
  entry(device, user, transport, now).report.accepted += count;
}

void DeviceRegistry::refused(const std::string& device, const std::string& user, Transport transport,
                             std::uint64_t count, std::string why) {
  const double now = unix_now_s();
  std::lock_guard lock(mutex_);
  Entry& e = entry(device, user, transport, now);
  e.report.refused += count;
  e.report.last_error = std::move(why);
  e.report.last_error_unix_s = now;
  e.refused_unlogged += count;
  if (e.refused_unlogged > 0 && now - e.last_logged_unix_s >= kRefusalLogIntervalS) {
    spdlog::warn("{} {} ({}): {} refused: {}", e.report.transport, device, user, e.refused_unlogged,
                 e.report.last_error);
    e.refused_unlogged = 0;
    e.last_logged_unix_s = now;
  }
}

void DeviceRegistry::frames(const std::string& device, const std::string& user, Transport transport, std::string how) {
  const double now = unix_now_s();
  std::lock_guard lock(mutex_);
  entry(device, user, transport, now).report.frames = std::move(how);
}

std::vector<DeviceReport> DeviceRegistry::reports() const {
  std::lock_guard lock(mutex_);
  std::vector<DeviceReport> out;
  out.reserve(devices_.size());
  for (const auto& [id, e] : devices_) out.push_back(e.report);
  return out;
}

std::string DeviceRegistry::render_metrics() const {
  std::string accepted =
      "# HELP pdrd_device_accepted_total Samples (phone apps: readings) taken, per device.\n"
      "# TYPE pdrd_device_accepted_total counter\n";
  std::string refused =
      "# HELP pdrd_device_refused_total Samples, readings, lines or messages refused, per device "
      "(why: GET /v1/devices).\n# TYPE pdrd_device_refused_total counter\n";
  std::lock_guard lock(mutex_);
  for (const auto& [id, e] : devices_) {
    const DeviceReport& d = e.report;
    const std::string labels = "{device=\"" + label_value(id) + "\",transport=\"" + label_value(d.transport) + "\"}";
    accepted += "pdrd_device_accepted_total" + labels + " " + std::to_string(d.accepted) + "\n";
    refused += "pdrd_device_refused_total" + labels + " " + std::to_string(d.refused) + "\n";
  }
  return accepted + refused;
}

}  // namespace pdr::server

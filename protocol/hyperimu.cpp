#include "protocol/hyperimu.hpp"

#include <charconv>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "protocol/text_lines.hpp"

namespace pdr::protocol {

std::size_t HyperImuFormat::fields() const {
  std::size_t n = (timestamp ? 1 : 0) + (mac ? 1 : 0);
  for (const auto& s : sensors) n += s.values;
  return n;
}

HyperImuFormat parse_hyperimu_format(std::string_view text) {
  HyperImuFormat format;
  std::vector<std::string_view> words;
  split_fields(text, ',', words);
  for (std::size_t i = 0; i < words.size(); ++i) {
    const std::string_view w = words[i];
    const bool leading = format.sensors.empty();
    if (w == "timestamp" && leading && !format.timestamp) {
      format.timestamp = true;
    } else if (w == "mac" && leading && !format.mac) {
      format.mac = true;
      format.mac_first = !format.timestamp;
    } else if (w == "accelerometer" || w == "acc") {
      format.sensors.push_back({SensorType::Accelerometer, 3});
    } else if (w == "gyroscope" || w == "gyr") {
      format.sensors.push_back({SensorType::Gyroscope, 3});
    } else if (w == "magnetometer" || w == "mag" || w == "magnetic_field") {
      format.sensors.push_back({SensorType::Magnetometer, 3});
    } else if (w == "pressure" || w == "pre" || w == "barometer") {
      format.sensors.push_back({SensorType::Pressure, 3});
    } else if (w.substr(0, 4) == "skip") {
      std::size_t n = 0;
      const auto digits = w.substr(4);
      const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), n);
      if (ec != std::errc() || end != digits.data() + digits.size() || n == 0 || n > 64) {
        throw std::invalid_argument("'" + std::string(w) + "': skipN needs N from 1 to 64");
      }
      format.sensors.push_back({std::nullopt, n});
    } else {
      throw std::invalid_argument("'" + std::string(w) +
                                  "': expected timestamp or mac (before the sensors), accelerometer, gyroscope, "
                                  "magnetometer, pressure or skipN");
    }
  }
  bool accelerometer = false;
  for (const auto& s : format.sensors) accelerometer |= s.sensor == SensorType::Accelerometer;
  if (!accelerometer) throw std::invalid_argument("the accelerometer is needed (add accelerometer)");
  return format;
}

std::string to_string(const HyperImuFormat& format) {
  std::string out;
  if (format.mac && format.mac_first) out = "mac,";
  if (format.timestamp) out += "timestamp,";
  if (format.mac && !format.mac_first) out += "mac,";
  if (!out.empty()) out.pop_back();
  for (const auto& s : format.sensors) {
    if (!out.empty()) out += ',';
    if (!s.sensor) {
      out += "skip" + std::to_string(s.values);
      continue;
    }
    switch (*s.sensor) {
      case SensorType::Accelerometer: out += "accelerometer"; break;
      case SensorType::Gyroscope: out += "gyroscope"; break;
      case SensorType::Magnetometer: out += "magnetometer"; break;
      case SensorType::Pressure: out += "pressure"; break;
    }
  }
  return out;
}

bool parse_hyperimu_line(std::string_view line, const HyperImuFormat& format, std::int64_t time_ns_if_untimed,
                         std::vector<AppReading>& out) {
  std::vector<std::string_view> fields;
  split_fields(line, ',', fields);
  if (fields.size() != format.fields()) return false;
  std::size_t next = 0;
  std::int64_t time_ns = time_ns_if_untimed;
  if (format.mac && format.mac_first) ++next;
  if (format.timestamp) {
    const auto ms = parse_int64(fields[next++]);
    // Beyond this a time in ns no longer fits: not a real clock.
    if (!ms || *ms < 0 || *ms > std::numeric_limits<std::int64_t>::max() / 1'000'000) return false;
    time_ns = *ms * 1'000'000;
  }
  if (format.mac && !format.mac_first) ++next;
  const std::size_t first = out.size();
  for (const auto& s : format.sensors) {
    AppReading r{s.sensor.value_or(SensorType::Accelerometer), time_ns, {0, 0, 0}};
    for (std::size_t k = 0; k < s.values; ++k) {
      const auto v = parse_double(fields[next++]);
      if (!v) {
        out.resize(first);
        return false;
      }
      if (k < 3) r.value[static_cast<Eigen::Index>(k)] = *v;
    }
    if (s.sensor) out.push_back(r);
  }
  return true;
}

namespace {

// What the app's options put into a line that the format does not expect, where the fields
// show it: a MAC address (six hex pairs), an NMEA sentence, a GPS fix's three numbers at the end.
std::string option_hint(const std::vector<std::string_view>& fields, const HyperImuFormat& format) {
  for (const auto f : fields) {
    if (f.rfind("$G", 0) == 0) return " (an NMEA sentence: turn the app's GPS NMEA option off)";
  }
  for (std::size_t i = 0; i < fields.size() && i < 2; ++i) {
    const auto f = fields[i];
    if (f.size() == 17 && f[2] == ':' && f[5] == ':' && fields.size() == format.fields() + 1) {
      return i == 0 ? " (it starts with a MAC address: put mac first in hyperimu-format)"
                    : " (a MAC address after the timestamp: put mac second in hyperimu-format)";
    }
  }
  if (fields.size() == format.fields() + 3) {
    const auto lat = parse_double(fields[fields.size() - 3]), lon = parse_double(fields[fields.size() - 2]);
    // A sensor's three zeros would pass for a fix at 0, 0: not that.
    if (lat && lon && std::abs(*lat) <= 90 && std::abs(*lon) <= 180 && (*lat != 0 || *lon != 0)) {
      return " (3 more at the end, as the app's GPS option adds: turn it off, or end hyperimu-format with skip3)";
    }
  }
  return "";
}

}  // namespace

std::string hyperimu_line_problem(std::string_view line, const HyperImuFormat& format) {
  std::vector<std::string_view> fields;
  split_fields(line, ',', fields);
  if (fields.size() != format.fields()) {
    return std::to_string(fields.size()) + " values per line, hyperimu-format '" + to_string(format) + "' expects " +
           std::to_string(format.fields()) + option_hint(fields, format) +
           ": set hyperimu-format (or the phone's hyperimu-device-formats) to the app's sensors in its order";
  }
  return "a value is not a finite number (or the timestamp not whole ms): '" + std::string(line.substr(0, 200)) + "'";
}

}  // namespace pdr::protocol

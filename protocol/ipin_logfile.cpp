// IPIN competition logfiles from the LOPSI 'GetSensorData' app: '%' header lines, then one
// reading per line "TYPE;AppTimestamp(s);SensorTimestamp(s);values...;Accuracy", and POSI
// ground-truth lines "POSI;Timestamp(s);Counter;Latitude;Longitude;floor;building".
#include <algorithm>
#include <cmath>

#include "core/local_frame.hpp"
#include "protocol/recording_formats.hpp"
#include "protocol/text_lines.hpp"

namespace pdr::protocol {

namespace {

// Tolerance on the norm of the rotation vector's (x, y, z) before w = sqrt(1 - |xyz|^2).
constexpr double kMaxQuaternionVectorNormSquared = 1.0 + 1e-6;

struct Counters {
  explicit Counters(const std::string& file)
      : lines(file),
        acce(file, "ACCE"),
        gyro(file, "GYRO"),
        magn(file, "MAGN"),
        ahrs(file, "AHRS"),
        pres(file, "PRES"),
        posi(file, "POSI") {}
  SkipCounter lines;  // lines that are neither a header nor a 'TYPE;...' reading
  SkipCounter acce, gyro, magn, ahrs, pres, posi;
};

struct Posi {
  double t_s;  // common clock
  GeoPoint where;
  int floor;
};

// Parses fields[i] for each i in `indices` into `out`; false if any is not a finite number.
template <std::size_t N>
bool numbers_at(const std::vector<std::string_view>& fields, const std::size_t (&indices)[N], double (&out)[N]) {
  for (std::size_t k = 0; k < N; ++k) {
    const auto value = parse_double(fields[indices[k]]);
    if (!value) return false;
    out[k] = *value;
  }
  return true;
}

void read_header_line(std::string_view line, Recording& r, std::string& manufacturer, std::string& model) {
  const auto colon = line.find(':');
  if (colon == std::string_view::npos) return;
  const std::string_view key = trim(line.substr(1, colon - 1));
  const std::string value(trim(line.substr(colon + 1)));
  if (key == "Manufacturer") manufacturer = value;
  if (key == "Model") model = value;
  if (key == "API Android version") r.metadata["android_api"] = value;
  // Writers other than the GetSensorData app put the phone on one line:
  // "% Phone: Brand:OPPO Model:PBCM10 AndroidName:8.1.0 APILevel:27".
  if (key == "Phone") {
    for (std::size_t begin = 0; begin < value.size();) {
      const std::size_t end = std::min(value.find(' ', begin), value.size());
      const std::string_view item = std::string_view(value).substr(begin, end - begin);
      const auto separator = item.find(':');
      if (separator != std::string_view::npos) {
        const std::string_view name = item.substr(0, separator), text = item.substr(separator + 1);
        if (name == "Brand") manufacturer = text;
        if (name == "Model") model = text;
        if (name == "APILevel") r.metadata["android_api"] = text;
      }
      begin = end + 1;
    }
  }
}

void to_landmarks(const std::vector<Posi>& points, Recording& r) {
  if (points.empty()) return;
  const GeoPoint origin = points.front().where;
  r.landmark_origin_lat_deg = origin.lat_deg;
  r.landmark_origin_lon_deg = origin.lon_deg;
  for (const auto& p : points) {
    const Eigen::Vector2d east_north_m = to_local(origin, p.where);
    r.landmarks.push_back({p.t_s, east_north_m.x(), east_north_m.y(), p.floor});
  }
}

double median(std::vector<double> values) {
  if (values.empty()) return 0;
  const auto mid = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), mid, values.end());
  return *mid;
}

class Parser {
 public:
  explicit Parser(const SourceFile& file) : file_(file), counters_(file.name) {}

  Recording run() {
    LineReader reader(file_.content);
    std::string manufacturer;
    std::string model;
    while (auto line = reader.next()) {
      const std::string_view text = trim(line->text);
      if (text.empty()) continue;
      if (text.front() == '%') {
        read_header_line(text, r_, manufacturer, model);
        continue;
      }
      if (!is_ipin_reading_line(text)) {
        counters_.lines.skip_malformed(*line, skip_reason::kFieldCount, text);
        continue;
      }
      counters_.lines.accept();
      split_fields(text, ';', fields_);
      // Some writers end lines with ';': an empty last field is not a value.
      if (fields_.size() > 1 && fields_.back().empty()) fields_.pop_back();
      read_reading(*line);
    }
    r_.device = manufacturer.empty() || model.empty() ? manufacturer + model : manufacturer + " " + model;
    r_.common_minus_sensor_s = median(std::move(app_minus_sensor_s_));
    to_landmarks(posi_, r_);
    for (SkipCounter* c : {&counters_.lines, &counters_.acce, &counters_.gyro, &counters_.magn, &counters_.ahrs,
                           &counters_.pres, &counters_.posi}) {
      c->report(r_.problems);
    }
    return std::move(r_);
  }

 private:
  void read_reading(const TextLine& line) {
    const std::string_view type = fields_[0];
    if (type == "ACCE") {
      read_vec3(line, counters_.acce, r_.accelerometer, true);
    } else if (type == "GYRO") {
      read_vec3(line, counters_.gyro, r_.gyroscope, false);
    } else if (type == "MAGN") {
      // The header documents "Mag_X;;Mag_Y" (an empty field); the data lines may not have it.
      if (fields_.size() == 8 && fields_[4].empty()) fields_.erase(fields_.begin() + 4);
      read_vec3(line, counters_.magn, r_.magnetometer, false);
    } else if (type == "AHRS") {
      read_ahrs(line);
    } else if (type == "PRES") {
      read_pressure(line);
    } else if (type == "POSI") {
      read_posi(line);
    }
    // Every other type (WIFI, BLE4, GNSS, LIGH, SOUN, ...) is valid and not used.
  }

  bool expect_fields(const TextLine& line, SkipCounter& counter, std::size_t count) {
    if (fields_.size() == count) return true;
    counter.skip_malformed(line, skip_reason::kFieldCount, line.text);
    return false;
  }

  // TYPE;App;Sensor;x;y;z;Accuracy
  void read_vec3(const TextLine& line, SkipCounter& counter, std::vector<Vec3Sample>& out, bool is_clock_reference) {
    double v[5];
    if (!expect_fields(line, counter, 7)) return;
    if (!numbers_at(fields_, {1, 2, 3, 4, 5}, v)) {
      counter.skip_malformed(line, skip_reason::kNotANumber, line.text);
      return;
    }
    // Clocks too far apart for their difference to be a number give no clock offset (an
    // infinite one would make every later time infinite): the line is not a reading.
    if (is_clock_reference && !std::isfinite(v[0] - v[1])) {
      counter.skip(line, skip_reason::kOutOfRange, line.text);
      return;
    }
    const std::size_t before = out.size();
    push_in_order(out, Vec3Sample{v[1], {v[2], v[3], v[4]}}, line, counter);
    if (is_clock_reference && out.size() > before) app_minus_sensor_s_.push_back(v[0] - v[1]);
  }

  // AHRS;App;Sensor;Pitch;Roll;Yaw;Quat(2);Quat(3);Quat(4);Accuracy: x, y, z of Android's
  // rotation vector (device to east-north-up), whose w = cos(angle / 2) is not negative.
  void read_ahrs(const TextLine& line) {
    double v[4];
    if (!expect_fields(line, counters_.ahrs, 10)) return;
    if (!numbers_at(fields_, {2, 6, 7, 8}, v)) {
      counters_.ahrs.skip_malformed(line, skip_reason::kNotANumber, line.text);
      return;
    }
    const double xyz_squared = v[1] * v[1] + v[2] * v[2] + v[3] * v[3];
    if (xyz_squared > kMaxQuaternionVectorNormSquared) {
      counters_.ahrs.skip(line, skip_reason::kOutOfRange, line.text);
      return;
    }
    OrientationSample s;
    s.t_s = v[0];
    s.device_to_world = Eigen::Quaterniond(std::sqrt(std::max(0.0, 1 - xyz_squared)), v[1], v[2], v[3]);
    s.device_to_world.normalize();
    push_in_order(r_.orientation, s, line, counters_.ahrs);
  }

  // PRES;App;Sensor;Pressure(mbar);Accuracy
  void read_pressure(const TextLine& line) {
    double v[2];
    if (!expect_fields(line, counters_.pres, 5)) return;
    if (!numbers_at(fields_, {2, 3}, v)) {
      counters_.pres.skip_malformed(line, skip_reason::kNotANumber, line.text);
      return;
    }
    push_in_order(r_.pressure, ScalarSample{v[0], v[1]}, line, counters_.pres);
  }

  // POSI;Timestamp(common clock);Counter;Latitude;Longitude;floor;building
  void read_posi(const TextLine& line) {
    double v[4];
    if (!expect_fields(line, counters_.posi, 7)) return;
    if (!numbers_at(fields_, {1, 3, 4, 5}, v)) {
      counters_.posi.skip_malformed(line, skip_reason::kNotANumber, line.text);
      return;
    }
    if (std::abs(v[1]) > 90 || std::abs(v[2]) > 180 || v[3] != std::round(v[3]) || std::abs(v[3]) > 1000) {
      counters_.posi.skip(line, skip_reason::kOutOfRange, line.text);
      return;
    }
    push_in_order(posi_, Posi{v[0], {v[1], v[2]}, static_cast<int>(v[3])}, line, counters_.posi);
  }

  const SourceFile& file_;
  Counters counters_;
  Recording r_;
  std::vector<std::string_view> fields_;
  std::vector<double> app_minus_sensor_s_;
  std::vector<Posi> posi_;
};

}  // namespace

bool is_ipin_reading_line(std::string_view line) {
  if (line.size() < 5 || line[4] != ';') return false;
  return std::all_of(line.begin(), line.begin() + 4,
                     [](char c) { return (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9'); });
}

Recording parse_ipin_logfile(const SourceFile& file) { return Parser(file).run(); }

}  // namespace pdr::protocol

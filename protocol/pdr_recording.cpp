// The project's own recording format (protocol/RECORDING_FORMAT.md): a version header,
// "#key: value" metadata, then one reading per line: a one-letter code, the time and values.
#include <charconv>
#include <cmath>
#include <map>

#include "protocol/recording_formats.hpp"
#include "protocol/text_lines.hpp"

namespace pdr::protocol {

namespace {

constexpr std::string_view kHeader = "pdr-recording 1";
// Tolerance on |q|^2 of an orientation line; the quaternion is kept as written.
constexpr double kMaxQuaternionNormSquaredError = 1e-6;

// Metadata keys that are Recording fields rather than entries of Recording::metadata.
constexpr std::string_view kDeviceKey = "device";
constexpr std::string_view kClockOffsetKey = "common_minus_sensor_s";
constexpr std::string_view kOriginLatKey = "landmark_origin_lat_deg";
constexpr std::string_view kOriginLonKey = "landmark_origin_lon_deg";
constexpr std::string_view kSourceFormatKey = "source_format";

// One line code per stream, with the number of fields after the code.
struct Code {
  char letter;
  const char* stream;
  std::size_t values;  // including the time
};
constexpr Code kAccelerometer{'A', "A (accelerometer)", 4};
constexpr Code kGyroscope{'G', "G (gyroscope)", 4};
constexpr Code kMagnetometer{'M', "M (magnetometer)", 4};
constexpr Code kMagnetometerBias{'B', "B (magnetometer bias)", 4};
constexpr Code kPressure{'P', "P (pressure)", 2};
constexpr Code kOrientation{'Q', "Q (orientation)", 5};
constexpr Code kMocap{'T', "T (mocap pose)", 13};
constexpr Code kStep{'S', "S (true step)", 1};
constexpr Code kLandmark{'L', "L (landmark)", 4};
constexpr Code kCodes[] = {kAccelerometer, kGyroscope, kMagnetometer, kMagnetometerBias, kPressure,
                           kOrientation,   kMocap,     kStep,         kLandmark};
constexpr std::size_t kMaxValues = 13;

bool is_field_key(std::string_view key) {
  return key == kDeviceKey || key == kClockOffsetKey || key == kOriginLatKey || key == kOriginLonKey;
}

bool is_key(std::string_view key) {
  if (key.empty()) return false;
  for (char c : key) {
    if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_')) return false;
  }
  return true;
}

class Parser {
 public:
  explicit Parser(const SourceFile& file) : file_(file), other_(file.name) {
    for (const Code& c : kCodes) counters_.emplace_back(file.name, c.stream);
  }

  Recording run() {
    LineReader reader(file_.content);
    bool header_seen = false;
    while (auto line = reader.next()) {
      const std::string_view text = trim(line->text);
      if (text.empty()) continue;
      if (!header_seen) {
        if (text != kHeader) {
          throw FormatError(
              file_.name, line->number,
              "unsupported header '" + std::string(text.substr(0, 40)) + "' (expected '" + std::string(kHeader) + "')");
        }
        header_seen = true;
        continue;
      }
      if (text.front() == '#') {
        read_metadata(*line, text.substr(1));
        continue;
      }
      read_reading(*line, text);
    }
    if (!header_seen) throw FormatError(file_.name, 0, "empty file");
    other_.report(r_.problems);
    for (const auto& c : counters_) c.report(r_.problems);
    return std::move(r_);
  }

 private:
  // "#key: value"; a '#' line without that shape is a comment.
  void read_metadata(const TextLine& line, std::string_view text) {
    const auto colon = text.find(':');
    if (colon == std::string_view::npos || !is_key(text.substr(0, colon))) return;
    const std::string_view key = text.substr(0, colon);
    const std::string_view value = trim(text.substr(colon + 1));
    if (key == kDeviceKey) {
      r_.device = value;
    } else if (double* field = numeric_field(key)) {
      const auto number = parse_double(value);
      if (!number) throw FormatError(file_.name, line.number, "metadata " + std::string(key) + " is not a number");
      *field = *number;
    } else {
      r_.metadata[std::string(key)] = value;
    }
  }

  // The Recording field behind a numeric metadata key, or nullptr.
  double* numeric_field(std::string_view key) {
    if (key == kClockOffsetKey) return &r_.common_minus_sensor_s;
    if (key == kOriginLatKey) return &r_.landmark_origin_lat_deg;
    if (key == kOriginLonKey) return &r_.landmark_origin_lon_deg;
    return nullptr;
  }

  void read_reading(const TextLine& line, std::string_view text) {
    split_whitespace(text, fields_);
    std::size_t index = 0;
    while (index < std::size(kCodes) && !(fields_[0].size() == 1 && fields_[0][0] == kCodes[index].letter)) {
      ++index;
    }
    if (index == std::size(kCodes)) {
      other_.skip_malformed(line, skip_reason::kUnknownCode, text);
      return;
    }
    other_.accept();
    const Code& code = kCodes[index];
    SkipCounter& counter = counters_[index];
    if (fields_.size() != code.values + 1) {
      counter.skip_malformed(line, skip_reason::kFieldCount, text);
      return;
    }
    double v[kMaxValues];
    for (std::size_t i = 0; i < code.values; ++i) {
      const auto value = parse_double(fields_[i + 1]);
      if (!value) {
        counter.skip_malformed(line, skip_reason::kNotANumber, text);
        return;
      }
      v[i] = *value;
    }
    store(code.letter, v, line, counter);
  }

  void store(char letter, const double* v, const TextLine& line, SkipCounter& counter) {
    switch (letter) {
      case 'A': return push_in_order(r_.accelerometer, Vec3Sample{v[0], {v[1], v[2], v[3]}}, line, counter);
      case 'G': return push_in_order(r_.gyroscope, Vec3Sample{v[0], {v[1], v[2], v[3]}}, line, counter);
      case 'M': return push_in_order(r_.magnetometer, Vec3Sample{v[0], {v[1], v[2], v[3]}}, line, counter);
      case 'B': return push_in_order(r_.magnetometer_bias, Vec3Sample{v[0], {v[1], v[2], v[3]}}, line, counter);
      case 'P': return push_in_order(r_.pressure, ScalarSample{v[0], v[1]}, line, counter);
      case 'Q': {
        const Eigen::Quaterniond q(v[1], v[2], v[3], v[4]);
        if (std::abs(q.squaredNorm() - 1) > kMaxQuaternionNormSquaredError) {
          return counter.skip(line, skip_reason::kOutOfRange, line.text);
        }
        return push_in_order(r_.orientation, OrientationSample{v[0], q}, line, counter);
      }
      case 'T': {
        MocapPose pose;
        pose.t_s = v[0];
        pose.position_m = {v[1], v[2], v[3]};
        for (int i = 0; i < 9; ++i) pose.rotation(i / 3, i % 3) = v[4 + i];
        return push_in_order(r_.mocap, pose, line, counter);
      }
      case 'S': {
        // Both feet can land in the same switch sample: equal step times are allowed.
        if (!r_.true_step_times_s.empty() && v[0] < r_.true_step_times_s.back()) {
          return counter.skip(line, skip_reason::kTimeBackwards);
        }
        counter.accept();
        r_.true_step_times_s.push_back(v[0]);
        return;
      }
      case 'L': {
        if (v[3] != std::round(v[3]) || std::abs(v[3]) > 1000) {
          return counter.skip(line, skip_reason::kOutOfRange, line.text);
        }
        return push_in_order(r_.landmarks, Landmark{v[0], v[1], v[2], static_cast<int>(v[3])}, line, counter);
      }
    }
  }

  const SourceFile& file_;
  Recording r_;
  SkipCounter other_;                  // reading lines by code: known, or skipped as unknown
  std::vector<SkipCounter> counters_;  // one per kCodes entry
  std::vector<std::string_view> fields_;
};

// Appends numbers in their shortest form that reads back exactly.
class Writer {
 public:
  Writer& code(char letter) {
    out_ += letter;
    return *this;
  }
  Writer& num(double value) {
    char buffer[32];
    const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
    out_ += ' ';
    out_.append(buffer, result.ptr);
    return *this;
  }
  Writer& vec(const Eigen::Vector3d& v) { return num(v.x()).num(v.y()).num(v.z()); }
  void end_line() { out_ += '\n'; }
  void meta(std::string_view key, std::string_view value) {
    out_ += '#';
    out_ += key;
    out_ += ": ";
    // Metadata is one line: line breaks inside a value would start a new record.
    for (char c : value) out_ += (c == '\n' || c == '\r') ? ' ' : c;
    out_ += '\n';
  }
  void meta(std::string_view key, double value) {
    char buffer[32];
    const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
    meta(key, std::string_view(buffer, static_cast<std::size_t>(result.ptr - buffer)));
  }
  void raw(std::string_view text) { out_ += text; }
  std::string take() { return std::move(out_); }

 private:
  std::string out_;
};

}  // namespace

Recording parse_pdr_recording(const SourceFile& file) { return Parser(file).run(); }

std::string serialize_pdr_recording(const Recording& r) {
  Writer w;
  w.raw(kHeader);
  w.raw("\n");
  if (!r.device.empty()) w.meta(kDeviceKey, r.device);
  w.meta(kClockOffsetKey, r.common_minus_sensor_s);
  if (!r.landmarks.empty()) {
    w.meta(kOriginLatKey, r.landmark_origin_lat_deg);
    w.meta(kOriginLonKey, r.landmark_origin_lon_deg);
  }
  // A converted recording remembers what it was converted from.
  std::map<std::string, std::string> metadata = r.metadata;
  if (!r.format.empty() && r.format != kPdrRecording) metadata.try_emplace(std::string(kSourceFormatKey), r.format);
  for (const auto& [key, value] : metadata) {
    if (is_key(key) && !is_field_key(key)) w.meta(key, value);
  }
  const auto vec3_stream = [&w](char letter, const std::vector<Vec3Sample>& stream) {
    for (const auto& s : stream) {
      w.code(letter).num(s.t_s).vec(s.value).end_line();
    }
  };
  vec3_stream(kAccelerometer.letter, r.accelerometer);
  vec3_stream(kGyroscope.letter, r.gyroscope);
  vec3_stream(kMagnetometer.letter, r.magnetometer);
  vec3_stream(kMagnetometerBias.letter, r.magnetometer_bias);
  for (const auto& s : r.pressure) w.code(kPressure.letter).num(s.t_s).num(s.value).end_line();
  for (const auto& s : r.orientation) {
    const auto& q = s.device_to_world;
    w.code(kOrientation.letter).num(s.t_s).num(q.w()).num(q.x()).num(q.y()).num(q.z()).end_line();
  }
  for (const auto& p : r.mocap) {
    w.code(kMocap.letter).num(p.t_s).vec(p.position_m);
    for (int i = 0; i < 9; ++i) w.num(p.rotation(i / 3, i % 3));
    w.end_line();
  }
  for (double t : r.true_step_times_s) w.code(kStep.letter).num(t).end_line();
  for (const auto& l : r.landmarks) {
    w.code(kLandmark.letter).num(l.t_s).num(l.east_m).num(l.north_m).num(l.floor).end_line();
  }
  return w.take();
}

}  // namespace pdr::protocol

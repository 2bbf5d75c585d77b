// oxford-steps trace folders (Oxford Step Counter dataset): accelerometer.csv
// "t_ns,accuracy,ax,ay,az" (ns since boot; the reading's accuracy as Android reports it,
// SensorManager.SENSOR_STATUS_ACCURACY_*: 0 unreliable .. 3 high), stepcounter.csv "t_ns,foot1,foot2"
// from foot switches, and metadata.txt naming the sensor.
#include <cmath>

#include "protocol/recording_formats.hpp"
#include "protocol/text_lines.hpp"

namespace pdr::protocol {

namespace {

constexpr double kSecondsPerNanosecond = 1e-9;
// SENSOR_STATUS_NO_CONTACT (-1) .. SENSOR_STATUS_ACCURACY_HIGH (3). Every status is a reading:
// the step counter has no use for the accuracy, which says how the phone rates its calibration.
constexpr double kMinAccuracy = -1;
constexpr double kMaxAccuracy = 3;

void read_accelerometer(const SourceFile& file, Recording& r) {
  SkipCounter counter(file.name);
  for_each_number_row(file.content, ',', 5, false, counter, [&](const TextLine& line, const std::vector<double>& v) {
    if (!(v[1] >= kMinAccuracy && v[1] <= kMaxAccuracy) || v[1] != std::floor(v[1])) {
      counter.skip(line, skip_reason::kOutOfRange, line.text);
      return;
    }
    push_in_order(r.accelerometer, Vec3Sample{v[0] * kSecondsPerNanosecond, {v[2], v[3], v[4]}}, line, counter);
  });
  counter.report(r.problems);
}

// Each 0 -> 1 change of either foot switch is one step; the first row only sets the state.
void read_stepcounter(const SourceFile& file, Recording& r) {
  SkipCounter counter(file.name);
  bool have_state = false;
  double last_t_s = 0;
  bool foot_down[2] = {false, false};
  for_each_number_row(file.content, ',', 3, false, counter, [&](const TextLine& line, const std::vector<double>& v) {
    const double t_s = v[0] * kSecondsPerNanosecond;
    if ((v[1] != 0 && v[1] != 1) || (v[2] != 0 && v[2] != 1)) {
      counter.skip(line, skip_reason::kOutOfRange, line.text);
      return;
    }
    if (have_state && !(t_s > last_t_s)) {
      counter.skip(line, skip_reason::kTimeBackwards);
      return;
    }
    counter.accept();
    for (int foot = 0; foot < 2; ++foot) {
      const bool down = v[1 + foot] == 1;
      if (have_state && down && !foot_down[foot]) r.true_step_times_s.push_back(t_s);
      foot_down[foot] = down;
    }
    have_state = true;
    last_t_s = t_s;
  });
  counter.report(r.problems);
}

// metadata.txt: "accelerometer : MPU6500 Acceleration Sensor".
void read_metadata(const SourceFile& file, Recording& r) {
  LineReader reader(file.content);
  while (auto line = reader.next()) {
    const auto colon = line->text.find(':');
    if (colon == std::string_view::npos) continue;
    // Metadata keys are lower_snake_case: "Linear Acceleration" -> "linear_acceleration_sensor".
    std::string key;
    for (char c : trim(line->text.substr(0, colon))) {
      const bool alnum = (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9');
      key += alnum ? c : (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : '_';
    }
    if (key.empty()) continue;
    r.metadata[key + "_sensor"] = trim(line->text.substr(colon + 1));
  }
}

// Trace names start with the phone: "<Phone>_<User>_<Surface>_<Placement>_<n>" (the labels
// are read by clients/io/dataset_names).
std::string device_from_trace_name(std::string_view name) {
  const auto underscore = name.find('_');
  return underscore == std::string_view::npos ? std::string() : std::string(name.substr(0, underscore));
}

}  // namespace

Recording parse_oxford_steps(const Source& folder) {
  Recording r;
  if (const SourceFile* f = folder.find("accelerometer.csv")) read_accelerometer(*f, r);
  if (const SourceFile* f = folder.find("stepcounter.csv")) read_stepcounter(*f, r);
  if (const SourceFile* f = folder.find("metadata.txt")) read_metadata(*f, r);
  r.device = device_from_trace_name(folder.name);
  return r;
}

}  // namespace pdr::protocol

// tyrex-attitude folders (Inria Tyrex benchmarks-attitude-smartphones): space-separated
// text files whose first column is the phone's clock in seconds, groundtruth.csv from
// motion capture already on that clock, and record.properties naming the device.
#include "protocol/recording_formats.hpp"
#include "protocol/text_lines.hpp"

namespace pdr::protocol {

namespace {

void read_vec3_file(const Source& folder, const char* file_name, std::vector<Vec3Sample>& out,
                    std::vector<std::string>& problems) {
  const SourceFile* file = folder.find(file_name);
  if (!file) return;
  SkipCounter counter(file->name);
  for_each_number_row(file->content, ' ', 4, false, counter, [&](const TextLine& line, const std::vector<double>& v) {
    push_in_order(out, Vec3Sample{v[0], {v[1], v[2], v[3]}}, line, counter);
  });
  counter.report(problems);
}

// magnetometer.txt: t mx my mz bx by bz (uncalibrated field and Android's hard-iron estimate).
void read_magnetometer(const SourceFile& file, Recording& r) {
  SkipCounter counter(file.name);
  for_each_number_row(file.content, ' ', 7, false, counter, [&](const TextLine& line, const std::vector<double>& v) {
    const std::size_t before = r.magnetometer.size();
    push_in_order(r.magnetometer, Vec3Sample{v[0], {v[1], v[2], v[3]}}, line, counter);
    if (r.magnetometer.size() > before) {
      r.magnetometer_bias.push_back(Vec3Sample{v[0], {v[4], v[5], v[6]}});
    }
  });
  counter.report(r.problems);
}

// groundtruth.csv: header, then t_s,x_m,y_m,z_m,r11..r33.
void read_groundtruth(const SourceFile& file, Recording& r) {
  SkipCounter counter(file.name);
  for_each_number_row(file.content, ',', 13, true, counter, [&](const TextLine& line, const std::vector<double>& v) {
    MocapPose pose;
    pose.t_s = v[0];
    pose.position_m = {v[1], v[2], v[3]};
    for (int i = 0; i < 9; ++i) pose.rotation(i / 3, i % 3) = v[4 + i];
    push_in_order(r.mocap, pose, line, counter);
  });
  counter.report(r.problems);
}

// record.properties: INI-like "Key = value" lines; only the device is used.
void read_properties(const SourceFile& file, Recording& r) {
  LineReader reader(file.content);
  std::string manufacturer;
  std::string model;
  while (auto line = reader.next()) {
    const auto eq = line->text.find('=');
    if (eq == std::string_view::npos) continue;
    const std::string_view key = trim(line->text.substr(0, eq));
    const std::string value(trim(line->text.substr(eq + 1)));
    if (key == "Manufacturer") manufacturer = value;
    if (key == "Model") model = value;
    if (key == "OSVersion") r.metadata["android_api"] = value;
    if (key == "StartTime") r.metadata["start_time_unix_s"] = value;
  }
  r.device = manufacturer.empty() || model.empty() ? manufacturer + model : manufacturer + " " + model;
}

}  // namespace

Recording parse_tyrex_attitude(const Source& folder) {
  Recording r;
  read_vec3_file(folder, "accelerometer.txt", r.accelerometer, r.problems);
  read_vec3_file(folder, "gyroscope-calibrated.txt", r.gyroscope, r.problems);
  if (const SourceFile* f = folder.find("magnetometer.txt")) read_magnetometer(*f, r);
  if (const SourceFile* f = folder.find("groundtruth.csv")) read_groundtruth(*f, r);
  if (const SourceFile* f = folder.find("record.properties")) read_properties(*f, r);
  return r;
}

}  // namespace pdr::protocol

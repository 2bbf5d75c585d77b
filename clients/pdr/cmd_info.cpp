// pdr info PATH: what a recording holds (format, device, streams with rate, jitter,
// duration and gaps, ground truth) and the problems found while reading it.
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <set>

#include "clients/io/datasets.hpp"
#include "clients/io/load_recording.hpp"
#include "clients/pdr/args.hpp"
#include "clients/pdr/commands.hpp"
#include "core/stream_stats.hpp"

namespace pdr::cli {

namespace {

struct NamedStats {
  const char* name;
  const char* unit;
  StreamStats stats;
};

std::vector<NamedStats> all_stream_stats(const Recording& r) {
  return {{"accelerometer", "m/s^2", stream_stats(r.accelerometer)},
          {"gyroscope", "rad/s", stream_stats(r.gyroscope)},
          {"magnetometer", "uT", stream_stats(r.magnetometer)},
          {"pressure", "hPa", stream_stats(r.pressure)},
          {"orientation", "quaternion", stream_stats(r.orientation)}};
}

nlohmann::json stats_json(const StreamStats& s) {
  return {{"count", s.count},
          {"start_s", s.start_s},
          {"duration_s", s.duration_s},
          {"rate_hz", s.rate_hz},
          {"mean_rate_hz", s.mean_rate_hz},
          {"jitter_s", s.jitter_s},
          {"max_interval_s", s.max_interval_s},
          {"gap_count", s.gap_count},
          {"gap_total_s", s.gap_total_s}};
}

std::set<int> landmark_floors(const Recording& r) {
  std::set<int> floors;
  for (const auto& l : r.landmarks) floors.insert(l.floor);
  return floors;
}

nlohmann::json info_json(const Recording& r) {
  nlohmann::json streams = nlohmann::json::object();
  for (const auto& s : all_stream_stats(r)) {
    streams[s.name] = stats_json(s.stats);
    streams[s.name]["unit"] = s.unit;
  }
  streams["magnetometer"]["has_android_bias"] = !r.magnetometer_bias.empty();
  nlohmann::json truth = {{"mocap", stats_json(stream_stats(r.mocap))},
                          {"true_steps", r.true_step_times_s.size()},
                          {"landmarks",
                           {{"count", r.landmarks.size()},
                            {"floors", landmark_floors(r)},
                            {"origin_lat_deg", r.landmark_origin_lat_deg},
                            {"origin_lon_deg", r.landmark_origin_lon_deg}}}};
  return {{"name", r.name},         {"format", r.format},
          {"device", r.device},     {"common_minus_sensor_s", r.common_minus_sensor_s},
          {"streams", streams},     {"ground_truth", truth},
          {"metadata", r.metadata}, {"problems", r.problems}};
}

template <class... Values>
std::string format(const char* pattern, Values... values) {
  char buffer[160];
  std::snprintf(buffer, sizeof buffer, pattern, values...);
  return buffer;
}

std::string stats_row(const char* name, const StreamStats& s) {
  return format("  %-14s %8zu %8.2f %8.2f %9.3f %9.3f %9.2f %5zu %8.3f\n", name, s.count, s.rate_hz, s.mean_rate_hz,
                s.jitter_s * 1e3, s.start_s, s.duration_s, s.gap_count, s.max_interval_s);
}

void print_info(const Recording& r) {
  std::cout << "recording   " << r.name << "\n"
            << "format      " << r.format << "\n"
            << "device      " << (r.device.empty() ? "(unknown)" : r.device) << "\n"
            << "clocks      common - sensor = " << format("%.4f", r.common_minus_sensor_s) << " s\n\n";
  std::cout << format("  %-14s %8s %8s %8s %9s %9s %9s %5s %8s\n", "stream", "count", "rate Hz", "mean Hz", "jitter ms",
                      "start s", "length s", "gaps", "max dt s");
  std::vector<std::string> absent;
  for (const auto& s : all_stream_stats(r)) {
    if (s.stats.count == 0) {
      absent.push_back(s.name);
      continue;
    }
    std::cout << stats_row(s.name, s.stats);
  }
  if (!r.mocap.empty()) std::cout << stats_row("mocap (truth)", stream_stats(r.mocap));
  if (!absent.empty()) {
    std::cout << "  absent:";
    for (const auto& a : absent) std::cout << " " << a;
    std::cout << "\n";
  }
  std::cout << "  (gaps: intervals over " << kDefaultStreamStatsSettings.gap_threshold_s << " s)\n";
  if (!r.magnetometer_bias.empty()) std::cout << "  magnetometer: Android's hard-iron estimate present\n";

  std::cout << "\nground truth\n"
            << "  mocap poses  " << r.mocap.size() << "\n"
            << "  true steps   " << r.true_step_times_s.size() << "\n"
            << "  landmarks    " << r.landmarks.size();
  if (!r.landmarks.empty()) {
    std::cout << " (floors";
    for (int f : landmark_floors(r)) std::cout << " " << f;
    std::cout << "; origin " << format("%.7f", r.landmark_origin_lat_deg) << ", "
              << format("%.7f", r.landmark_origin_lon_deg) << " deg)";
  }
  std::cout << "\n";
  if (!r.metadata.empty()) {
    std::cout << "\nmetadata\n";
    for (const auto& [key, value] : r.metadata) std::cout << "  " << key << ": " << value << "\n";
  }
  std::cout << "\nproblems" << (r.problems.empty() ? "    none\n" : "\n");
  for (const auto& p : r.problems) std::cout << "  " << p << "\n";
}

// A relative PATH that does not exist here is also looked for in the shared datasets folder,
// so that `pdr info tyrex-attitude/Jakob_Nexus5_NoDist_Texting` works from anywhere.
std::filesystem::path resolve(const std::filesystem::path& path) {
  std::error_code ec;
  if (std::filesystem::exists(path, ec) || path.is_absolute()) return path;
  if (const auto datasets = io::datasets_dir()) {
    if (std::filesystem::exists(*datasets / path, ec)) return *datasets / path;
  }
  return path;
}

}  // namespace

int cmd_info(const Words& words) {
  Args args(words, {{"json", "", "print JSON instead of text"}});
  args.expect_positionals(1, 1, "pdr info PATH [--json]");
  const Recording recording = io::load_recording(resolve(args.positionals()[0]));
  if (args.flag("json")) {
    std::cout << info_json(recording).dump() << "\n";
  } else {
    print_info(recording);
  }
  return 0;
}

}  // namespace pdr::cli

#include <iostream>

#include "clients/io/files.hpp"
#include "clients/io/load_recording.hpp"
#include "clients/pdr/args.hpp"
#include "clients/pdr/commands.hpp"
#include "clients/pdr/pipeline_options.hpp"
#include "core/recording_replay.hpp"
#include "protocol/track_formats.hpp"
#include "protocol/user_calibration_json.hpp"

namespace pdr::cli {

namespace {

std::string geojson_path_for(const std::string& csv_path) {
  const auto dot = csv_path.rfind('.');
  const auto slash = csv_path.rfind('/');
  const bool has_extension = dot != std::string::npos && (slash == std::string::npos || dot > slash);
  return (has_extension ? csv_path.substr(0, dot) : csv_path) + ".geojson";
}

}  // namespace

int cmd_run(const Words& words) {
  Args args(words,
            Options{{"out", "TRACK.csv", "write the track there (required)"},
                    {"calibration", "FILE", "the user's calibration (JSON: stride, magnetometer, declination)"},
                    {"geojson", "FILE",
                     "the track as GeoJSON, around the recording's own origin (default: --out's name, .geojson)"},
                    {"json", "", "print JSON instead of text"}} +
                kPipelineOptions);
  const std::string usage = std::string("pdr run RECORDING [--calibration FILE] ") + kPipelineOptionsUsage +
                            " --out TRACK.csv [--geojson FILE] [--json]";
  args.expect_positionals(1, 1, usage);
  const auto out_path = args.option("out");
  if (!out_path) throw UsageError("usage: " + usage);

  const std::string geojson_path = args.option_or("geojson", geojson_path_for(*out_path));
  io::check_writable(*out_path);
  io::check_writable(geojson_path);
  const Recording recording = io::load_recording(args.positionals()[0]);
  Pipeline pipeline(pipeline_settings(args));
  if (auto calibration = args.option("calibration")) {
    pipeline.apply_calibration(protocol::parse_user_calibration(nlohmann::json::parse(io::read_file(*calibration))));
  }
  std::vector<PositionEvent> track;
  std::size_t mode_changes = 0, notices = 0;
  for (const PipelineEvent& event : run_recording(pipeline, recording)) {
    if (auto* p = std::get_if<PositionEvent>(&event)) track.push_back(*p);
    if (std::holds_alternative<ModeChangeEvent>(event)) ++mode_changes;
    if (auto* n = std::get_if<NoticeEvent>(&event)) {
      ++notices;
      if (!args.flag("json")) std::cerr << "notice at " << n->t_s << " s: " << n->code << ": " << n->text << "\n";
    }
  }

  const double offset = recording.common_minus_sensor_s;
  io::write_file(*out_path, protocol::track_csv(track, offset));
  const GeoPoint origin{recording.landmark_origin_lat_deg, recording.landmark_origin_lon_deg};
  io::write_file(geojson_path, protocol::track_geojson(track, origin, offset).dump() + "\n");

  int steps = 0;
  double distance_m = 0;
  for (const auto& e : track) {
    steps += e.steps;
    distance_m += e.length_m;
  }
  const auto diagnostics = pipeline.diagnostics();
  if (args.flag("json")) {
    std::cout << nlohmann::json{{"recording", recording.name},
                                {"track_csv", *out_path},
                                {"track_geojson", geojson_path},
                                {"events", track.size()},
                                {"steps", steps},
                                {"distance_m", distance_m},
                                {"mode_changes", mode_changes},
                                {"notices", notices},
                                {"samples_in", diagnostics.samples_in},
                                {"samples_dropped", diagnostics.samples_dropped}}
                     .dump(2)
              << "\n";
  } else {
    std::cout << recording.name << ": " << track.size() << " steps/strides, " << steps << " steps, " << distance_m
              << " m; " << mode_changes << " mode changes; " << diagnostics.samples_dropped << " of "
              << diagnostics.samples_in << " samples dropped\n"
              << "track: " << *out_path << ", " << geojson_path << "\n";
  }
  return 0;
}

}  // namespace pdr::cli

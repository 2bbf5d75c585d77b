#include <filesystem>
#include <iostream>

#include "clients/io/files.hpp"
#include "clients/io/load_recording.hpp"
#include "clients/pdr/args.hpp"
#include "clients/pdr/commands.hpp"
#include "clients/pdr/map_matching.hpp"
#include "clients/pdr/pipeline_options.hpp"
#include "core/recording_replay.hpp"
#include "protocol/floor_plan_geojson.hpp"
#include "protocol/site_json.hpp"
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
                    {"fixes", "first|every|none",
                     "first: the recording's first position fix (IPIN POSI) places the walk, which then starts "
                     "there; every: with --map-match, each later one is a measurement too (default: none)"},
                    {"floor-plan", "GEOJSON",
                     "the floor's plan for --map-match: first feature its outline, the "
                     "others its rooms"},
                    {"site", "FILE",
                     "the site the walk is in (protocol/site_json.hpp): its frame and latitude/longitude, its "
                     "storey height, the start floor's plan for --map-match"},
                    {"map-match", "", "keep the track in the floor plan's corridors"},
                    {"json", "", "print JSON instead of text"}} +
                kPipelineOptions);
  const std::string usage = std::string("pdr run RECORDING [--calibration FILE] ") + kPipelineOptionsUsage +
                            " [--fixes first|every|none] [--floor-plan GEOJSON | --site FILE] [--map-match]"
                            " --out TRACK.csv [--geojson FILE] [--json]";
  args.expect_positionals(1, 1, usage);
  const auto out_path = args.option("out");
  if (!out_path) throw UsageError("usage: " + usage);
  const std::string fixes = args.option_or("fixes", "none");
  if (fixes != "first" && fixes != "every" && fixes != "none") {
    throw UsageError("--fixes takes first, every or none, not '" + fixes + "'");
  }
  const auto plan_path = args.option("floor-plan");
  const auto site_path = args.option("site");
  if (plan_path && site_path) throw UsageError("--floor-plan or --site, not both: a site has its floors' plans");
  if (plan_path && !args.flag("map-match")) throw UsageError("--floor-plan goes with --map-match");
  if (args.flag("map-match") && !plan_path && !site_path) throw UsageError("--map-match needs --floor-plan or --site");
  if (fixes == "every" && !args.flag("map-match")) {
    throw UsageError("--fixes every needs --map-match: the matcher takes the fixes");
  }
  std::optional<protocol::SiteDocument> site;
  if (site_path) {
    const std::filesystem::path beside = std::filesystem::path(*site_path).parent_path();
    site = protocol::parse_site(io::read_file(*site_path), *site_path,
                                [&](const std::string& name) { return io::read_file(beside / name); });
  }

  const std::string geojson_path = args.option_or("geojson", geojson_path_for(*out_path));
  io::check_writable(*out_path);
  io::check_writable(geojson_path);
  const Recording recording = io::load_recording(args.positionals()[0]);
  const double offset = recording.common_minus_sensor_s;
  std::vector<Fix> fix_list;
  if (fixes != "none") {
    if (recording.landmarks.empty()) {
      throw std::runtime_error(recording.name + ": --fixes " + fixes +
                               ": the recording has no position fix (IPIN POSI)");
    }
    // A site's frame is its own: the recording's fixes, east/north of its own origin, are moved
    // into it through their latitude/longitude.
    const GeoPoint recording_origin{recording.landmark_origin_lat_deg, recording.landmark_origin_lon_deg};
    for (const Landmark& mark : recording.landmarks) {
      const Eigen::Vector2d en(mark.east_m, mark.north_m);
      const Eigen::Vector2d xy = site ? to_local(site->site.origin, to_geographic(recording_origin, en)) : en;
      fix_list.push_back({mark.t_s - offset, xy, kSurveyedFixSigma_m});
      if (fixes == "first") break;
    }
  }
  // The frame: the site's, else around the first fix, else around the plan's south-west corner,
  // else the recording's own origin (0, 0 where it has none).
  std::optional<GeoPoint> placed_origin;
  if (site) {
    placed_origin = site->site.origin;
  } else if (!fix_list.empty()) {
    placed_origin = GeoPoint{recording.landmark_origin_lat_deg, recording.landmark_origin_lon_deg};
  }
  const int start_floor = !fix_list.empty() ? recording.landmarks.front().floor : site ? site->site.default_floor : 0;
  std::shared_ptr<const FloorPlan> plan;
  if (site && args.flag("map-match")) {
    const SiteFloor* floor = site->site.floor(start_floor);
    if (!floor || !floor->plan) {
      throw std::runtime_error(*site_path + ": no plan for floor " + std::to_string(start_floor) +
                               ", where the walk starts: --map-match needs one");
    }
    plan = floor->plan;
  }
  if (plan_path) {
    auto file = protocol::parse_floor_plan_geojson(io::read_file(*plan_path), placed_origin, *plan_path);
    plan = std::make_shared<const FloorPlan>(std::move(file.plan));
    placed_origin = file.origin;
  }
  PipelineSettings settings = pipeline_settings(args);
  if (site) settings.floors.floor_height_m = site->site.floor_height_m;
  Pipeline pipeline(settings);
  if (auto calibration = args.option("calibration")) {
    pipeline.apply_calibration(protocol::parse_user_calibration(nlohmann::json::parse(io::read_file(*calibration))));
  }
  // The first fix's floor is the start's (else the site's default); the barometer, where the
  // phone has one, counts on from it. Later fixes place the walk on the plan only.
  if (!fix_list.empty() || site) {
    StartState start;
    start.floor = start_floor;
    pipeline.reset(start);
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

  std::size_t inconsistent_fixes = 0;
  if (!fix_list.empty() || plan) {
    PlacedTrack placed = placed_track(track, fix_list, plan, MapMatcherSettings{});
    track = std::move(placed.events);
    inconsistent_fixes = placed.inconsistent_fixes;
  }
  io::write_file(*out_path, protocol::track_csv(track, offset, placed_origin));
  const GeoPoint origin =
      placed_origin.value_or(GeoPoint{recording.landmark_origin_lat_deg, recording.landmark_origin_lon_deg});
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
                                {"samples_dropped", diagnostics.samples_dropped},
                                {"fixes", fix_list.size()},
                                {"floor", diagnostics.floor},
                                {"floor_source", diagnostics.floor_source},
                                {"floor_changes", diagnostics.floor_changes},
                                {"inconsistent_fixes", inconsistent_fixes}}
                     .dump(2)
              << "\n";
  } else {
    std::cout << recording.name << ": " << track.size() << " steps/strides, " << steps << " steps, " << distance_m
              << " m; " << mode_changes << " mode changes; " << diagnostics.samples_dropped << " of "
              << diagnostics.samples_in << " samples dropped\n"
              << "track: " << *out_path << ", " << geojson_path << "\n";
    if (inconsistent_fixes > 0) {
      std::cout << inconsistent_fixes << " of " << fix_list.size()
                << " fixes disagreed with the walk beyond their uncertainty and were taken over it\n";
    }
  }
  return 0;
}

}  // namespace pdr::cli

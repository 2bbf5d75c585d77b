// pdr eval floors [--datasets DIR] [--floor-height M] [--json]: the floor from the barometer
// (core/floor_tracker, through the pipeline as pdr run and pdrd run it) against the floor of
// every IPIN-format log's surveyed points (POSI). The first point gives the start's floor, as
// a first fix would; each later one is scored by the floor of the last position at or before
// it, which is what a dashboard shows then. Logs whose phone has no barometer are listed and
// not scored.
#include <algorithm>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "clients/io/datasets.hpp"
#include "clients/io/load_recording.hpp"
#include "clients/pdr/args.hpp"
#include "clients/pdr/commands.hpp"
#include "clients/pdr/pipeline_options.hpp"
#include "core/recording_replay.hpp"

namespace pdr::cli {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

json evaluate_log(const Recording& recording, const PipelineSettings& settings) {
  json out = {{"recording", recording.name}, {"barometer", !recording.pressure.empty()}};
  const auto& marks = recording.landmarks;
  if (recording.pressure.empty() || marks.size() < 2) return out;
  Pipeline pipeline(settings);
  StartState start;
  start.floor = marks.front().floor;
  pipeline.reset(start);
  std::vector<PositionEvent> positions;
  int by_stairs = 0, by_lift = 0;
  for (const PipelineEvent& event : run_recording(pipeline, recording)) {
    if (const auto* p = std::get_if<PositionEvent>(&event)) positions.push_back(*p);
    if (const auto* n = std::get_if<NoticeEvent>(&event); n && n->code == "floor_change") {
      (n->text.ends_with("by stairs") ? by_stairs : by_lift) += 1;
    }
  }
  // The movement state where the floor changes (the barometer's slope gives it, steps going
  // with it), and how often the walk is called stairs at all.
  int passing = 0, passing_with_state = 0, stairs_positions = 0;
  for (std::size_t i = 0; i < positions.size(); ++i) {
    const MovementState s = positions[i].mode.state;
    stairs_positions += s == MovementState::Upstairs || s == MovementState::Downstairs;
    if (i == 0 || positions[i].floor == positions[i - 1].floor) continue;
    ++passing;
    passing_with_state +=
        s == (positions[i].floor > positions[i - 1].floor ? MovementState::Upstairs : MovementState::Downstairs);
  }
  int scored = 0, right = 0, true_changes = 0;
  for (std::size_t i = 1; i < marks.size(); ++i) {
    true_changes += std::abs(marks[i].floor - marks[i - 1].floor);
    const double t_s = marks[i].t_s - recording.common_minus_sensor_s;
    const auto after = std::upper_bound(positions.begin(), positions.end(), t_s,
                                        [](double t, const PositionEvent& p) { return t < p.t_s; });
    const int shown = after == positions.begin() ? start.floor : std::prev(after)->floor;
    ++scored;
    right += shown == marks[i].floor;
  }
  out.update({{"points", scored},
              {"right_floor", right},
              {"floor_changes", pipeline.diagnostics().floor_changes},
              {"true_floor_changes", true_changes},
              {"by_stairs", by_stairs},
              {"by_lift", by_lift},
              {"positions", positions.size()},
              {"stairs_positions", stairs_positions},
              {"floor_passing_positions", passing},
              {"passing_with_stairs_state", passing_with_state}});
  return out;
}

}  // namespace

int eval_floors(const Words& words) {
  const Args args(words,
                  Options{{"datasets", "DIR", "the datasets folder (default: ../shared/datasets or $PDR_DATASETS)"},
                          {"floor-height", "M", "one storey, metres (default: the pipeline's)"},
                          {"json", "", "print JSON instead of text"}} +
                      kPipelineOptions);
  args.expect_positionals(
      0, 0, std::string("pdr eval floors [--datasets DIR] [--floor-height M] ") + kPipelineOptionsUsage + " [--json]");
  const auto datasets =
      args.option("datasets") ? std::optional<fs::path>(*args.option("datasets")) : io::datasets_dir();
  if (!datasets) throw std::runtime_error("no datasets folder (set --datasets or PDR_DATASETS)");
  PipelineSettings settings = pipeline_settings(args);
  if (const auto h = args.number("floor-height")) {
    settings.floors.floor_height_m = *h;
    try {
      FloorTracker check(settings.floors);
    } catch (const std::invalid_argument&) {
      throw UsageError("--floor-height: one storey is 1 to 20 metres, not " + *args.option("floor-height"));
    }
  }

  std::vector<fs::path> paths;
  for (const auto& entry : fs::directory_iterator(*datasets / "ipin2023-track3")) {
    if (entry.path().extension() == ".txt") paths.push_back(entry.path());
  }
  std::sort(paths.begin(), paths.end());
  json logs = json::array();
  int points = 0, right = 0, false_changes = 0, missed_changes = 0, scored_logs = 0;
  for (const fs::path& path : paths) {
    json log = evaluate_log(io::load_recording(path), settings);
    if (log.contains("points")) {
      ++scored_logs;
      points += log["points"].get<int>();
      right += log["right_floor"].get<int>();
      const int extra = log["floor_changes"].get<int>() - log["true_floor_changes"].get<int>();
      false_changes += std::max(extra, 0);
      missed_changes += std::max(-extra, 0);
    }
    logs.push_back(std::move(log));
  }
  if (scored_logs == 0) {
    throw std::runtime_error((*datasets / "ipin2023-track3").string() + ": no log with a barometer and two points");
  }
  const json summary = {{"floor_height_m", settings.floors.floor_height_m},
                        {"logs_scored", scored_logs},
                        {"points", points},
                        {"right_floor", right},
                        {"share_right", static_cast<double>(right) / points},
                        {"false_floor_changes", false_changes},
                        {"missed_floor_changes", missed_changes}};
  if (args.flag("json")) {
    std::cout << json{{"logs", logs}, {"summary", summary}}.dump(1) << "\n";
    return 0;
  }
  std::printf("ipin2023-track3: floor from the barometer at each surveyed point after the first (storey %.2f m)\n",
              settings.floors.floor_height_m);
  std::printf("%-48s %7s %6s %8s %6s %7s %5s %9s\n", "recording", "points", "right", "changes", "true", "stairs",
              "lift", "up/down");
  for (const auto& l : logs) {
    if (!l.contains("points")) {
      std::printf("%-48s (no barometer)\n", l["recording"].get<std::string>().c_str());
      continue;
    }
    std::printf("%-48s %7d %6d %8d %6d %7d %5d %4d/%-4d\n", l["recording"].get<std::string>().c_str(),
                l["points"].get<int>(), l["right_floor"].get<int>(), l["floor_changes"].get<int>(),
                l["true_floor_changes"].get<int>(), l["by_stairs"].get<int>(), l["by_lift"].get<int>(),
                l["stairs_positions"].get<int>(), l["positions"].get<int>());
  }
  std::printf("right floor at %d of %d points (%.1f%%); %d false and %d missed floor changes\n", right, points,
              100.0 * right / points, false_changes, missed_changes);
  std::printf("(stairs, lift: how each change was made; up/down: positions called Upstairs or Downstairs, of all)\n");
  return 0;
}

}  // namespace pdr::cli

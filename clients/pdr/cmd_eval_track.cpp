// `pdr eval track`: trajectory accuracy on the shared recordings with ground truth, like the
// paper's Table 7: tyrex-attitude (motion capture), ipin2023-track3 (a museum) and
// ms-indoor-site1 (a mall, another phone; surveyed landmarks), the last two also as the phone's
// own orientation heads a textbook PDR.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>

#include "clients/io/dataset_names.hpp"
#include "clients/io/datasets.hpp"
#include "clients/io/files.hpp"
#include "clients/io/load_recording.hpp"
#include "clients/io/svg_plot.hpp"
#include "clients/pdr/ahrs_baseline.hpp"
#include "clients/pdr/args.hpp"
#include "clients/pdr/commands.hpp"
#include "clients/pdr/map_matching.hpp"
#include "clients/pdr/pipeline_options.hpp"
#include "clients/pdr/pipeline_positions.hpp"
#include "core/error_stats.hpp"
#include "core/offline/track_alignment.hpp"
#include "protocol/floor_plan_geojson.hpp"
#include "protocol/magnetometer_calibration_json.hpp"

namespace pdr::cli {

namespace {

namespace fs = std::filesystem;

struct TrackResult {
  std::string recording;
  std::string dataset;    // "tyrex" or "ipin"
  std::string alignment;  // "fitted rotation" or "absolute heading"
  std::string group;      // movement state / pose
  double distance_m = 0;
  std::vector<double> errors_m;
  std::vector<Eigen::Vector2d> estimated, truth;  // aligned, for the plot
};

// The tyrex phone's magnetometer calibration, as its user would make it from the
// calib_mag_Nexus5_* sessions (the phone turned slowly in all directions). The hard iron moves
// between sessions by up to 20 microtesla, so one session is chosen robustly: the accepted fit
// whose offset is nearest the per-axis median of all sessions' offsets.
nlohmann::json tyrex_phone_calibration(const fs::path& tyrex_dir) {
  std::vector<MagCalibration> fits;
  for (const auto& entry : fs::directory_iterator(tyrex_dir)) {
    if (entry.path().filename().string().rfind("calib_mag_", 0) != 0) continue;
    std::vector<Eigen::Vector3d> raw;
    for (const auto& s : io::load_recording(entry.path()).magnetometer) raw.push_back(s.value);
    const MagCalibration fit = fit_mag_calibration(raw);
    if (fit.model != MagModel::None) fits.push_back(fit);
  }
  if (fits.empty()) throw std::runtime_error("tyrex-attitude: the calib_mag recordings give no calibration");
  Eigen::Vector3d median;
  for (int axis = 0; axis < 3; ++axis) {
    std::vector<double> values;
    for (const auto& f : fits) values.push_back(f.offset_ut[axis]);
    median[axis] = percentile(values, 50);
  }
  const auto nearest =
      std::min_element(fits.begin(), fits.end(), [&](const MagCalibration& a, const MagCalibration& b) {
        return (a.offset_ut - median).norm() < (b.offset_ut - median).norm();
      });
  return {{"magnetometer", *nearest}};
}

std::vector<TimedPoint> timed_points(const Recording& recording, const std::vector<PositionEvent>& positions) {
  std::vector<TimedPoint> track;
  const double t0 = recording.accelerometer.empty() ? 0.0 : recording.accelerometer.front().t_s;
  track.push_back({t0, {0, 0}});
  for (const PositionEvent& p : positions) track.push_back({p.t_s, {p.east_m, p.north_m}});
  return track;
}

std::vector<TimedPoint> estimated_track(const Recording& recording, const PipelineSettings& settings,
                                        const nlohmann::json& calibration) {
  return timed_points(recording, pipeline_positions(recording, settings, calibration));
}

std::vector<TimedPoint> timed_points(const std::vector<MatchedPoint>& matched) {
  std::vector<TimedPoint> track;
  for (const auto& m : matched) track.push_back({m.t_s, m.position.xy});
  return track;
}

// A mall walk map-matched from nothing: when the particles first converged (seconds from the
// first stride; negative: never) and the absolute errors at the landmarks after that.
struct UnfixedMatch {
  double converged_after_s = -1;
  std::vector<double> errors_m;
};

UnfixedMatch match_without_fix(const Recording& recording, const std::vector<MatchedPoint>& matched) {
  UnfixedMatch u;
  if (matched.empty()) return u;
  const auto first =
      std::find_if(matched.begin(), matched.end(), [](const MatchedPoint& m) { return m.position.converged; });
  if (first == matched.end()) return u;
  u.converged_after_s = first->t_s - matched.front().t_s;
  const std::vector<TimedPoint> track = timed_points(matched);
  for (const Landmark& mark : recording.landmarks) {
    const double t = mark.t_s - recording.common_minus_sensor_s;
    if (t < first->t_s || t > matched.back().t_s) continue;
    u.errors_m.push_back((position_at(track, t) - Eigen::Vector2d(mark.east_m, mark.north_m)).norm());
  }
  return u;
}

// Over the walks: the share that converged within `within_s`, and the errors after convergence
// pooled (NaN where none converged).
struct UnfixedSummary {
  std::size_t walks = 0;
  double within_s = 0;
  double converged_share = 0;
  double p50_m = 0, p75_m = 0;
};

UnfixedSummary unfixed_summary(const std::vector<UnfixedMatch>& walks, double within_s) {
  std::size_t converged = 0;
  std::vector<double> errors;
  for (const auto& w : walks) {
    if (w.converged_after_s >= 0 && w.converged_after_s <= within_s) ++converged;
    errors.insert(errors.end(), w.errors_m.begin(), w.errors_m.end());
  }
  return {walks.size(), within_s, walks.empty() ? 0.0 : static_cast<double>(converged) / walks.size(),
          percentile(errors, 50), percentile(errors, 75)};
}

// Motion capture: start on the truth at the first event, fit one rotation, error at each event.
TrackResult evaluate_tyrex(const Recording& recording, const std::vector<TimedPoint>& est, const std::string& group) {
  TrackResult r{recording.name, "tyrex", "fitted rotation", group, 0, {}, {}, {}};
  std::vector<TimedPoint> truth;
  for (const auto& m : recording.mocap) truth.push_back({m.t_s, m.position_m.head<2>()});
  if (truth.size() < 2) return r;
  const TrackComparison c = compare_with_capture(est, truth);
  r.distance_m = c.distance_m;
  const double angle = fit_rotation(c.estimated, c.truth);
  r.errors_m = aligned_errors_m(c, angle);
  for (const auto& d : c.estimated) r.estimated.push_back(rotate(d, angle) + c.truth_start);
  for (const auto& t : truth) r.truth.push_back(t.xy);
  return r;
}

// Landmarks: start on the first one; errors at the others, with the absolute heading or one fitted rotation.
std::vector<TrackResult> evaluate_landmarks(const Recording& recording, const std::vector<TimedPoint>& est,
                                            const std::string& dataset, const std::string& group) {
  std::vector<TrackResult> results;
  const auto& marks = recording.landmarks;
  if (marks.size() < 2) return results;
  const TrackComparison c = compare_at_landmarks(est, marks, recording.common_minus_sensor_s);
  const auto& d_est = c.estimated;
  const auto& d_true = c.truth;
  const Eigen::Vector2d est0 = c.estimated_start, true0 = c.truth_start;
  for (bool fitted : {false, true}) {
    TrackResult r{
        recording.name, dataset, fitted ? "fitted rotation" : "absolute heading", group, c.distance_m, {}, {}, {}};
    const double angle = fitted ? fit_rotation(d_est, d_true) : 0.0;
    r.errors_m = aligned_errors_m(c, angle);
    for (const auto& p : est) r.estimated.push_back(rotate(p.xy - est0, angle) + true0);
    r.truth.push_back(true0);
    for (std::size_t i = 0; i < d_true.size(); ++i) r.truth.push_back(d_true[i] + true0);
    results.push_back(std::move(r));
  }
  return results;
}

double mean_percent(const TrackResult& r) {
  const ErrorStats s = error_stats(r.errors_m);
  return r.distance_m > 0 ? 100.0 * s.mean / r.distance_m : 0.0;
}

// One landmark dataset's figures (a group, or all of it with group ""): the median over walks of
// the mean error / distance, with the absolute heading and with one fitted rotation, and the
// 75 % error pooled over every landmark, absolute.
nlohmann::json landmark_summary(const std::vector<TrackResult>& results, const std::string& dataset,
                                const std::string& group) {
  std::vector<double> absolute_pct, fitted_pct, absolute_errors;
  for (const auto& r : results) {
    if (r.dataset != dataset || (!group.empty() && r.group != group) || r.errors_m.empty()) continue;
    if (r.alignment == "fitted rotation") {
      fitted_pct.push_back(mean_percent(r));
    } else {
      absolute_pct.push_back(mean_percent(r));
      absolute_errors.insert(absolute_errors.end(), r.errors_m.begin(), r.errors_m.end());
    }
  }
  return {{"walks", absolute_pct.size()},
          {"median_mean_pct_absolute", percentile(absolute_pct, 50)},
          {"median_mean_pct_fitted", percentile(fitted_pct, 50)},
          {"p75_m_absolute", percentile(absolute_errors, 75)}};
}

void print_row(const std::string& label, const std::string& alignment, double distance, const ErrorStats& s,
               double pct) {
  std::printf("%-44s %-17s %7.1f %5zu %6.2f %6.2f %6.2f %6.2f %6.1f%%\n", label.c_str(), alignment.c_str(), distance,
              s.count, s.mean, s.p50, s.p75, s.p95, pct);
}

void write_plot(const fs::path& dir, const TrackResult& r) {
  io::Plot plot;
  plot.title = r.recording + " (" + r.alignment + ")";
  plot.x_label = r.dataset == "tyrex" ? "room x (m)" : "east (m)";
  plot.y_label = r.dataset == "tyrex" ? "room y (m)" : "north (m)";
  plot.equal_aspect = true;
  plot.series.push_back({"estimated", r.estimated, io::series_color(0), false});
  plot.series.push_back({r.dataset == "tyrex" ? "motion capture" : "landmarks", r.truth, io::series_color(1), true});
  const std::string suffix = r.alignment == "absolute heading" ? "_absolute" : "";
  io::write_file(dir / (fs::path(r.recording).stem().string() + suffix + ".svg"), io::render_svg(plot));
}

}  // namespace

int eval_track(const Words& words) {
  Args args(words, Options{{"datasets", "DIR", "the datasets folder (default: ../shared/datasets or $PDR_DATASETS)"},
                           {"plot-dir", "DIR", "write each track's plot there (SVG)"},
                           {"calibration", "FILE", "one user calibration (JSON) for every recording"},
                           {"phone-calibration", "", "calibrate tyrex's magnetometer from its calib_mag sessions"},
                           {"json", "", "print JSON instead of text"}} +
                       kPipelineOptions);
  args.expect_positionals(
      0, 0,
      std::string("pdr eval track [--datasets DIR] [--plot-dir DIR] [--calibration FILE | --phone-calibration] ") +
          kPipelineOptionsUsage + "|truth [--json]");
  // --mode truth forces each recording's labelled mode: the track error without recognition errors.
  const bool true_modes = args.option("mode") == "truth";
  const PipelineSettings settings = true_modes ? PipelineSettings{} : pipeline_settings(args);
  const auto datasets =
      args.option("datasets") ? std::optional<fs::path>(*args.option("datasets")) : io::datasets_dir();
  if (!datasets) throw std::runtime_error("no datasets folder (set --datasets or PDR_DATASETS)");
  // By default every recording runs as a new phone would: no calibration, everything learnt
  // online from the stream. A given calibration applies to every recording; --phone-calibration
  // gives tyrex the one its user would make from the phone's calibration sessions.
  const nlohmann::json given =
      args.option("calibration") ? nlohmann::json::parse(io::read_file(*args.option("calibration"))) : nlohmann::json();
  const nlohmann::json tyrex_calibration =
      given.is_null() && args.flag("phone-calibration") ? tyrex_phone_calibration(*datasets / "tyrex-attitude") : given;

  std::vector<TrackResult> results;
  std::vector<fs::path> tyrex;
  for (const auto& entry : fs::directory_iterator(*datasets / "tyrex-attitude")) tyrex.push_back(entry.path());
  std::sort(tyrex.begin(), tyrex.end());
  for (const auto& path : tyrex) {
    const auto name = io::parse_tyrex_name(path.filename().string());
    if (!name || !name->mode) continue;
    const Recording rec = io::load_recording(path);
    const std::string group = to_string(*name->mode) + (name->disturbed ? " Dist" : " NoDist");
    PipelineSettings recording_settings = settings;
    if (true_modes) recording_settings.forced_mode = name->mode;
    results.push_back(evaluate_tyrex(rec, estimated_track(rec, recording_settings, tyrex_calibration), group));
  }
  // The IPIN-format logs: the museum, and the mall floor by floor (absent: skipped). Each also as
  // the textbook PDR headed by the phone's own orientation gives it (dataset "...-ahrs").
  std::vector<std::pair<fs::path, std::string>> logs;  // path, dataset
  for (const auto& entry : fs::directory_iterator(*datasets / "ipin2023-track3"))
    logs.emplace_back(entry.path(), "ipin");
  if (fs::is_directory(*datasets / "ms-indoor-site1")) {
    for (const auto& floor : fs::directory_iterator(*datasets / "ms-indoor-site1")) {
      if (!floor.is_directory()) continue;
      for (const auto& entry : fs::directory_iterator(floor.path())) {
        if (entry.path().extension() == ".txt") logs.emplace_back(entry.path(), "ms");
      }
    }
  }
  std::sort(logs.begin(), logs.end());
  // The mall's walks also map-matched on their floor's plan: from the first landmark as the only
  // fix (dataset "ms-matched", absolute heading only), and from no fix at all.
  const MapMatcherSettings matcher_settings;
  std::vector<UnfixedMatch> unfixed;
  for (const auto& [path, dataset] : logs) {
    const Recording rec = io::load_recording(path);
    PipelineSettings recording_settings = settings;
    if (true_modes) recording_settings.forced_mode = MotionMode{MovementState::Walking, Pose::Holding};
    const std::string group = dataset == "ms" ? "floor " + path.parent_path().filename().string() : "Walking/Holding";
    const std::vector<PositionEvent> positions = pipeline_positions(rec, recording_settings, given);
    for (auto& r : evaluate_landmarks(rec, timed_points(rec, positions), dataset, group)) {
      results.push_back(std::move(r));
    }
    const fs::path plan_path = path.parent_path() / "geojson_map.json";
    if (dataset == "ms" && fs::exists(plan_path) && !rec.landmarks.empty()) {
      const GeoPoint origin{rec.landmark_origin_lat_deg, rec.landmark_origin_lon_deg};
      const auto plan = std::make_shared<const FloorPlan>(
          protocol::parse_floor_plan_geojson(io::read_file(plan_path), origin, plan_path.string()).plan);
      const Fix fix{rec.landmarks.front().t_s - rec.common_minus_sensor_s, {0, 0}, kSurveyedFixSigma_m};
      const auto matched = map_match(positions, plan, std::span(&fix, 1), matcher_settings).points;
      // Absolute only: one rotation fitted in hindsight would turn a track the walls hold.
      for (auto& r : evaluate_landmarks(rec, timed_points(matched), "ms-matched", group)) {
        if (r.alignment == "absolute heading") results.push_back(std::move(r));
      }
      unfixed.push_back(match_without_fix(rec, map_match(positions, plan, {}, matcher_settings).points));
    }
    for (auto& r : evaluate_landmarks(rec, ahrs_baseline_track(rec), dataset + "-ahrs", group)) {
      results.push_back(std::move(r));
    }
  }

  if (auto dir = args.option("plot-dir")) {
    fs::create_directories(*dir);
    for (const auto& r : results) write_plot(*dir, r);
  }

  // Pooled per group (pose and state) and the summary figures the targets name.
  std::map<std::string, std::vector<const TrackResult*>> groups;
  for (const auto& r : results) groups[r.dataset + " " + r.group + " / " + r.alignment].push_back(&r);
  std::vector<double> tyrex_walking_pct;
  for (const auto& r : results) {
    if (r.dataset == "tyrex" && r.group.rfind("Walking", 0) == 0) tyrex_walking_pct.push_back(mean_percent(r));
  }
  const double tyrex_mean_pct = error_stats(tyrex_walking_pct).mean;
  const nlohmann::json summaries = {{"ipin", landmark_summary(results, "ipin", "")},
                                    {"ipin-ahrs", landmark_summary(results, "ipin-ahrs", "")},
                                    {"ms", landmark_summary(results, "ms", "")},
                                    {"ms-ahrs", landmark_summary(results, "ms-ahrs", "")},
                                    {"ms-matched", landmark_summary(results, "ms-matched", "")}};
  const UnfixedSummary ms_without_fix = unfixed_summary(unfixed, 60.0);
  nlohmann::json ms_floors;
  for (const auto& r : results) {
    if (r.dataset == "ms" && !ms_floors.contains(r.group)) {
      ms_floors[r.group] = {{"pipeline", landmark_summary(results, "ms", r.group)},
                            {"ahrs", landmark_summary(results, "ms-ahrs", r.group)},
                            {"matched", landmark_summary(results, "ms-matched", r.group)}};
    }
  }
  const double ipin_median_pct = summaries["ipin"]["median_mean_pct_fitted"].get<double>();
  const double ipin_abs_p75 = summaries["ipin"]["p75_m_absolute"].get<double>();

  if (args.flag("json")) {
    nlohmann::json rows = nlohmann::json::array();
    for (const auto& r : results) {
      const ErrorStats s = error_stats(r.errors_m);
      rows.push_back({{"recording", r.recording},
                      {"dataset", r.dataset},
                      {"alignment", r.alignment},
                      {"group", r.group},
                      {"distance_m", r.distance_m},
                      {"points", s.count},
                      {"mean_m", s.mean},
                      {"p50_m", s.p50},
                      {"p75_m", s.p75},
                      {"p95_m", s.p95},
                      {"mean_pct_distance", mean_percent(r)}});
    }
    std::cout << nlohmann::json{{"recordings", rows},
                                {"ipin_median_mean_pct_fitted", ipin_median_pct},
                                {"ipin_p75_m_absolute", ipin_abs_p75},
                                {"tyrex_walking_mean_pct", tyrex_mean_pct},
                                {"landmarks", summaries},
                                {"ms_floors", ms_floors},
                                {"ms_matched_without_fix",
                                 {{"walks", ms_without_fix.walks},
                                  {"converged_within_s", ms_without_fix.within_s},
                                  {"converged_share", ms_without_fix.converged_share},
                                  {"p50_m_after_convergence", ms_without_fix.p50_m},
                                  {"p75_m_after_convergence", ms_without_fix.p75_m}}}}
                     .dump(2)
              << "\n";
    return 0;
  }
  std::printf("%-44s %-17s %7s %5s %6s %6s %6s %6s %7s\n", "recording", "alignment", "dist_m", "n", "mean", "p50",
              "p75", "p95", "mean/d");
  for (const auto& r : results) {
    print_row(r.recording + " [" + r.group + "]", r.alignment, r.distance_m, error_stats(r.errors_m), mean_percent(r));
  }
  std::printf("\npooled by group (errors in m; mean/d = pooled mean error / mean distance)\n");
  for (const auto& [group, members] : groups) {
    std::vector<double> errors;
    double distance = 0;
    for (const auto* r : members) {
      errors.insert(errors.end(), r->errors_m.begin(), r->errors_m.end());
      distance += r->distance_m;
    }
    const ErrorStats s = error_stats(errors);
    const double mean_distance = distance / static_cast<double>(members.size());
    print_row(group, std::to_string(members.size()) + " recordings", mean_distance, s,
              mean_distance > 0 ? 100.0 * s.mean / mean_distance : 0.0);
  }
  std::printf("\nipin2023-track3, fitted rotation: median over recordings of mean error / distance = %.2f%%\n",
              ipin_median_pct);
  std::printf("ipin2023-track3, absolute heading: 75%% landmark error = %.1f m\n", ipin_abs_p75);
  std::printf("tyrex-attitude walking: mean of (mean error / distance) = %.2f%%\n", tyrex_mean_pct);
  std::printf(
      "\nlandmarks, median over walks of mean error / distance (absolute heading, fitted rotation), "
      "75%% error absolute:\n");
  for (const auto& [name, sum] : summaries.items()) {
    if (sum["walks"].get<std::size_t>() == 0) continue;
    std::printf("  %-10s %3zu walks  %6.2f%%  %6.2f%%  %6.1f m\n", name.c_str(), sum["walks"].get<std::size_t>(),
                sum["median_mean_pct_absolute"].get<double>(), sum["median_mean_pct_fitted"].get<double>(),
                sum["p75_m_absolute"].get<double>());
  }
  if (ms_without_fix.walks > 0) {
    std::printf(
        "ms-indoor-site1 map-matched with no fix: %.0f%% of %zu walks converge within %.0f s; after it, "
        "p50 %.1f m, p75 %.1f m\n",
        100.0 * ms_without_fix.converged_share, ms_without_fix.walks, ms_without_fix.within_s, ms_without_fix.p50_m,
        ms_without_fix.p75_m);
  }
  return 0;
}

}  // namespace pdr::cli

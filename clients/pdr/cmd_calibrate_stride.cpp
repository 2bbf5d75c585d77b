// pdr calibrate-stride RECORDING... [--pose P] [--out params.json] [--json]: fits the step
// length model (a, b, c per pose) by least squares to recordings with ground truth (tyrex
// motion capture, IPIN landmarks), reports the distance-walked error before (population
// defaults) and after, and cross-validates: fitted on one walk of a user, tested on that
// user's other walks in the same pose.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>

#include "clients/io/files.hpp"
#include "clients/io/load_recording.hpp"
#include "clients/pdr/args.hpp"
#include "clients/pdr/commands.hpp"
#include "clients/pdr/step_tools.hpp"
#include "core/error_stats.hpp"

namespace pdr::cli {

namespace {

using nlohmann::json;

struct Walk {
  std::string name;
  std::string user;
  Pose pose = Pose::Holding;
  std::vector<WalkSegment> segments;
};

// Signed error of the distance walked, percent of the truth.
double distance_error_percent(const StrideParams& params, const Walk& walk) {
  StrideModel model;
  model.set_params(walk.pose, params);
  double predicted = 0, truth = 0;
  for (const WalkSegment& s : walk.segments) {
    truth += s.distance_m;
    for (const StepEvent& e : s.events) predicted += model.event_length_m(walk.pose, e);
  }
  return truth > 0 ? 100 * (predicted - truth) / truth : NAN;
}

double truth_distance_m(const Walk& walk) {
  double d = 0;
  for (const WalkSegment& s : walk.segments) d += s.distance_m;
  return d;
}

constexpr double kCrossWithin_percent = 5;  // the bar for a user's other walks

// How the cross-validated pairs did: how many within kCrossWithin_percent, and the median
// absolute error with the population defaults and with the one-walk calibration.
json cross_summary_json(const json& cross) {
  std::vector<double> before, after;
  for (const auto& c : cross) {
    before.push_back(std::abs(c["error_before_percent"].get<double>()));
    after.push_back(std::abs(c["error_after_percent"].get<double>()));
  }
  const auto within = std::count_if(after.begin(), after.end(), [](double e) { return e <= kCrossWithin_percent; });
  return {{"pairs", cross.size()},
          {"within_percent", kCrossWithin_percent},
          {"pairs_within", within},
          {"median_abs_error_before_percent", percentile(before, 50)},
          {"median_abs_error_after_percent", percentile(after, 50)},
          {"max_abs_error_after_percent", after.empty() ? NAN : *std::max_element(after.begin(), after.end())}};
}

json fit_json(const StrideFit& fit) {
  return {{"a", fit.params.a},
          {"b", fit.params.b},
          {"c", fit.params.c},
          {"fitted_a", fit.fitted_a},
          {"fitted_b", fit.fitted_b},
          {"note", fit.note},
          {"segments", fit.segments},
          {"steps", fit.steps},
          {"frequency_spread_hz", fit.frequency_spread_hz},
          {"variance_spread", fit.variance_spread}};
}

}  // namespace

int cmd_calibrate_stride(const Words& words) {
  const Args args(words, {{"pose", "P", "take every walk as this pose: Holding, Calling, Swinging or Pocket"},
                          {"out", "FILE", "write the fitted parameters there (JSON), for pdr steps --stride-params"},
                          {"json", "", "print JSON instead of text"}});
  args.expect_positionals(1, 1000, "pdr calibrate-stride RECORDING... [--pose P] [--out params.json] [--json]");
  const std::optional<Pose> forced = pose_option(args);
  if (const auto out = args.option("out")) io::check_writable(*out);

  std::vector<Walk> walks;
  json skipped = json::array();
  for (const auto& path : args.positionals()) {
    const Recording r = io::load_recording(path);
    Walk w{r.name, recording_user(r), recording_pose(r, forced), {}};
    w.segments = truth_segments(r, detect_recording_steps(r, w.pose));
    if (w.segments.empty()) {
      skipped.push_back(r.name);
      continue;
    }
    walks.push_back(std::move(w));
  }
  if (walks.empty()) throw std::runtime_error("no recording with ground truth (motion capture or landmarks)");

  StrideModel model;
  json poses = json::object(), rows = json::array(), cross = json::array();
  std::map<Pose, std::vector<const Walk*>> by_pose;
  for (const Walk& w : walks) by_pose[w.pose].push_back(&w);
  for (const auto& [pose, list] : by_pose) {
    const StrideParams defaults = default_stride_params(pose);
    std::vector<WalkSegment> all;
    for (const Walk* w : list) all.insert(all.end(), w->segments.begin(), w->segments.end());
    const StrideFit fit = fit_stride_params(all, defaults);
    model.set_params(pose, fit.params);
    poses[std::string(to_string(pose))] = fit_json(fit);
    for (const Walk* w : list) {
      rows.push_back({{"recording", w->name},
                      {"pose", std::string(to_string(pose))},
                      {"distance_m", truth_distance_m(*w)},
                      {"error_before_percent", distance_error_percent(defaults, *w)},
                      {"error_after_percent", distance_error_percent(fit.params, *w)}});
    }
    // Fitted on one walk, tested on the same user's other walks in this pose.
    for (const Walk* train : list) {
      if (train->user.empty()) continue;
      const StrideFit one = fit_stride_params(train->segments, defaults);
      for (const Walk* test : list) {
        if (test == train || test->user != train->user) continue;
        cross.push_back({{"calibrated_on", train->name},
                         {"tested_on", test->name},
                         {"pose", std::string(to_string(pose))},
                         {"fitted_a", one.fitted_a},
                         {"fitted_b", one.fitted_b},
                         {"error_before_percent", distance_error_percent(defaults, *test)},
                         {"error_after_percent", distance_error_percent(one.params, *test)}});
      }
    }
  }
  if (const auto out = args.option("out")) io::write_file(*out, model.to_json().dump(2) + "\n");

  if (args.flag("json")) {
    std::cout << json{{"fits", poses},
                      {"recordings", rows},
                      {"cross_validation", cross},
                      {"cross_validation_summary", cross_summary_json(cross)},
                      {"skipped", skipped},
                      {"stride_params", model.to_json()}}
                     .dump(1)
              << "\n";
    return 0;
  }
  for (const auto& [pose, f] : poses.items()) {
    std::printf("%s: a %.4f  b %.5f  c %.4f  (%zu segments, %zu steps, frequency spread %.3f Hz)%s%s\n", pose.c_str(),
                f["a"].get<double>(), f["b"].get<double>(), f["c"].get<double>(), f["segments"].get<std::size_t>(),
                f["steps"].get<std::size_t>(), f["frequency_spread_hz"].get<double>(),
                f["note"].get<std::string>().empty() ? "" : "\n  ", f["note"].get<std::string>().c_str());
  }
  std::printf("\ndistance walked, error %% (fit on all of them)\n%-40s %-9s %9s %8s %8s\n", "recording", "pose",
              "true_m", "before", "after");
  for (const auto& r : rows) {
    std::printf("%-40s %-9s %9.1f %8.2f %8.2f\n", r["recording"].get<std::string>().c_str(),
                r["pose"].get<std::string>().c_str(), r["distance_m"].get<double>(),
                r["error_before_percent"].get<double>(), r["error_after_percent"].get<double>());
  }
  if (!cross.empty()) {
    std::printf("\ncross-validated: fitted on one walk, tested on the same user's other walks\n%-36s %-36s %8s %8s\n",
                "calibrated on", "tested on", "before", "after");
    for (const auto& c : cross) {
      std::printf("%-36s %-36s %8.2f %8.2f\n", c["calibrated_on"].get<std::string>().c_str(),
                  c["tested_on"].get<std::string>().c_str(), c["error_before_percent"].get<double>(),
                  c["error_after_percent"].get<double>());
    }
    const json summary = cross_summary_json(cross);
    std::printf("%zu of %zu pairs within %.0f %%; median |error| %.1f %% before, %.1f %% after (worst %.1f %%)\n",
                summary["pairs_within"].get<std::size_t>(), summary["pairs"].get<std::size_t>(), kCrossWithin_percent,
                summary["median_abs_error_before_percent"].get<double>(),
                summary["median_abs_error_after_percent"].get<double>(),
                summary["max_abs_error_after_percent"].get<double>());
  }
  for (const auto& s : skipped) std::printf("skipped (no ground truth): %s\n", s.get<std::string>().c_str());
  if (const auto out = args.option("out")) std::printf("parameters written to %s\n", out->c_str());
  return 0;
}

}  // namespace pdr::cli

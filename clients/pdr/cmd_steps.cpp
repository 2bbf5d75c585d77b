// pdr steps RECORDING [--pose P] [--stride-params FILE] [--json]: every step or stride the
// detector finds (time on the recording's common clock, steps, length) and the totals.
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "clients/io/load_recording.hpp"
#include "clients/pdr/args.hpp"
#include "clients/pdr/commands.hpp"
#include "clients/pdr/step_tools.hpp"

namespace pdr::cli {

int cmd_steps(const Words& words) {
  const Args args(words,
                  {{"pose", "P", "take the walk as this pose: Holding, Calling, Swinging or Pocket"},
                   {"stride-params", "FILE", "stride model from pdr calibrate-stride (default: the population's)"},
                   {"json", "", "print JSON instead of text"}});
  args.expect_positionals(1, 1, "pdr steps RECORDING [--pose P] [--stride-params FILE] [--json]");
  const Recording recording = io::load_recording(args.positionals()[0]);
  const Pose pose = recording_pose(recording, pose_option(args));
  const StrideModel model = stride_model_option(args);
  const std::vector<StepEvent> events = detect_recording_steps(recording, pose);

  nlohmann::json rows = nlohmann::json::array();
  double distance_m = 0;
  for (const StepEvent& e : events) {
    const double length_m = model.event_length_m(pose, e);
    distance_m += length_m;
    rows.push_back({{"t_s", e.t_s + recording.common_minus_sensor_s},
                    {"steps", e.steps},
                    {"period_s", e.period_s},
                    {"acc_variance", e.acc_variance},
                    {"length_m", length_m}});
  }
  const int steps = total_steps(events);
  if (args.flag("json")) {
    nlohmann::json out = {{"recording", recording.name},
                          {"pose", std::string(to_string(pose))},
                          {"stride_params", model.to_json()[std::string(to_string(pose))]},
                          {"events", rows},
                          {"totals", {{"events", events.size()}, {"steps", steps}, {"distance_m", distance_m}}}};
    if (!recording.true_step_times_s.empty()) out["totals"]["true_steps"] = recording.true_step_times_s.size();
    std::cout << out.dump(1) << "\n";
    return 0;
  }
  std::printf("%s: pose %s (events are %s)\n", recording.name.c_str(), std::string(to_string(pose)).c_str(),
              peak_is_stride(pose) ? "strides of two steps" : "steps");
  std::printf("%10s %5s %8s %9s %8s\n", "t_s", "steps", "period_s", "acc_var", "length_m");
  for (const auto& r : rows) {
    std::printf("%10.3f %5d %8.3f %9.3f %8.3f\n", r["t_s"].get<double>(), r["steps"].get<int>(),
                r["period_s"].get<double>(), r["acc_variance"].get<double>(), r["length_m"].get<double>());
  }
  std::printf("total: %zu events, %d steps, %.1f m", events.size(), steps, distance_m);
  if (!recording.true_step_times_s.empty()) std::printf(" (true steps: %zu)", recording.true_step_times_s.size());
  std::printf("\n");
  return 0;
}

}  // namespace pdr::cli

// pdr modes: the motion mode of every window of a recording, as the streaming recognizer
// decides it.
#include <cstdio>
#include <iostream>
#include <map>

#include "clients/io/load_recording.hpp"
#include "clients/pdr/args.hpp"
#include "clients/pdr/commands.hpp"
#include "clients/pdr/mode_dataset.hpp"
#include "core/conditioning.hpp"
#include "core/mode_recognizer.hpp"

namespace pdr::cli {

int cmd_modes(const Words& words) {
  Args args(words, {{"model", "FILE", "motion-mode model (default: deploy/models/modes-default.json)"},
                    {"json", "", "print JSON instead of text"}});
  args.expect_positionals(1, 1, "pdr modes RECORDING [--model MODEL] [--json]");
  const std::filesystem::path model_path = args.option_or("model", default_mode_model_path().string());
  auto model = std::make_shared<const ModeModel>(load_mode_model(model_path));
  const Recording recording = io::load_recording(args.positionals()[0]);

  ModeRecognizer recognizer(model);
  std::vector<ModeDecision> decisions;
  for (const ImuFrame& frame : condition_recording(recording)) {
    if (auto d = recognizer.update(frame)) decisions.push_back(*d);
  }
  std::map<std::string, int> counts;
  for (const auto& d : decisions) counts[to_string(d.smoothed)]++;
  const auto common = [&](double t_s) { return t_s + recording.common_minus_sensor_s; };

  if (args.flag("json")) {
    nlohmann::json rows = nlohmann::json::array();
    for (const auto& d : decisions) {
      rows.push_back({{"t_s", common(d.t_s)},
                      {"state", to_string(d.smoothed.state)},
                      {"pose", to_string(d.smoothed.pose)},
                      {"state_prob", d.state_prob},
                      {"pose_prob", d.pose_prob},
                      {"raw_state", to_string(d.raw.state)},
                      {"raw_pose", to_string(d.raw.pose)},
                      {"used_gyro", d.used_gyro}});
    }
    std::cout << nlohmann::json{{"recording", recording.name},
                                {"model", model_path.string()},
                                {"windows", rows},
                                {"smoothed_counts", counts}}
                     .dump(2)
              << "\n";
    return 0;
  }
  // state/pose are the smoothed decision; raw_* the window's own; probabilities are the raw ones.
  std::printf("t_s,state,pose,state_prob,pose_prob,raw_state,raw_pose\n");
  for (const auto& d : decisions) {
    std::printf("%.3f,%s,%s,%.3f,%.3f,%s,%s\n", common(d.t_s), to_string(d.smoothed.state).data(),
                to_string(d.smoothed.pose).data(), d.state_prob, d.pose_prob, to_string(d.raw.state).data(),
                to_string(d.raw.pose).data());
  }
  return 0;
}

}  // namespace pdr::cli

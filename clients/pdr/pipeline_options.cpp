#include "clients/pdr/pipeline_options.hpp"

#include <filesystem>
#include <memory>

#include "clients/pdr/mode_dataset.hpp"

namespace pdr::cli {

PipelineSettings pipeline_settings(const Args& args) {
  PipelineSettings settings;
  settings.refine_hard_iron = !args.flag("no-hard-iron-refinement");
  settings.gyro_hard_iron = !args.flag("no-gyro-hard-iron");
  settings.heading.check_compass = !args.flag("no-compass-check");
  if (auto mode = args.option("mode")) {
    const auto slash = mode->find('/');
    const auto state = parse_movement_state(mode->substr(0, slash));
    const auto pose = slash == std::string::npos ? std::nullopt : parse_pose(mode->substr(slash + 1));
    if (!state || !pose) throw UsageError("--mode takes STATE/POSE, e.g. Walking/Pocket: '" + *mode + "'");
    settings.forced_mode = MotionMode{*state, *pose};
    return settings;
  }
  const std::string model = args.option_or("model", default_mode_model_path().string());
  if (model == "none") return settings;
  if (!args.option("model") && !std::filesystem::exists(model)) return settings;  // no shipped model
  settings.mode_model = std::make_shared<const ModeModel>(load_mode_model(model));
  return settings;
}

}  // namespace pdr::cli

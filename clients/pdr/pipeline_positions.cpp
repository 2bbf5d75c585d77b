#include "clients/pdr/pipeline_positions.hpp"

#include <variant>

#include "core/recording_replay.hpp"
#include "protocol/user_calibration_json.hpp"

namespace pdr::cli {

std::vector<PositionEvent> pipeline_positions(const Recording& recording, const PipelineSettings& settings,
                                              const nlohmann::json& calibration) {
  Pipeline pipeline(settings);
  if (!calibration.is_null()) pipeline.apply_calibration(protocol::parse_user_calibration(calibration));
  std::vector<PositionEvent> positions;
  for (const auto& event : run_recording(pipeline, recording)) {
    if (const auto* p = std::get_if<PositionEvent>(&event)) positions.push_back(*p);
  }
  return positions;
}

}  // namespace pdr::cli

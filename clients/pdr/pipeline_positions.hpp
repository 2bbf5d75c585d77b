#pragma once
// A recorded walk streamed through the real Pipeline, as pdrd would run it: the one setup that
// `pdr eval track` and `pdr eval heading` share, so that both measure what runs live.

#include <nlohmann/json.hpp>
#include <vector>

#include "core/pipeline.hpp"
#include "core/recording.hpp"

namespace pdr::cli {

/// Every position the pipeline emits for `recording`, in order, after applying `calibration`
/// (a UserCalibration JSON; null: none, the magnetometer is learnt online).
std::vector<PositionEvent> pipeline_positions(const Recording& recording, const PipelineSettings& settings,
                                              const nlohmann::json& calibration);

}  // namespace pdr::cli

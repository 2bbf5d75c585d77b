#pragma once
// JSON form of a pipeline snapshot (core/pipeline.hpp's PipelineSnapshot), as the daemon's
// store keeps it between runs:
//   {"version": 1,
//    "start": {"east_m", "north_m", "heading_deg", "heading_known", "floor", "position_known"},
//    "position": {"east_m", "north_m", "variance_m2"},
//    "heading_offset_rad", "heading_offset_pending", "last_heading_deg",
//    "mode": {"state": "Walking", "pose": "Holding"},
//    "counters": {"positions", "steps", "distance_m"},
//    "calibration": { see protocol/user_calibration_json.hpp },
//    "learnt_hard_iron_ut": [x, y, z] or null,   (absent in snapshots from before it was kept)
//    "floor", "placed"}   (absent in snapshots from before floors and fixes: 0, false)

#include <nlohmann/json.hpp>

#include "core/pipeline.hpp"

namespace pdr::protocol {

nlohmann::json to_json(const PipelineSnapshot& snapshot);
/// Throws std::invalid_argument, its text starting "snapshot: ", for anything missing, of the
/// wrong type, or of another version.
PipelineSnapshot parse_pipeline_snapshot(const nlohmann::json& j);

}  // namespace pdr::protocol

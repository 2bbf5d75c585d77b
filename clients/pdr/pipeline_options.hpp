#pragma once
// The pipeline settings that `pdr run` and `pdr eval track` share: which mode model, or a
// forced mode.

#include <string>

#include "clients/pdr/args.hpp"
#include "core/pipeline.hpp"

namespace pdr::cli {

/// The options pipeline_settings() reads, for the Args of a command that calls it.
inline const Options kPipelineOptions{
    {"model", "FILE|none", "motion-mode model (default: deploy/models/modes-default.json; none: no recognition)"},
    {"mode", "STATE/POSE", "force one motion mode, e.g. Walking/Pocket, instead of recognising it"},
    {"no-hard-iron-refinement", "", "apply a given magnetometer calibration as it is, without refining its offset"},
    {"no-gyro-hard-iron", "", "do not learn the magnetometer's offset from the gyroscope"},
    {"no-compass-check", "", "use the compass even when it does not turn with the gyroscope"}};

inline constexpr const char* kPipelineOptionsUsage =
    "[--model FILE|none] [--mode STATE/POSE] [--no-hard-iron-refinement] [--no-gyro-hard-iron] [--no-compass-check]";

/// --model FILE (default: the shipped deploy/models/modes-default.json; "none": no
/// recognition) and --mode STATE/POSE (e.g. Walking/Pocket: forced, no recognition);
/// --no-hard-iron-refinement applies a given magnetometer calibration as it is.
PipelineSettings pipeline_settings(const Args& args);

}  // namespace pdr::cli

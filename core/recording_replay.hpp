#pragma once
// A recording as the stream a phone would have sent: every sample of every sensor, in time order.

#include <vector>

#include "core/pipeline.hpp"
#include "core/recording.hpp"

namespace pdr {

/// All accelerometer, gyroscope, magnetometer and pressure samples merged by sensor time
/// (stable: equal times keep the order accelerometer, gyroscope, magnetometer, pressure).
std::vector<RawSample> interleave_samples(const Recording& recording);

/// Feeds the whole recording through `pipeline`, as a phone streaming it would, and returns
/// every event it produced, in order.
std::vector<PipelineEvent> run_recording(Pipeline& pipeline, const Recording& recording);

}  // namespace pdr

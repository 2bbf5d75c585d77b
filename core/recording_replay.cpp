#include "core/recording_replay.hpp"

#include <algorithm>

namespace pdr {

std::vector<RawSample> interleave_samples(const Recording& r) {
  std::vector<RawSample> out;
  out.reserve(r.accelerometer.size() + r.gyroscope.size() + r.magnetometer.size() + r.pressure.size());
  for (const auto& s : r.accelerometer) out.push_back({SensorType::Accelerometer, s.t_s, s.value});
  for (const auto& s : r.gyroscope) out.push_back({SensorType::Gyroscope, s.t_s, s.value});
  for (const auto& s : r.magnetometer) out.push_back({SensorType::Magnetometer, s.t_s, s.value});
  for (const auto& s : r.pressure) out.push_back({SensorType::Pressure, s.t_s, {s.value, 0, 0}});
  std::stable_sort(out.begin(), out.end(), [](const RawSample& a, const RawSample& b) { return a.t_s < b.t_s; });
  return out;
}

std::vector<PipelineEvent> run_recording(Pipeline& pipeline, const Recording& recording) {
  std::vector<PipelineEvent> events;
  for (const RawSample& s : interleave_samples(recording)) {
    pipeline.push(s);
    pipeline.poll(events);
  }
  pipeline.finish();
  pipeline.poll(events);
  return events;
}

}  // namespace pdr

#include "clients/pdr/phone_stream.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

#include "core/resampler.hpp"

namespace pdr::cli {

std::vector<protocol::IngestBatch> make_batches(std::span<const RawSample> samples, double batch_s,
                                                const std::string& user, const std::string& device,
                                                const std::string& session) {
  std::vector<protocol::IngestBatch> out;
  for (const auto chunk : protocol::split_by_time(samples, batch_s)) {
    out.push_back({user, device, session, out.size(), "", {chunk.begin(), chunk.end()}});
  }
  return out;
}

std::vector<RawSample> resample_imu(const Recording& recording, double rate_hz) {
  std::vector<RawSample> out;
  const auto add = [&](const std::vector<Vec3Sample>& stream, SensorType sensor) {
    // No gap limit: the load generator wants a continuous stream whatever the recording.
    Resampler resampler(rate_hz, 1e9);
    for (const auto& s : stream) {
      resampler.push(s.t_s, s.value, [&](const GridSample& g) {
        out.push_back({sensor, resampler.grid_time_s(g.index), g.value});
      });
    }
  };
  add(recording.accelerometer, SensorType::Accelerometer);
  add(recording.gyroscope, SensorType::Gyroscope);
  add(recording.magnetometer, SensorType::Magnetometer);
  std::stable_sort(out.begin(), out.end(), [](const RawSample& a, const RawSample& b) { return a.t_s < b.t_s; });
  return out;
}

std::vector<SendSlot> schedule_sends(std::span<const double> ready_s, double speed, double loss, double jitter_ms,
                                     std::uint64_t seed, bool in_order) {
  if (!(speed >= 0) || !std::isfinite(speed)) throw std::invalid_argument("speed must be 0 or more");
  if (!(loss >= 0 && loss <= 1)) throw std::invalid_argument("loss must be between 0 and 1");
  if (!(jitter_ms >= 0) || !std::isfinite(jitter_ms)) throw std::invalid_argument("jitter must be 0 or more");
  std::mt19937_64 random(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<SendSlot> slots;
  slots.reserve(ready_s.size());
  for (std::size_t k = 0; k < ready_s.size(); ++k) {
    // Both draws happen for every batch, so the loss pattern does not depend on the speed.
    const double jitter_s = unit(random) * jitter_ms / 1000;
    const bool lost = unit(random) < loss;
    double at_s = speed > 0 ? std::max(0.0, ready_s[k] / speed + jitter_s) : 0.0;
    if (in_order && !slots.empty()) at_s = std::max(at_s, slots.back().send_at_s);
    slots.push_back({k, at_s, lost});
  }
  std::stable_sort(slots.begin(), slots.end(),
                   [](const SendSlot& a, const SendSlot& b) { return a.send_at_s < b.send_at_s; });
  return slots;
}

std::vector<std::vector<PositionEvent>> positions_per_batch(const PipelineSettings& settings,
                                                            std::span<const protocol::IngestBatch> batches) {
  Pipeline pipeline(settings);
  std::vector<std::vector<PositionEvent>> out(batches.size());
  std::vector<PipelineEvent> events;
  for (std::size_t k = 0; k < batches.size(); ++k) {
    for (const RawSample& s : batches[k].samples) pipeline.push(s);
    events.clear();
    pipeline.poll(events);
    for (const auto& e : events) {
      if (const auto* p = std::get_if<PositionEvent>(&e)) out[k].push_back(*p);
    }
  }
  return out;
}

}  // namespace pdr::cli

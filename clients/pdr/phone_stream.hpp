#pragma once
// What `pdr replay` and `pdr load` send as a phone would: a recording cut into batches, when
// each batch goes out (speed, loss, jitter), and which positions the daemon's pipeline emits
// after each batch. No sockets here.

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "core/pipeline.hpp"
#include "core/recording.hpp"
#include "protocol/wire_messages.hpp"

namespace pdr::cli {

/// `samples` (time-ordered) cut into batches of `batch_s` of sensor time, numbered 0, 1, ...
std::vector<protocol::IngestBatch> make_batches(std::span<const RawSample> samples, double batch_s,
                                                const std::string& user, const std::string& device,
                                                const std::string& session);

/// The accelerometer, gyroscope and magnetometer of `recording` interpolated linearly onto one
/// grid at `rate_hz` (sensor times k / rate_hz), merged as interleave_samples orders them.
/// This is how `pdr load` makes every phone a 100 Hz acc+gyr+mag phone whatever the
/// recording's rates (tyrex: 200 Hz acc/gyr decimated, 50 Hz mag interpolated). Pressure is left out.
std::vector<RawSample> resample_imu(const Recording& recording, double rate_hz);

/// When one batch is sent, relative to the start of the stream.
struct SendSlot {
  std::size_t batch = 0;  // index into the batches
  double send_at_s = 0;   // wall-clock seconds after the start
  bool lost = false;      // dropped by the simulated network: never sent
};

/// A phone's sending plan. Batch k is ready once its last sample is taken, ready_s[k] seconds
/// of sensor time after the first sample; it goes out at ready_s[k] / speed plus a uniform
/// delay in [0, jitter_ms] (so jitter can reorder batches), and is lost with probability
/// `loss`. speed 0: no clock, every batch at 0 in order, jitter ignored (as fast as acks allow).
/// `in_order` (a stream transport: WebSocket): nothing overtakes, a delayed batch holds back
/// the ones after it. Sorted by send time (stable). Deterministic for a given seed.
/// Throws std::invalid_argument for speed < 0, loss outside [0, 1], jitter_ms < 0 or non-finite values.
std::vector<SendSlot> schedule_sends(std::span<const double> ready_s, double speed, double loss, double jitter_ms,
                                     std::uint64_t seed, bool in_order = false);

/// For each batch, the positions the daemon emits once it has processed that batch: it runs
/// the same Pipeline, pushing a whole batch and then polling (server/user_session.cpp).
/// With the daemon's settings (same mode model) the answer is exact, since the pipeline is
/// deterministic; it is what makes the load generator's latency free of the step detector's
/// algorithmic delay.
std::vector<std::vector<PositionEvent>> positions_per_batch(const PipelineSettings& settings,
                                                            std::span<const protocol::IngestBatch> batches);

}  // namespace pdr::cli

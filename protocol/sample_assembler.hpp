#pragma once
// What the phone-app adapters (Sensor Logger, HyperIMU, SensorServer) share: the app's clock
// turned into the pipeline's seconds, and per-reading input cut into IngestBatches that the
// same user sessions take as the native protocol's (see protocol/PHONE_APPS.md).
// Pure computation: no sockets, no wall clock.

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <vector>

#include "core/pipeline.hpp"
#include "protocol/wire_messages.hpp"

namespace pdr::protocol {

/// One reading as an app delivers it: the app's clock in integer nanoseconds (whatever its
/// epoch), the value in the pipeline's units (RawSample's).
struct AppReading {
  SensorType sensor = SensorType::Accelerometer;
  std::int64_t time_ns = 0;
  Eigen::Vector3d value{0, 0, 0};
};

/// One device's app clock (UTC ns, ms, ns since boot: all given here in integer ns) as the
/// pipeline's seconds. The origin is chosen once, at the device's first reading, so that
/// times stay small (a double of seconds since the origin keeps nanoseconds for 100 days)
/// and every later reading keeps its exact spacing. A new app session may come with a clock
/// that restarted (a phone rebooted: ns since boot start again); its first reading then
/// continues 10 ms after the last one, so the walk goes on instead of going back in time.
class DeviceClock {
 public:
  static constexpr double kResumeGapS = 0.01;

  /// `time_ns` must be >= 0 (the parsers refuse negative times), so differences never overflow.
  double to_seconds(std::int64_t time_ns);
  /// The next reading may come from a clock that started over.
  void new_session() { rebase_pending_ = origin_ns_.has_value(); }

 private:
  std::optional<std::int64_t> origin_ns_;
  bool rebase_pending_ = false;
  double last_s_ = 0;
};

struct AssemblerSettings {
  double batch_period_s = 0.25;  // sensor time per batch (fewer, larger batches than per reading)
  double max_hold_s = 2.0;       // a stream this far behind the newest is no longer waited for
};
inline constexpr AssemblerSettings kDefaultAssemblerSettings{};

/// Cuts readings that arrive per stream (each stream in its sensor's order, the streams
/// independently) into batches that each cover a time slice after the previous one's, so
/// the pipeline sees exactly what interleave_samples would give for the same samples:
/// a sample is released once every active stream has reached its time. A stream is
/// active while its newest reading is within max_hold_s of the newest of all streams, so a
/// sensor that stops never holds the others back for longer than that. No stream is ever
/// reordered; a reading older than what was already released goes into the next batch
/// (the pipeline drops or handles it, and counts it).
class SampleAssembler {
 public:
  SampleAssembler(std::string user, std::string device, std::string session,
                  const AssemblerSettings& settings = kDefaultAssemblerSettings);

  /// One reading; non-finite times or values are counted in dropped() and not kept.
  void add(const RawSample& sample);
  /// Appends the batches that are complete now (numbered from 0 in this session).
  void take_ready(std::vector<IngestBatch>& out);
  /// Appends everything still held (the app session ended or the connection closed).
  void take_all(std::vector<IngestBatch>& out);

  const std::string& session() const { return session_; }
  std::uint64_t next_seq() const { return next_seq_; }
  std::uint64_t dropped() const { return dropped_; }
  std::size_t held() const { return held_; }

 private:
  static constexpr std::size_t kStreams = 4;  // SensorType values, in the merge's tie order
  static constexpr std::size_t kMaxHeldSamples = 4 * kMaxSamplesPerBatch;
  struct Stream {
    std::deque<RawSample> queued;
    std::optional<double> newest_t_s;
  };

  // Moves every queued sample with t_s <= cut into batches, merged by time (ties in
  // SensorType order), at most kMaxSamplesPerBatch each.
  void release(double cut, std::vector<IngestBatch>& out);

  const std::string user_;
  const std::string device_;
  const std::string session_;
  const AssemblerSettings settings_;
  std::array<Stream, kStreams> streams_;
  std::optional<double> released_until_s_;
  std::size_t held_ = 0;
  std::uint64_t next_seq_ = 0;
  std::uint64_t dropped_ = 0;
};

/// An app's device or session name made into a protocol id (1 to 64 of [A-Za-z0-9._-]):
/// other characters become '_', longer names are cut; empty gives "unnamed".
std::string sanitize_id(std::string_view name);

}  // namespace pdr::protocol

#pragma once
// pdrd's wire protocol (see protocol/WIRE_PROTOCOL.md): the ingest batch a phone sends over
// WebSocket or UDP, the ack and error replies, and the events pushed to dashboards.
// Pure parsing and serialization: bytes in, values or a specific error out; no sockets.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/pipeline.hpp"

namespace pdr::protocol {

// Limits. Anything larger is rejected before it is parsed.
inline constexpr std::size_t kMaxBatchBytes = 256 * 1024;  // one WebSocket message
inline constexpr std::size_t kMaxDatagramBytes = 65507;    // one UDP datagram (IPv4 maximum)
inline constexpr std::size_t kMaxSamplesPerBatch = 8192;   // all streams together
inline constexpr std::size_t kMaxIdBytes = 64;             // user, device, session, token
inline constexpr std::size_t kDatagramHeaderBytes = 8;     // magic + CRC-32
inline constexpr char kDatagramMagic[4] = {'P', 'D', 'R', '1'};
inline constexpr int kProtocolVersion = 1;
// The largest seq: the largest integer a JSON number carries exactly in every language
// (2^53 - 1, JavaScript's Number.MAX_SAFE_INTEGER), so a phone never sends one it cannot count.
inline constexpr std::uint64_t kMaxSeq = (std::uint64_t{1} << 53) - 1;
// The largest |t_s| in seconds: covers an uptime clock and Unix-epoch seconds (until the
// year 2286), and keeps sub-microsecond resolution in a double.
inline constexpr double kMaxSampleTime_s = 1e10;

/// Why a message was rejected. The snake_case name (error_name) is what the wire carries.
enum class WireError {
  ok,
  too_large,            // over the byte or sample limit
  malformed_json,       // not JSON (NaN, Infinity and numbers beyond a double, e.g. 1e999, neither)
  wrong_type,           // a field has the wrong JSON type, or the message is not an object
  missing_field,        // a required field is absent
  unsupported_version,  // "v" is not kProtocolVersion
  bad_id,               // user/device/session/token empty, too long or with other characters
  datagram_too_short,   // fewer bytes than the datagram header
  bad_magic,            // the datagram does not start with "PDR1"
  bad_checksum,         // the CRC-32 does not match the payload
  out_of_range,         // seq above kMaxSeq, or a sample time beyond kMaxSampleTime_s
};
std::string_view error_name(WireError error);

struct ParseError {
  WireError code = WireError::ok;
  std::string detail;  // names the field and the reason, e.g. "samples.acc[3][2]: not finite"
};

/// A value or the reason there is none.
template <class T>
struct Parsed {
  std::optional<T> value;
  ParseError error;
  explicit operator bool() const { return value.has_value(); }
};

/// One batch of samples from one phone session.
struct IngestBatch {
  std::string user;     // who walks: one pipeline per user
  std::string device;   // which phone (informational)
  std::string session;  // the phone's recording session; seq counts within it
  std::uint64_t seq = 0;
  std::string token;  // UDP only (WebSocket authenticates at the upgrade); empty if absent.
                      // pdrd sets it to the token that let the batch in, for every transport.
  /// Every sample, in the order the pipeline gets them: each stream in the order the phone
  /// sent it, the streams merged by sensor time (ties: accelerometer, gyroscope,
  /// magnetometer, pressure), exactly as pdr::interleave_samples orders a recording.
  std::vector<RawSample> samples;
};

/// True for 1..kMaxIdBytes characters from [A-Za-z0-9._-].
bool valid_id(std::string_view id);

Parsed<IngestBatch> parse_batch(std::string_view json);
/// The batch as JSON; samples are grouped per stream, keeping their order.
std::string serialize_batch(const IngestBatch& batch);

/// A UDP datagram: "PDR1", CRC-32 (IEEE, as zlib's crc32) of the payload as 4 bytes
/// big-endian, then the payload: a batch JSON from the phone, an ack JSON from pdrd.
/// open_datagram checks the envelope and gives the payload (a view into `datagram`).
Parsed<std::string_view> open_datagram(std::span<const std::byte> datagram);
std::vector<std::byte> seal_datagram(std::string_view payload);
Parsed<IngestBatch> parse_datagram(std::span<const std::byte> datagram);
std::vector<std::byte> serialize_datagram(const IngestBatch& batch);
std::uint32_t crc32(std::span<const std::byte> bytes);

/// The reply to one batch, sent once the batch's results are committed to the store.
struct Ack {
  std::string session;
  std::uint64_t seq = 0;
  bool duplicate = false;  // already received: not processed again
};
std::string serialize_ack(const Ack& ack);
/// A rejected message. `code` is error_name() of a WireError, or a server-side reason
/// ("unauthorized", "too_many_users", "store_failed"); `seq` when the batch had one.
std::string serialize_error(std::string_view code, std::string_view detail,
                            std::optional<std::uint64_t> seq = std::nullopt);
/// What the server sends a phone: an ack or an error.
struct Reply {
  std::optional<Ack> ack;
  std::string error_code;  // empty for an ack
  std::string detail;
  std::optional<std::uint64_t> seq;  // of the rejected batch, when known
};
Parsed<Reply> parse_reply(std::string_view json);
/// serialize_ack or serialize_error, as the reply holds.
std::string serialize_reply(const Reply& reply);

/// One event pushed to dashboards: the pipeline's event and whose it is.
struct PushEvent {
  std::string user;
  PipelineEvent event;
};
std::string serialize_event(std::string_view user, const PipelineEvent& event);
Parsed<PushEvent> parse_event(std::string_view json);
/// What a dashboard that subscribed with `array=1` is sent: serialized events, in order, as one
/// JSON array; one message carries every event that was waiting for the connection.
std::string serialize_event_array(std::span<const std::string_view> events);
/// One event (an object) or several (an array of them, as serialize_event_array writes).
Parsed<std::vector<PushEvent>> parse_events(std::string_view json);

/// Cuts a time-ordered sample stream into consecutive batches covering `period_s` of sensor
/// time each (the last may be shorter), at most kMaxSamplesPerBatch samples each.
std::vector<std::span<const RawSample>> split_by_time(std::span<const RawSample> samples, double period_s);

}  // namespace pdr::protocol

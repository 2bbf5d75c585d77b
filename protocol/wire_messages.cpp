#include "protocol/wire_messages.hpp"

#include "protocol/json_events.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>

namespace pdr::protocol {

namespace {

using nlohmann::json;

// The streams of a batch, in the tie order of the merge (interleave_samples' order).
struct StreamName {
  SensorType sensor;
  const char* key;
  std::size_t values;  // numbers after the time
};
constexpr std::array<StreamName, 4> kStreams{{{SensorType::Accelerometer, "acc", 3},
                                              {SensorType::Gyroscope, "gyr", 3},
                                              {SensorType::Magnetometer, "mag", 3},
                                              {SensorType::Pressure, "pre", 1}}};

template <class T>
Parsed<T> failure(WireError code, std::string detail) {
  return {std::nullopt, {code, std::move(detail)}};
}

// Field lookups that say which field is missing or mistyped, instead of throwing.
const json* find(const json& object, const char* key) {
  const auto it = object.find(key);
  return it == object.end() ? nullptr : &*it;
}

// The one rule for an id, however it was read: present when required, a string, and valid_id.
std::optional<ParseError> check_id(const char* key, bool required, bool present, bool is_string,
                                   const std::string& value) {
  if (!present) {
    if (!required) return std::nullopt;
    return ParseError{WireError::missing_field, std::string(key) + ": required"};
  }
  if (!is_string) return ParseError{WireError::wrong_type, std::string(key) + ": must be a string"};
  if (!valid_id(value)) {
    return ParseError{WireError::bad_id, std::string(key) + ": 1 to " + std::to_string(kMaxIdBytes) +
                                             " characters from A-Z a-z 0-9 . _ -"};
  }
  return std::nullopt;
}

std::optional<ParseError> read_id(const json& object, const char* key, bool required, std::string& out) {
  const json* v = find(object, key);
  const bool is_string = v && v->is_string();
  if (is_string) out = v->get<std::string>();
  return check_id(key, required, v != nullptr, is_string, out);
}

std::optional<ParseError> read_seq(const json& object, std::uint64_t& out) {
  const json* v = find(object, "seq");
  if (!v) return ParseError{WireError::missing_field, "seq: required"};
  if (!v->is_number_unsigned()) {
    return ParseError{WireError::wrong_type, "seq: must be a non-negative integer"};
  }
  out = v->get<std::uint64_t>();
  return std::nullopt;
}

// The JSON parser already refuses NaN, Infinity and overflowing numbers: numbers are finite.
std::optional<ParseError> read_number(const json& v, const std::string& where, double& out) {
  if (!v.is_number()) return ParseError{WireError::wrong_type, where + ": must be a number"};
  out = v.get<double>();
  return std::nullopt;
}

// Merges per-stream sequences by time without reordering any stream; at equal times the
// earlier stream in kStreams goes first. This is what interleave_samples' stable sort gives
// for a recording, so a recording sent in batches reaches the pipeline in the same order.
std::vector<RawSample> merge_streams(std::array<std::vector<RawSample>, kStreams.size()>& streams) {
  std::size_t total = 0;
  for (const auto& s : streams) total += s.size();
  std::vector<RawSample> out;
  out.reserve(total);
  std::array<std::size_t, kStreams.size()> next{};
  while (out.size() < total) {
    std::size_t best = kStreams.size();
    for (std::size_t k = 0; k < kStreams.size(); ++k) {
      if (next[k] == streams[k].size()) continue;
      if (best == kStreams.size() || streams[k][next[k]].t_s < streams[best][next[best]].t_s) best = k;
    }
    out.push_back(streams[best][next[best]++]);
  }
  return out;
}

// A batch read in one pass as read_json reports it: no JSON tree, no allocation per number.
// This is pdrd's hottest path under load (each phone sends ten batches a second).
// Errors are remembered, not returned at once, so that the error reported is the one a
// check of the whole document in field order (type, v, ids, seq, samples, streams in kStreams
// order) finds first; a malformed document is reported as such whatever else is wrong with it.
class BatchReader : public JsonHandler {
 public:
  Parsed<IngestBatch> result() {
    auto fail = [](WireError code, std::string detail) { return failure<IngestBatch>(code, std::move(detail)); };
    if (!top_is_object_) return fail(WireError::wrong_type, "message: must be a JSON object");
    if (!type_seen_) return fail(WireError::missing_field, "type: required");
    if (!type_is_batch_) return fail(WireError::wrong_type, "type: must be \"batch\"");
    if (!version_seen_) return fail(WireError::missing_field, "v: required");
    if (!version_ok_) {
      return fail(WireError::unsupported_version, "v: this server speaks version " + std::to_string(kProtocolVersion));
    }
    for (auto& id : ids_) {
      if (auto e = id.check()) return {std::nullopt, std::move(*e)};
    }
    if (!seq_seen_) return fail(WireError::missing_field, "seq: required");
    if (!seq_ok_) return fail(WireError::wrong_type, "seq: must be a non-negative integer");
    if (seq_ > kMaxSeq) return fail(WireError::out_of_range, "seq: above 2^53 - 1");
    if (!samples_seen_) return fail(WireError::missing_field, "samples: required");
    if (!samples_is_object_) return fail(WireError::wrong_type, "samples: must be an object");
    std::size_t total = 0;
    for (std::size_t k = 0; k < kStreams.size(); ++k) {
      const Stream& stream = streams_[k];
      if (stream.not_array) {
        return fail(WireError::wrong_type, std::string("samples.") + kStreams[k].key + ": must be an array");
      }
      total += stream.rows;
      if (total > kMaxSamplesPerBatch) {
        return fail(WireError::too_large,
                    "samples: more than " + std::to_string(kMaxSamplesPerBatch) + " in one batch");
      }
      if (stream.error) return {std::nullopt, *stream.error};
    }
    std::array<std::vector<RawSample>, kStreams.size()> samples;
    for (std::size_t k = 0; k < kStreams.size(); ++k) samples[k] = std::move(streams_[k].samples);
    IngestBatch batch;
    batch.user = std::move(ids_[0].value);
    batch.device = std::move(ids_[1].value);
    batch.session = std::move(ids_[2].value);
    batch.token = std::move(ids_[3].value);
    batch.seq = seq_;
    batch.samples = merge_streams(samples);
    return {std::move(batch), {}};
  }

  void literal() override { scalar(Scalar::other); }
  void number(double value, bool is_unsigned, std::uint64_t unsigned_value) override {
    number_ = value;
    unsigned_ = unsigned_value;
    scalar(is_unsigned ? Scalar::unsigned_number : Scalar::number);
  }
  void string(std::string& value) override {
    string_ = &value;
    scalar(Scalar::string);
  }
  void key(std::string& name) override {
    if (skip_ == 0) key_.assign(name);
  }
  void start_container(bool object) override { enter(object); }
  void end_container() override { leave(); }

 private:
  enum class Scalar { number, unsigned_number, string, other };
  // Where the reader is: each level is entered by a container that matters to a batch;
  // containers anywhere else are skipped whole.
  enum class Level { none, top, samples, stream, row };

  struct Id {
    const char* key;
    bool required;
    bool seen = false;
    bool is_string = false;
    std::string value;
    std::optional<ParseError> check() const { return check_id(key, required, seen, is_string, value); }
  };

  struct Stream {
    bool not_array = false;
    std::size_t rows = 0;
    std::optional<ParseError> error;  // the first, in the phone's row order
    std::vector<RawSample> samples;
  };

  std::string where(std::size_t row) const {
    return std::string("samples.") + kStreams[stream_].key + "[" + std::to_string(row) + "]";
  }
  void row_error(std::string detail) {
    Stream& s = streams_[stream_];
    if (!s.error) s.error = ParseError{WireError::wrong_type, std::move(detail)};
  }
  std::string row_shape() const {
    return kStreams[stream_].values == 3 ? ": must be [t_s, x, y, z]" : ": must be [t_s, value]";
  }

  void scalar(Scalar kind) {
    if (skip_ > 0) return;
    switch (level_) {
      case Level::none: break;  // a bare scalar document: top_is_object_ stays false
      case Level::top: top_value(kind); break;
      case Level::samples:
        if (select_stream()) streams_[stream_].not_array = true;
        break;
      case Level::stream:
        row_error(where(streams_[stream_].rows) + row_shape());
        ++streams_[stream_].rows;
        break;
      case Level::row:
        if (kind == Scalar::number || kind == Scalar::unsigned_number) {
          if (column_ < 4) row_values_[column_] = number_;
        } else if (!bad_column_) {
          bad_column_ = column_;
        }
        ++column_;
        break;
    }
  }

  void top_value(Scalar kind) {
    if (key_ == "type") {
      type_seen_ = true;
      type_is_batch_ = kind == Scalar::string && *string_ == "batch";
    } else if (key_ == "v") {
      version_seen_ = true;
      version_ok_ = kind != Scalar::string && kind != Scalar::other && number_ == kProtocolVersion;
    } else if (key_ == "seq") {
      seq_seen_ = true;
      seq_ok_ = kind == Scalar::unsigned_number;
      seq_ = unsigned_;
    } else if (key_ == "samples") {
      samples_seen_ = true;
      samples_is_object_ = false;
    } else {
      for (auto& id : ids_) {
        if (key_ != id.key) continue;
        id.seen = true;
        id.is_string = kind == Scalar::string;
        if (id.is_string) id.value = std::move(*string_);
      }
    }
  }

  // The stream named by key_ becomes current, starting afresh (a repeated key: the last wins).
  bool select_stream() {
    for (std::size_t k = 0; k < kStreams.size(); ++k) {
      if (key_ == kStreams[k].key) {
        stream_ = k;
        streams_[k] = Stream{};
        return true;
      }
    }
    return false;
  }

  void enter(bool object) {
    if (skip_ > 0) {
      ++skip_;
      return;
    }
    switch (level_) {
      case Level::none:
        if (object) {
          top_is_object_ = true;
          level_ = Level::top;
        } else {
          skip_ = 1;
        }
        return;
      case Level::top:
        if (key_ == "samples") {
          samples_seen_ = true;
          samples_is_object_ = object;
          if (object) {
            level_ = Level::samples;
            return;
          }
        } else {
          top_value(Scalar::other);
        }
        break;
      case Level::samples:
        if (select_stream()) {
          if (!object) {
            level_ = Level::stream;
            return;
          }
          streams_[stream_].not_array = true;
        }
        break;
      case Level::stream:
        if (!object) {
          level_ = Level::row;
          column_ = 0;
          bad_column_.reset();
          return;
        }
        row_error(where(streams_[stream_].rows) + row_shape());
        ++streams_[stream_].rows;
        break;
      case Level::row:
        if (!bad_column_) bad_column_ = column_;
        ++column_;
        break;
    }
    skip_ = 1;
  }

  void leave() {
    if (skip_ > 0) {
      --skip_;
      return;
    }
    switch (level_) {
      case Level::none: break;
      case Level::top: level_ = Level::none; break;
      case Level::samples: level_ = Level::top; break;
      case Level::stream: level_ = Level::samples; break;
      case Level::row:
        end_row();
        level_ = Level::stream;
        break;
    }
  }

  void end_row() {
    Stream& s = streams_[stream_];
    const StreamName& name = kStreams[stream_];
    const std::size_t row = s.rows++;
    if (column_ != name.values + 1) {
      row_error(where(row) + row_shape());
    } else if (bad_column_) {
      row_error(where(row) + "[" + std::to_string(*bad_column_) + "]: must be a number");
    } else if (!(std::abs(row_values_[0]) <= kMaxSampleTime_s)) {
      if (!s.error) s.error = ParseError{WireError::out_of_range, where(row) + "[0]: t_s beyond 1e10 s"};
    } else if (!s.error && s.rows <= kMaxSamplesPerBatch) {
      s.samples.push_back(
          {name.sensor,
           row_values_[0],
           {row_values_[1], name.values == 3 ? row_values_[2] : 0, name.values == 3 ? row_values_[3] : 0}});
    }
  }

  Level level_ = Level::none;
  int skip_ = 0;  // depth inside a container being skipped
  std::string key_;
  double number_ = 0;
  std::uint64_t unsigned_ = 0;
  std::string* string_ = nullptr;

  bool top_is_object_ = false;
  bool type_seen_ = false, type_is_batch_ = false;
  bool version_seen_ = false, version_ok_ = false;
  bool seq_seen_ = false, seq_ok_ = false;
  std::uint64_t seq_ = 0;
  bool samples_seen_ = false, samples_is_object_ = false;
  std::array<Id, 4> ids_{{{"user", true, false, false, {}},
                          {"device", true, false, false, {}},
                          {"session", true, false, false, {}},
                          {"token", false, false, false, {}}}};

  std::array<Stream, kStreams.size()> streams_{};
  std::size_t stream_ = 0;
  std::size_t column_ = 0;
  std::optional<std::size_t> bad_column_;
  std::array<double, 4> row_values_{};
};

std::size_t stream_index(SensorType sensor) {
  for (std::size_t k = 0; k < kStreams.size(); ++k) {
    if (kStreams[k].sensor == sensor) return k;
  }
  return 0;
}

json mode_json(const MotionMode& mode) {
  return {{"state", std::string(to_string(mode.state))}, {"pose", std::string(to_string(mode.pose))}};
}

std::optional<MotionMode> parse_mode(const json* v) {
  if (!v || !v->is_object()) return std::nullopt;
  const json* state = find(*v, "state");
  const json* pose = find(*v, "pose");
  if (!state || !pose || !state->is_string() || !pose->is_string()) return std::nullopt;
  auto s = parse_movement_state(state->get<std::string>());
  auto p = parse_pose(pose->get<std::string>());
  if (!s || !p) return std::nullopt;
  return MotionMode{*s, *p};
}

// A document nested too deep is discarded, as one that is not JSON.
json parse_object(std::string_view text) {
  if (!json_depth_at_most(text)) return json(json::value_t::discarded);
  return json::parse(text.begin(), text.end(), nullptr, /*allow_exceptions=*/false);
}

}  // namespace

std::string_view error_name(WireError error) {
  switch (error) {
    case WireError::ok: return "ok";
    case WireError::too_large: return "too_large";
    case WireError::malformed_json: return "malformed_json";
    case WireError::wrong_type: return "wrong_type";
    case WireError::missing_field: return "missing_field";
    case WireError::unsupported_version: return "unsupported_version";
    case WireError::bad_id: return "bad_id";
    case WireError::datagram_too_short: return "datagram_too_short";
    case WireError::bad_magic: return "bad_magic";
    case WireError::bad_checksum: return "bad_checksum";
    case WireError::out_of_range: return "out_of_range";
  }
  return "unknown";
}

bool valid_id(std::string_view id) {
  if (id.empty() || id.size() > kMaxIdBytes) return false;
  return std::all_of(id.begin(), id.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' || c == '_' ||
           c == '-';
  });
}

Parsed<IngestBatch> parse_batch(std::string_view text) {
  if (text.size() > kMaxBatchBytes) {
    return failure<IngestBatch>(WireError::too_large,
                                "message: more than " + std::to_string(kMaxBatchBytes) + " bytes");
  }
  BatchReader reader;
  if (!read_json(text, reader)) {
    return failure<IngestBatch>(WireError::malformed_json, "message: not valid JSON");
  }
  return reader.result();
}

std::string serialize_batch(const IngestBatch& batch) {
  json samples = json::object();
  for (const RawSample& s : batch.samples) {
    const StreamName& stream = kStreams[stream_index(s.sensor)];
    json row = json::array({s.t_s, s.value.x()});
    if (stream.values == 3) {
      row.push_back(s.value.y());
      row.push_back(s.value.z());
    }
    samples[stream.key].push_back(std::move(row));
  }
  json doc = {
      {"type", "batch"},          {"v", kProtocolVersion}, {"user", batch.user},           {"device", batch.device},
      {"session", batch.session}, {"seq", batch.seq},      {"samples", std::move(samples)}};
  if (!batch.token.empty()) doc["token"] = batch.token;
  return doc.dump();
}

std::uint32_t crc32(std::span<const std::byte> bytes) {
  static const auto table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  std::uint32_t crc = 0xFFFFFFFFu;
  for (std::byte b : bytes) crc = table[(crc ^ std::to_integer<std::uint32_t>(b)) & 0xFFu] ^ (crc >> 8);
  return crc ^ 0xFFFFFFFFu;
}

Parsed<std::string_view> open_datagram(std::span<const std::byte> datagram) {
  if (datagram.size() > kMaxDatagramBytes) {
    return failure<std::string_view>(WireError::too_large,
                                     "datagram: more than " + std::to_string(kMaxDatagramBytes) + " bytes");
  }
  if (datagram.size() < kDatagramHeaderBytes) {
    return failure<std::string_view>(WireError::datagram_too_short, "datagram: shorter than its 8-byte header");
  }
  if (std::memcmp(datagram.data(), kDatagramMagic, sizeof kDatagramMagic) != 0) {
    return failure<std::string_view>(WireError::bad_magic, "datagram: does not start with PDR1");
  }
  std::uint32_t sent = 0;
  for (std::size_t i = 4; i < 8; ++i) sent = (sent << 8) | std::to_integer<std::uint32_t>(datagram[i]);
  const auto payload = datagram.subspan(kDatagramHeaderBytes);
  if (crc32(payload) != sent) return failure<std::string_view>(WireError::bad_checksum, "datagram: CRC-32 mismatch");
  return {std::string_view(reinterpret_cast<const char*>(payload.data()), payload.size()), {}};
}

std::vector<std::byte> seal_datagram(std::string_view payload) {
  std::vector<std::byte> out(kDatagramHeaderBytes + payload.size());
  std::memcpy(out.data(), kDatagramMagic, sizeof kDatagramMagic);
  std::memcpy(out.data() + kDatagramHeaderBytes, payload.data(), payload.size());
  const std::uint32_t crc = crc32(std::span(out).subspan(kDatagramHeaderBytes));
  for (std::size_t i = 0; i < 4; ++i) out[4 + i] = static_cast<std::byte>(crc >> (24 - 8 * i));
  return out;
}

Parsed<IngestBatch> parse_datagram(std::span<const std::byte> datagram) {
  const auto payload = open_datagram(datagram);
  if (!payload) return {std::nullopt, payload.error};
  return parse_batch(*payload.value);
}

std::vector<std::byte> serialize_datagram(const IngestBatch& batch) { return seal_datagram(serialize_batch(batch)); }

std::string serialize_ack(const Ack& ack) {
  return json{{"type", "ack"}, {"session", ack.session}, {"seq", ack.seq}, {"duplicate", ack.duplicate}}.dump();
}

std::string serialize_error(std::string_view code, std::string_view detail, std::optional<std::uint64_t> seq) {
  json doc = {{"type", "error"}, {"code", std::string(code)}, {"detail", std::string(detail)}};
  if (seq) doc["seq"] = *seq;
  return doc.dump();
}

std::string serialize_reply(const Reply& reply) {
  return reply.ack ? serialize_ack(*reply.ack) : serialize_error(reply.error_code, reply.detail, reply.seq);
}

Parsed<Reply> parse_reply(std::string_view text) {
  const json doc = parse_object(text);
  if (doc.is_discarded() || !doc.is_object())
    return failure<Reply>(WireError::malformed_json, "reply: not a JSON object");
  const json* type = find(doc, "type");
  if (type && *type == "ack") {
    Ack ack;
    const json* duplicate = find(doc, "duplicate");
    if (read_id(doc, "session", true, ack.session) || read_seq(doc, ack.seq) || !duplicate ||
        !duplicate->is_boolean()) {
      return failure<Reply>(WireError::wrong_type, "ack: needs session, seq and duplicate");
    }
    ack.duplicate = duplicate->get<bool>();
    return {Reply{std::move(ack), "", "", std::nullopt}, {}};
  }
  if (type && *type == "error") {
    const json* code = find(doc, "code");
    const json* detail = find(doc, "detail");
    if (!code || !code->is_string() || !detail || !detail->is_string()) {
      return failure<Reply>(WireError::wrong_type, "error: needs code and detail");
    }
    Reply reply{std::nullopt, code->get<std::string>(), detail->get<std::string>(), std::nullopt};
    if (const json* seq = find(doc, "seq"); seq && seq->is_number_unsigned()) reply.seq = seq->get<std::uint64_t>();
    return {std::move(reply), {}};
  }
  return failure<Reply>(WireError::wrong_type, "type: must be \"ack\" or \"error\"");
}

std::string serialize_event(std::string_view user, const PipelineEvent& event) {
  json doc;
  if (const auto* p = std::get_if<PositionEvent>(&event)) {
    doc = {{"type", "position"},
           {"t_s", p->t_s},
           {"east_m", p->east_m},
           {"north_m", p->north_m},
           {"heading_deg", p->heading_deg},
           {"length_m", p->length_m},
           {"steps", p->steps},
           {"state", std::string(to_string(p->mode.state))},
           {"pose", std::string(to_string(p->mode.pose))},
           {"position_sigma_m", p->position_sigma_m},
           {"heading_sigma_deg", p->heading_sigma_deg},
           {"height_m", p->height_m},
           {"floor", p->floor}};
    if (p->t_unix_s) doc["t_unix_s"] = *p->t_unix_s;
    if (p->geo) {
      doc["lat_deg"] = p->geo->lat_deg;
      doc["lon_deg"] = p->geo->lon_deg;
    }
    if (!p->site.empty()) doc["site"] = p->site;
    if (p->unmatched_en) {
      doc["raw_east_m"] = p->unmatched_en->x();
      doc["raw_north_m"] = p->unmatched_en->y();
    }
  } else if (const auto* m = std::get_if<ModeChangeEvent>(&event)) {
    doc = {{"type", "mode"}, {"t_s", m->t_s}, {"from", mode_json(m->from)}, {"to", mode_json(m->to)}};
  } else {
    const auto& n = std::get<NoticeEvent>(event);
    doc = {{"type", "notice"}, {"t_s", n.t_s}, {"code", n.code}, {"text", n.text}};
  }
  doc["user"] = std::string(user);
  // A notice's text is the pipeline's: replace invalid UTF-8 rather than throw.
  return doc.dump(-1, ' ', false, json::error_handler_t::replace);
}

namespace {

Parsed<PushEvent> event_from(const json& doc) {
  if (!doc.is_object()) return failure<PushEvent>(WireError::wrong_type, "event: not a JSON object");
  PushEvent out;
  if (auto e = read_id(doc, "user", true, out.user)) return {std::nullopt, std::move(*e)};
  const json* type = find(doc, "type");
  double t_s = 0;
  const json* t = find(doc, "t_s");
  if (!type || !t || read_number(*t, "t_s", t_s))
    return failure<PushEvent>(WireError::wrong_type, "event: needs type and t_s");
  // Each numeric field of a position, in one place, so that a missing one is named.
  auto number = [&](const char* key, double& v) {
    const json* f = find(doc, key);
    return f && !read_number(*f, key, v);
  };
  if (*type == "position") {
    PositionEvent p;
    p.t_s = t_s;
    double steps = 0;
    const json* state = find(doc, "state");
    const json* pose = find(doc, "pose");
    const auto s = state && state->is_string() ? parse_movement_state(state->get<std::string>()) : std::nullopt;
    const auto ps = pose && pose->is_string() ? parse_pose(pose->get<std::string>()) : std::nullopt;
    if (!number("east_m", p.east_m) || !number("north_m", p.north_m) || !number("heading_deg", p.heading_deg) ||
        !number("length_m", p.length_m) || !number("steps", steps) || !number("position_sigma_m", p.position_sigma_m) ||
        !number("heading_sigma_deg", p.heading_sigma_deg) || !s || !ps) {
      return failure<PushEvent>(WireError::wrong_type, "position: missing or mistyped field");
    }
    // A position is one step or one stride: a count that must fit an int, and be whole.
    if (!(steps >= 0 && steps <= 1000) || steps != std::floor(steps)) {
      return failure<PushEvent>(WireError::wrong_type, "position: steps must be a whole number from 0 to 1000");
    }
    // height_m, floor and t_unix_s are newer than the rest: a daemon from before them sends none.
    double floor = 0;
    if (find(doc, "height_m") && !number("height_m", p.height_m)) {
      return failure<PushEvent>(WireError::wrong_type, "position: height_m must be a number");
    }
    if (find(doc, "floor") &&
        (!number("floor", floor) || std::abs(floor) > kMaxFloorNumber || floor != std::floor(floor))) {
      return failure<PushEvent>(WireError::wrong_type,
                                "position: floor must be a whole number within +-" + std::to_string(kMaxFloorNumber));
    }
    if (find(doc, "t_unix_s")) {
      double unix_s = 0;
      if (!number("t_unix_s", unix_s))
        return failure<PushEvent>(WireError::wrong_type, "position: t_unix_s must be a number");
      p.t_unix_s = unix_s;
    }
    // A position placed in a site has both degrees, within WGS-84's range, and the site's id.
    if (find(doc, "lat_deg") || find(doc, "lon_deg")) {
      GeoPoint g;
      if (!number("lat_deg", g.lat_deg) || !number("lon_deg", g.lon_deg) || std::abs(g.lat_deg) > 90 ||
          std::abs(g.lon_deg) > 180) {
        return failure<PushEvent>(WireError::wrong_type, "position: lat_deg and lon_deg must be WGS-84 degrees");
      }
      p.geo = g;
    }
    if (auto e = read_id(doc, "site", false, p.site)) return {std::nullopt, std::move(*e)};
    // A matched position has the pipeline's own beside it.
    if (find(doc, "raw_east_m") || find(doc, "raw_north_m")) {
      Eigen::Vector2d raw;
      if (!number("raw_east_m", raw.x()) || !number("raw_north_m", raw.y())) {
        return failure<PushEvent>(WireError::wrong_type, "position: raw_east_m and raw_north_m must both be numbers");
      }
      p.unmatched_en = raw;
    }
    p.mode = {*s, *ps};
    p.steps = static_cast<int>(steps);
    p.floor = static_cast<int>(floor);
    out.event = p;
  } else if (*type == "mode") {
    auto from = parse_mode(find(doc, "from"));
    auto to = parse_mode(find(doc, "to"));
    if (!from || !to) return failure<PushEvent>(WireError::wrong_type, "mode: needs from and to");
    out.event = ModeChangeEvent{t_s, *from, *to};
  } else if (*type == "notice") {
    const json* code = find(doc, "code");
    const json* note = find(doc, "text");
    if (!code || !code->is_string() || !note || !note->is_string()) {
      return failure<PushEvent>(WireError::wrong_type, "notice: needs code and text");
    }
    out.event = NoticeEvent{t_s, code->get<std::string>(), note->get<std::string>()};
  } else {
    return failure<PushEvent>(WireError::wrong_type, "type: must be position, mode or notice");
  }
  return {std::move(out), {}};
}

}  // namespace

Parsed<PushEvent> parse_event(std::string_view text) {
  const json doc = parse_object(text);
  if (doc.is_discarded() || !doc.is_object())
    return failure<PushEvent>(WireError::malformed_json, "event: not a JSON object");
  return event_from(doc);
}

Parsed<std::vector<PushEvent>> parse_events(std::string_view text) {
  using Events = std::vector<PushEvent>;
  const json doc = parse_object(text);
  if (doc.is_discarded() || !(doc.is_object() || doc.is_array())) {
    return failure<Events>(WireError::malformed_json, "events: not a JSON object or array");
  }
  Events out;
  const std::size_t count = doc.is_array() ? doc.size() : 1;
  for (std::size_t i = 0; i < count; ++i) {
    auto event = event_from(doc.is_array() ? doc[i] : doc);  // an index, not a copy of the tree
    if (!event) return {std::nullopt, std::move(event.error)};
    out.push_back(std::move(*event.value));
  }
  return {std::move(out), {}};
}

std::string serialize_event_array(std::span<const std::string_view> events) {
  std::size_t size = 2;
  for (const auto& e : events) size += e.size() + 1;
  std::string out;
  out.reserve(size);
  out += '[';
  for (const auto& e : events) {
    if (out.size() > 1) out += ',';
    out += e;
  }
  out += ']';
  return out;
}

std::vector<std::span<const RawSample>> split_by_time(std::span<const RawSample> samples, double period_s) {
  std::vector<std::span<const RawSample>> out;
  std::size_t begin = 0;
  while (begin < samples.size()) {
    const double end_t = samples[begin].t_s + period_s;
    std::size_t end = begin + 1;
    while (end < samples.size() && end - begin < kMaxSamplesPerBatch && samples[end].t_s < end_t) ++end;
    out.push_back(samples.subspan(begin, end - begin));
    begin = end;
  }
  return out;
}

}  // namespace pdr::protocol

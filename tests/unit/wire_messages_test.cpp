// Unit tests for protocol/wire_messages.cpp.
#include "protocol/wire_messages.hpp"

#include <gtest/gtest.h>

#include <cstring>

#include "core/recording_replay.hpp"

using namespace pdr;
using namespace pdr::protocol;

namespace {

std::string batch_json(const std::string& samples, const std::string& extra = "") {
  return R"({"type":"batch","v":1,"user":"alice","device":"pixel-7","session":"s1","seq":7)" + extra +
         R"(,"samples":)" + samples + "}";
}

WireError error_of(const std::string& text) { return parse_batch(text).error.code; }

std::span<const std::byte> bytes(const std::string& s) {
  return {reinterpret_cast<const std::byte*>(s.data()), s.size()};
}

}  // namespace

TEST(WireMessagesTest, ParsesABatchAndMergesStreamsByTime) {
  const auto p = parse_batch(batch_json(
      R"({"acc":[[0.0,0,0,9.8],[0.02,0,0,9.7]],"gyr":[[0.01,0.1,0.2,0.3],[0.02,1,2,3]],"pre":[[0.0,1013.25]]})"));
  ASSERT_TRUE(p) << p.error.detail;
  const IngestBatch& b = *p.value;
  EXPECT_EQ(b.user, "alice");
  EXPECT_EQ(b.device, "pixel-7");
  EXPECT_EQ(b.session, "s1");
  EXPECT_EQ(b.seq, 7u);
  EXPECT_TRUE(b.token.empty());
  ASSERT_EQ(b.samples.size(), 5u);
  // Time order; at equal times accelerometer, gyroscope, magnetometer, pressure.
  EXPECT_EQ(b.samples[0].sensor, SensorType::Accelerometer);
  EXPECT_EQ(b.samples[1].sensor, SensorType::Pressure);
  EXPECT_DOUBLE_EQ(b.samples[1].value.x(), 1013.25);
  EXPECT_EQ(b.samples[2].sensor, SensorType::Gyroscope);
  EXPECT_EQ(b.samples[3].sensor, SensorType::Accelerometer);
  EXPECT_DOUBLE_EQ(b.samples[3].value.z(), 9.7);
  EXPECT_EQ(b.samples[4].sensor, SensorType::Gyroscope);
  EXPECT_DOUBLE_EQ(b.samples[4].value.y(), 2);
}

TEST(WireMessagesTest, KeepsEachStreamInThePhonesOrderEvenWhenTimeGoesBack) {
  const auto p = parse_batch(batch_json(R"({"acc":[[0.5,1,0,0],[0.1,2,0,0]],"mag":[[0.3,0,0,40]]})"));
  ASSERT_TRUE(p);
  ASSERT_EQ(p.value->samples.size(), 3u);
  // Never reordered by time within a stream: the pipeline sees what the phone sent.
  EXPECT_DOUBLE_EQ(p.value->samples[0].t_s, 0.3);
  EXPECT_DOUBLE_EQ(p.value->samples[1].value.x(), 1);
  EXPECT_DOUBLE_EQ(p.value->samples[2].value.x(), 2);
}

TEST(WireMessagesTest, RejectsEachKindOfBadBatchWithItsCodeAndField) {
  EXPECT_EQ(error_of("{not json"), WireError::malformed_json);
  EXPECT_EQ(error_of(R"({"acc": NaN})"), WireError::malformed_json);
  EXPECT_EQ(error_of("[1,2]"), WireError::wrong_type);
  EXPECT_EQ(error_of(R"({"type":"batch","user":"a"})"), WireError::missing_field);
  EXPECT_EQ(error_of(R"({"type":"batch","v":2,"user":"a","device":"d","session":"s","seq":1,"samples":{}})"),
            WireError::unsupported_version);
  EXPECT_EQ(error_of(R"({"type":"batch","v":1,"user":"../etc","device":"d","session":"s","seq":1,"samples":{}})"),
            WireError::bad_id);
  EXPECT_EQ(error_of(R"({"type":"batch","v":1,"user":"a","device":"d","session":"s","seq":-1,"samples":{}})"),
            WireError::wrong_type);
  EXPECT_EQ(error_of(R"({"type":"batch","v":1,"user":"a","device":"d","session":"s","seq":1.5,"samples":{}})"),
            WireError::wrong_type);
  EXPECT_EQ(error_of(batch_json(R"({"acc":[[0,1,2]]})")), WireError::wrong_type);
  EXPECT_EQ(error_of(batch_json(R"({"acc":[[0,1,"2",3]]})")), WireError::wrong_type);
  EXPECT_EQ(error_of(batch_json(R"({"gyr":{"t":1}})")), WireError::wrong_type);

  EXPECT_EQ(error_of(batch_json(R"({"acc":[[0,0,0,9.8],[0.01,0,1e999,9.8]]})")), WireError::malformed_json);
  const auto where = parse_batch(batch_json(R"({"acc":[[0,0,0,9.8],[0.01,0,null,9.8]]})"));
  EXPECT_EQ(where.error.code, WireError::wrong_type);
  EXPECT_EQ(where.error.detail, "samples.acc[1][2]: must be a number");

  // seq beyond what a JSON number carries exactly; a time beyond the protocol's range.
  EXPECT_EQ(
      error_of(R"({"type":"batch","v":1,"user":"a","device":"d","session":"s","seq":9007199254740992,"samples":{}})"),
      WireError::out_of_range);
  EXPECT_TRUE(parse_batch(
      R"({"type":"batch","v":1,"user":"a","device":"d","session":"s","seq":9007199254740991,"samples":{}})"));
  const auto late = parse_batch(batch_json(R"({"acc":[[1.7e9,0,0,9.8],[2e10,0,0,9.8]]})"));
  EXPECT_EQ(late.error.code, WireError::out_of_range);
  EXPECT_EQ(late.error.detail, "samples.acc[1][0]: t_s beyond 1e10 s");

  const auto type = parse_batch(R"({"type":"batch","v":1,"user":7,"device":"d","session":"s","seq":1,"samples":{}})");
  EXPECT_EQ(type.error.code, WireError::wrong_type);
  EXPECT_EQ(type.error.detail, "user: must be a string");
}

TEST(WireMessagesTest, EnforcesSizeLimitsBeforeParsing) {
  std::string big = batch_json("{}");
  big.insert(big.size() - 1, std::string(kMaxBatchBytes, ' '));
  EXPECT_EQ(error_of(big), WireError::too_large);

  std::string rows;
  for (std::size_t i = 0; i <= kMaxSamplesPerBatch; ++i) rows += (i ? ",[" : "[") + std::to_string(i) + ",1013]";
  EXPECT_EQ(error_of(batch_json(R"({"pre":[)" + rows + "]}")), WireError::too_large);
  EXPECT_FALSE(valid_id(std::string(kMaxIdBytes + 1, 'a')));
  EXPECT_TRUE(valid_id(std::string(kMaxIdBytes, 'a')));
  EXPECT_FALSE(valid_id(""));
  EXPECT_FALSE(valid_id("a b"));
}

TEST(WireMessagesTest, BatchRoundTripsExactly) {
  IngestBatch b{"bob", "s7", "walk-1", 42, "phone-token", {}};
  b.samples = {{SensorType::Accelerometer, 1.0 / 3.0, {0.1, -9.80665, 1e-7}},
               {SensorType::Gyroscope, 1.0 / 3.0, {1, 2, 3}},
               {SensorType::Magnetometer, 0.5, {-20.25, 33.5, 0.001}},
               {SensorType::Pressure, 0.75, {1013.25, 0, 0}}};
  const auto p = parse_batch(serialize_batch(b));
  ASSERT_TRUE(p) << p.error.detail;
  EXPECT_EQ(p.value->token, "phone-token");
  EXPECT_EQ(p.value->seq, 42u);
  ASSERT_EQ(p.value->samples.size(), b.samples.size());
  for (std::size_t i = 0; i < b.samples.size(); ++i) {
    EXPECT_EQ(p.value->samples[i].sensor, b.samples[i].sensor);
    EXPECT_EQ(p.value->samples[i].t_s, b.samples[i].t_s);  // bit-exact: doubles survive JSON
    EXPECT_EQ(p.value->samples[i].value, b.samples[i].value);
  }
}

TEST(WireMessagesTest, Crc32MatchesTheStandardCheckValue) {
  EXPECT_EQ(crc32(bytes("123456789")), 0xCBF43926u);  // the CRC-32/ISO-HDLC check value
  EXPECT_EQ(crc32(bytes("")), 0u);
}

TEST(WireMessagesTest, DatagramRoundTripsAndRejectsCorruption) {
  IngestBatch b{"carol", "a5", "s", 3, "", {{SensorType::Accelerometer, 1, {0, 0, 9.8}}}};
  auto d = serialize_datagram(b);
  ASSERT_GT(d.size(), kDatagramHeaderBytes);
  EXPECT_EQ(std::memcmp(d.data(), "PDR1", 4), 0);
  const auto p = parse_datagram(d);
  ASSERT_TRUE(p) << p.error.detail;
  EXPECT_EQ(p.value->user, "carol");

  auto flipped = d;
  flipped.back() ^= std::byte{1};
  EXPECT_EQ(parse_datagram(flipped).error.code, WireError::bad_checksum);
  auto magic = d;
  magic[0] = std::byte{'X'};
  EXPECT_EQ(parse_datagram(magic).error.code, WireError::bad_magic);
  EXPECT_EQ(parse_datagram(std::span(d).first(5)).error.code, WireError::datagram_too_short);
  std::vector<std::byte> huge(kMaxDatagramBytes + 1);
  EXPECT_EQ(parse_datagram(huge).error.code, WireError::too_large);
}

TEST(WireMessagesTest, RepliesRoundTrip) {
  const auto ack = parse_reply(serialize_ack({"s1", 9, true}));
  ASSERT_TRUE(ack && ack.value->ack);
  EXPECT_EQ(ack.value->ack->session, "s1");
  EXPECT_EQ(ack.value->ack->seq, 9u);
  EXPECT_TRUE(ack.value->ack->duplicate);
  const auto err =
      parse_reply(serialize_error(error_name(WireError::wrong_type), "samples.acc[0][1]: must be a number", 4));
  ASSERT_TRUE(err);
  EXPECT_FALSE(err.value->ack);
  EXPECT_EQ(err.value->error_code, "wrong_type");
  EXPECT_EQ(err.value->seq, 4u);
  EXPECT_FALSE(parse_reply("{}"));
  EXPECT_FALSE(parse_reply(R"({"type":"ack","x":)" + std::string(100, '[') + std::string(100, ']') + "}"));
  EXPECT_EQ(serialize_reply({pdr::protocol::Ack{"s1", 9, true}, "", "", std::nullopt}), serialize_ack({"s1", 9, true}));
  EXPECT_EQ(serialize_reply({std::nullopt, "user_busy", "why", 3}), serialize_error("user_busy", "why", 3));
}

TEST(WireMessagesTest, EventsRoundTrip) {
  PositionEvent p{12.5, 3.25, -4.5, 271.5, 0.72, 2, {MovementState::Walking, Pose::Swinging}, 0.8, 5.5, -6.1, -2};
  const auto e = parse_event(serialize_event("dave", p));
  ASSERT_TRUE(e) << e.error.detail;
  EXPECT_EQ(e.value->user, "dave");
  const auto& q = std::get<PositionEvent>(e.value->event);
  EXPECT_EQ(q.t_s, p.t_s);
  EXPECT_EQ(q.east_m, p.east_m);
  EXPECT_EQ(q.north_m, p.north_m);
  EXPECT_EQ(q.heading_deg, p.heading_deg);
  EXPECT_EQ(q.length_m, p.length_m);
  EXPECT_EQ(q.steps, 2);
  EXPECT_EQ(q.mode, p.mode);
  EXPECT_EQ(q.position_sigma_m, p.position_sigma_m);
  EXPECT_EQ(q.heading_sigma_deg, p.heading_sigma_deg);
  EXPECT_EQ(q.height_m, -6.1);
  EXPECT_EQ(q.floor, -2);
  EXPECT_FALSE(q.t_unix_s);
  p.t_unix_s = 1'766'620'800.25;
  const auto stamped = parse_event(serialize_event("dave", p));
  ASSERT_TRUE(stamped);
  EXPECT_EQ(std::get<PositionEvent>(stamped.value->event).t_unix_s, p.t_unix_s);
  EXPECT_FALSE(q.geo);
  EXPECT_EQ(q.site, "");
  p.geo = GeoPoint{30.293096384, 120.07574388};
  p.site = "mall";
  const auto sited = parse_event(serialize_event("dave", p));
  ASSERT_TRUE(sited) << sited.error.detail;
  const auto& placed = std::get<PositionEvent>(sited.value->event);
  ASSERT_TRUE(placed.geo);
  EXPECT_EQ(placed.geo->lat_deg, p.geo->lat_deg);
  EXPECT_EQ(placed.geo->lon_deg, p.geo->lon_deg);
  EXPECT_EQ(placed.site, "mall");
  EXPECT_FALSE(placed.unmatched_en);
  p.unmatched_en = Eigen::Vector2d(12.75, -3.5);
  const auto matched = parse_event(serialize_event("dave", p));
  ASSERT_TRUE(matched);
  EXPECT_EQ(std::get<PositionEvent>(matched.value->event).unmatched_en, p.unmatched_en);
  for (const char* bad : {R"("lat_deg":91,"lon_deg":0)", R"("lat_deg":1)", R"("lat_deg":1,"lon_deg":"2")",
                          R"("lat_deg":1,"lon_deg":2,"site":"a b")", R"("site":7)", R"("raw_east_m":1)",
                          R"("raw_east_m":1,"raw_north_m":null)"}) {
    const std::string text = R"({"type":"position","user":"a","t_s":1,"east_m":1,"north_m":2,"heading_deg":3,)"
                             R"("length_m":0.7,"steps":1,"state":"Walking","pose":"Holding","position_sigma_m":0.9,)"
                             R"("heading_sigma_deg":6,)" +
                             std::string(bad) + "}";
    EXPECT_FALSE(parse_event(text)) << bad;
  }

  const ModeChangeEvent m{3, {MovementState::Walking, Pose::Holding}, {MovementState::Running, Pose::Pocket}};
  const auto me = parse_event(serialize_event("dave", m));
  ASSERT_TRUE(me);
  EXPECT_EQ(std::get<ModeChangeEvent>(me.value->event).to, m.to);
  const auto ne = parse_event(serialize_event("dave", NoticeEvent{4, "gap", "no samples for 2 s"}));
  ASSERT_TRUE(ne);
  EXPECT_EQ(std::get<NoticeEvent>(ne.value->event).code, "gap");
  EXPECT_FALSE(parse_event(R"({"type":"position","user":"dave","t_s":1})"));
  // Found by tests/fuzz: a step count beyond an int was converted unchecked.
  const std::string position =
      R"({"type":"position","user":"a","t_s":1,"east_m":1,"north_m":2,"heading_deg":3,"length_m":0.7,"steps":STEPS,)"
      R"("state":"Walking","pose":"Holding","position_sigma_m":0.9,"heading_sigma_deg":6})";
  auto with_steps = [&](const std::string& steps) {
    return parse_event(std::string(position).replace(position.find("STEPS"), 5, steps));
  };
  EXPECT_TRUE(with_steps("2"));
  EXPECT_EQ(with_steps("1e300").error.code, WireError::wrong_type);
  EXPECT_EQ(with_steps("1.5").error.code, WireError::wrong_type);
  EXPECT_EQ(with_steps("-1").error.code, WireError::wrong_type);
  // A daemon from before floors sends neither height_m nor floor: ground floor, no height.
  const auto old = with_steps("1");
  ASSERT_TRUE(old);
  EXPECT_EQ(std::get<PositionEvent>(old.value->event).floor, 0);
  auto with_floor = [&](const std::string& floor) {
    return parse_event(std::string(position).replace(position.find("STEPS"), 5, "1,\"floor\":" + floor));
  };
  ASSERT_TRUE(with_floor("-3"));
  EXPECT_EQ(std::get<PositionEvent>(with_floor("-3").value->event).floor, -3);
  for (const char* bad : {"0.5", "201", "\"1\"", "1e300", "null"}) {
    EXPECT_EQ(with_floor(bad).error.code, WireError::wrong_type) << bad;
  }
}

TEST(WireMessagesTest, EventArraysKeepOrderAndRefuseABadElement) {
  const std::string position =
      serialize_event("dave", PositionEvent{1.5, 1, 2, 90, 0.7, 1, {MovementState::Walking, Pose::Holding}, 0.5, 4});
  const std::string notice = serialize_event("erin", NoticeEvent{2, "gap", "no samples for 2 s"});
  const std::string_view both[] = {position, notice};
  const std::string array = serialize_event_array(both);
  EXPECT_EQ(array, "[" + position + "," + notice + "]");

  const auto events = parse_events(array);
  ASSERT_TRUE(events) << events.error.detail;
  ASSERT_EQ(events.value->size(), 2u);
  EXPECT_EQ((*events.value)[0].user, "dave");
  EXPECT_EQ(std::get<PositionEvent>((*events.value)[0].event).t_s, 1.5);
  EXPECT_EQ(std::get<NoticeEvent>((*events.value)[1].event).code, "gap");

  const auto single = parse_events(position);  // what a subscriber without array=1 gets
  ASSERT_TRUE(single);
  EXPECT_EQ(single.value->size(), 1u);
  ASSERT_TRUE(parse_events("[]"));
  EXPECT_TRUE(parse_events("[]").value->empty());
  EXPECT_EQ(parse_events("[" + position + ",1]").error.code, WireError::wrong_type);
  EXPECT_EQ(parse_events("[" + position).error.code, WireError::malformed_json);
  EXPECT_EQ(parse_events("\"text\"").error.code, WireError::malformed_json);
}

TEST(WireMessagesTest, SplitByTimeThenParseGivesInterleaveOrder) {
  // Three streams at different rates with equal timestamps: batches cut by time and merged
  // again on arrival must reproduce interleave_samples exactly.
  Recording r;
  for (int i = 0; i < 200; ++i) r.accelerometer.push_back({i * 0.01, {0, 0, 9.8 + i}});
  for (int i = 0; i < 100; ++i) r.gyroscope.push_back({i * 0.02, {0.001 * i, 0, 0}});
  for (int i = 0; i < 40; ++i) r.magnetometer.push_back({i * 0.05, {20, 0, -40.0 - i}});
  const auto all = interleave_samples(r);
  std::vector<RawSample> received;
  std::uint64_t seq = 0;
  const auto chunks = split_by_time(all, 0.25);
  EXPECT_EQ(chunks.size(), 8u);
  for (const auto& chunk : chunks) {
    IngestBatch b{"u", "d", "s", seq++, "", {chunk.begin(), chunk.end()}};
    const auto p = parse_batch(serialize_batch(b));
    ASSERT_TRUE(p);
    received.insert(received.end(), p.value->samples.begin(), p.value->samples.end());
  }
  ASSERT_EQ(received.size(), all.size());
  for (std::size_t i = 0; i < all.size(); ++i) {
    ASSERT_EQ(received[i].sensor, all[i].sensor) << i;
    ASSERT_EQ(received[i].t_s, all[i].t_s) << i;
    ASSERT_EQ(received[i].value, all[i].value) << i;
  }
}

#pragma once
// What the fuzz targets share: a failed invariant as a crash libFuzzer records, the input cut
// into files, the checks run on what the phone-app parsers return (their readings go through
// the same clock and SampleAssembler as in the daemon), and the pdr-recording round trip that
// every recording reader's result must survive (it is what `pdr` converts recordings to).

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "core/recording.hpp"
#include "protocol/recording_formats.hpp"
#include "protocol/sample_assembler.hpp"

namespace pdr::fuzz {

inline std::string_view as_text(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

/// A broken invariant: abort, so that libFuzzer saves the input like any other crash.
[[noreturn]] inline void fail(const char* what, std::string_view detail = {}) {
  std::fprintf(stderr, "fuzz invariant broken: %s %.*s\n", what, static_cast<int>(detail.size()), detail.data());
  std::abort();
}

inline void check(bool ok, const char* what, std::string_view detail = {}) {
  if (!ok) fail(what, detail);
}

/// Same bits (so that -0 and 0 differ, as a round trip "bit for bit" must keep them).
inline bool same(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

template <class Derived>
bool same(const Eigen::MatrixBase<Derived>& a, const Eigen::MatrixBase<Derived>& b) {
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    if (!same(a.derived().coeff(i), b.derived().coeff(i))) return false;
  }
  return true;
}

/// The input as consecutive parts separated by NUL bytes (text files hold none, so a seed is
/// the files joined with '\0'); a missing part is empty.
inline std::vector<std::string_view> split_parts(std::string_view input, std::size_t count) {
  std::vector<std::string_view> parts;
  for (std::size_t i = 0; i < count; ++i) {
    const auto end = input.find('\0');
    parts.push_back(input.substr(0, end));
    input = end == std::string_view::npos ? std::string_view{} : input.substr(end + 1);
  }
  return parts;
}

/// The readings of one app session as the daemon takes them (server/app_ingest.cpp): each
/// through the device's clock into a SampleAssembler, complete batches taken as they form.
/// What comes out must be what went in: every stream in its order, nothing lost but the
/// non-finite, batches numbered from 0 and within the batch limit.
inline void check_assembly(const std::vector<protocol::AppReading>& readings) {
  protocol::DeviceClock clock;
  protocol::SampleAssembler assembler("fuzz-user", "fuzz-device", "fuzz-session");
  std::vector<protocol::IngestBatch> batches;
  std::vector<RawSample> kept[4];
  std::uint64_t non_finite = 0;
  for (const auto& r : readings) {
    // The parsers refuse negative times (DeviceClock relies on it: differences cannot overflow).
    check(r.time_ns >= 0, "app reading with a negative time");
    const RawSample sample{r.sensor, clock.to_seconds(r.time_ns), r.value};
    if (std::isfinite(sample.t_s) && sample.value.allFinite()) {
      kept[static_cast<std::size_t>(sample.sensor)].push_back(sample);
    } else {
      ++non_finite;
    }
    assembler.add(sample);
    assembler.take_ready(batches);
  }
  assembler.take_all(batches);
  check(assembler.held() == 0, "assembler holds samples after take_all");
  check(assembler.dropped() == non_finite, "assembler dropped other samples than the non-finite");
  std::size_t next[4] = {0, 0, 0, 0};
  for (std::size_t b = 0; b < batches.size(); ++b) {
    const auto& batch = batches[b];
    check(batch.seq == b, "batches not numbered from 0 in order");
    check(!batch.samples.empty() && batch.samples.size() <= protocol::kMaxSamplesPerBatch,
          "batch empty or over the sample limit");
    for (const auto& s : batch.samples) {
      const auto k = static_cast<std::size_t>(s.sensor);
      check(k < 4 && next[k] < kept[k].size(), "assembler made up a sample");
      const RawSample& want = kept[k][next[k]++];
      check(same(s.t_s, want.t_s) && same(s.value, want.value), "assembler reordered or changed a stream");
    }
  }
  for (std::size_t k = 0; k < 4; ++k) check(next[k] == kept[k].size(), "assembler lost a sample");
}

/// A metadata value as the pdr-recording writer and reader give it back: one line, trimmed.
inline std::string one_line(std::string_view value) {
  std::string out;
  for (char c : value) out += (c == '\n' || c == '\r') ? ' ' : c;
  const auto blank = [](char c) { return c == ' ' || c == '\t' || c == '\r'; };
  while (!out.empty() && blank(out.back())) out.pop_back();
  std::size_t begin = 0;
  while (begin < out.size() && blank(out[begin])) ++begin;
  return out.substr(begin);
}

/// Any parsed recording, written in the project's format and read back, must give the same
/// streams bit for bit (protocol/RECORDING_FORMAT.md promises it; `pdr` converts with it).
inline void check_pdr_round_trip(const Recording& r) {
  const std::string text = protocol::serialize_pdr_recording(r);
  Recording back;
  try {
    back = protocol::parse_pdr_recording({"round-trip.pdrrec", text});
  } catch (const protocol::FormatError& e) {
    fail("serialize_pdr_recording wrote what parse_pdr_recording refuses:", e.what());
  }
  check(back.problems.empty(), "re-reading a written recording skipped lines",
        back.problems.empty() ? "" : back.problems.front());
  const auto vec3 = [](const std::vector<Vec3Sample>& a, const std::vector<Vec3Sample>& b, const char* what) {
    check(a.size() == b.size(), what);
    for (std::size_t i = 0; i < a.size(); ++i) check(same(a[i].t_s, b[i].t_s) && same(a[i].value, b[i].value), what);
  };
  vec3(r.accelerometer, back.accelerometer, "round trip changed the accelerometer");
  vec3(r.gyroscope, back.gyroscope, "round trip changed the gyroscope");
  vec3(r.magnetometer, back.magnetometer, "round trip changed the magnetometer");
  vec3(r.magnetometer_bias, back.magnetometer_bias, "round trip changed the magnetometer bias");
  check(r.pressure.size() == back.pressure.size(), "round trip changed the pressure");
  for (std::size_t i = 0; i < r.pressure.size(); ++i) {
    check(same(r.pressure[i].t_s, back.pressure[i].t_s) && same(r.pressure[i].value, back.pressure[i].value),
          "round trip changed the pressure");
  }
  check(r.orientation.size() == back.orientation.size(), "round trip changed the orientation");
  for (std::size_t i = 0; i < r.orientation.size(); ++i) {
    check(same(r.orientation[i].t_s, back.orientation[i].t_s) &&
              same(r.orientation[i].device_to_world.coeffs(), back.orientation[i].device_to_world.coeffs()),
          "round trip changed the orientation");
  }
  check(r.mocap.size() == back.mocap.size(), "round trip changed the mocap poses");
  for (std::size_t i = 0; i < r.mocap.size(); ++i) {
    check(same(r.mocap[i].t_s, back.mocap[i].t_s) && same(r.mocap[i].position_m, back.mocap[i].position_m) &&
              same(r.mocap[i].rotation, back.mocap[i].rotation),
          "round trip changed the mocap poses");
  }
  check(r.true_step_times_s.size() == back.true_step_times_s.size(), "round trip changed the steps");
  for (std::size_t i = 0; i < r.true_step_times_s.size(); ++i) {
    check(same(r.true_step_times_s[i], back.true_step_times_s[i]), "round trip changed the steps");
  }
  check(r.landmarks.size() == back.landmarks.size(), "round trip changed the landmarks");
  for (std::size_t i = 0; i < r.landmarks.size(); ++i) {
    const Landmark &a = r.landmarks[i], &b = back.landmarks[i];
    check(same(a.t_s, b.t_s) && same(a.east_m, b.east_m) && same(a.north_m, b.north_m) && a.floor == b.floor,
          "round trip changed the landmarks");
  }
  if (!r.landmarks.empty()) {
    check(same(r.landmark_origin_lat_deg, back.landmark_origin_lat_deg) &&
              same(r.landmark_origin_lon_deg, back.landmark_origin_lon_deg),
          "round trip changed the landmark origin");
  }
  check(same(r.common_minus_sensor_s, back.common_minus_sensor_s), "round trip changed the clock offset");
  check(one_line(r.device) == back.device, "round trip changed the device", r.device);
  for (const auto& [key, value] : r.metadata) {
    const auto it = back.metadata.find(key);
    check(it != back.metadata.end() && it->second == one_line(value), "round trip changed metadata", key);
  }
}

}  // namespace pdr::fuzz

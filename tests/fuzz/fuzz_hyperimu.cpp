// HyperIMU's CSV stream (protocol/hyperimu.hpp). The first line of the input is the line
// format (pdrd.conf's hyperimu-format, parsed by parse_hyperimu_format; the default when it is
// refused), the rest the bytes of a TCP connection: cut by LineSplitter at read boundaries
// the input's own bytes choose, each line parsed as the listener does
// (server/hyperimu_listener.cpp), the readings then on to the device clock and the
// SampleAssembler.
#include <stdexcept>

#include "fuzz_support.hpp"
#include "protocol/hyperimu.hpp"

using namespace pdr;
using namespace pdr::protocol;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view input = fuzz::as_text(data, size);
  const auto newline = input.find('\n');
  const std::string_view format_text = input.substr(0, newline);
  std::string_view stream = newline == std::string_view::npos ? std::string_view{} : input.substr(newline + 1);
  HyperImuFormat format;
  try {
    format = parse_hyperimu_format(format_text);
  } catch (const std::invalid_argument&) {
    format = parse_hyperimu_format("timestamp,accelerometer,gyroscope,magnetometer");
  }
  // A format written out by to_string must read back as the same format.
  try {
    fuzz::check(to_string(parse_hyperimu_format(to_string(format))) == to_string(format),
                "to_string + parse_hyperimu_format changed the format", format_text);
  } catch (const std::invalid_argument& e) {
    fuzz::fail("parse_hyperimu_format refuses what to_string wrote:", e.what());
  }
  LineSplitter splitter;
  std::vector<AppReading> readings;
  std::int64_t untimed_ns = 0;
  // Read sizes from 1 to 64 bytes, taken from the stream's own bytes.
  while (!stream.empty()) {
    const std::size_t chunk = std::min<std::size_t>(stream.size(), 1 + static_cast<unsigned char>(stream[0]) % 64);
    splitter.feed(stream.substr(0, chunk), [&](std::string_view line) {
      fuzz::check(!line.empty() && line.size() <= LineSplitter::kMaxLineBytes, "LineSplitter gave a bad line");
      const std::size_t before = readings.size();
      if (!parse_hyperimu_line(line, format, untimed_ns, readings)) {
        fuzz::check(readings.size() == before, "parse_hyperimu_line refused a line but kept readings");
      }
      untimed_ns += 10'000'000;  // hyperimu-sampling-ms, default 10
    });
    stream.remove_prefix(chunk);
  }
  fuzz::check_assembly(readings);
  return 0;
}

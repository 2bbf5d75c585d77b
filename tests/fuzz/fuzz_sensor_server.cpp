// SensorServer's WebSocket messages (protocol/sensor_server.hpp), one reading each. The input
// is a connection's messages, one per line, and their readings go on as in the daemon
// (server/sensor_server_connector.cpp, then the device clock and the SampleAssembler).
#include "fuzz_support.hpp"
#include "protocol/sensor_server.hpp"

using namespace pdr;
using namespace pdr::protocol;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string_view rest = fuzz::as_text(data, size);
  std::vector<AppReading> readings;
  while (!rest.empty()) {
    const auto end = rest.find('\n');
    const std::string_view message = rest.substr(0, end);
    rest = end == std::string_view::npos ? std::string_view{} : rest.substr(end + 1);
    const auto parsed = parse_sensor_server_message(message);
    if (!parsed) {
      fuzz::check(parsed.error.code != WireError::ok, "parse_sensor_server_message refused without a reason");
      continue;
    }
    if (*parsed.value) readings.push_back(**parsed.value);
  }
  fuzz::check_assembly(readings);
  return 0;
}

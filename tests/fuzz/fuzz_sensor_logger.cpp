// Sensor Logger's HTTP push body (protocol/sensor_logger.hpp), and what the daemon does next
// with the readings it gives (server/app_ingest.cpp: the device clock, the SampleAssembler).
#include "fuzz_support.hpp"
#include "protocol/sensor_logger.hpp"

using namespace pdr;
using namespace pdr::protocol;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto parsed = parse_sensor_logger(fuzz::as_text(data, size));
  if (!parsed) {
    fuzz::check(parsed.error.code != WireError::ok, "parse_sensor_logger refused without a reason");
    return 0;
  }
  // The endpoint makes ids of these; any string must give a valid one.
  fuzz::check(valid_id(sanitize_id(parsed.value->session_id)) && valid_id(sanitize_id(parsed.value->device_id)),
              "sanitize_id made an invalid id");
  fuzz::check_assembly(parsed.value->readings);
  return 0;
}

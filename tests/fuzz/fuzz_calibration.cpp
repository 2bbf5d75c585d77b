// A user's calibration as PUT /v1/users/{id}/calibration validates it (server/rest_api.cpp,
// store_calibration): refused when nested too deep, parsed with nlohmann::json, read by parse_user_calibration (which
// throws std::invalid_argument for anything it refuses), then stored as calibration.dump() and sent back in the reply.
// Any other exception escapes here as it would escape the handler, and is reported as a crash.
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "core/pipeline.hpp"
#include "fuzz_support.hpp"
#include "protocol/json_events.hpp"
#include "protocol/pipeline_snapshot_json.hpp"
#include "protocol/user_calibration_json.hpp"

using namespace pdr;
using nlohmann::json;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto text = fuzz::as_text(data, size);
  if (!protocol::json_depth_at_most(text)) return 0;
  const json calibration = json::parse(text, nullptr, false);
  if (calibration.is_discarded()) return 0;
  UserCalibration parsed;
  try {
    parsed = protocol::parse_user_calibration(calibration);
  } catch (const std::invalid_argument&) {
    return 0;
  }
  const std::string stored = calibration.dump();
  // The reply carries the calibration back.
  const std::string reply = json{{"user", "fuzz"}, {"revision", 1}, {"calibration", calibration}}.dump();
  // What is stored is read back when the user's session starts (server/user_session.cpp).
  Pipeline session;
  session.apply_calibration(parsed);
  session.apply_calibration(protocol::parse_user_calibration(json::parse(stored)));
  // And it goes into the session's snapshot.
  protocol::to_json(session.snapshot()).dump();
  return 0;
}

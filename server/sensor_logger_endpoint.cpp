#include "server/sensor_logger_endpoint.hpp"

#include <algorithm>
#include <nlohmann/json.hpp>

#include "protocol/sensor_logger.hpp"
#include "server/app_ingest.hpp"
#include "server/shared_state.hpp"

namespace pdr::server {

HttpResponse handle_sensor_logger_push(SharedState& state, const HttpRequest& request) {
  if (request.method != "POST") {
    HttpResponse r = json_error(405, "method_not_allowed", "POST only");
    r.headers = {{"Allow", "POST"}};
    return r;
  }
  const auto tokens = request_tokens(request.authorization, request.target);
  if (!state.authorized(Role::phone, tokens)) {
    state.metrics().drop(DropReason::unauthorized);
    return refuse_credentials(state, tokens, "phone token required (?token= or Authorization: Bearer)");
  }
  auto parsed = protocol::parse_sensor_logger(request.body);
  if (!parsed) {
    state.metrics().drop(drop_reason(parsed.error.code));
    return json_error(parsed.error.code == protocol::WireError::too_large ? 413 : 400,
                      protocol::error_name(parsed.error.code), parsed.error.detail);
  }
  const auto& push = *parsed.value;
  if (push.dropped) state.metrics().drop(DropReason::bad_reading, push.dropped);
  const std::string device = protocol::sanitize_id(push.device_id);
  std::string user = query_parameter(request.target, "user");
  if (user.empty()) user = user_for_device(state.config(), device);
  if (!protocol::valid_id(user)) {
    state.metrics().drop(DropReason::bad_id);
    return json_error(400, "bad_id", "user: 1 to 64 characters from A-Z a-z 0-9 . _ -");
  }
  const auto token = state.phone_token_for(tokens, user);
  if (!token) {
    state.metrics().drop(DropReason::unauthorized);
    return json_error(403, "forbidden", "this token may not stream for " + user);
  }
  AppInput input{Transport::sensor_logger, user,   device,      protocol::sanitize_id(push.session_id), push.readings,
                 push.message_id,          *token, std::nullopt};
  // Before a verdict, a push without Android's `accuracy` is taken as iOS's default frame.
  if (push.summed_gravity) input.gravity_doubt = {push.gravity_sign, push.android_fields ? 1 : -1};
  const auto outcome = state.app_ingest().ingest(input);
  if (outcome == AppIngest::Outcome::refused) {
    return json_error(503, "too_many_users", "the server's user limit is reached");
  }
  if (push.dropped) {
    state.devices().refused(
        device, user, Transport::sensor_logger, push.dropped,
        std::to_string(push.dropped) + " entries of a used sensor with a missing, mistyped or non-finite field");
  }
  const bool duplicate = outcome == AppIngest::Outcome::duplicate;
  // The push's newest location good enough to be a fix (GNSS outdoors; indoors the phone's own
  // accuracy is seldom this good, and a worse one is left).
  const double good_m = state.config().location_fix_accuracy_m;
  const auto good = std::find_if(push.locations.rbegin(), push.locations.rend(),
                                 [&](const protocol::AppLocation& l) { return l.accuracy_m <= good_m; });
  if (!duplicate && good != push.locations.rend()) {
    if (auto session = state.session(user, false)) session->phone_location(good->where, good->accuracy_m);
  }
  return {200,
          "application/json",
          nlohmann::json{{"user", user},
                         {"accepted", duplicate ? 0 : push.readings.size()},
                         {"dropped", push.dropped},
                         {"ignored", push.ignored},
                         {"duplicate", duplicate}}
              .dump(),
          {}};
}

}  // namespace pdr::server

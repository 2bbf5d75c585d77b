#pragma once
// POST /v1/ingest/sensorlogger: Sensor Logger's "HTTP Push" (protocol/sensor_logger.hpp).
// A function of the request, like handle_request, so tests need no sockets.

#include <string_view>

#include "server/rest_api.hpp"

namespace pdr::server {

class SharedState;

inline constexpr std::string_view kSensorLoggerPath = "/v1/ingest/sensorlogger";

/// Token: "Authorization: Bearer" or ?token= (a phone token). User: ?user=, else the
/// device's entry in device-users, else the app's deviceId made into an id. Answers 200
/// {"accepted","dropped","ignored","duplicate"}, or a 4xx error as the REST API does.
HttpResponse handle_sensor_logger_push(SharedState& state, const HttpRequest& request);

}  // namespace pdr::server

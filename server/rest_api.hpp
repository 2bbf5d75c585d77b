#pragma once
// The REST API as a plain function of a request: no sockets, so tests call it directly.
// http_session converts Beast messages to and from these.

#include <string>

namespace pdr::server {

class SharedState;

struct HttpRequest {
  std::string method;  // "GET", "PUT", ...
  std::string target;  // path and query, e.g. "/v1/users/alice/track?since=0&format=geojson"
  std::string body;
  std::string authorization;  // the Authorization header ("Bearer TOKEN"), may be empty
};

struct HttpResponse {
  int status = 200;
  std::string content_type = "application/json";
  std::string body;
};

/// Routes and answers one request. Errors are JSON {"error": code, "detail": text}.
HttpResponse handle_request(SharedState& state, const HttpRequest& request);

/// The token of a request: "Authorization: Bearer TOKEN", else the `token` query parameter.
std::string request_token(const std::string& authorization, const std::string& target);
/// The value of query parameter `name` in `target` (percent-decoding not needed: ids and
/// tokens are [A-Za-z0-9._-]); empty when absent.
std::string query_parameter(const std::string& target, const std::string& name);

}  // namespace pdr::server

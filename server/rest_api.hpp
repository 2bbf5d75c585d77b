#pragma once
// The REST API as a plain function of a request: no sockets, so tests call it directly.
// http_session converts Beast messages to and from these.

#include <functional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace pdr::server {

class SharedState;

/// The status handle_request returns when the answer goes to HttpRequest::answer_later.
inline constexpr int kAnsweredLater = 0;

struct HttpResponse {
  int status = 200;
  std::string content_type = "application/json";
  std::string body;
  std::vector<std::pair<std::string, std::string>> headers;  // more fields, e.g. Allow
};

struct HttpRequest {
  std::string method;  // "GET", "PUT", ...
  std::string target;  // path and query, e.g. "/v1/users/alice/track?since=0&format=geojson"
  std::string body;
  std::string authorization;  // the Authorization header ("Bearer TOKEN"), may be empty
  /// Where an answer that needs a session's strand or the store goes (DELETE of a user): any
  /// thread, once. handle_request then returns status kAnsweredLater.
  std::function<void(HttpResponse)> answer_later{};
};

/// A JSON error {"error": code, "detail": detail}.
HttpResponse json_error(int status, std::string_view code, std::string_view detail);
/// The refusal of a request whose `tokens` do not grant the role it needs: 401 with
/// `WWW-Authenticate: Bearer` when none of them is a token pdrd knows (or there is none), 403
/// when one is known but lacks the right.
HttpResponse refuse_credentials(const SharedState& state, const std::vector<std::string>& tokens,
                                std::string_view detail);

/// Routes and answers one request. Errors are JSON {"error": code, "detail": text}. HEAD is
/// answered as GET (the caller sends no body); a trailing slash is ignored; unknown users are
/// 404, except for PUT .../calibration, which may precede a user's first walk.
HttpResponse handle_request(SharedState& state, const HttpRequest& request);

/// The tokens a request presents: "Authorization: Bearer TOKEN" (any case of the scheme)
/// and the `token` query parameter, either or both; one empty token when it has none.
/// The request is authorized when any of them grants the role.
std::vector<std::string> request_tokens(const std::string& authorization, const std::string& target);
/// The value of query parameter `name` in `target`, percent-decoded (a browser sends a time's
/// ':' as %3A and its '+' as %2B; '+' itself stays '+', as RFC 3986 gives it no meaning);
/// empty when absent. A '%' without two hex digits after it stays as it is.
std::string query_parameter(const std::string& target, const std::string& name);

}  // namespace pdr::server

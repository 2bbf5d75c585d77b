#include "server/rest_api.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>

#include "core/pipeline.hpp"
#include "protocol/json_events.hpp"
#include "protocol/magnetometer_calibration_json.hpp"
#include "protocol/track_formats.hpp"
#include "protocol/user_calibration_json.hpp"
#include "protocol/utc_time.hpp"
#include "protocol/wire_messages.hpp"
#include "server/rest_sites.hpp"
#include "server/shared_state.hpp"

namespace pdr::server {

namespace {

using nlohmann::json;

HttpResponse ok(const json& body) { return {200, "application/json", body.dump(), {}}; }

std::string path_of(const std::string& target) { return target.substr(0, target.find('?')); }

// "/v1/users/alice/track" -> {"v1", "users", "alice", "track"}; "/v1//users" has an empty
// part, which names no resource.
std::vector<std::string> split_path(const std::string& path) {
  std::vector<std::string> parts;
  std::size_t begin = 1;
  while (begin <= path.size()) {
    const auto end = std::min(path.find('/', begin), path.size());
    parts.push_back(path.substr(begin, end - begin));
    begin = end + 1;
  }
  return parts;
}

// A path the API answers: the methods it allows (Allow's value), and the user and the
// user's resource ("", "track", "calibration", "calibration/magnetometer:start", ...) it names.
struct Resource {
  std::string_view allow;
  std::string user;
  std::string leaf;
  bool site = false;  // /v1/sites...: rest_sites.hpp answers
};

std::optional<Resource> find_resource(const std::vector<std::string>& parts) {
  constexpr std::string_view get = "GET, HEAD";
  if (parts == std::vector<std::string>{"healthz"} || parts == std::vector<std::string>{"metrics"} ||
      parts == std::vector<std::string>{"v1", "sessions"} || parts == std::vector<std::string>{"v1", "users"} ||
      parts == std::vector<std::string>{"v1", "devices"}) {
    return Resource{get, "", ""};
  }
  if (std::find(parts.begin(), parts.end(), "") != parts.end()) return std::nullopt;
  if (parts.size() >= 2 && parts[0] == "v1" && parts[1] == "sites") {
    if (parts.size() == 2) return Resource{get, "", "", true};
    if (parts.size() == 3) return Resource{"GET, HEAD, PUT, DELETE", "", "", true};
    if (parts.size() == 5 && parts[3] == "floors") return Resource{get, "", "", true};
    return std::nullopt;
  }
  if (parts.size() < 3 || parts.size() > 5 || parts[0] != "v1" || parts[1] != "users") return std::nullopt;
  const std::string leaf = parts.size() == 3 ? "" : parts.size() == 4 ? parts[3] : parts[3] + "/" + parts[4];
  std::string_view allow;
  if (leaf.empty()) allow = "GET, HEAD, DELETE";
  if (leaf == "track") allow = get;
  if (leaf == "calibration") allow = "GET, HEAD, PUT";
  if (leaf == "reset" || leaf == "fix" || leaf == "calibration/magnetometer:start" ||
      leaf == "calibration/magnetometer:finish") {
    allow = "POST";
  }
  if (allow.empty()) return std::nullopt;
  return Resource{allow, parts[2], leaf};
}

bool allows(std::string_view allow, std::string_view method) {
  while (!allow.empty()) {
    const auto end = std::min(allow.find(", "), allow.size());
    if (allow.substr(0, end) == method) return true;
    allow.remove_prefix(std::min(end + 2, allow.size()));
  }
  return false;
}

// A user pdrd has met: a session since it started, or a cursor, a track or a calibration in
// the store.
bool known_user(SharedState& state, const std::string& user) {
  const auto session = state.session(user, false);
  return (session && !session->forgotten()) || state.store().cursor(user) || state.store().last_point(user) ||
         state.store().calibration(user);
}

// Deletes everything pdrd holds of the user: the live walk (on its session's strand) and, in
// order after what the session stored before, every row of the store.
HttpResponse delete_user(SharedState& state, const std::string& user, const HttpRequest& request) {
  if (!request.answer_later) return json_error(500, "internal", "DELETE needs an asynchronous answer");
  auto answer = [&state, respond = request.answer_later, user](bool committed) {
    if (committed) state.forget_everywhere(user);  // the MQTT broker's retained position too
    respond(committed ? ok({{"user", user}, {"deleted", true}})
                      : json_error(503, "store_unavailable", "the store could not commit the deletion"));
  };
  if (auto session = state.session(user, false)) {
    session->forget(std::move(answer));
  } else {
    Store::Write erase;
    erase.user = user;
    erase.erase_user = true;
    erase.on_commit = std::move(answer);
    state.store().submit(std::move(erase));
  }
  return {kAnsweredLater, "", "", {}};
}

json status_json(const SessionStatus& s) {
  json out = {{"user", s.user},
              {"live", s.live},
              {"device", s.device},
              {"phone_session", s.phone_session},
              {"transport", s.transport},
              {"next_seq", s.next_seq},
              {"batches", s.sequence.released},
              {"duplicates", s.sequence.duplicates},
              {"lost", s.sequence.lost},
              {"reordered", s.sequence.reordered},
              {"samples_in", s.samples_in},
              {"samples_dropped", s.samples_dropped},
              {"positions", s.positions},
              {"calibration_revision", s.calibration_revision},
              {"last_seen_unix_s", s.last_seen_unix_s}};
  out["site"] = s.site.empty() ? json(nullptr) : json(s.site);
  out["last_position"] = s.last_position ? json::parse(*s.last_position) : json(nullptr);
  out["mode"] = s.mode ? json{{"state", to_string(s.mode->state)}, {"pose", to_string(s.mode->pose)}} : json(nullptr);
  if (s.pipeline) {
    const auto& g = s.pipeline->gyro_iron;
    out["magnetometer"] = {{"source", s.pipeline->mag_source},
                           {"compass_trusted", s.pipeline->compass_trusted},
                           {"gyro_hard_iron",
                            {{"converged", g.converged},
                             {"offset_ut", {g.offset_ut.x(), g.offset_ut.y(), g.offset_ut.z()}},
                             {"pinned_directions", g.pinned_directions},
                             {"rotation_seen_deg", g.rotation_seen_deg},
                             {"residual_ut", g.residual_ut},
                             {"variance_ratio", g.variance_ratio}}}};
    out["floor"] = {
        {"number", s.pipeline->floor}, {"source", s.pipeline->floor_source}, {"changes", s.pipeline->floor_changes}};
  } else {
    out["magnetometer"] = nullptr;
    out["floor"] = nullptr;
  }
  return out;
}

// Validates, stores and applies a user's calibration; the answer of PUT .../calibration.
HttpResponse store_calibration(SharedState& state, const std::string& user, const json& calibration) {
  UserCalibration parsed;
  try {
    parsed = protocol::parse_user_calibration(calibration);
  } catch (const std::invalid_argument& e) {
    return json_error(400, "invalid_calibration", e.what());
  }
  const std::int64_t revision = state.store().put_calibration(user, calibration.dump());
  if (auto session = state.session(user, false)) session->apply_calibration(std::move(parsed), revision);
  return ok({{"user", user}, {"revision", revision}, {"calibration", calibration}});
}

// What the store knows of a user pdrd holds no session for (it restarted since): the cursor
// committed with the user's last batch, the last stored position and its mode.
SessionStatus stored_status(SharedState& state, const std::string& user, const PhoneCursor& c) {
  SessionStatus s;
  s.user = user;
  s.device = c.device;
  s.phone_session = c.phone_session;
  s.next_seq = c.next_seq;
  s.sequence = {c.released, c.duplicates, c.lost, c.reordered};
  s.positions = c.positions;
  s.last_seen_unix_s = c.updated_unix_s;
  if (const auto last = state.store().last_point(user)) {
    s.last_position = last->event_json;
    const json p = json::parse(last->event_json, nullptr, false);
    if (p.is_object()) {
      const auto movement = parse_movement_state(p.value("state", ""));
      const auto pose = parse_pose(p.value("pose", ""));
      if (movement && pose) s.mode = MotionMode{*movement, *pose};
    }
  }
  if (const auto calibration = state.store().calibration(user)) s.calibration_revision = calibration->revision;
  return s;
}

HttpResponse put_calibration(SharedState& state, const std::string& user, const std::string& body) {
  if (!protocol::json_depth_at_most(body)) return json_error(400, "malformed_json", "body: nested too deep");
  const json calibration = json::parse(body, nullptr, false);
  if (calibration.is_discarded()) return json_error(400, "malformed_json", "body: not valid JSON");
  return store_calibration(state, user, calibration);
}

HttpResponse start_calibration_turn(SharedState& state, const std::string& user) {
  auto session = state.session(user, true);
  if (!session) return json_error(503, "too_many_users", "max-known-users reached");
  session->start_calibration_turn();
  return ok({{"user", user},
             {"collecting", true},
             {"detail",
              "turn the phone slowly through every direction, away from metal, then POST "
              "/v1/users/" +
                  user + "/calibration/magnetometer:finish"}});
}

// Fits `pdr magcal`'s model to the readings of the turn; stored with the user's other
// calibration values, as an upload of the same would be.
HttpResponse finish_calibration_turn(SharedState& state, const std::string& user) {
  auto session = state.session(user, false);
  auto readings = session ? session->finish_calibration_turn() : std::nullopt;
  if (!readings) return json_error(409, "no_calibration_turn", "POST .../calibration/magnetometer:start first");
  const MagCalibration fit = fit_mag_calibration(*readings);
  if (fit.model == MagModel::None) {
    return {422,
            "application/json",
            json{{"error", "calibration_failed"},
                 {"detail", "no model fits the turn (sphere: " + std::string(to_string(fit.sphere_issue)) +
                                "): turn the phone through more directions"},
                 {"readings", readings->size()},
                 {"coverage", fit.coverage}}
                .dump(),
            {}};
  }
  json calibration = json::object();
  if (const auto stored = state.store().calibration(user)) calibration = json::parse(stored->json);
  calibration.update(fitted_calibration_json(fit, *readings, "calibration turn", "pdrd stream"));
  return store_calibration(state, user, calibration);
}

// What was uploaded (or fitted from a calibration turn), and what each phone of the user
// taught the gyroscope's hard-iron estimate.
HttpResponse get_calibration(SharedState& state, const std::string& user) {
  const auto stored = state.store().calibration(user);
  const auto learnt = state.store().learnt_hard_irons(user);
  if (!stored && learnt.empty())
    return json_error(404, "not_found", "no calibration stored or learnt for user " + user);
  json phones = json::array();
  for (const auto& l : learnt) {
    phones.push_back({{"device", l.device},
                      {"source", "gyroscope"},
                      {"offset_ut", l.offset_ut},
                      {"updated_unix_s", l.updated_unix_s}});
  }
  return ok({{"user", user},
             {"revision", stored ? stored->revision : 0},
             {"calibration", stored ? json::parse(stored->json) : json::object()},
             {"learnt", std::move(phones)}});
}

// A body's optional "floor" into `floor` (left as it is when absent); the 400 answer for one
// that is not a whole floor number.
std::optional<HttpResponse> read_floor(const json& doc, std::optional<int>& floor) {
  const auto it = doc.find("floor");
  if (it == doc.end()) return std::nullopt;
  if (!it->is_number_integer() || std::abs(it->get<std::int64_t>()) > kMaxFloorNumber) {
    return json_error(400, "wrong_type",
                      "floor: must be a whole floor number within +-" + std::to_string(kMaxFloorNumber));
  }
  floor = static_cast<int>(it->get<std::int64_t>());
  return std::nullopt;
}

// A body's optional "site": a site pdrd knows, which the user walks in from then on. The 400 or
// 404 answer where it is not.
std::optional<HttpResponse> read_site(SharedState& state, const json& doc,
                                      std::shared_ptr<const RegisteredSite>& site) {
  const auto it = doc.find("site");
  if (it == doc.end()) return std::nullopt;
  if (!it->is_string() || !protocol::valid_id(it->get<std::string>())) {
    return json_error(400, "bad_id", "site: 1 to 64 characters from A-Z a-z 0-9 . _ -");
  }
  site = state.sites().find(it->get<std::string>());
  if (!site) return json_error(404, "unknown_site", "no site " + it->get<std::string>() + ": PUT /v1/sites/{id} first");
  return std::nullopt;
}

std::optional<std::string> site_id(const std::shared_ptr<const RegisteredSite>& site) {
  return site ? std::optional<std::string>(site->id) : std::nullopt;
}

HttpResponse post_reset(SharedState& state, const std::string& user, const std::string& body) {
  StartState start;
  std::shared_ptr<const RegisteredSite> site;
  if (!body.empty()) {
    const json doc =
        protocol::json_depth_at_most(body) ? json::parse(body, nullptr, false) : json(json::value_t::discarded);
    if (doc.is_discarded() || !doc.is_object()) return json_error(400, "malformed_json", "body: must be a JSON object");
    for (auto [key, field] : {std::pair{"east_m", &start.east_m}, std::pair{"north_m", &start.north_m},
                              std::pair{"heading_deg", &start.heading_deg}}) {
      const auto it = doc.find(key);
      if (it == doc.end()) continue;
      if (!it->is_number() || !std::isfinite(it->get<double>())) {
        return json_error(400, "wrong_type", std::string(key) + ": must be a finite number");
      }
      *field = it->get<double>();
    }
    start.heading_known = doc.contains("heading_deg");
    start.position_known = doc.contains("east_m") || doc.contains("north_m");
    std::optional<int> floor;
    if (auto refused = read_floor(doc, floor)) return *refused;
    if (auto refused = read_site(state, doc, site)) return *refused;
    start.floor = floor.value_or(site ? site->site.default_floor : 0);
  }
  auto session = state.session(user, true);
  if (!session) return json_error(503, "too_many_users", "max-known-users reached");
  session->reset(start, site_id(site));
  return ok({{"user", user},
             {"start",
              {{"east_m", start.east_m},
               {"north_m", start.north_m},
               {"heading_deg", start.heading_deg},
               {"heading_known", start.heading_known},
               {"floor", start.floor}}}});
}

// A position fix: site metres (east_m, north_m) or WGS-84 (lat_deg, lon_deg), placed by the
// site the body names, else the user's, else geo-origin; sigma_m, its 1-sigma uncertainty;
// optionally the floor and the site. Answered once the position it gives is stored.
HttpResponse post_fix(SharedState& state, const std::string& user, const HttpRequest& request) {
  if (!request.answer_later) return json_error(500, "internal", "a fix needs an asynchronous answer");
  const json doc = protocol::json_depth_at_most(request.body) ? json::parse(request.body, nullptr, false)
                                                              : json(json::value_t::discarded);
  if (doc.is_discarded() || !doc.is_object()) return json_error(400, "malformed_json", "body: must be a JSON object");
  auto number = [&](const char* key) -> std::optional<double> {
    const auto it = doc.find(key);
    if (it == doc.end() || !it->is_number() || !std::isfinite(it->get<double>())) return std::nullopt;
    return it->get<double>();
  };
  PositionFix fix;
  std::shared_ptr<const RegisteredSite> site;
  if (auto refused = read_site(state, doc, site)) return *refused;
  const bool metres = doc.contains("east_m") || doc.contains("north_m");
  const bool degrees = doc.contains("lat_deg") || doc.contains("lon_deg");
  if (metres == degrees) {
    return json_error(400, "wrong_type", "a fix is east_m and north_m, or lat_deg and lon_deg (one of the two)");
  }
  if (metres) {
    const auto e = number("east_m"), n = number("north_m");
    if (!e || !n) return json_error(400, "wrong_type", "east_m, north_m: must both be finite numbers");
    fix.east_north_m = {*e, *n};
  } else {
    const auto lat = number("lat_deg"), lon = number("lon_deg");
    if (!lat || !lon || std::abs(*lat) > 90 || std::abs(*lon) > 180) {
      return json_error(400, "wrong_type", "lat_deg, lon_deg: must both be degrees (WGS-84)");
    }
    auto frame = site;
    if (!frame) {
      const auto session = state.session(user, false);
      if (session) frame = state.sites().find(session->status()->site);
    }
    const auto origin = frame ? std::optional<GeoPoint>(frame->site.origin) : state.config().geo_origin;
    if (!origin) {
      return json_error(409, "no_geo_origin",
                        "a fix in degrees needs the site's position: name a site, or set geo-origin in pdrd.conf");
    }
    fix.east_north_m = to_local(*origin, {*lat, *lon});
  }
  const auto sigma = number("sigma_m");
  if (!sigma || !(*sigma >= 0.01 && *sigma <= 10000)) {
    return json_error(400, "wrong_type", "sigma_m: the fix's 1-sigma uncertainty, 0.01 to 10000 metres");
  }
  fix.sigma_m = *sigma;
  if (auto refused = read_floor(doc, fix.floor)) return *refused;
  if (site && !fix.floor) fix.floor = site->site.default_floor;  // a door's tag names the site, not the floor
  auto session = state.session(user, true);
  if (!session) return json_error(503, "too_many_users", "max-known-users reached");
  session->fix(fix, site_id(site), [user, respond = request.answer_later](FixOutcome out, bool committed) {
    if (!committed) return respond(json_error(503, "store_unavailable", "the store could not commit the fix"));
    respond(ok({{"user", user},
                {"taken", out.taken},
                {"inconsistent", out.inconsistent},
                {"distance_m", out.distance_m},
                {"position",
                 {{"east_m", out.east_north_m.x()},
                  {"north_m", out.east_north_m.y()},
                  {"sigma_m", std::sqrt(out.variance_m2)}}}}));
  });
  return {kAnsweredLater, "", "", {}};
}

HttpResponse get_track(SharedState& state, const std::string& user, const std::string& target) {
  std::int64_t since = 0;
  if (const std::string text = query_parameter(target, "since"); !text.empty()) {
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), since);
    if (ec != std::errc() || end != text.data() + text.size() || since < 0) {
      return json_error(400, "wrong_type", "since: must be a point id (non-negative integer)");
    }
  }
  const std::string format = query_parameter(target, "format");
  if (!format.empty() && format != "json" && format != "geojson" && format != "csv" && format != "gpx") {
    return json_error(400, "wrong_type", "format: json, geojson, csv or gpx");
  }
  TimeRange range;
  for (auto [name, end] : {std::pair{"from", &range.from_unix_s}, std::pair{"to", &range.to_unix_s}}) {
    const std::string text = query_parameter(target, name);
    if (text.empty()) continue;
    *end = protocol::parse_utc(text);
    if (!*end) {
      return json_error(
          400, "wrong_type",
          std::string(name) + ": a UTC time, ISO 8601 with its zone (2026-12-25T13:00:00Z) or Unix seconds");
    }
  }
  const std::size_t limit = state.config().track_page_limit;
  const auto points = state.store().track(user, since, limit, range);
  const std::int64_t next = points.empty() ? since : points.back().id;
  const bool complete = points.size() < limit;
  if (format == "json" || format.empty()) {
    json out = json::array();
    for (const auto& p : points) {
      json e = json::parse(p.event_json);
      e["id"] = p.id;
      out.push_back(std::move(e));
    }
    return ok({{"user", user}, {"points", std::move(out)}, {"next_since", next}, {"complete", complete}});
  }
  // Positions of a user in a site carry their own latitude/longitude; others are placed around
  // geo-origin where it is set.
  const auto& origin = state.config().geo_origin;
  std::vector<PositionEvent> track;
  track.reserve(points.size());
  bool placed = origin.has_value();
  for (const auto& p : points) {
    auto parsed = protocol::parse_event(p.event_json);
    if (parsed && std::holds_alternative<PositionEvent>(parsed.value->event)) {
      track.push_back(std::get<PositionEvent>(parsed.value->event));
      placed |= track.back().geo.has_value();
    }
  }
  if (!placed && format != "csv" && !track.empty()) {
    return json_error(409, "no_geo_origin",
                      format + " needs the site's position: walk in a site, or set geo-origin in pdrd.conf");
  }
  // CSV and GPX have no room for the paging cursor: it goes in headers.
  const std::vector<std::pair<std::string, std::string>> paging = {{"X-Next-Since", std::to_string(next)},
                                                                   {"X-Complete", complete ? "true" : "false"}};
  if (format == "csv") return {200, "text/csv; charset=utf-8", protocol::track_csv(track, 0, origin), paging};
  if (format == "gpx") return {200, "application/gpx+xml", protocol::track_gpx(track, origin, user), paging};
  json collection = protocol::track_geojson(track, origin, 0);
  // Foreign members (RFC 7946 section 6.1): the paging cursor, as in the JSON answer.
  collection["user"] = user;
  collection["next_since"] = next;
  collection["complete"] = complete;
  return {200, "application/geo+json", collection.dump(), {}};
}

HttpResponse healthz(SharedState& state) {
  const auto store = state.store().stats();
  const auto& m = state.metrics();
  return ok({{"status", "ok"},
             {"uptime_s", std::chrono::duration<double>(std::chrono::steady_clock::now() - state.started()).count()},
             {"users_known", m.users_known.load()},
             {"sessions_live", m.sessions_live.load()},
             {"store",
              {{"commits", store.commits},
               {"queued", store.queued},
               {"failures", store.failures},
               {"failing", state.store().failing()}}}});
}

HttpResponse metrics(SharedState& state) {
  auto& m = state.metrics();
  std::string body = m.render();
  const auto store = state.store().stats();
  body +=
      "# HELP pdrd_store_queue_depth Writes waiting for the next group commit.\n"
      "# TYPE pdrd_store_queue_depth gauge\npdrd_store_queue_depth " +
      std::to_string(store.queued) + "\n";
  body +=
      "# HELP pdrd_store_commits_total Group commits.\n# TYPE pdrd_store_commits_total counter\n"
      "pdrd_store_commits_total " +
      std::to_string(store.commits) + "\n";
  body +=
      "# HELP pdrd_store_purged_rows_total Rows deleted for being older than retention-days.\n"
      "# TYPE pdrd_store_purged_rows_total counter\npdrd_store_purged_rows_total " +
      std::to_string(store.purged) + "\n";
  body += state.devices().render_metrics();
  return {200, "text/plain; version=0.0.4", std::move(body), {}};
}

// Every user the store knows, the ones pdrd has met since it started from memory, as `key`
// (/v1/sessions: "sessions", /v1/users: "users").
HttpResponse users(SharedState& state, const std::string& key) {
  std::map<std::string, json> by_user;
  for (const auto& s : state.sessions()) {
    if (!s->forgotten()) by_user.emplace(s->user(), status_json(*s->status()));
  }
  for (const auto& [user, cursor] : state.store().cursors()) {
    if (!by_user.count(user)) by_user.emplace(user, status_json(stored_status(state, user, cursor)));
  }
  json list = json::array();
  for (auto& [user, status] : by_user) list.push_back(std::move(status));
  return ok({{key, std::move(list)}});
}

// What each device's stream brought, what was refused and why.
HttpResponse devices(SharedState& state) {
  json list = json::array();
  for (const auto& d : state.devices().reports()) {
    list.push_back({{"device", d.device},
                    {"user", d.user},
                    {"transport", d.transport},
                    {"last_seen_unix_s", d.last_seen_unix_s},
                    {"accepted", d.accepted},
                    {"refused", d.refused},
                    {"last_error", d.last_error.empty() ? json(nullptr) : json(d.last_error)},
                    {"last_error_unix_s", d.last_error.empty() ? json(nullptr) : json(d.last_error_unix_s)},
                    {"frames", d.frames.empty() ? json(nullptr) : json(d.frames)}});
  }
  return ok({{"devices", std::move(list)}});
}

HttpResponse get_user(SharedState& state, const std::string& user) {
  if (auto session = state.session(user, false); session && !session->forgotten()) {
    return ok(status_json(*session->status()));
  }
  if (const auto cursor = state.store().cursor(user)) return ok(status_json(stored_status(state, user, *cursor)));
  return ok({{"user", user}, {"live", false}, {"last_position", nullptr}, {"mode", nullptr}});
}

HttpResponse route(SharedState& state, const HttpRequest& request) {
  std::string path = path_of(request.target);
  while (path.size() > 1 && path.back() == '/') path.pop_back();
  if (path == "/v1/ingest" || path == "/v1/subscribe") {
    HttpResponse r =
        json_error(426, "upgrade_required", path + " is a WebSocket endpoint: connect with a WebSocket client");
    r.headers = {{"Upgrade", "websocket"}, {"Connection", "Upgrade"}};
    return r;
  }
  const auto parts = split_path(path);
  const auto resource = find_resource(parts);
  if (!resource) return json_error(404, "not_found", "no such resource: " + path);
  const std::string method = request.method == "HEAD" ? "GET" : request.method;
  if (!allows(resource->allow, request.method)) {
    HttpResponse r = json_error(405, "method_not_allowed",
                                request.method + " not allowed on " + path + " (" + std::string(resource->allow) + ")");
    r.headers = {{"Allow", std::string(resource->allow)}};
    return r;
  }
  if (path == "/healthz") return healthz(state);  // probes need no token
  const auto tokens = request_tokens(request.authorization, request.target);
  const bool is_write = method != "GET";
  if (!state.authorized(is_write ? Role::admin : Role::dashboard, tokens)) {
    return refuse_credentials(state, tokens, is_write ? "admin token required" : "dashboard or admin token required");
  }
  if (path == "/metrics") return metrics(state);
  if (resource->site) return site_request(state, method, parts, request.body);
  if (parts.size() == 2 && parts[1] == "devices") return devices(state);
  if (parts.size() == 2) return users(state, parts[1]);  // /v1/sessions or /v1/users

  const std::string& user = resource->user;
  const std::string& leaf = resource->leaf;
  if (!protocol::valid_id(user)) return json_error(400, "bad_id", "user: 1 to 64 characters from A-Z a-z 0-9 . _ -");
  // PUT .../calibration may come before the user's first walk; everything else needs a user.
  if (!(leaf == "calibration" && method == "PUT") && !known_user(state, user)) {
    return json_error(404, "not_found", "unknown user " + user);
  }
  if (leaf.empty()) return method == "DELETE" ? delete_user(state, user, request) : get_user(state, user);
  if (leaf == "calibration")
    return method == "PUT" ? put_calibration(state, user, request.body) : get_calibration(state, user);
  if (leaf == "reset") return post_reset(state, user, request.body);
  if (leaf == "fix") return post_fix(state, user, request);
  if (leaf == "calibration/magnetometer:start") return start_calibration_turn(state, user);
  if (leaf == "calibration/magnetometer:finish") return finish_calibration_turn(state, user);
  return get_track(state, user, request.target);
}

std::string percent_decoded(const std::string& text) {
  auto hex = [](char c) -> int {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
  };
  std::string out;
  out.reserve(text.size());
  for (std::size_t i = 0; i < text.size(); ++i) {
    const int hi = text[i] == '%' && i + 2 < text.size() ? hex(text[i + 1]) : -1;
    const int lo = hi >= 0 ? hex(text[i + 2]) : -1;
    if (lo >= 0) {
      out += static_cast<char>(hi * 16 + lo);
      i += 2;
    } else {
      out += text[i];
    }
  }
  return out;
}

}  // namespace

std::string query_parameter(const std::string& target, const std::string& name) {
  const auto q = target.find('?');
  if (q == std::string::npos) return "";
  std::size_t begin = q + 1;
  while (begin <= target.size()) {
    const auto end = std::min(target.find('&', begin), target.size());
    const std::string pair = target.substr(begin, end - begin);
    const auto eq = pair.find('=');
    if (pair.substr(0, eq) == name) return eq == std::string::npos ? "" : percent_decoded(pair.substr(eq + 1));
    begin = end + 1;
  }
  return "";
}

std::vector<std::string> request_tokens(const std::string& authorization, const std::string& target) {
  std::vector<std::string> tokens;
  // RFC 7235: the auth scheme is case-insensitive ("bearer", "BEARER"), one space after it.
  constexpr std::string_view bearer = "bearer ";
  if (authorization.size() > bearer.size() &&
      std::equal(bearer.begin(), bearer.end(), authorization.begin(),
                 [](char a, char b) { return a == std::tolower(static_cast<unsigned char>(b)); })) {
    tokens.push_back(authorization.substr(bearer.size()));
  }
  if (target.find("token=") != std::string::npos) tokens.push_back(query_parameter(target, "token"));
  if (tokens.empty()) tokens.emplace_back();
  return tokens;
}

HttpResponse json_error(int status, std::string_view code, std::string_view detail) {
  return {status, "application/json", json{{"error", code}, {"detail", detail}}.dump(), {}};
}

HttpResponse refuse_credentials(const SharedState& state, const std::vector<std::string>& tokens,
                                std::string_view detail) {
  // Phone and dashboard tokens between them are every token pdrd knows (the admin's grants both).
  if (state.authorized(Role::phone, tokens) || state.authorized(Role::dashboard, tokens)) {
    return json_error(403, "forbidden", std::string(detail) + ": this token lacks the right");
  }
  HttpResponse r = json_error(401, "unauthorized", detail);
  r.headers = {{"WWW-Authenticate", std::string("Bearer realm=\"pdrd\"")}};
  return r;
}

HttpResponse handle_request(SharedState& state, const HttpRequest& request) {
  try {
    return route(state, request);
  } catch (const StoreError& e) {
    return json_error(503, "store_unavailable", e.what());
  } catch (const std::exception& e) {
    return json_error(500, "internal", e.what());
  }
}

}  // namespace pdr::server

#include "server/rest_sites.hpp"

#include <charconv>
#include <nlohmann/json.hpp>

#include "protocol/json_events.hpp"
#include "protocol/recording_formats.hpp"
#include "protocol/site_json.hpp"
#include "protocol/wire_messages.hpp"
#include "server/shared_state.hpp"

namespace pdr::server {

namespace {

using json = nlohmann::json;

HttpResponse ok(const json& body) { return {200, "application/json", body.dump(), {}}; }

// What a list shows of a site: no plans, which are large.
json summary(const RegisteredSite& s) {
  json floors = json::array();
  for (const SiteFloor& f : s.site.floors) {
    floors.push_back({{"number", f.number}, {"name", f.name}, {"plan", f.plan != nullptr}, {"rooms", f.rooms}});
  }
  return {{"id", s.id},
          {"name", s.site.name},
          {"origin", {{"lat_deg", s.site.origin.lat_deg}, {"lon_deg", s.site.origin.lon_deg}}},
          {"floor_height_m", s.site.floor_height_m},
          {"default_floor", s.site.default_floor},
          {"floors", std::move(floors)}};
}

}  // namespace

HttpResponse site_request(SharedState& state, const std::string& method, const std::vector<std::string>& parts,
                          const std::string& body) {
  auto& sites = state.sites();
  if (parts.size() == 2) {
    json list = json::array();
    for (const auto& s : sites.all()) list.push_back(summary(*s));
    return ok({{"sites", std::move(list)}});
  }
  const std::string& id = parts[2];
  if (!protocol::valid_id(id)) return json_error(400, "bad_id", "site: 1 to 64 characters from A-Z a-z 0-9 . _ -");
  if (method == "PUT") {
    if (!protocol::json_depth_at_most(body)) return json_error(400, "malformed_json", "body: nested too deeply");
    try {
      return ok(summary(*sites.put(id, body)));
    } catch (const protocol::FormatError& e) {
      return json_error(400, "bad_site", e.what());
    } catch (const StoreError& e) {
      return json_error(503, "store_unavailable", e.what());
    }
  }
  if (method == "DELETE") {
    if (!sites.remove(id)) return json_error(404, "not_found", "unknown site " + id);
    return ok({{"site", id}, {"deleted", true}});
  }
  const auto site = sites.find(id);
  if (!site) return json_error(404, "not_found", "unknown site " + id);
  if (parts.size() == 3) {
    json out = json::parse(site->json);
    out["id"] = id;
    return ok(out);
  }
  // /v1/sites/{id}/floors/{n}: the floor's plan in the site frame's metres, as the dashboard draws it.
  int number = 0;
  const std::string& text = parts[4];
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), number);
  const SiteFloor* floor = ec == std::errc() && end == text.data() + text.size() ? site->site.floor(number) : nullptr;
  if (!floor) return json_error(404, "not_found", "site " + id + " has no floor " + text);
  json out = protocol::floor_plan_json(*floor);
  out["site"] = id;
  return ok(out);
}

}  // namespace pdr::server

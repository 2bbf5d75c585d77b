#include "protocol/site_json.hpp"

#include <cmath>
#include <set>

#include "core/floor_tracker.hpp"
#include "protocol/floor_plan_geojson.hpp"
#include "protocol/recording_formats.hpp"

namespace pdr::protocol {

namespace {

using json = nlohmann::json;

constexpr std::size_t kMaxNameBytes = 200;

struct Reader {
  const std::string& file;

  [[noreturn]] void fail(const std::string& message) const { throw FormatError(file, 0, message); }

  double number(const json& object, const char* key, double fallback, double lo, double hi) const {
    const auto it = object.find(key);
    if (it == object.end()) return fallback;
    if (!it->is_number() || !(it->get<double>() >= lo && it->get<double>() <= hi)) {
      fail(std::string(key) + ": a number from " + json(lo).dump() + " to " + json(hi).dump());
    }
    return it->get<double>();
  }

  int floor_number(const json& object, const char* key, int fallback) const {
    const double v = number(object, key, fallback, -kMaxFloorNumber, kMaxFloorNumber);
    if (v != std::floor(v)) fail(std::string(key) + ": a whole number");
    return static_cast<int>(v);
  }

  std::string name(const json& object) const {
    const auto it = object.find("name");
    if (it == object.end()) return "";
    if (!it->is_string() || it->get<std::string>().size() > kMaxNameBytes) {
      fail("name: a string of at most " + std::to_string(kMaxNameBytes) + " bytes");
    }
    return it->get<std::string>();
  }
};

}  // namespace

SiteDocument parse_site(std::string_view text, const std::string& file_name, const PlanFileReader& read_plan_file) {
  const Reader reader{file_name};
  json doc = json::parse(text, nullptr, false);
  if (doc.is_discarded() || !doc.is_object()) reader.fail("not a JSON object");
  for (const auto& [key, value] : doc.items()) {
    if (key != "name" && key != "origin" && key != "floor_height_m" && key != "default_floor" && key != "floors") {
      reader.fail("unknown member '" + key + "'");
    }
  }
  SiteDocument out;
  Site& site = out.site;
  site.name = reader.name(doc);
  site.floor_height_m = reader.number(doc, "floor_height_m", site.floor_height_m, 1.0, 50.0);
  site.default_floor = reader.floor_number(doc, "default_floor", 0);

  std::optional<GeoPoint> origin;
  if (doc.contains("origin")) {
    const json& o = doc["origin"];
    if (!o.is_object() || !o.contains("lat_deg") || !o.contains("lon_deg")) {
      reader.fail("origin: {\"lat_deg\": ..., \"lon_deg\": ...}");
    }
    origin = GeoPoint{reader.number(o, "lat_deg", 0, -90, 90), reader.number(o, "lon_deg", 0, -180, 180)};
  }

  json floors_out = json::array();
  std::set<int> numbers;
  if (doc.contains("floors")) {
    const json& floors = doc["floors"];
    if (!floors.is_array() || floors.size() > 2 * kMaxFloorNumber + 1) {
      reader.fail("floors: an array of at most " + std::to_string(2 * kMaxFloorNumber + 1) + " floors");
    }
    for (std::size_t i = 0; i < floors.size(); ++i) {
      const json& f = floors[i];
      const std::string where = "floors[" + std::to_string(i) + "]";
      if (!f.is_object() || !f.contains("number")) reader.fail(where + ": an object with a \"number\"");
      SiteFloor floor;
      floor.number = reader.floor_number(f, "number", 0);
      floor.name = reader.name(f);
      if (!numbers.insert(floor.number).second)
        reader.fail(where + ": floor " + std::to_string(floor.number) + " twice");
      json floor_out = {{"number", floor.number}};
      if (!floor.name.empty()) floor_out["name"] = floor.name;
      std::string plan_text;
      std::string plan_name = file_name + " " + where + ".plan";
      if (f.contains("plan") && f.contains("plan_file")) reader.fail(where + ": plan or plan_file, not both");
      if (f.contains("plan")) {
        plan_text = f["plan"].dump();
      } else if (f.contains("plan_file")) {
        if (!f["plan_file"].is_string()) reader.fail(where + ".plan_file: a file name");
        if (!read_plan_file) reader.fail(where + ".plan_file: give the plan inline (\"plan\") here");
        plan_name = f["plan_file"].get<std::string>();
        plan_text = read_plan_file(plan_name);
      }
      if (!plan_text.empty()) {
        FloorPlanFile plan = parse_floor_plan_geojson(plan_text, origin, plan_name);
        origin = plan.origin;  // the first plan places a site that did not say where it is
        floor.rooms = plan.rooms;
        floor.plan = std::make_shared<const FloorPlan>(std::move(plan.plan));
        floor_out["plan"] = json::parse(plan_text);
      }
      site.floors.push_back(std::move(floor));
      floors_out.push_back(std::move(floor_out));
    }
  }
  if (!origin) reader.fail("origin: needed where no floor has a plan to place the site");
  site.origin = *origin;
  out.json = {{"origin", {{"lat_deg", site.origin.lat_deg}, {"lon_deg", site.origin.lon_deg}}},
              {"floor_height_m", site.floor_height_m},
              {"default_floor", site.default_floor},
              {"floors", std::move(floors_out)}};
  if (!site.name.empty()) out.json["name"] = site.name;
  return out;
}

json floor_plan_json(const SiteFloor& floor) {
  auto ring_json = [](const Ring& ring) {
    json r = json::array();
    for (const auto& p : ring) r.push_back({std::round(p.x() * 100) / 100, std::round(p.y() * 100) / 100});
    return r;
  };
  json out = {{"number", floor.number}, {"name", floor.name}, {"outline", json::array()}, {"rooms", json::array()}};
  if (!floor.plan) return out;
  for (const Ring& ring : floor.plan->outline()) out["outline"].push_back(ring_json(ring));
  for (const auto& room : floor.plan->rooms()) {
    json rings = json::array();
    for (const Ring& ring : room) rings.push_back(ring_json(ring));
    out["rooms"].push_back(std::move(rings));
  }
  return out;
}

}  // namespace pdr::protocol

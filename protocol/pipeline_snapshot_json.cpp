#include "protocol/pipeline_snapshot_json.hpp"

#include <cstdint>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "protocol/user_calibration_json.hpp"

namespace pdr::protocol {

namespace {

// A floor number: absent (a snapshot from before floors) is the ground floor, 0.
int floor_number(const nlohmann::json& parent, const char* name) {
  const auto it = parent.find("floor");
  if (it == parent.end()) return 0;
  if (!it->is_number_integer() || std::abs(it->get<std::int64_t>()) > kMaxFloorNumber) {
    throw std::invalid_argument(std::string("snapshot: ") + name + ": a whole floor number within +-" +
                                std::to_string(kMaxFloorNumber));
  }
  return static_cast<int>(it->get<std::int64_t>());
}

}  // namespace

nlohmann::json to_json(const PipelineSnapshot& s) {
  const auto& learnt = s.learnt_hard_iron_ut;
  return {
      {"version", 1},
      {"start",
       {{"east_m", s.start.east_m},
        {"north_m", s.start.north_m},
        {"heading_deg", s.start.heading_deg},
        {"heading_known", s.start.heading_known},
        {"floor", s.start.floor},
        {"position_known", s.start.position_known}}},
      {"position", {{"east_m", s.east_m}, {"north_m", s.north_m}, {"variance_m2", s.position_variance_m2}}},
      {"heading_offset_rad", s.heading_offset_rad},
      {"heading_offset_pending", s.heading_offset_pending},
      {"last_heading_deg", s.last_heading_deg},
      {"mode", {{"state", to_string(s.mode.state)}, {"pose", to_string(s.mode.pose)}}},
      {"counters", {{"positions", s.positions}, {"steps", s.steps}, {"distance_m", s.distance_m}}},
      {"calibration", to_json(s.calibration)},
      {"learnt_hard_iron_ut", learnt ? nlohmann::json{learnt->x(), learnt->y(), learnt->z()} : nlohmann::json(nullptr)},
      {"floor", s.floor},
      {"placed", s.placed}};
}

PipelineSnapshot parse_pipeline_snapshot(const nlohmann::json& j) {
  try {
    if (!j.is_object() || j.value("version", 0) != 1) throw std::invalid_argument("snapshot: unknown version");
    PipelineSnapshot s;
    s.calibration = parse_user_calibration(j.at("calibration"));
    const auto& start = j.at("start");
    s.start = {start.at("east_m").get<double>(),      start.at("north_m").get<double>(),
               start.at("heading_deg").get<double>(), start.at("heading_known").get<bool>(),
               floor_number(start, "start.floor"),    start.value("position_known", false)};
    const auto& p = j.at("position");
    s.east_m = p.at("east_m").get<double>();
    s.north_m = p.at("north_m").get<double>();
    s.position_variance_m2 = p.at("variance_m2").get<double>();
    s.heading_offset_rad = j.at("heading_offset_rad").get<double>();
    s.heading_offset_pending = j.at("heading_offset_pending").get<bool>();
    s.last_heading_deg = j.at("last_heading_deg").get<double>();
    const auto state = parse_movement_state(j.at("mode").at("state").get<std::string>());
    const auto pose = parse_pose(j.at("mode").at("pose").get<std::string>());
    if (!state || !pose) throw std::invalid_argument("snapshot: mode: unknown state or pose");
    s.mode = {*state, *pose};
    const auto& c = j.at("counters");
    s.positions = c.at("positions").get<std::size_t>();
    s.steps = c.at("steps").get<std::size_t>();
    s.distance_m = c.at("distance_m").get<double>();
    s.floor = floor_number(j, "floor");
    s.placed = j.value("placed", false);
    if (const auto learnt = j.find("learnt_hard_iron_ut"); learnt != j.end() && !learnt->is_null()) {
      if (!learnt->is_array() || learnt->size() != 3) {
        throw std::invalid_argument("snapshot: learnt_hard_iron_ut: three microtesla values");
      }
      s.learnt_hard_iron_ut =
          Eigen::Vector3d(learnt->at(0).get<double>(), learnt->at(1).get<double>(), learnt->at(2).get<double>());
    }
    return s;
  } catch (const nlohmann::json::exception& e) {
    throw std::invalid_argument(std::string("snapshot: ") + e.what());
  }
}

}  // namespace pdr::protocol

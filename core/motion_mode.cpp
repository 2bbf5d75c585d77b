#include "core/motion_mode.hpp"

#include <algorithm>
#include <cctype>
#include <string>

namespace pdr {

namespace {

bool iequals(std::string_view a, std::string_view b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
           return std::tolower(static_cast<unsigned char>(x)) == std::tolower(static_cast<unsigned char>(y));
         });
}

}  // namespace

std::string_view to_string(MovementState state) {
  switch (state) {
    case MovementState::Still: return "Still";
    case MovementState::Walking: return "Walking";
    case MovementState::Running: return "Running";
    case MovementState::Upstairs: return "Upstairs";
    case MovementState::Downstairs: return "Downstairs";
  }
  return "?";
}

std::string_view to_string(Pose pose) {
  switch (pose) {
    case Pose::Holding: return "Holding";
    case Pose::Calling: return "Calling";
    case Pose::Swinging: return "Swinging";
    case Pose::Pocket: return "Pocket";
  }
  return "?";
}

std::string to_string(const MotionMode& mode) {
  return std::string(to_string(mode.state)) + "/" + std::string(to_string(mode.pose));
}

std::optional<MovementState> parse_movement_state(std::string_view name) {
  for (auto s : kAllStates) {
    if (iequals(name, to_string(s))) return s;
  }
  return std::nullopt;
}

std::optional<Pose> parse_pose(std::string_view name) {
  for (auto p : kAllPoses) {
    if (iequals(name, to_string(p))) return p;
  }
  return std::nullopt;
}

}  // namespace pdr

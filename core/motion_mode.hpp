#pragma once
// Motion mode = movement state x phone pose (the paper's 16 combinations), plus Still.

#include <optional>
#include <string>
#include <string_view>

namespace pdr {

enum class MovementState { Still, Walking, Running, Upstairs, Downstairs };
enum class Pose { Holding, Calling, Swinging, Pocket };

struct MotionMode {
  MovementState state = MovementState::Walking;
  Pose pose = Pose::Holding;
  friend bool operator==(const MotionMode&, const MotionMode&) = default;

  template <class A>
  void visit_state(A& a) {
    a(state, pose);
  }
};

inline constexpr MovementState kAllStates[] = {MovementState::Still, MovementState::Walking, MovementState::Running,
                                               MovementState::Upstairs, MovementState::Downstairs};
inline constexpr Pose kAllPoses[] = {Pose::Holding, Pose::Calling, Pose::Swinging, Pose::Pocket};

std::string_view to_string(MovementState state);
std::string_view to_string(Pose pose);
std::string to_string(const MotionMode& mode);  // "Walking/Pocket"
/// Case-insensitive name ("walking", "Pocket"); nullopt for anything else.
std::optional<MovementState> parse_movement_state(std::string_view name);
std::optional<Pose> parse_pose(std::string_view name);

/// Swinging and Pocket: one acceleration peak per stride (two steps).
inline bool peak_is_stride(Pose pose) { return pose == Pose::Swinging || pose == Pose::Pocket; }

}  // namespace pdr

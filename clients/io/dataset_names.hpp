#pragma once
// What the shared datasets' folder names say about a recording: user, placement, and the
// movement state and pose they stand for (the mapping of ../shared/datasets/README.md).

#include <optional>
#include <string>
#include <string_view>

#include "core/motion_mode.hpp"

namespace pdr::io {

/// tyrex-attitude: `<User>_Nexus5_<Dist|NoDist>_<Motion>`.
struct TyrexName {
  std::string user;
  bool disturbed = false;  // Dist: walks past magnets
  std::string motion;      // Texting, AR, Phoning, Swinging, FrontPocket, BackPocket, RunningHand, RunningPocket
  std::optional<MotionMode> mode;  // nullopt for AR (camera-style handling, not a plain walk)
};
std::optional<TyrexName> parse_tyrex_name(std::string_view folder_name);

/// oxford-steps: `Samsung_<User>_<Surface>_<Placement>_<n>`.
struct OxfordName {
  std::string user;
  std::string placement;     // as spelt in the folder name
  std::optional<Pose> pose;  // InHand: Holding; FrontPocket, BackPocket: Pocket; others: none of the four
};
std::optional<OxfordName> parse_oxford_name(std::string_view folder_name);

}  // namespace pdr::io

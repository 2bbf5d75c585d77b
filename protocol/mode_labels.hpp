#pragma once
// Label files for training the motion-mode model on any recording: time spans with a
// movement state and, optionally, a phone pose. Text, one span per line:
//
//   # comment lines and blank lines are ignored
//   start_s,end_s,state[,pose]
//   12.5,80.0,Walking,Pocket
//   80.0,95.0,Still
//   95.0,140.0,Upstairs,-
//
// Times are seconds on the recording's common clock (the clock `pdr modes` prints), start <
// end; state is Still, Walking, Running, Upstairs or Downstairs and pose Holding, Calling,
// Swinging or Pocket (any case); a missing pose or "-" means "not one of the four" (the
// window trains the movement state only). Windows not wholly inside one span are not used.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/motion_mode.hpp"

namespace pdr::protocol {

struct ModeLabelSpan {
  double start_s = 0;  // common clock, seconds
  double end_s = 0;
  MovementState state = MovementState::Walking;
  std::optional<Pose> pose;
};

inline constexpr std::size_t kMaxLabelSpans = 100000;

/// Throws FormatError naming `file_name` and the line for any malformed line (wrong field
/// count, non-finite or reversed times, unknown state or pose) or too many spans. Spans may
/// not overlap (sorted by start in the result).
std::vector<ModeLabelSpan> parse_mode_labels(std::string_view text, const std::string& file_name);

}  // namespace pdr::protocol

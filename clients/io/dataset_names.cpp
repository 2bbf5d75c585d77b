#include "clients/io/dataset_names.hpp"

#include <algorithm>
#include <cctype>
#include <vector>

namespace pdr::io {

namespace {

std::vector<std::string> split(std::string_view text, char sep) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  for (std::size_t i = 0; i <= text.size(); ++i) {
    if (i == text.size() || text[i] == sep) {
      parts.emplace_back(text.substr(start, i - start));
      start = i + 1;
    }
  }
  return parts;
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

std::optional<MotionMode> tyrex_mode(const std::string& motion) {
  using S = MovementState;
  if (motion == "Texting") return MotionMode{S::Walking, Pose::Holding};
  if (motion == "Phoning") return MotionMode{S::Walking, Pose::Calling};
  if (motion == "Swinging") return MotionMode{S::Walking, Pose::Swinging};
  if (motion == "FrontPocket" || motion == "BackPocket") return MotionMode{S::Walking, Pose::Pocket};
  // Running with the phone in the hand: the arm pumps, so the phone swings with it.
  if (motion == "RunningHand") return MotionMode{S::Running, Pose::Swinging};
  if (motion == "RunningPocket") return MotionMode{S::Running, Pose::Pocket};
  return std::nullopt;
}

}  // namespace

std::optional<TyrexName> parse_tyrex_name(std::string_view folder_name) {
  const auto parts = split(folder_name, '_');
  if (parts.size() != 4 || (parts[2] != "Dist" && parts[2] != "NoDist")) return std::nullopt;
  return TyrexName{parts[0], parts[2] == "Dist", parts[3], tyrex_mode(parts[3])};
}

std::optional<OxfordName> parse_oxford_name(std::string_view folder_name) {
  const auto parts = split(folder_name, '_');
  if (parts.size() != 5) return std::nullopt;
  const std::string placement = lower(parts[3]);
  std::optional<Pose> pose;
  if (placement == "inhand") pose = Pose::Holding;
  if (placement == "frontpocket" || placement == "backpocket") pose = Pose::Pocket;
  return OxfordName{parts[1], parts[3], pose};
}

}  // namespace pdr::io

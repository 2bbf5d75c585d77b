#include "core/mode_vote.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace pdr {

ModeVote::ModeVote(int windows, double min_pose_prob) : windows_(windows), min_pose_prob_(min_pose_prob) {
  if (windows < 1 || windows > kMaxWindows) {
    throw std::invalid_argument("mode vote: windows must be 1.." + std::to_string(kMaxWindows));
  }
}

void ModeVote::reset() { count_ = next_ = 0; }

MotionMode ModeVote::add(MotionMode raw, double pose_prob) {
  if (count_ > 0 && !(pose_prob >= min_pose_prob_)) raw.pose = smoothed_.pose;
  recent_[std::size_t(next_)] = raw;
  next_ = (next_ + 1) % windows_;
  count_ = std::min(count_ + 1, windows_);
  std::array<int, kMaxWindows> votes{};
  int best = 0;
  for (int i = 0; i < count_; ++i) {
    for (int j = 0; j < count_; ++j) votes[std::size_t(i)] += recent_[std::size_t(i)] == recent_[std::size_t(j)];
    best = std::max(best, votes[std::size_t(i)]);
  }
  for (int i = 0; i < count_; ++i) {
    if (votes[std::size_t(i)] == best && recent_[std::size_t(i)] == smoothed_) return smoothed_;
  }
  for (int age = 0; age < count_; ++age) {
    const int i = (next_ - 1 - age + windows_) % windows_;
    if (votes[std::size_t(i)] == best) return smoothed_ = recent_[std::size_t(i)];
  }
  return smoothed_;
}

}  // namespace pdr

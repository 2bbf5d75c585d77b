#include "core/mode_vote.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace pdr {

ModeVote::ModeVote(int windows) : windows_(windows) {
  if (windows < 1 || windows > kMaxWindows) {
    throw std::invalid_argument("mode vote: windows must be 1.." + std::to_string(kMaxWindows));
  }
}

void ModeVote::reset() { count_ = next_ = 0; }

MotionMode ModeVote::add(MotionMode raw) {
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

#include "core/mode_recognizer.hpp"

#include <cmath>
#include <stdexcept>

namespace pdr {

namespace {
bool finite(const ImuFrame& f) {
  return std::isfinite(f.t_s) && f.acc.allFinite() && (!f.has_gyro || f.gyro.allFinite());
}
}  // namespace

ModeRecognizer::ModeRecognizer(std::shared_ptr<const ModeModel> model, const ModeRecognizerSettings& settings)
    : model_(std::move(model)), settings_(settings) {
  if (!model_) throw std::invalid_argument("mode recognizer: no model");
  if (settings_.vote_windows < 1 || settings_.vote_windows > kMaxVoteWindows) {
    throw std::invalid_argument("mode recognizer: vote_windows must be 1.." + std::to_string(kMaxVoteWindows));
  }
  reset();
}

void ModeRecognizer::reset() {
  restart();
  counters_ = {};
}

void ModeRecognizer::restart() {
  next_ = filled_ = since_decision_ = 0;
  last_t_s_.reset();
  recent_count_ = recent_next_ = 0;
}

MotionMode ModeRecognizer::vote() const {
  // Most frequent mode among the recent decisions; a tie keeps the current smoothed mode if
  // it is among the tied, else goes to the newest.
  std::array<int, kMaxVoteWindows> count{};
  int best = 0;
  for (int i = 0; i < recent_count_; ++i) {
    for (int j = 0; j < recent_count_; ++j) count[std::size_t(i)] += recent_[std::size_t(i)] == recent_[std::size_t(j)];
    best = std::max(best, count[std::size_t(i)]);
  }
  for (int i = 0; i < recent_count_; ++i) {
    if (count[std::size_t(i)] == best && recent_[std::size_t(i)] == smoothed_) return smoothed_;
  }
  for (int age = 0; age < recent_count_; ++age) {
    const int i = (recent_next_ - 1 - age + settings_.vote_windows) % settings_.vote_windows;
    if (count[std::size_t(i)] == best) return recent_[std::size_t(i)];
  }
  return smoothed_;
}

std::optional<ModeDecision> ModeRecognizer::update(const ImuFrame& frame) {
  ++counters_.frames;
  if (!finite(frame)) {
    ++counters_.rejected_frames;
    ++counters_.restarts;
    restart();
    return std::nullopt;
  }
  if (last_t_s_ && (frame.t_s <= *last_t_s_ || frame.t_s - *last_t_s_ > settings_.max_gap_s)) {
    ++counters_.restarts;
    restart();
  }
  last_t_s_ = frame.t_s;
  ring_[next_] = frame;
  next_ = (next_ + 1) % kModeWindowFrames;
  if (filled_ < kModeWindowFrames) ++filled_;
  ++since_decision_;
  if (filled_ < kModeWindowFrames || since_decision_ < kModeWindowHopFrames) return std::nullopt;
  since_decision_ = 0;

  bool has_gyro = true;
  for (std::size_t i = 0; i < kModeWindowFrames; ++i) {
    window_[i] = ring_[(next_ + i) % kModeWindowFrames];
    has_gyro = has_gyro && window_[i].has_gyro;
  }
  const auto features = compute_mode_features(window_);
  if (!mode_features_finite(features)) {  // finite frames can still overflow a square
    ++counters_.restarts;
    restart();
    return std::nullopt;
  }
  const auto c = classify_mode_window(*model_, features, has_gyro);
  ++counters_.windows;
  recent_[std::size_t(recent_next_)] = c.mode;
  recent_next_ = (recent_next_ + 1) % settings_.vote_windows;
  recent_count_ = std::min(recent_count_ + 1, settings_.vote_windows);
  smoothed_ = vote();
  return ModeDecision{frame.t_s, c.mode, smoothed_, c.state_prob, c.pose_prob, has_gyro && model_->with_gyro.has_value()};
}

}  // namespace pdr

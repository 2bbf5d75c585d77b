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
    : model_(std::move(model)), settings_(settings), vote_(settings.vote_windows, settings.min_pose_prob) {
  if (!model_) throw std::invalid_argument("mode recognizer: no model");
  reset();
}

void ModeRecognizer::reset() {
  restart();
  counters_ = {};
}

void ModeRecognizer::restart() {
  next_ = filled_ = since_decision_ = 0;
  last_t_s_.reset();
  vote_.reset();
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
  const MotionMode smoothed = vote_.add(c.mode, c.pose_prob);
  return ModeDecision{frame.t_s,    c.mode,      smoothed,
                      c.state_prob, c.pose_prob, has_gyro && model_->with_gyro.has_value()};
}

}  // namespace pdr

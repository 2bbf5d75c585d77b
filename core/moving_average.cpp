#include "core/moving_average.hpp"

#include <stdexcept>

namespace pdr {

namespace {

int checked_samples(int samples) {
  if (samples < 1 || samples > MovingAverage::kMaxSamples) {
    throw std::invalid_argument("moving average length must be 1 to 1000 samples");
  }
  return samples;
}

}  // namespace

MovingAverage::MovingAverage(int samples) : window_(static_cast<std::size_t>(checked_samples(samples))) {}

Eigen::Vector3d MovingAverage::update(const Eigen::Vector3d& x) {
  if (window_.full()) sum_ -= window_.front();
  window_.push_back(x);
  sum_ += x;
  if (++updates_since_resum_ >= samples()) {
    sum_.setZero();
    for (std::size_t i = 0; i < window_.size(); ++i) sum_ += window_[i];
    updates_since_resum_ = 0;
  }
  return sum_ / static_cast<double>(window_.size());
}

void MovingAverage::reset() {
  window_.clear();
  sum_.setZero();
  updates_since_resum_ = 0;
}

}  // namespace pdr

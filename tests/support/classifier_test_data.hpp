#pragma once
// Shared fixture of the classifier tests: three Gaussian blobs in 3-D, drawn from a fixed
// generator (raw mt19937 output, Box-Muller), so every run and library sees the same samples.

#include <cmath>
#include <numbers>
#include <random>

#include "core/classifier_types.hpp"

namespace pdr::test {

struct Blobs {
  SampleMatrix x;
  LabelVector y;
};

inline Blobs three_blobs(int per_class, double spread, unsigned seed) {
  std::mt19937 rng(seed);
  auto uniform = [&] { return (double(rng()) + 1) / (double(std::mt19937::max()) + 2); };
  auto normal = [&] { return std::sqrt(-2 * std::log(uniform())) * std::cos(2 * std::numbers::pi * uniform()); };
  const double centres[3][3] = {{0, 0, 0}, {4, 0, 0}, {0, 4, 1}};
  Blobs b;
  b.x.resize(3 * per_class, 3);
  for (int c = 0; c < 3; ++c) {
    for (int i = 0; i < per_class; ++i) {
      const int r = c * per_class + i;
      for (int f = 0; f < 3; ++f) b.x(r, f) = centres[c][f] + spread * normal();
      b.y.push_back(c + 10);  // labels need not start at zero
    }
  }
  return b;
}

template <class Classifier>
double accuracy(const Classifier& c, const Blobs& b) {
  int correct = 0;
  for (Eigen::Index r = 0; r < b.x.rows(); ++r)
    correct += c.predict(b.x.row(r).transpose()).label == b.y[std::size_t(r)];
  return double(correct) / double(b.x.rows());
}

}  // namespace pdr::test

#pragma once
// k-nearest-neighbour classifier on standardised features (Euclidean distance, majority vote,
// ties to the nearer neighbours). A baseline for the motion-mode recognizer: it keeps every
// training sample, so it is evaluated but not shipped in model files.

#include <Eigen/Core>

#include "core/classifier_types.hpp"
#include "core/feature_scaler.hpp"

namespace pdr {

struct KnnSettings {
  int k = 5;  // neighbours that vote
};

class KnnClassifier {
 public:
  /// Throws std::invalid_argument for empty or mismatched input, non-finite samples or k < 1.
  static KnnClassifier train(const SampleMatrix& samples, const LabelVector& labels, const KnnSettings& settings);

  /// Winning class and its share of the k votes.
  ClassPrediction predict(const Eigen::Ref<const Eigen::VectorXd>& features) const;

 private:
  FeatureScaler scaler_;
  SampleMatrix scaled_;
  LabelVector labels_;
  int k_ = 1;
};

}  // namespace pdr

#pragma once
// Small multilayer perceptron: standardised features -> one tanh hidden layer -> softmax,
// trained full-batch with Adam on cross-entropy plus L2. A baseline for the motion-mode
// recognizer (evaluated, not shipped). Deterministic: weights start from a seeded generator.

#include <Eigen/Core>
#include <vector>

#include "core/classifier_types.hpp"
#include "core/feature_scaler.hpp"

namespace pdr {

struct MlpSettings {
  int hidden_units = 32;
  int epochs = 400;  // full-batch Adam steps
  double learning_rate = 0.01;
  double l2 = 1e-3;  // weight decay on the weights (not the biases)
  unsigned seed = 1;
};

class MlpClassifier {
 public:
  /// Throws std::invalid_argument for empty or mismatched input or non-finite samples.
  static MlpClassifier train(const SampleMatrix& samples, const LabelVector& labels, const MlpSettings& settings);

  /// Class of highest softmax output and that output.
  ClassPrediction predict(const Eigen::Ref<const Eigen::VectorXd>& features) const;

 private:
  FeatureScaler scaler_;
  std::vector<int> class_labels_;
  Eigen::MatrixXd w1_, w2_;  // hidden x features, classes x hidden
  Eigen::VectorXd b1_, b2_;
};

}  // namespace pdr

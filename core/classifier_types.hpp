#pragma once
// Shared vocabulary of the motion-mode classifiers (SVM, decision tree, kNN, MLP): training
// samples are the rows of a matrix, labels are small non-negative integers chosen by the caller.

#include <Eigen/Core>
#include <vector>

namespace pdr {

/// One row per training sample, one column per feature (unscaled).
using SampleMatrix = Eigen::MatrixXd;
using LabelVector = std::vector<int>;

struct ClassPrediction {
  int label = -1;
  double probability = 0;  // the classifier's probability of `label`, 0..1
};

}  // namespace pdr

#pragma once
// Evaluation of motion-mode recognition the way the paper's Tables 3-5 report it: confusion
// matrices of the combined mode, the movement state and the pose, with per-class accuracy,
// for the proposed SVM + trees and the baselines (flat SVM over all modes, kNN, MLP).

#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/knn_classifier.hpp"
#include "core/mlp_classifier.hpp"
#include "core/mode_trainer.hpp"

namespace pdr {

enum class ModeMethod { SvmTrees, FlatSvm, Knn, Mlp };
inline constexpr ModeMethod kAllModeMethods[] = {ModeMethod::SvmTrees, ModeMethod::FlatSvm, ModeMethod::Knn, ModeMethod::Mlp};
std::string_view to_string(ModeMethod method);

struct ModeMethodSettings {
  ModeTrainingSettings proposed;
  SvmSettings flat_svm{.c = 10, .gamma = 0, .probability = false, .seed = 1};
  KnnSettings knn{.k = 5};
  MlpSettings mlp;
};

/// Trains `method` on `train` and classifies every window of `test`, as the recogniser does:
/// with the gyroscope's features when the window has a gyroscope and the training had any,
/// with the accelerometer's alone otherwise. Baselines see the time-domain and spectrum
/// features together and predict the combined mode directly.
/// Windows without a pose are dropped from training and test alike; augmented (rotated) test
/// windows are skipped, so the result has one mode per real posed test window.
std::vector<MotionMode> train_and_predict(ModeMethod method, std::span<const LabelledWindow> train,
                                          std::span<const LabelledWindow> test, const ModeMethodSettings& settings);

struct ConfusionMatrix {
  std::vector<std::string> labels;      // row = truth, column = prediction, same order
  std::vector<std::vector<int>> counts;
  int total() const;
  double accuracy() const;              // trace / total, 0 when empty
  double class_accuracy(std::size_t row) const;  // recall of one class, 0 when it has no windows
};

struct ModeConfusion {
  ConfusionMatrix combined;  // the (state, pose) combinations present in truth or prediction
  ConfusionMatrix state;
  ConfusionMatrix pose;
};

/// Throws std::invalid_argument when the two lists differ in length.
ModeConfusion confusion(std::span<const MotionMode> truth, std::span<const MotionMode> predicted);

}  // namespace pdr

#pragma once
// Evaluation of motion-mode recognition the way the paper's Tables 3-5 report it: confusion
// matrices of the combined mode, the movement state and the pose, with per-class accuracy,
// for the proposed SVM + trees and the baselines (flat SVM over all modes, kNN, MLP).

#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/offline/knn_classifier.hpp"
#include "core/offline/mlp_classifier.hpp"
#include "core/offline/mode_trainer.hpp"

namespace pdr {

enum class ModeMethod { SvmTrees, FlatSvm, Knn, Mlp };
inline constexpr ModeMethod kAllModeMethods[] = {ModeMethod::SvmTrees, ModeMethod::FlatSvm, ModeMethod::Knn,
                                                 ModeMethod::Mlp};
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
/// windows are skipped, so the result has one mode per real posed test window. With
/// `pose_probabilities`, each mode's pose probability is appended to it (SVM + trees: the leaf's
/// purity; the baselines give none and append 1).
std::vector<MotionMode> train_and_predict(ModeMethod method, std::span<const LabelledWindow> train,
                                          std::span<const LabelledWindow> test, const ModeMethodSettings& settings,
                                          std::vector<double>* pose_probabilities = nullptr);

struct ConfusionMatrix {
  std::vector<std::string> labels;  // row = truth, column = prediction, same order
  std::vector<std::vector<int>> counts;
  int total() const;
  double accuracy() const;                       // trace / total, 0 when empty
  double class_accuracy(std::size_t row) const;  // recall of one class, 0 when it has no windows
};

struct ModeConfusion {
  ConfusionMatrix combined;  // the (state, pose) combinations present in truth or prediction
  ConfusionMatrix state;
  ConfusionMatrix pose;
};

/// Throws std::invalid_argument when the two lists differ in length.
ModeConfusion confusion(std::span<const MotionMode> truth, std::span<const MotionMode> predicted);

/// One recording's walking and running windows (true state Walking or Running) scored on the
/// combined mode: where a pooled accuracy comes from, and what a user's own recording that
/// scores low is taken for.
struct RecordingScore {
  std::string recording;
  int windows = 0;
  int correct = 0;
  std::optional<MotionMode> most_confused_with;  // the wrong mode given most often; nullopt: none
  int most_confused_windows = 0;                 // windows given that mode
};

/// One score per recording that has walking or running windows, in order of first appearance;
/// ties for the most frequent wrong mode go to the first in (state, pose) order. Throws
/// std::invalid_argument when the three lists differ in length.
std::vector<RecordingScore> walking_running_scores_by_recording(std::span<const MotionMode> truth,
                                                                std::span<const MotionMode> predicted,
                                                                std::span<const std::string> recordings);

struct ModeSmoothing {
  int vote_windows = 3;      // ModeRecognizerSettings::vote_windows
  double min_pose_prob = 0;  // ModeRecognizerSettings::min_pose_prob
  double max_gap_s = 1.92;   // consecutive windows further apart start a new vote
};

/// Decisions smoothed the way ModeRecognizer smooths them (ModeVote), for held-out windows
/// that are whole recordings: each recording's windows in time order, a new vote where
/// consecutive ones are more than `max_gap_s` apart (a stretch without labels). Each decision
/// votes with its pose probability (`pose_probabilities`, one per prediction, or empty: all 1).
/// Returned in the order given. Throws std::invalid_argument when the lists differ in length
/// or vote_windows is out of ModeVote's range (core/mode_vote).
std::vector<MotionMode> smoothed_by_recording(std::span<const MotionMode> predicted,
                                              std::span<const double> pose_probabilities,
                                              std::span<const std::string> recordings, std::span<const double> t_s,
                                              const ModeSmoothing& smoothing);

}  // namespace pdr

#pragma once
// Training of the motion-mode model from labelled windows, and selection of its features and
// hyper-parameters by grouped (e.g. leave-one-subject-out) cross-validation.

#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/decision_tree.hpp"
#include "core/mode_features.hpp"
#include "core/mode_model.hpp"
#include "core/motion_mode.hpp"
#include "core/svm_classifier.hpp"

namespace pdr {

/// One window of a labelled recording.
struct LabelledWindow {
  ModeFeatureVector features{};
  bool has_gyro = false;
  MovementState state = MovementState::Walking;
  std::optional<Pose> pose;  // nullopt: a placement outside the four poses (purse, armband)
  std::string subject;       // who walked: the unit of leave-one-subject-out
  std::string source;        // dataset/recording, for messages and grouping
  double t_s = 0;            // window's last frame, recording's common clock
  bool augmented = false;    // a rotated copy (training only): evaluation skips these
};

/// Named feature sets the selection chooses among.
enum class StateFeatureSet {
  AllTime,         // mean, variance, energy of every axis and both magnitudes
  OrientationFree, // the magnitudes' statistics and the axis variances: no gravity direction
  OrientationFreeAndCadence,  // plus the spectrum of |acc|: step rate tells running apart
};
enum class PoseFeatureSet {
  SpectrumAndVariances,      // the paper's choice: frequency features and variances
  SpectrumVariancesAndMeans, // plus the axis means (gravity direction: screen up vs at the ear)
  OrientationFree,           // magnitudes, gyro totals and gravity cosines, time and spectrum
  // How the phone sits and moves relative to gravity (the pose geometry of mode_features.hpp,
  // with |gravity x|) plus the variances and spectra of |acc| and of the gyro total: nothing
  // that changes sign when the phone is upside down or at the other ear, so a tree learnt on
  // one walker's grip has less of it to memorise.
  GeometryAndCadence,
};

struct ModeTrainingSettings {
  // Defaults: what selection by leave-one-subject-out on tyrex-attitude alone picked (pdr eval
  // modes). pdr train --shared, which also holds out each IPIN log, picked C = 1 and depth 8.
  SvmSettings state_svm{.c = 10, .gamma = 0.01, .probability = true, .seed = 1};
  DecisionTreeSettings pose_tree{.max_depth = 3, .min_samples_leaf = 20, .min_samples_split = 40};
  StateFeatureSet state_features = StateFeatureSet::OrientationFreeAndCadence;
  PoseFeatureSet pose_features = PoseFeatureSet::GeometryAndCadence;
  // Bounds the model's size (the SVM keeps support vectors) and balances the datasets:
  // at most this many windows per (state, pose) and sensor set, evenly spaced in input order.
  std::size_t max_windows_per_mode = 300;
};

/// Stage-1 features; without gyro features when `uses_gyro` is false.
std::vector<std::size_t> state_feature_indices(StateFeatureSet set, bool uses_gyro);
std::vector<std::size_t> pose_feature_indices(PoseFeatureSet set, bool uses_gyro);
std::string_view to_string(StateFeatureSet set);
std::string_view to_string(PoseFeatureSet set);

/// Trains both classifier sets: with gyro on the windows that have one (none: no such
/// set), accelerometer-only on all windows. Windows without a pose train the state SVM only.
/// Throws std::invalid_argument when there are no windows.
ModeModel train_mode_model(std::span<const LabelledWindow> windows, const ModeTrainingSettings& settings);

/// Combined-mode accuracy of every candidate under grouped cross-validation: each distinct
/// group (one per window, e.g. its subject) is held out once and the model trained on the
/// rest; held-out augmented copies are not scored. The SVM's probability fit is skipped here
/// (it does not move the decision much and costs five trainings). One accuracy (0..1) per
/// candidate, in order.
std::vector<double> cross_validate_mode_settings(std::span<const LabelledWindow> windows,
                                                 const std::vector<std::string>& groups,
                                                 std::span<const ModeTrainingSettings> candidates);

/// The grid the trainer searches: feature sets of both stages, SVM C and gamma, tree depth.
std::vector<ModeTrainingSettings> mode_settings_grid();

struct ModeSelection {
  ModeTrainingSettings best;       // first of the grid with the highest accuracy
  double best_accuracy = 0;        // its cross-validated combined-mode accuracy
  std::size_t candidates = 0;
};

/// Cross-validates the whole grid (see cross_validate_mode_settings) and picks the best.
ModeSelection select_mode_settings(std::span<const LabelledWindow> windows, const std::vector<std::string>& groups);

/// Settings as JSON, for the model's training description and `pdr eval modes`.
nlohmann::json to_json(const ModeTrainingSettings& settings);

}  // namespace pdr

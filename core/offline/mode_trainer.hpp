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

/// Named feature sets the selection chooses among. Both stage-1 sets hold the spectra of
/// |acc| and of the gyro total: the step rate (and the power in the running band, 2.5-4 Hz)
/// and the rate at which the limb carrying the phone turns (on tyrex-attitude a swinging arm
/// turns about twice as fast running as walking, for each walker) tell
/// running from a vigorous walk for any walker, while variances scale with how vigorously one
/// walks (one walker's swinging walk has the |acc| variance of the other's run); a selection within
/// one walker's data cannot see that, so it is not left to choose.
enum class StateFeatureSet {
  AllTimeAndCadence,          // mean, variance, energy of every axis and both magnitudes
  OrientationFreeAndCadence,  // the magnitudes' statistics and the axis variances: no gravity direction
};
enum class PoseFeatureSet {
  SpectrumAndVariances,  // the paper's choice: frequency features and variances
  OrientationFree,       // magnitudes, gyro totals and gravity cosines, time and spectrum
  // How the phone sits and moves relative to gravity (the pose geometry of mode_features.hpp,
  // with |gravity x|, without the per-axis gyro shares) plus the variances and spectra of |acc|
  // and of the gyro total: nothing that changes sign when the phone is upside down or at the
  // other ear, nor with the device axis a limb turns it about, so a tree learnt on one walker's
  // grip has less of it to memorise. Without the 4-10 Hz band powers: impacts, which depend on
  // the shoe and the floor more than on the pose. With them, the Walking tree learnt on one
  // walker splits Calling from Pocket on the gyro total's 4-10 Hz power, which sits between the
  // two poses for the other, and never on the tilt-rate power (pdr eval modes leave-one-subject-
  // out scores lower with them than without).
  GeometryAndCadence,
};

struct ModeTrainingSettings {
  // Defaults (pdr train --no-select): what pdr train --shared's selection (leave-one-subject-
  // out, tyrex users and IPIN logs, one-standard-error rule) chose before the swing radius;
  // the shipped model now has stage 1 all-time-domain+cadence (deploy/models/README.md).
  SvmSettings state_svm{.c = 1, .gamma = 0.01, .probability = true, .seed = 1};
  DecisionTreeSettings pose_tree{.max_depth = 4, .min_samples_leaf = 20, .min_samples_split = 40};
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

/// Cross-validated combined-mode score of one candidate: held-out windows classified right.
struct ModeCvScore {
  std::size_t correct = 0;
  std::size_t windows = 0;  // real (not augmented) posed windows scored, over all folds
  double accuracy() const;  // correct / windows, 0..1; 0 without windows
  /// Binomial standard error of accuracy(), sqrt(p (1 - p) / windows). Overlapping windows are
  /// not independent, so this is a lower bound of the real uncertainty.
  double standard_error() const;
};

/// Combined-mode score of every candidate under grouped cross-validation: each distinct
/// group (one per window, e.g. its subject) is held out once and the model trained on the
/// rest; held-out augmented copies are not scored. Decisions are those of train_mode_model's
/// model and classify_mode_window, except that the SVM's probability fit is skipped (it does
/// not move the decision much and costs five trainings); candidates that share a stage's
/// settings share its training. One score per candidate, in order. Throws
/// std::invalid_argument for mismatched groups or non-finite features.
std::vector<ModeCvScore> cross_validate_mode_settings(std::span<const LabelledWindow> windows,
                                                      const std::vector<std::string>& groups,
                                                      std::span<const ModeTrainingSettings> candidates);

/// The grid the trainer searches: feature sets of both stages, SVM C and gamma, tree depth.
std::vector<ModeTrainingSettings> mode_settings_grid();

/// The one-standard-error rule: among the candidates whose accuracy is within one standard
/// error of the best one's, the most regularised (smallest SVM C, then smallest gamma, then
/// shallowest tree; equal ones by accuracy, then order). Differences smaller than the noise
/// of the folds say nothing about a new walker, and the simpler model carries over better.
/// Throws std::invalid_argument unless there is one score per candidate (and at least one).
std::size_t one_standard_error_choice(std::span<const ModeTrainingSettings> candidates,
                                      std::span<const ModeCvScore> scores);

struct ModeSelection {
  ModeTrainingSettings chosen;  // by one_standard_error_choice
  ModeCvScore chosen_score;
  ModeCvScore best_score;  // the most accurate candidate's (first of equals)
  std::size_t candidates = 0;
};

/// Cross-validates the whole grid (see cross_validate_mode_settings) and chooses by the
/// one-standard-error rule.
ModeSelection select_mode_settings(std::span<const LabelledWindow> windows, const std::vector<std::string>& groups);

/// The selection as JSON (rule, candidates, chosen and best accuracy with its standard error),
/// for the model's training description and `pdr eval modes`.
nlohmann::json to_json(const ModeSelection& selection);

nlohmann::json to_json(const ModeTrainingSettings& settings);

}  // namespace pdr

#pragma once
// Labelled motion-mode windows from recordings on disk: any recording with a label file
// (protocol/mode_labels.hpp), and the shared datasets with the labels their READMEs give.
//
// Shared-data labelling (documented in deploy/models/README.md):
// - tyrex-attitude: Texting -> Walking/Holding, Phoning -> Walking/Calling, Swinging ->
//   Walking/Swinging, FrontPocket and BackPocket -> Walking/Pocket, RunningHand ->
//   Running/Swinging (the phone swings with the arm: see the README), RunningPocket ->
//   Running/Pocket. AR (camera-style, phone held up while walking) is left out.
// - oxford-steps (no gyroscope): InHand -> Walking/Holding, Front/BackPocket ->
//   Walking/Pocket, Armband, NeckPouch, Purse -> Walking without pose (state only).
// - ipin2023-track3: Walking/Holding from the first to the last POSI (the opening phase of
//   waving the phone about is left out); in Trial52 the pressure slope marks the stairs.
// - Everywhere: a window whose acceleration magnitude barely varies is Still (the walker
//   stands), one in between is ambiguous and dropped; see kStill* below.
// - Augmentation (training only): each posed window is repeated with the phone turned the
//   ways that pose allows, since two walkers never hold a phone alike: Holding tilted
//   +-15..30 degrees, Calling at the other ear and tilted, Pocket upside down or screen in or
//   out, Swinging with the screen still facing across the body (any end first, screen in or
//   out). The copies have LabelledWindow::augmented.

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "core/mode_model.hpp"
#include "core/offline/mode_trainer.hpp"
#include "core/recording.hpp"
#include "protocol/mode_labels.hpp"

namespace pdr::cli {

// Physical criterion of standing still: the standard deviation of |acc| over the window
// (2.56 s). Walking with the phone in hand gives >= 1 m/s^2; a phone lying or held by a
// standing person 0.02-0.1 m/s^2 (measured on the shared data, see the README).
inline constexpr double kStillMaxAccStdMps2 = 0.25;
inline constexpr double kMovingMinAccStdMps2 = 0.4;  // between the two: ambiguous, unused

// Stairs from the barometer: pressure slope over a centred span, hPa/s. One floor (~3-4 m,
// ~0.4 hPa) in ~10-20 s of stairs is 0.02-0.04 hPa/s; walking on one floor stays < 0.005.
inline constexpr double kStairsMinSlopeHpaPerS = 0.012;
inline constexpr double kStairsSlopeSpanS = 6.0;

/// Windows of one recording, labelled by `spans` (common clock). Applies the Still criterion
/// to spans labelled Walking or Running when `detect_still`; adds rotated copies when `augment`.
std::vector<LabelledWindow> labelled_windows(const Recording& recording,
                                             const std::vector<protocol::ModeLabelSpan>& spans,
                                             const std::string& subject, bool detect_still, bool augment);

/// The device rotations (besides none) a pose allows, applied to acc and gyro for augmentation.
std::vector<Eigen::Matrix3d> pose_rotations(Pose pose);

/// Reads `recording_path` and its label file.
std::vector<LabelledWindow> labelled_windows_from_files(const std::filesystem::path& recording_path,
                                                        const std::filesystem::path& labels_path,
                                                        const std::string& subject);

struct SharedDatasets {
  bool tyrex = true;
  bool oxford = true;
  bool ipin = true;
  bool augment = true;
};

/// Windows of the shared datasets under `datasets_dir`, labelled as described above.
/// Deterministic order (datasets, then recordings by name).
std::vector<LabelledWindow> shared_dataset_windows(const std::filesystem::path& datasets_dir,
                                                   const SharedDatasets& which);

/// deploy/models/modes-default.json in the source tree.
std::filesystem::path default_mode_model_path();

/// Reads and parses a model file; throws ModeModelError or std::runtime_error naming the path.
ModeModel load_mode_model(const std::filesystem::path& path);

/// The label spans the shared-data rules give one recording (for `pdr modes --labels`-style
/// checks and tests); empty when the recording is not labelled by those rules.
std::vector<protocol::ModeLabelSpan> shared_dataset_labels(const Recording& recording, const std::string& folder_name);

}  // namespace pdr::cli

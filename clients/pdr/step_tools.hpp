#pragma once
// What `pdr steps`, `pdr eval steps` and `pdr calibrate-stride` share: the pose a recording is
// walked in, step detection on a whole recording, and step and distance references from the
// datasets' ground truth (motion capture, landmarks).

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "clients/pdr/args.hpp"
#include "core/recording.hpp"
#include "core/step_detector.hpp"
#include "core/stride_length.hpp"

namespace pdr::cli {

/// The pose the detector and the stride model use for a recording: `forced` if given, else
/// what the folder name says (tyrex motion, oxford placement), else Holding. Oxford's Purse,
/// NeckPouch and Armband are none of the paper's poses; they are body-worn with no pendulum of
/// their own (the bag hangs from the shoulder, the band sits on the upper arm), they peak once
/// per step like a phone held in front, so they are counted as Holding: one event per step.
Pose recording_pose(const Recording& recording, std::optional<Pose> forced);

/// Step events of the whole recording (conditioned, mode forced to Walking in `pose`), with
/// t_s moved back by the conditioning delay: the sensor-clock time of the peak itself.
std::vector<StepEvent> detect_recording_steps(const Recording& recording, Pose pose,
                                              const StepDetectorSettings& settings = kDefaultStepDetectorSettings);

int total_steps(const std::vector<StepEvent>& events);

/// Steps counted from the motion capture alone (tyrex-attitude has no foot switches). Gait is
/// periodic over a stride whatever the placement, so the stride period of each 6 s window is
/// the highest local maximum of the autocorrelation of the captured phone's 3-D velocity
/// between 0.9 and 1.8 s, and the window holds 2 * 6 / period steps. Windows with a capture
/// gap, slower than 0.3 m/s along the path (standing, turning on the spot) or without a clear
/// periodicity (normalised autocorrelation below 0.2) are left out, of both counts.
struct MocapStepReference {
  double steps = 0;
  double covered_s = 0;                              // total length of the windows used
  std::vector<std::pair<double, double>> windows_s;  // [start, end), sensor clock
};
MocapStepReference mocap_step_reference(const Recording& recording);

/// Steps of `events` inside the reference's windows.
int steps_in_windows(const std::vector<StepEvent>& events, const MocapStepReference& reference);

/// Walk segments of known length for the stride fit, from whatever ground truth the recording
/// has: motion capture (each event's true length is the phone's horizontal displacement over
/// its period, a stride or a step, chained in segments of about 10 s; events where the
/// capture has a gap are left out) or landmarks (the events between two consecutive
/// landmarks, with the straight-line distance between them). Empty when there is neither.
std::vector<WalkSegment> truth_segments(const Recording& recording, const std::vector<StepEvent>& events);

/// `pdr eval steps` as library calls, so that the StepDetectorDatasetTest suite checks the
/// numbers the command prints. Oxford: per trace (true steps, detected, accuracy 1 - |err| /
/// true, the count under the paper's one-peak-per-stride rule, and suspicious foot-switch
/// intervals) and per placement, with the median and worst accuracy. Tyrex: per walking
/// walk (running left out), steps detected against mocap_step_reference() under both rules. Both throw
/// std::runtime_error when the folder holds no recording.
nlohmann::json evaluate_oxford_steps(const std::filesystem::path& folder);
nlohmann::json evaluate_tyrex_steps(const std::filesystem::path& folder);

/// --pose P, checked; nullopt when not given.
std::optional<Pose> pose_option(const Args& args);
/// Population defaults, or the parameters in the JSON file given with --stride-params.
StrideModel stride_model_option(const Args& args);

/// The user a recording belongs to, from its folder or file name ("" when unknown).
std::string recording_user(const Recording& recording);

}  // namespace pdr::cli

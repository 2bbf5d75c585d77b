// Motion-mode recognition on the shared real recordings: the shipped default model, and
// leave-one-subject-out on tyrex-attitude with the shipped settings (no grid search here, to
// stay fast). Thresholds sit a few points under what was measured (docs/accuracy.md; docs/experiments/models.md)
// so that they catch regressions, not noise.
#include <gtest/gtest.h>

#include <map>

#include "clients/io/datasets.hpp"
#include "clients/io/load_recording.hpp"
#include "clients/pdr/mode_dataset.hpp"
#include "core/conditioning.hpp"
#include "core/mode_recognizer.hpp"
#include "core/offline/mode_evaluation.hpp"

using namespace pdr;

namespace {

std::optional<std::filesystem::path> datasets() {
  auto dir = io::datasets_dir();
  if (dir && !std::filesystem::is_directory(*dir / "tyrex-attitude")) return std::nullopt;
  return dir;
}

// Share of a recording's windows whose smoothed mode is `expected`.
double share_recognized(const std::filesystem::path& recording, MotionMode expected,
                        const std::shared_ptr<const ModeModel>& model, bool& used_gyro) {
  const Recording r = io::load_recording(recording);
  ModeRecognizer recognizer(model);
  int hits = 0, total = 0;
  for (const auto& f : condition_recording(r)) {
    if (auto d = recognizer.update(f)) {
      ++total;
      hits += d->smoothed == expected;
      used_gyro = d->used_gyro;
    }
  }
  return total ? double(hits) / total : 0.0;
}

}  // namespace

TEST(ModeRecognizerDatasetTest, DefaultModelLoadsAndRecognizesRealRecordings) {
  const auto dir = datasets();
  if (!dir) GTEST_SKIP() << "shared datasets absent (set PDR_DATASETS): nothing to recognise";
  const auto model = std::make_shared<const ModeModel>(cli::load_mode_model(cli::default_mode_model_path()));
  ASSERT_TRUE(model->with_gyro.has_value());
  bool gyro = false;
  // Training data, so a sanity check of the whole chain (files -> conditioning -> windows ->
  // features -> model) rather than a measure of generalisation.
  EXPECT_GT(share_recognized(*dir / "tyrex-attitude/Jakob_Nexus5_NoDist_RunningPocket",
                             {MovementState::Running, Pose::Pocket}, model, gyro),
            0.8);  // measured 0.86
  EXPECT_TRUE(gyro);
  EXPECT_GT(share_recognized(*dir / "oxford-steps/Samsung_Dario_Hard_FrontPocket_1",
                             {MovementState::Walking, Pose::Pocket}, model, gyro),
            0.75);
  EXPECT_FALSE(gyro);  // accelerometer-only recording: the model's acc-only set
}

TEST(ModeRecognizerDatasetTest, LeaveOneSubjectOutOnTyrex) {
  const auto dir = datasets();
  if (!dir) GTEST_SKIP() << "shared datasets absent (set PDR_DATASETS): no tyrex-attitude to evaluate on";
  const auto windows =
      cli::shared_dataset_windows(*dir, {.tyrex = true, .oxford = false, .ipin = false, .augment = true});
  std::vector<MotionMode> truth, predicted;
  for (const std::string subject : {"Guillaume", "Jakob"}) {
    std::vector<LabelledWindow> train, test;
    for (const auto& w : windows) (w.subject == subject ? test : train).push_back(w);
    const auto p = train_and_predict(ModeMethod::SvmTrees, train, test, {});
    predicted.insert(predicted.end(), p.begin(), p.end());
    for (const auto& w : test) {
      if (!w.augmented) truth.push_back({w.state, *w.pose});
    }
  }
  const auto c = confusion(truth, predicted);
  // Measured with the built-in settings (orientation-free+cadence, C = 1, depth 4), every
  // window classified with its gyroscope: state 0.984, combined 0.929, pose 0.936 (0.892 and
  // 0.904 with the 4-10 Hz bands in the pose set and no tilt-rate power; 0.856 and 0.862 while
  // it held the per-axis gyro shares: the running pocket tree learnt Guillaume's axis; 0.802
  // and 0.813 while one gyro-less window sent every window to the accelerometer-only set).
  EXPECT_GT(c.state.accuracy(), 0.96);
  EXPECT_GT(c.combined.accuracy(), 0.91);
  EXPECT_GT(c.pose.accuracy(), 0.92);
}

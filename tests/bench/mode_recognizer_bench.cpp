// Motion-mode recognition throughput with the shipped default model: windows classified per
// second, for the classifier alone (features given) and for the whole streaming recognizer
// (128 frames in per window: ring buffer, features with their FFTs, SVM, tree, vote).
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>
#include <numbers>

#include "clients/io/datasets.hpp"
#include "clients/io/files.hpp"
#include "core/mode_recognizer.hpp"

namespace {

std::shared_ptr<const pdr::ModeModel> default_model() {
  static const auto model = std::make_shared<const pdr::ModeModel>(
      pdr::parse_mode_model(pdr::io::read_file(pdr::io::source_dir() / "deploy" / "models" / "modes-default.json")));
  return model;
}

// Walking-like frames: gravity on y, 1.9 Hz steps, leg rotation at the stride.
pdr::ImuFrame frame(std::size_t n, bool gyro) {
  const double t = double(n) / pdr::kModeSampleRateHz, phase = 2 * std::numbers::pi * 1.9 * t;
  pdr::ImuFrame f;
  f.t_s = t;
  f.acc = {0.5 * std::sin(phase / 2), 9.81 + 2 * std::sin(phase), 0.8 * std::cos(phase)};
  f.gyro = {1.5 * std::sin(phase / 2), 0.2 * std::cos(phase), 0.1 * std::sin(phase)};
  f.has_gyro = gyro;
  return f;
}

void BM_ClassifyWindow(benchmark::State& state) {
  const bool gyro = state.range(0) != 0;
  const auto model = default_model();
  std::vector<pdr::ImuFrame> window;
  for (std::size_t n = 0; n < pdr::kModeWindowFrames; ++n) window.push_back(frame(n, gyro));
  const auto features = pdr::compute_mode_features(window);
  for (auto _ : state) benchmark::DoNotOptimize(pdr::classify_mode_window(*model, features, gyro));
  state.SetItemsProcessed(state.iterations());  // items = windows
}
BENCHMARK(BM_ClassifyWindow)->Arg(1)->Arg(0)->ArgName("gyro");

void BM_RecognizerPerWindow(benchmark::State& state) {
  const bool gyro = state.range(0) != 0;
  pdr::ModeRecognizer recognizer(default_model());
  std::size_t n = 0, windows = 0;
  for (std::size_t i = 0; i < pdr::kModeWindowFrames; ++i) recognizer.update(frame(n++, gyro));
  for (auto _ : state) {
    for (std::size_t i = 0; i < pdr::kModeWindowHopFrames; ++i) {
      if (recognizer.update(frame(n++, gyro))) ++windows;
    }
  }
  state.SetItemsProcessed(std::int64_t(windows));
}
BENCHMARK(BM_RecognizerPerWindow)->Arg(1)->Arg(0)->ArgName("gyro");

}  // namespace

// The whole streaming pipeline (conditioning, magnetometer calibration, mode recognition with
// the shipped model, steps, stride length, heading, position): raw samples per second on one
// core, and the heap one user's Pipeline holds. These two numbers bound how many phones one
// pdrd core can carry: a phone at 100 Hz with accelerometer, gyroscope and magnetometer is
// 300 samples/s.
#include <benchmark/benchmark.h>
#include <malloc.h>

#include <cmath>
#include <memory>
#include <numbers>

#include "clients/io/datasets.hpp"
#include "clients/io/files.hpp"
#include "clients/io/load_recording.hpp"
#include "core/pipeline.hpp"
#include "core/recording_replay.hpp"
#include "protocol/pipeline_snapshot_json.hpp"

namespace {

pdr::PipelineSettings shipped_settings() {
  static const auto model = std::make_shared<const pdr::ModeModel>(
      pdr::parse_mode_model(pdr::io::read_file(pdr::io::source_dir() / "deploy" / "models" / "modes-default.json")));
  pdr::PipelineSettings settings;
  settings.mode_model = model;
  return settings;
}

// A phone at 100 Hz carried by a walker: accelerometer (1.9 Hz steps on gravity), gyroscope,
// magnetometer (a field turning slowly with the walk), as pdrd receives them.
std::vector<pdr::RawSample> synthetic_phone(double seconds) {
  std::vector<pdr::RawSample> samples;
  for (int n = 0; n < static_cast<int>(seconds * 100); ++n) {
    const double t = n / 100.0, phase = 2 * std::numbers::pi * 1.9 * t, yaw = 0.05 * t;
    samples.push_back({pdr::SensorType::Accelerometer,
                       t,
                       {0.5 * std::sin(phase / 2), 9.81 + 2 * std::sin(phase), 0.8 * std::cos(phase)}});
    samples.push_back({pdr::SensorType::Gyroscope,
                       t,
                       {1.5 * std::sin(phase / 2), 0.2 * std::cos(phase), 0.05 + 0.1 * std::sin(phase)}});
    samples.push_back({pdr::SensorType::Magnetometer, t, {20 * std::cos(yaw), 20 * std::sin(yaw), -40}});
  }
  return samples;
}

void run(benchmark::State& state, const std::vector<pdr::RawSample>& samples) {
  const auto settings = shipped_settings();
  std::vector<pdr::PipelineEvent> events;
  std::int64_t positions = 0;
  for (auto _ : state) {
    pdr::Pipeline pipeline(settings);
    for (const auto& s : samples) pipeline.push(s);
    pipeline.finish();
    pipeline.poll(events);
    positions += static_cast<std::int64_t>(events.size());
    events.clear();
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(samples.size()));  // items = samples
  state.counters["events"] =
      benchmark::Counter(static_cast<double>(positions) / static_cast<double>(state.iterations()));
  state.counters["phones_per_core"] =
      benchmark::Counter(static_cast<double>(samples.size()) / 300.0, benchmark::Counter::kIsIterationInvariantRate);
}

void BM_PipelineSyntheticPhone100Hz(benchmark::State& state) { run(state, synthetic_phone(60)); }
BENCHMARK(BM_PipelineSyntheticPhone100Hz)->Unit(benchmark::kMillisecond);

// A real walk: tyrex-attitude, Nexus 5, swinging hand (acc/gyro ~200 Hz, magnetometer 50 Hz).
void BM_PipelineTyrexSwinging(benchmark::State& state) {
  const auto dir = pdr::io::datasets_dir();
  if (!dir) return state.SkipWithError("../shared/datasets not found (set PDR_DATASETS)");
  const auto recording = pdr::io::load_recording(*dir / "tyrex-attitude" / "Guillaume_Nexus5_NoDist_Swinging");
  run(state, pdr::interleave_samples(recording));
}
BENCHMARK(BM_PipelineTyrexSwinging)->Unit(benchmark::kMillisecond);

// Bytes the process has taken from malloc (small blocks and mmap'd large ones): glibc's count.
double heap_in_use_bytes() {
  const struct mallinfo2 m = mallinfo2();
  return static_cast<double>(m.uordblks + m.hblkhd);
}

// Heap held by one user's pipeline after a minute of walking (its buffers at full size).
void BM_PipelineMemoryPerUser(benchmark::State& state) {
  const auto settings = shipped_settings();
  const auto samples = synthetic_phone(60);
  std::vector<pdr::PipelineEvent> events;
  events.reserve(1024);
  double bytes = 0;
  for (auto _ : state) {
    const double before = heap_in_use_bytes();
    auto pipeline = std::make_unique<pdr::Pipeline>(settings);
    for (const auto& s : samples) pipeline->push(s);
    pipeline->poll(events);
    events.clear();
    bytes = heap_in_use_bytes() - before;
    benchmark::DoNotOptimize(pipeline.get());
  }
  state.counters["heap_KiB"] = bytes / 1024;
}
BENCHMARK(BM_PipelineMemoryPerUser)->Unit(benchmark::kMillisecond)->Iterations(3);

// The snapshot pdrd commits with every batch that gives a position (server/user_session.cpp):
// its cost per stride, against the pipeline's own work for that stride.
void BM_PipelineSnapshotJson(benchmark::State& state) {
  pdr::Pipeline pipeline(shipped_settings());
  for (const auto& s : synthetic_phone(60)) pipeline.push(s);
  std::size_t bytes = 0;
  for (auto _ : state) {
    const std::string text = pdr::protocol::to_json(pipeline.snapshot()).dump();
    bytes = text.size();
    benchmark::DoNotOptimize(text.data());
  }
  state.counters["bytes"] = static_cast<double>(bytes);
}
BENCHMARK(BM_PipelineSnapshotJson);

}  // namespace

// Reading one ingest batch: what pdrd does ten times a second per phone. A typical batch is
// 0.1 s of a 100 Hz phone: 10 accelerometer, 10 gyroscope and 10 magnetometer rows.
// BM_JsonTreeOfABatch is only nlohmann's DOM parse of the same text, for scale: the cost of
// any parser that first builds the JSON tree.
#include <benchmark/benchmark.h>

#include <nlohmann/json.hpp>

#include "protocol/wire_messages.hpp"

namespace {

std::string typical_batch() {
  pdr::protocol::IngestBatch batch{"phone-0042", "pixel-7", "2026-12-12T10-00-00Z", 17, "", {}};
  for (int n = 0; n < 10; ++n) {
    const double t = 1520.0 + n * 0.01;
    batch.samples.push_back({pdr::SensorType::Accelerometer, t, {0.1234 + n, 9.7312, 1.0521}});
    batch.samples.push_back({pdr::SensorType::Gyroscope, t + 0.001, {0.0102, -0.0213, 0.0031 * n}});
    batch.samples.push_back({pdr::SensorType::Magnetometer, t + 0.002, {20.51, -31.02, -40.2 + n}});
  }
  return pdr::protocol::serialize_batch(batch);
}

void BM_ParseBatch(benchmark::State& state) {
  const std::string text = typical_batch();
  for (auto _ : state) {
    auto parsed = pdr::protocol::parse_batch(text);
    if (!parsed) state.SkipWithError(parsed.error.detail.c_str());
    benchmark::DoNotOptimize(parsed);
  }
  state.SetItemsProcessed(state.iterations() * 30);  // samples
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(text.size()));
}
BENCHMARK(BM_ParseBatch);

void BM_JsonTreeOfABatch(benchmark::State& state) {
  const std::string text = typical_batch();
  for (auto _ : state) benchmark::DoNotOptimize(nlohmann::json::parse(text));
  state.SetItemsProcessed(state.iterations() * 30);
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(text.size()));
}
BENCHMARK(BM_JsonTreeOfABatch);

}  // namespace

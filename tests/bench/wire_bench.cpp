// Reading one ingest batch: what pdrd does ten times a second per phone. A typical batch is
// 0.1 s of a 100 Hz phone: 10 accelerometer, 10 gyroscope and 10 magnetometer rows.
// For scale, nlohmann on the same text: BM_JsonTreeOfABatch builds its DOM (the cost of any
// parser that starts from the tree), BM_JsonAcceptOfABatch only checks it (nlohmann's lexer
// alone, what the batch parser cost while it ran on nlohmann's SAX interface).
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

// Items are samples (30 per batch).
void report_batches(benchmark::State& state, const std::string& text) {
  state.SetItemsProcessed(state.iterations() * 30);
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(text.size()));
}

void BM_ParseBatch(benchmark::State& state) {
  const std::string text = typical_batch();
  for (auto _ : state) {
    auto parsed = pdr::protocol::parse_batch(text);
    if (!parsed) state.SkipWithError(parsed.error.detail.c_str());
    benchmark::DoNotOptimize(parsed);
  }
  report_batches(state, text);
}
BENCHMARK(BM_ParseBatch);

void BM_JsonTreeOfABatch(benchmark::State& state) {
  const std::string text = typical_batch();
  for (auto _ : state) benchmark::DoNotOptimize(nlohmann::json::parse(text));
  report_batches(state, text);
}
BENCHMARK(BM_JsonTreeOfABatch);

void BM_JsonAcceptOfABatch(benchmark::State& state) {
  const std::string text = typical_batch();
  for (auto _ : state) benchmark::DoNotOptimize(nlohmann::json::accept(text));
  report_batches(state, text);
}
BENCHMARK(BM_JsonAcceptOfABatch);

}  // namespace

// Map matching's cost: particle-strides per second on a real floor plan, ms-indoor-site1's F1 (a
// mall floor of over a thousand wall edges), walked with the strides the pipeline gives for one
// of that floor's recorded walks. A phone takes a stride about every half second, so one core
// holds (particle-strides per second) / (2 x particles) walkers.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <memory>

#include "clients/io/datasets.hpp"
#include "clients/io/files.hpp"
#include "clients/io/load_recording.hpp"
#include "core/map_matcher.hpp"
#include "core/recording_replay.hpp"
#include "protocol/floor_plan_geojson.hpp"

namespace {

struct Walk {
  std::shared_ptr<const pdr::FloorPlan> plan;
  std::vector<pdr::PositionEvent> strides;
};

// The first walk of F1 (by name) and its floor's plan around the walk's first waypoint; empty
// without the datasets.
const Walk& mall_walk() {
  static const Walk walk = [] {
    Walk w;
    const auto datasets = pdr::io::datasets_dir();
    if (!datasets) return w;
    const std::filesystem::path floor = *datasets / "ms-indoor-site1" / "F1";
    std::filesystem::path first;
    for (const auto& entry : std::filesystem::directory_iterator(floor)) {
      if (entry.path().extension() == ".txt" && (first.empty() || entry.path() < first)) first = entry.path();
    }
    const pdr::Recording recording = pdr::io::load_recording(first);
    w.plan = std::make_shared<const pdr::FloorPlan>(
        pdr::protocol::parse_floor_plan_geojson(
            pdr::io::read_file(floor / "geojson_map.json"),
            pdr::GeoPoint{recording.landmark_origin_lat_deg, recording.landmark_origin_lon_deg}, "geojson_map.json")
            .plan);
    pdr::Pipeline pipeline;
    for (const auto& event : pdr::run_recording(pipeline, recording)) {
      if (const auto* p = std::get_if<pdr::PositionEvent>(&event)) w.strides.push_back(*p);
    }
    return w;
  }();
  return walk;
}

void BM_MapMatcherStride(benchmark::State& state) {
  const Walk& walk = mall_walk();
  if (!walk.plan || walk.strides.empty()) {
    state.SkipWithError("no ../shared/datasets/ms-indoor-site1 (set PDR_DATASETS)");
    return;
  }
  pdr::MapMatcherSettings settings;
  settings.particles = static_cast<int>(state.range(0));
  pdr::MapMatcher matcher(walk.plan, settings);
  matcher.start_at({0, 0}, 1.0);
  std::size_t next = 0;
  for (auto _ : state) {
    if (next == walk.strides.size()) {  // the walk again, from its start
      next = 0;
      matcher.start_at({0, 0}, 1.0);
    }
    matcher.on_stride(walk.strides[next].length_m, walk.strides[next].heading_deg);
    benchmark::DoNotOptimize(matcher.estimate());
    ++next;
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));  // items = particle-strides
}
BENCHMARK(BM_MapMatcherStride)->Arg(250)->Arg(1000)->Arg(4000);

}  // namespace

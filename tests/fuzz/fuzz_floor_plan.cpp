// A floor plan as `pdr run --floor-plan` and `pdr eval track` read it
// (protocol/floor_plan_geojson.cpp), which throws FormatError for anything it refuses; then the
// map matcher on it, started without a fix and walked a few strides, whose estimate must stay
// finite whatever the plan. Any other exception escapes and is reported as a crash.
#include <cmath>
#include <memory>

#include "core/map_matcher.hpp"
#include "fuzz_support.hpp"
#include "protocol/floor_plan_geojson.hpp"
#include "protocol/recording_formats.hpp"

using namespace pdr;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::optional<protocol::FloorPlanFile> file;
  try {
    file = protocol::parse_floor_plan_geojson(fuzz::as_text(data, size), std::nullopt, "fuzz.geojson");
  } catch (const protocol::FormatError&) {
    return 0;
  }
  MapMatcherSettings settings;
  settings.particles = 20;
  settings.particles_without_fix = 50;
  MapMatcher matcher(std::make_shared<const FloorPlan>(std::move(file->plan)), settings);
  matcher.start_anywhere();
  if (!matcher.started()) matcher.start_at({0, 0}, 1.0);
  for (int k = 0; k < 20; ++k) matcher.on_stride(0.7, 37.0 * k);
  const MatchedPosition m = matcher.estimate();
  if (!m.xy.allFinite() || !std::isfinite(m.spread_m)) fuzz::fail("map matcher estimate not finite");
  return 0;
}

// A site as PUT /v1/sites/{id} takes it (protocol/site_json.cpp, plans inline), which throws
// FormatError for anything it refuses; what it takes must serve again: its stored document
// parses to the same one, and each floor's drawing serializes. Any other exception escapes and
// is reported as a crash.
#include "fuzz_support.hpp"
#include "protocol/recording_formats.hpp"
#include "protocol/site_json.hpp"

using namespace pdr;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::optional<protocol::SiteDocument> doc;
  try {
    doc = protocol::parse_site(fuzz::as_text(data, size), "fuzz.json", {});
  } catch (const protocol::FormatError&) {
    return 0;
  }
  if (protocol::parse_site(doc->json.dump(), "stored.json", {}).json != doc->json) {
    fuzz::fail("a stored site parses to another");
  }
  for (const SiteFloor& floor : doc->site.floors) (void)protocol::floor_plan_json(floor).dump();
  return 0;
}

// Mode label files for `pdr train` (protocol/mode_labels.hpp). What parses must be sorted
// spans that do not overlap, each with start before end.
#include "fuzz_support.hpp"
#include "protocol/mode_labels.hpp"

using namespace pdr;
using namespace pdr::protocol;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::vector<ModeLabelSpan> spans;
  try {
    spans = parse_mode_labels(fuzz::as_text(data, size), "fuzz.labels");
  } catch (const FormatError&) {
    return 0;
  }
  for (std::size_t i = 0; i < spans.size(); ++i) {
    fuzz::check(spans[i].start_s < spans[i].end_s, "label span does not start before it ends");
    if (i > 0) fuzz::check(spans[i - 1].end_s <= spans[i].start_s, "label spans overlap or are not sorted");
  }
  return 0;
}

// Single-file recordings (protocol/recording_formats.hpp): parse_recording detects the format
// from the first lines and reads an IPIN logfile (protocol/ipin_logfile.cpp) or a
// pdr-recording (protocol/pdr_recording.cpp), as `pdr` and `pdr replay` do with a file. The
// input is the file; what reads must survive the pdr-recording round trip.
#include "fuzz_support.hpp"

using namespace pdr;
using namespace pdr::protocol;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Source source{"fuzz.txt", false, {{"fuzz.txt", std::string(fuzz::as_text(data, size))}}};
  Recording r;
  try {
    r = parse_recording(source);
  } catch (const FormatError&) {
    return 0;
  }
  fuzz::check(!r.accelerometer.empty(), "parse_recording took a recording without accelerometer");
  fuzz::check_pdr_round_trip(r);
  return 0;
}

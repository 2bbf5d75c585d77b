// oxford-steps folders (protocol/oxford_steps.cpp) through parse_recording, as `pdr` reads a
// folder. The input is the folder: its name (the phone is read from it), then
// accelerometer.csv, stepcounter.csv and metadata.txt, separated by NUL bytes (fuzz_support.hpp:
// split_parts). The folder name also goes through the dataset name parser
// (clients/io/dataset_names.hpp). What reads must survive the pdr-recording round trip.
#include "clients/io/dataset_names.hpp"
#include "fuzz_support.hpp"

using namespace pdr;
using namespace pdr::protocol;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const char* const kFiles[] = {"accelerometer.csv", "stepcounter.csv", "metadata.txt"};
  const auto parts = fuzz::split_parts(fuzz::as_text(data, size), 1 + std::size(kFiles));
  Source folder{std::string(parts[0]), true, {}};
  for (std::size_t i = 0; i < std::size(kFiles); ++i) folder.files.push_back({kFiles[i], std::string(parts[1 + i])});
  io::parse_oxford_name(folder.name);
  Recording r;
  try {
    r = parse_recording(folder);
  } catch (const FormatError&) {
    return 0;
  }
  fuzz::check(r.format == kOxfordSteps && !r.accelerometer.empty(), "oxford-steps folder read wrongly");
  fuzz::check_pdr_round_trip(r);
  return 0;
}

// tyrex-attitude folders (protocol/tyrex_attitude.cpp) through parse_recording, as `pdr` reads
// a folder. The input is the folder: its name, then accelerometer.txt,
// gyroscope-calibrated.txt, magnetometer.txt, groundtruth.csv and record.properties, separated
// by NUL bytes (fuzz_support.hpp: split_parts). The folder name also goes through the dataset
// name parser (clients/io/dataset_names.hpp). What reads must survive the pdr-recording round
// trip.
#include "clients/io/dataset_names.hpp"
#include "fuzz_support.hpp"

using namespace pdr;
using namespace pdr::protocol;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const char* const kFiles[] = {"accelerometer.txt", "gyroscope-calibrated.txt", "magnetometer.txt",
                                       "groundtruth.csv", "record.properties"};
  const auto parts = fuzz::split_parts(fuzz::as_text(data, size), 1 + std::size(kFiles));
  Source folder{std::string(parts[0]), true, {}};
  for (std::size_t i = 0; i < std::size(kFiles); ++i) folder.files.push_back({kFiles[i], std::string(parts[1 + i])});
  io::parse_tyrex_name(folder.name);
  Recording r;
  try {
    r = parse_recording(folder);
  } catch (const FormatError&) {
    return 0;
  }
  fuzz::check(r.format == kTyrexAttitude && !r.accelerometer.empty(), "tyrex-attitude folder read wrongly");
  fuzz::check(r.magnetometer_bias.size() == r.magnetometer.size(), "magnetometer bias not one per sample");
  fuzz::check_pdr_round_trip(r);
  return 0;
}

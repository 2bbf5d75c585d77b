// `pdr demo-walk OUT.pdrrec`: writes the made-up walk of clients/pdr/demo_walk.hpp, for a demo
// of pdrd with nothing downloaded (`pdr replay OUT.pdrrec --user alice`).
#include <cmath>
#include <iostream>

#include "clients/io/files.hpp"
#include "clients/pdr/args.hpp"
#include "clients/pdr/commands.hpp"
#include "clients/pdr/demo_walk.hpp"
#include "protocol/recording_formats.hpp"

namespace pdr::cli {

int cmd_demo_walk(const Words& words) {
  const Args args(words, {{"laps", "N", "laps of the square, 1 to 100 (default 2)"},
                          {"side", "METRES", "side of the square, 2 to 200 m (default 8)"}});
  args.expect_positionals(1, 1, "pdr demo-walk OUT.pdrrec [--laps N] [--side METRES]");
  DemoWalkSettings settings;
  if (const auto laps = args.number("laps")) {
    if (*laps < 1 || *laps > 100 || *laps != std::floor(*laps)) throw UsageError("--laps: a whole number, 1 to 100");
    settings.laps = static_cast<int>(*laps);
  }
  if (const auto side = args.number("side")) {
    if (!(*side >= 2 && *side <= 200)) throw UsageError("--side: 2 to 200 metres");
    settings.side_m = *side;
  }
  const std::string out = args.positionals()[0];
  io::check_writable(out);
  const Recording walk = demo_walk(settings);
  io::write_file(out, protocol::serialize_pdr_recording(walk));
  std::cout << "wrote " << out << ": " << settings.laps << " laps of a " << settings.side_m << " m square, "
            << walk.accelerometer.size() / settings.rate_hz << " s (made up, not a recording)\n";
  return 0;
}

}  // namespace pdr::cli

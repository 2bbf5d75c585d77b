#include <iostream>

#include "clients/pdr/args.hpp"
#include "clients/pdr/commands.hpp"

namespace pdr::cli {

// Placeholder until the recording importers land.
int cmd_info(const Words& words) {
  Args args(words, {});
  args.expect_positionals(1, 1, "pdr info PATH [--json]");
  std::cerr << "pdr info: not implemented yet\n";
  return 1;
}

}  // namespace pdr::cli

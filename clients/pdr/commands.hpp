#pragma once
// The subcommands of `pdr`. Each lives in its own cmd_<name>.cpp and returns the process
// exit code; errors are thrown (UsageError, or any std::exception) and reported by main.

#include <string>
#include <vector>

namespace pdr::cli {

using Words = std::vector<std::string>;

struct Command {
  const char* name;
  const char* summary;
  int (*run)(const Words& args);
};

int cmd_info(const Words& args);
int cmd_run(const Words& args);

/// `pdr eval track`: trajectory errors on tyrex-attitude and ipin2023-track3.
int eval_track(const Words& args);

/// Every subcommand, in the order `pdr --help` lists them.
const std::vector<Command>& commands();

}  // namespace pdr::cli

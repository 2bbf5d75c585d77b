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
/// `pdr demo-walk`: a made-up walk round a square, for a demo with no dataset (cmd_demo_walk.cpp).
int cmd_demo_walk(const Words& args);
int cmd_run(const Words& args);
int cmd_magcal(const Words& args);

/// `pdr eval WHAT`: dispatches to the evaluations below.
int cmd_eval(const Words& args);
/// `pdr eval track`: trajectory errors on tyrex-attitude and ipin2023-track3.
int eval_track(const Words& args);
/// `pdr eval heading`: heading errors of every method on tyrex-attitude.
int eval_heading(const Words& args);
/// `pdr eval modes`: motion-mode confusion matrices on tyrex-attitude (cmd_eval_modes.cpp).
int eval_modes(const Words& args);
/// `pdr train`: trains the motion-mode model (cmd_train.cpp).
int cmd_train(const Words& args);
/// `pdr modes`: the motion mode of every window of a recording (cmd_modes.cpp).
int cmd_modes(const Words& args);

/// `pdr steps`: every step or stride of a recording with its length (cmd_steps.cpp).
int cmd_steps(const Words& args);
/// `pdr eval steps`: step counts on oxford-steps and tyrex-attitude (cmd_eval_steps.cpp).
int eval_steps(const Words& args);
/// `pdr eval floors`: the barometer's floor at ipin2023-track3's surveyed points (cmd_eval_floors.cpp).
int eval_floors(const Words& args);
/// `pdr calibrate-stride`: fits the step-length model to walks with ground truth.
int cmd_calibrate_stride(const Words& args);

/// `pdr replay`: streams a recording to a running pdrd as a phone would (cmd_replay.cpp).
int cmd_replay(const Words& args);
/// `pdr load`: many simulated phones at once, with latency and throughput (cmd_load.cpp).
int cmd_load(const Words& args);

/// Every subcommand, in the order `pdr --help` lists them.
const std::vector<Command>& commands();

}  // namespace pdr::cli

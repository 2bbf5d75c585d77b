#pragma once
// `pdr info` run in-process, for its unit tests (bad arguments) and its dataset tests (real
// recordings), which read what it prints.

#include <string>
#include <utility>

#include "clients/pdr/commands.hpp"
#include "tests/support/capture_stdout.hpp"

namespace pdr::test {

// Runs `pdr info ARGS` in-process and returns its exit code and standard output.
inline std::pair<int, std::string> run_info(const pdr::cli::Words& args) {
  pdr::test::CaptureStdout capture;
  const int code = pdr::cli::cmd_info(args);
  return {code, capture.text()};
}

}  // namespace pdr::test

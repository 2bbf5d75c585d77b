#pragma once
// Command-line arguments of one `pdr` subcommand: positionals, `--name VALUE` options and
// `--flag` switches, parsed by CLI11. Every subcommand declares its options with a line of
// help each, so that a mistyped one is an error before any work starts and `--help` says
// what each does. CLI11 stays inside args.cpp: the commands see only this.

#include <map>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace pdr::cli {

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Thrown for `--help` (or `-h`) among a subcommand's words: what() lists its options.
struct HelpRequested : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// One option: `--name VALUE`, `value` naming what it takes (e.g. "FILE"); or, with `value`
/// empty, a flag. `help`: what it does, and its default.
struct Option {
  std::string name;
  std::string value;
  std::string help;
};
using Options = std::vector<Option>;
/// Both commands' options (those shared by several commands, added to one's own).
Options operator+(Options a, const Options& b);

class Args {
 public:
  /// Parses argv after the subcommand name. Throws UsageError for a missing value, an
  /// undeclared option or a flag given a value; HelpRequested for --help or -h, whatever
  /// else the words hold.
  Args(const std::vector<std::string>& words, const Options& options);

  const std::vector<std::string>& positionals() const { return positionals_; }
  bool flag(const std::string& name) const { return flags_.count(name) > 0; }
  std::optional<std::string> option(const std::string& name) const;
  std::string option_or(const std::string& name, const std::string& fallback) const;
  /// Parses the option as a number, strictly; throws UsageError naming the option.
  std::optional<double> number(const std::string& name) const;
  /// Throws UsageError unless there are between min and max positionals.
  void expect_positionals(std::size_t min, std::size_t max, const std::string& usage) const;

 private:
  std::vector<std::string> positionals_;
  std::set<std::string> flags_;
  std::map<std::string, std::string> options_;
};

}  // namespace pdr::cli

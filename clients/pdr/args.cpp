#include "clients/pdr/args.hpp"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <charconv>

namespace pdr::cli {

Options operator+(Options a, const Options& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

Args::Args(const std::vector<std::string>& words, const Options& options) {
  CLI::App app;
  app.set_help_flag("-h,--help", "this list");
  app.add_option("ARGS", positionals_)->group("");  // the command's usage line names them
  std::vector<std::pair<const Option*, CLI::Option*>> declared;
  for (const auto& o : options) {
    CLI::Option* added = o.value.empty() ? app.add_flag("--" + o.name)->description(o.help)
                                         : app.add_option("--" + o.name, o.help)->type_name(o.value);
    declared.emplace_back(&o, added);
  }
  for (const auto& w : words) {
    if (w == "--help" || w == "-h") {
      // The options only: the command's own usage line says the rest.
      std::string help = app.help();
      help.erase(0, std::min(help.find("Options:"), help.size()));
      help.erase(help.find_last_not_of('\n') + 1);
      throw HelpRequested(help);
    }
    // CLI11 would take --json=yes as a flag's value; a flag has none.
    for (const auto& o : options) {
      if (o.value.empty() && w.rfind("--" + o.name + "=", 0) == 0) throw UsageError("--" + o.name + " takes no value");
    }
  }
  std::vector<std::string> reversed(words.rbegin(), words.rend());  // as CLI11 takes them
  try {
    app.parse(reversed);
  } catch (const CLI::ParseError& e) {
    throw UsageError(std::string(e.what()) + " (--help lists the options)");
  }
  for (const auto& [o, added] : declared) {
    if (added->count() == 0) continue;
    if (o->value.empty()) {
      flags_.insert(o->name);
    } else {
      options_[o->name] = added->as<std::string>();
    }
  }
}

std::optional<std::string> Args::option(const std::string& name) const {
  auto it = options_.find(name);
  if (it == options_.end()) return std::nullopt;
  return it->second;
}

std::string Args::option_or(const std::string& name, const std::string& fallback) const {
  return option(name).value_or(fallback);
}

std::optional<double> Args::number(const std::string& name) const {
  auto text = option(name);
  if (!text) return std::nullopt;
  double value = 0;
  const char* end = text->data() + text->size();
  auto [ptr, ec] = std::from_chars(text->data(), end, value);
  if (ec != std::errc() || ptr != end) {
    throw UsageError("option --" + name + " is not a number: '" + *text + "'");
  }
  return value;
}

void Args::expect_positionals(std::size_t min, std::size_t max, const std::string& usage) const {
  if (positionals_.size() < min || positionals_.size() > max) throw UsageError("usage: " + usage);
}

}  // namespace pdr::cli

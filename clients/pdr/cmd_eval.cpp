// pdr eval WHAT: accuracy evaluations against the shared datasets' ground truth, one per
// row below (each in its own file).
#include <string>

#include "clients/pdr/args.hpp"
#include "clients/pdr/commands.hpp"

namespace pdr::cli {

namespace {

struct Evaluation {
  const char* name;
  int (*run)(const Words& args);
};

constexpr Evaluation kEvaluations[] = {
    {"track", eval_track}, {"heading", eval_heading}, {"modes", eval_modes},
    {"steps", eval_steps}, {"floors", eval_floors},
};

}  // namespace

int cmd_eval(const Words& words) {
  std::string names;
  for (const auto& e : kEvaluations) names += names.empty() ? e.name : std::string("|") + e.name;
  if (words.empty()) throw UsageError("usage: pdr eval " + names + " [ARGS...] [--json]");
  if (words.front() == "--help" || words.front() == "-h") {
    throw HelpRequested("evaluations: " + names + "; pdr eval WHAT --help lists its options");
  }
  for (const auto& e : kEvaluations) {
    if (words.front() == e.name) return e.run(Words(words.begin() + 1, words.end()));
  }
  throw UsageError("unknown evaluation '" + words.front() + "' (" + names + ")");
}

}  // namespace pdr::cli

// pdr eval steps [--json]: step counting against the foot switches of oxford-steps and the
// motion-capture periodicity of tyrex-attitude (see step_tools.hpp for the references).
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>

#include "clients/io/dataset_names.hpp"
#include "clients/io/datasets.hpp"
#include "clients/io/load_recording.hpp"
#include "clients/pdr/args.hpp"
#include "clients/pdr/commands.hpp"
#include "clients/pdr/step_tools.hpp"
#include "core/error_stats.hpp"

namespace pdr::cli {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::vector<fs::path> subfolders(const fs::path& folder) {
  std::vector<fs::path> out;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(folder, ec)) {
    if (entry.is_directory()) out.push_back(entry.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

double accuracy(double detected, double truth) { return truth > 0 ? 1 - std::abs(detected - truth) / truth : NAN; }

StepDetectorSettings papers_rule() {
  StepDetectorSettings s;
  s.stride_rule = StrideRule::PeakIsStride;
  return s;
}

// Foot-switch intervals that cannot be one step: longer than 1.7 local medians (a step the
// switch missed, inside a walk: at most 2 s) or shorter than 0.25 s (a bounce).
int suspicious_truth_intervals(const std::vector<double>& t) {
  int n = 0;
  for (std::size_t i = 1; i < t.size(); ++i) {
    std::vector<double> around;
    for (std::size_t j = std::max<std::size_t>(1, i > 5 ? i - 5 : 1); j < std::min(t.size(), i + 6); ++j) {
      around.push_back(t[j] - t[j - 1]);
    }
    const double median = percentile(around, 50);
    const double d = t[i] - t[i - 1];
    n += (d > 1.7 * median && d < 2.0) || d < 0.25;
  }
  return n;
}

json summary(const std::vector<double>& accuracies) {
  const auto within = std::count_if(accuracies.begin(), accuracies.end(), [](double a) { return a >= 0.98; });
  return {{"traces", accuracies.size()},
          {"median_accuracy", percentile(accuracies, 50)},
          {"worst_accuracy", *std::min_element(accuracies.begin(), accuracies.end())},
          {"within_2_percent", within}};
}

}  // namespace

json evaluate_oxford_steps(const fs::path& folder) {
  json traces = json::array();
  std::map<std::string, json> placements;
  std::vector<double> accuracies;
  for (const fs::path& dir : subfolders(folder)) {
    const auto name = io::parse_oxford_name(dir.filename().string());
    if (!name) continue;
    const Recording r = io::load_recording(dir);
    const Pose pose = recording_pose(r, std::nullopt);
    const int truth = static_cast<int>(r.true_step_times_s.size());
    const int detected = total_steps(detect_recording_steps(r, pose));
    const int paper = total_steps(detect_recording_steps(r, Pose::Pocket, papers_rule()));
    const double acc = accuracy(detected, truth);
    accuracies.push_back(acc);
    traces.push_back({{"trace", r.name},
                      {"user", name->user},
                      {"placement", name->placement},
                      {"pose", std::string(to_string(pose))},
                      {"true_steps", truth},
                      {"detected", detected},
                      {"accuracy", acc},
                      {"peak_is_stride_count", paper},
                      {"suspicious_truth_intervals", suspicious_truth_intervals(r.true_step_times_s)}});
    // Oxford spells Armband two ways.
    std::string placement = name->placement;
    std::transform(placement.begin(), placement.end(), placement.begin(),
                   [](unsigned char c) { return std::tolower(c); });
    json& p = placements[placement];
    if (p.is_null())
      p = {{"placement", name->placement},
           {"pose", std::string(to_string(pose))},
           {"traces", 0},
           {"true_steps", 0},
           {"detected", 0},
           {"peak_is_stride_count", 0},
           {"worst_accuracy", 1.0}};
    p["traces"] = p["traces"].get<int>() + 1;
    p["true_steps"] = p["true_steps"].get<int>() + truth;
    p["detected"] = p["detected"].get<int>() + detected;
    p["peak_is_stride_count"] = p["peak_is_stride_count"].get<int>() + paper;
    p["worst_accuracy"] = std::min(p["worst_accuracy"].get<double>(), acc);
  }
  if (traces.empty()) throw std::runtime_error(folder.string() + ": no oxford-steps trace");
  json by_placement = json::array();
  for (auto& [key, p] : placements) {
    p["accuracy"] = accuracy(p["detected"].get<int>(), p["true_steps"].get<int>());
    p["peak_is_stride_accuracy"] = accuracy(p["peak_is_stride_count"].get<int>(), p["true_steps"].get<int>());
    by_placement.push_back(p);
  }
  return {{"traces", traces}, {"placements", by_placement}, {"summary", summary(accuracies)}};
}

json evaluate_tyrex_steps(const fs::path& folder) {
  json recordings = json::array();
  for (const fs::path& dir : subfolders(folder)) {
    // Walks only: the reference's stride-period range (0.9-1.8 s) is not a runner's.
    const auto name = io::parse_tyrex_name(dir.filename().string());
    if (!name || !name->mode || name->mode->state != MovementState::Walking) continue;
    const Recording r = io::load_recording(dir);
    const Pose pose = name->mode->pose;
    const MocapStepReference ref = mocap_step_reference(r);
    if (ref.windows_s.empty()) continue;
    const int detected = steps_in_windows(detect_recording_steps(r, pose), ref);
    const int paper = steps_in_windows(detect_recording_steps(r, pose, papers_rule()), ref);
    recordings.push_back({{"recording", r.name},
                          {"user", name->user},
                          {"motion", name->motion},
                          {"pose", std::string(to_string(pose))},
                          {"state", std::string(to_string(name->mode->state))},
                          {"reference_steps", ref.steps},
                          {"covered_s", ref.covered_s},
                          {"detected", detected},
                          {"ratio", detected / ref.steps},
                          {"peak_is_stride_ratio", paper / ref.steps}});
  }
  if (recordings.empty()) throw std::runtime_error(folder.string() + ": no tyrex-attitude walk with motion capture");
  return {{"recordings", recordings}};
}

int eval_steps(const Words& words) {
  const Args args(words, {{"json", "", "print JSON instead of text"}});
  args.expect_positionals(0, 0, "pdr eval steps [--json]");
  const auto datasets = io::datasets_dir();
  if (!datasets) throw std::runtime_error("no datasets folder (set PDR_DATASETS)");
  const json oxford = evaluate_oxford_steps(*datasets / "oxford-steps");
  const json tyrex = evaluate_tyrex_steps(*datasets / "tyrex-attitude");
  if (args.flag("json")) {
    std::cout << json{{"oxford_steps", oxford}, {"tyrex_attitude", tyrex}}.dump(1) << "\n";
    return 0;
  }
  std::printf("oxford-steps: foot-switch steps; accuracy = 1 - |detected - true| / true\n");
  std::printf("%-36s %-9s %5s %5s %7s %9s %7s\n", "trace", "pose", "true", "det", "acc", "1pk=strd", "sus.gt");
  for (const auto& t : oxford["traces"]) {
    std::printf("%-36s %-9s %5d %5d %7.4f %9d %7d\n", t["trace"].get<std::string>().c_str(),
                t["pose"].get<std::string>().c_str(), t["true_steps"].get<int>(), t["detected"].get<int>(),
                t["accuracy"].get<double>(), t["peak_is_stride_count"].get<int>(),
                t["suspicious_truth_intervals"].get<int>());
  }
  std::printf("\n%-12s %-9s %6s %6s %6s %7s %7s %9s\n", "placement", "pose", "traces", "true", "det", "acc", "worst",
              "1pk=strd");
  for (const auto& p : oxford["placements"]) {
    std::printf("%-12s %-9s %6d %6d %6d %7.4f %7.4f %9.4f\n", p["placement"].get<std::string>().c_str(),
                p["pose"].get<std::string>().c_str(), p["traces"].get<int>(), p["true_steps"].get<int>(),
                p["detected"].get<int>(), p["accuracy"].get<double>(), p["worst_accuracy"].get<double>(),
                p["peak_is_stride_accuracy"].get<double>());
  }
  const json& s = oxford["summary"];
  std::printf("median accuracy %.4f, worst %.4f, %d of %d traces within 2%%\n", s["median_accuracy"].get<double>(),
              s["worst_accuracy"].get<double>(), s["within_2_percent"].get<int>(), s["traces"].get<int>());
  std::printf(
      "(1pk=strd: the paper's rule, one peak = a stride of two steps; sus.gt: foot-switch intervals\n"
      " that cannot be one step, i.e. missed or bounced steps in the truth itself)\n");

  std::printf("\ntyrex-attitude: steps in the windows where the motion capture shows a clear stride period\n");
  std::printf("%-36s %-9s %8s %6s %6s %6s %9s\n", "recording", "pose", "ref", "cov_s", "det", "ratio", "1pk=strd");
  for (const auto& r : tyrex["recordings"]) {
    std::printf("%-36s %-9s %8.1f %6.0f %6d %6.3f %9.3f\n", r["recording"].get<std::string>().c_str(),
                r["pose"].get<std::string>().c_str(), r["reference_steps"].get<double>(), r["covered_s"].get<double>(),
                r["detected"].get<int>(), r["ratio"].get<double>(), r["peak_is_stride_ratio"].get<double>());
  }
  return 0;
}

}  // namespace pdr::cli

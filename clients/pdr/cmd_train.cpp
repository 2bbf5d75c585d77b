// pdr train: trains the motion-mode model from labelled recordings and writes one model file.
#include <cstdio>
#include <iostream>
#include <map>
#include <set>

#include "clients/io/datasets.hpp"
#include "clients/io/files.hpp"
#include "clients/pdr/args.hpp"
#include "clients/pdr/commands.hpp"
#include "clients/pdr/mode_dataset.hpp"
#include "core/offline/mode_trainer.hpp"

namespace pdr::cli {

namespace {

namespace fs = std::filesystem;

constexpr const char* kUsage =
    "pdr train --out MODEL [--shared] [--datasets DIR] [--no-select] [RECORDING=LABELS ...] [--json]\n"
    "  --shared      add the shared datasets (tyrex-attitude, oxford-steps, ipin2023-track3) with\n"
    "                their built-in labels (see deploy/models/README.md)\n"
    "  RECORDING=LABELS  any recording pdr reads, with a label file of time spans, one per line:\n"
    "                  start_s,end_s,state[,pose]     (# comments, blank lines ignored)\n"
    "                times in seconds on the recording's common clock (as `pdr modes` prints),\n"
    "                state Still|Walking|Running|Upstairs|Downstairs, pose Holding|Calling|\n"
    "                Swinging|Pocket or '-'/missing (trains the state only). Only windows\n"
    "                wholly inside one span are used. The subject is the recording's name.\n"
    "  --no-select   skip the leave-one-subject-out selection of features and hyper-parameters\n"
    "                (one-standard-error rule) and use the built-in defaults, which are what it\n"
    "                chose on the shared data";

struct Selected {
  ModeTrainingSettings settings;
  nlohmann::json description;
};

// Leave-one-subject-out over the subjects that have gyro windows with a pose.
Selected select(const std::vector<LabelledWindow>& windows, bool enabled) {
  if (!enabled) return {ModeTrainingSettings{}, {{"method", "none (built-in defaults)"}}};
  std::vector<LabelledWindow> candidates;
  std::vector<std::string> groups;
  std::set<std::string> subjects;
  for (const auto& w : windows) {
    if (!w.has_gyro || !w.pose) continue;
    candidates.push_back(w);
    groups.push_back(w.subject);
    subjects.insert(w.subject);
  }
  if (subjects.size() < 2)
    return {ModeTrainingSettings{}, {{"method", "none: fewer than two subjects with gyro and pose"}}};
  const auto selection = select_mode_settings(candidates, groups);
  nlohmann::json description = to_json(selection);
  description["method"] = "leave-one-subject-out, combined-mode accuracy";
  description["subjects"] = subjects;
  return {selection.chosen, description};
}

}  // namespace

int cmd_train(const Words& words) {
  Args args(words, {{"out", "MODEL", "write the model there (JSON)"},
                    {"datasets", "DIR", "the datasets folder for --shared (default: ../shared/datasets)"},
                    {"shared", "", "add the shared datasets with their built-in labels"},
                    {"no-select", "", "skip the feature and hyper-parameter selection: the built-in defaults"},
                    {"json", "", "print JSON instead of text"}});
  const auto out = args.option("out");
  if (!out) throw UsageError(std::string("missing --out\nusage: ") + kUsage);
  io::check_writable(*out);
  std::vector<LabelledWindow> windows;
  nlohmann::json inputs = nlohmann::json::array();
  if (args.flag("shared")) {
    const auto datasets =
        args.option("datasets") ? std::optional<fs::path>(*args.option("datasets")) : io::datasets_dir();
    if (!datasets) throw std::runtime_error("--shared: no datasets folder (set --datasets or PDR_DATASETS)");
    windows = shared_dataset_windows(*datasets, {});
    inputs.push_back("shared datasets: tyrex-attitude, oxford-steps, ipin2023-track3");
  }
  for (const auto& p : args.positionals()) {
    const auto eq = p.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == p.size())
      throw UsageError("input '" + p + "' is not RECORDING=LABELS\nusage: " + kUsage);
    const fs::path recording = p.substr(0, eq), labels = p.substr(eq + 1);
    auto more = labelled_windows_from_files(recording, labels, recording.filename().string());
    windows.insert(windows.end(), more.begin(), more.end());
    inputs.push_back(recording.filename().string() + " labelled by " + labels.filename().string());
  }
  if (windows.empty())
    throw UsageError(std::string("no labelled windows: give --shared or RECORDING=LABELS\nusage: ") + kUsage);

  const Selected selected = select(windows, !args.flag("no-select"));
  ModeModel model = train_mode_model(windows, selected.settings);
  std::map<std::string, std::map<std::string, int>> counts;  // source dataset -> mode -> windows
  for (const auto& w : windows) {
    if (w.augmented) continue;
    const std::string dataset = w.source.substr(0, w.source.find('/'));
    counts[dataset][std::string(to_string(w.state)) + "/" + (w.pose ? std::string(to_string(*w.pose)) : "-")]++;
  }
  std::size_t augmented = 0;
  for (const auto& w : windows) augmented += w.augmented;
  const nlohmann::json training{
      {"inputs", inputs},
      {"windows", counts},
      {"augmented_copies", augmented},
      {"selection", selected.description},
      {"settings", to_json(selected.settings)},
      {"still_criterion", "std of |acc| over the window < 0.25 m/s^2 (0.25-0.4 dropped as ambiguous)"}};
  model.training_json = training.dump();
  const std::string text = serialize_mode_model(model);
  io::write_file(*out, text);

  if (args.flag("json")) {
    std::cout << nlohmann::json{{"out", *out}, {"bytes", text.size()}, {"training", training}}.dump(2) << "\n";
    return 0;
  }
  std::printf("wrote %s (%zu bytes)\n", out->c_str(), text.size());
  std::printf("selection: %s\n", selected.description.dump().c_str());
  std::printf("settings: %s\n", to_json(selected.settings).dump().c_str());
  for (const auto& [dataset, modes] : counts) {
    std::printf("%s:", dataset.c_str());
    for (const auto& [mode, n] : modes) std::printf(" %s=%d", mode.c_str(), n);
    std::printf("\n");
  }
  std::printf("combinations seen:");
  for (const auto& m : model.combinations_seen)
    std::printf(" %s/%s", to_string(m.state).data(), to_string(m.pose).data());
  std::printf("\n");
  return 0;
}

}  // namespace pdr::cli

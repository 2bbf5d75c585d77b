// pdr eval modes: motion-mode recognition accuracy on tyrex-attitude, like the paper's Tables
// 3-5 (combined, state and pose confusion matrices with per-class accuracy), for a 60/40
// random split and leave-one-subject-out, for the proposed SVM + trees and each baseline.
// SVM + trees chooses its features and hyper-parameters inside each fold's training part
// (the trainer's grid and one-standard-error rule), so no score has seen its test windows.
// Each result also scores every recording's walking and running windows, with the wrong mode
// they are most often given (printed for SVM + trees, leave-one-subject-out). SVM + trees,
// leave-one-subject-out, is also scored after the recogniser's majority vote (core/mode_vote),
// which is the mode pdrd goes by; the raw windows are the paper's measure.
#include <cstdio>
#include <iostream>
#include <map>
#include <random>
#include <set>

#include "clients/io/dataset_names.hpp"
#include "clients/io/datasets.hpp"
#include "clients/pdr/args.hpp"
#include "clients/pdr/commands.hpp"
#include "clients/pdr/mode_dataset.hpp"
#include "clients/pdr/progress.hpp"
#include "core/mode_recognizer.hpp"
#include "core/offline/mode_evaluation.hpp"

namespace pdr::cli {

namespace {

namespace fs = std::filesystem;

struct Result {
  std::string split;
  ModeMethod method;
  ModeConfusion confusion;
  std::vector<RecordingScore> by_recording;  // windows whose true state is Walking or Running
};

nlohmann::json matrix_json(const ConfusionMatrix& m) {
  std::vector<double> per_class;
  for (std::size_t i = 0; i < m.labels.size(); ++i) per_class.push_back(m.class_accuracy(i));
  return {{"labels", m.labels}, {"counts", m.counts}, {"accuracy", m.accuracy()}, {"class_accuracy", per_class}};
}

void print_matrix(const char* title, const ConfusionMatrix& m) {
  std::printf("  %s (rows truth, columns prediction), accuracy %.1f%%\n", title, 100 * m.accuracy());
  std::printf("    %-20s", "");
  for (std::size_t c = 0; c < m.labels.size(); ++c) std::printf(" %5zu", c);
  std::printf("   class acc\n");
  for (std::size_t r = 0; r < m.labels.size(); ++r) {
    int n = 0;
    for (int v : m.counts[r]) n += v;
    if (n == 0) continue;  // a class only ever predicted
    std::printf("    %2zu %-17s", r, m.labels[r].c_str());
    for (int v : m.counts[r]) std::printf(" %5d", v);
    std::printf("   %5.1f%%\n", 100 * m.class_accuracy(r));
  }
}

// Combined accuracy over all the walking and running windows of the recordings.
double moving_accuracy(const std::vector<RecordingScore>& scores) {
  int n = 0, correct = 0;
  for (const auto& score : scores) {
    n += score.windows;
    correct += score.correct;
  }
  return n ? double(correct) / n : 0.0;
}

// One train/test division of the windows, with the settings SVM + trees uses on it.
struct Fold {
  std::vector<bool> in_test;  // per window
  ModeTrainingSettings proposed;
  nlohmann::json selection;  // how `proposed` was chosen
};

// Groups for choosing settings inside a training part, never looking at its test windows:
// its subjects when it has two or more, otherwise (tyrex has two walkers, so each
// leave-one-subject-out fold trains on one) the subject's recording sessions, Dist and
// NoDist, which are different walks; a recording of no tyrex session is its own group.
std::vector<std::string> inner_groups(const std::vector<LabelledWindow>& train) {
  std::set<std::string> subjects;
  for (const auto& w : train) subjects.insert(w.subject);
  std::vector<std::string> groups;
  for (const auto& w : train) {
    if (subjects.size() >= 2) {
      groups.push_back(w.subject);
      continue;
    }
    const auto name = io::parse_tyrex_name(w.source.substr(w.source.find('/') + 1));
    groups.push_back(name ? w.subject + (name->disturbed ? "/Dist" : "/NoDist") : w.source);
  }
  return groups;
}

void select_for(Fold& fold, const std::vector<LabelledWindow>& windows) {
  std::vector<LabelledWindow> train;
  for (std::size_t i = 0; i < windows.size(); ++i) {
    if (!fold.in_test[i]) train.push_back(windows[i]);
  }
  const auto groups = inner_groups(train);
  const ModeSelection s = select_mode_settings(train, groups);
  fold.proposed = s.chosen;
  fold.selection.update(to_json(s));
  fold.selection["groups"] = std::set<std::string>(groups.begin(), groups.end());
  fold.selection["settings"] = to_json(s.chosen);
}

// Pooled truth, predictions, their pose probabilities, recordings and window times of `method` over `folds`.
void run_folds(ModeMethod method, const std::vector<LabelledWindow>& windows, const std::vector<Fold>& folds,
               ModeMethodSettings settings, std::vector<MotionMode>& truth, std::vector<MotionMode>& predicted,
               std::vector<double>& pose_probabilities, std::vector<std::string>& recordings,
               std::vector<double>& t_s) {
  for (const Fold& fold : folds) {
    std::vector<LabelledWindow> train, test;
    for (std::size_t i = 0; i < windows.size(); ++i) (fold.in_test[i] ? test : train).push_back(windows[i]);
    settings.proposed = fold.proposed;
    const auto p = train_and_predict(method, train, test, settings, &pose_probabilities);
    predicted.insert(predicted.end(), p.begin(), p.end());
    for (const auto& w : test) {
      if (!w.pose || w.augmented) continue;
      truth.push_back({w.state, *w.pose});
      recordings.push_back(w.source);
      t_s.push_back(w.t_s);
    }
  }
}

}  // namespace

int eval_modes(const Words& words) {
  Args args(words, {{"datasets", "DIR", "the datasets folder (default: ../shared/datasets or $PDR_DATASETS)"},
                    {"no-select", "", "skip the feature and hyper-parameter selection: the built-in defaults"},
                    {"json", "", "print JSON instead of text"}});
  args.expect_positionals(0, 0, "pdr eval modes [--datasets DIR] [--no-select] [--json]");
  const auto datasets =
      args.option("datasets") ? std::optional<fs::path>(*args.option("datasets")) : io::datasets_dir();
  if (!datasets) throw std::runtime_error("no datasets folder (set --datasets or PDR_DATASETS)");
  const auto windows =
      shared_dataset_windows(*datasets, {.tyrex = true, .oxford = false, .ipin = false, .augment = true});
  if (windows.empty()) throw std::runtime_error("no tyrex-attitude windows under " + datasets->string());
  std::set<std::string> subjects;
  for (const auto& w : windows) subjects.insert(w.subject);

  // 60/40: each real window with its rotated copies, drawn from a fixed generator.
  std::map<std::string, std::vector<Fold>> splits;
  Fold random;
  random.in_test.resize(windows.size());
  std::mt19937 rng(1);
  bool test_side = false;
  for (std::size_t i = 0; i < windows.size(); ++i) {
    if (!windows[i].augmented) test_side = double(rng()) / double(std::mt19937::max()) >= 0.6;
    random.in_test[i] = test_side;
  }
  splits["random-60/40"].push_back(random);
  for (const auto& subject : subjects) {
    Fold fold;
    for (const auto& w : windows) fold.in_test.push_back(w.subject == subject);
    fold.selection = {{"held_out", subject}};
    splits["leave-one-subject-out"].push_back(fold);
  }
  // Without --no-select, every fold chooses its own settings from its training part alone.
  nlohmann::json selection = nlohmann::json::object();
  for (auto& [split, folds] : splits) {
    for (Fold& fold : folds) {
      if (args.flag("no-select")) {
        fold.selection["method"] = "none (built-in defaults)";
        fold.selection["settings"] = to_json(fold.proposed);
      } else {
        select_for(fold, windows);
      }
      selection[split].push_back(fold.selection);
    }
  }

  std::vector<Result> results;
  const int vote_windows = kDefaultModeRecognizerSettings.vote_windows;
  constexpr double hop_s = kModeWindowHopFrames / kModeSampleRateHz;
  Progress progress("pdr eval modes: methods x splits", std::size(kAllModeMethods) * 2);
  for (ModeMethod method : kAllModeMethods) {
    for (const std::string split : {"random-60/40", "leave-one-subject-out"}) {
      progress.update(results.size());
      std::vector<MotionMode> truth, predicted;
      std::vector<std::string> recordings;
      std::vector<double> pose_probabilities, t_s;
      run_folds(method, windows, splits[split], {}, truth, predicted, pose_probabilities, recordings, t_s);
      results.push_back({split, method, confusion(truth, predicted),
                         walking_running_scores_by_recording(truth, predicted, recordings)});
      // What pdrd goes by: the recogniser's majority vote over each held-out recording.
      if (method != ModeMethod::SvmTrees || split != "leave-one-subject-out") continue;
      const ModeSmoothing smoothing{.vote_windows = vote_windows,
                                    .min_pose_prob = kDefaultModeRecognizerSettings.min_pose_prob,
                                    .max_gap_s = 1.5 * hop_s};
      const auto smoothed = smoothed_by_recording(predicted, pose_probabilities, recordings, t_s, smoothing);
      results.push_back({split + ", vote of " + std::to_string(vote_windows), method, confusion(truth, smoothed),
                         walking_running_scores_by_recording(truth, smoothed, recordings)});
    }
  }

  if (args.flag("json")) {
    nlohmann::json rows = nlohmann::json::array();
    for (const auto& r : results) {
      nlohmann::json by_recording = nlohmann::json::array();
      for (const auto& score : r.by_recording) {
        by_recording.push_back(
            {{"recording", score.recording},
             {"windows", score.windows},
             {"correct", score.correct},
             {"most_confused_with", score.most_confused_with ? to_string(*score.most_confused_with) : ""},
             {"most_confused_windows", score.most_confused_windows}});
      }
      rows.push_back({{"split", r.split},
                      {"method", to_string(r.method)},
                      {"combined", matrix_json(r.confusion.combined)},
                      {"state", matrix_json(r.confusion.state)},
                      {"pose", matrix_json(r.confusion.pose)},
                      {"walking_running_combined_accuracy", moving_accuracy(r.by_recording)},
                      {"walking_running_by_recording", by_recording}});
    }
    std::cout << nlohmann::json{{"dataset", "tyrex-attitude"},
                                {"subjects", subjects},
                                {"selection", selection},
                                {"results", rows}}
                     .dump(2)
              << "\n";
    return 0;
  }
  std::printf("tyrex-attitude, %zu subjects; SVM + trees settings chosen per fold:\n", subjects.size());
  for (const auto& [split, folds] : selection.items()) {
    for (const auto& fold : folds) std::printf("  %s: %s\n", split.c_str(), fold.dump().c_str());
  }
  for (const auto& r : results) {
    std::printf("\n== %s, %s: combined %.1f%% (walking/running combinations %.1f%%), state %.1f%%, pose %.1f%%\n",
                r.split.c_str(), to_string(r.method).data(), 100 * r.confusion.combined.accuracy(),
                100 * moving_accuracy(r.by_recording), 100 * r.confusion.state.accuracy(),
                100 * r.confusion.pose.accuracy());
    print_matrix("combined mode", r.confusion.combined);
    print_matrix("movement state", r.confusion.state);
    print_matrix("pose", r.confusion.pose);
  }
  for (const auto& r : results) {
    if (r.split != "leave-one-subject-out" || r.method != ModeMethod::SvmTrees) continue;
    std::printf("\n%s, %s, walking/running windows per recording\n", r.split.c_str(), to_string(r.method).data());
    std::printf("  %-54s %7s %7s   most often read as\n", "recording", "windows", "right");
    for (const auto& score : r.by_recording) {
      std::printf("  %-54s %7d %6.1f%%", score.recording.c_str(), score.windows, 100.0 * score.correct / score.windows);
      if (score.most_confused_with) {
        std::printf("   %s (%d)", to_string(*score.most_confused_with).c_str(), score.most_confused_windows);
      }
      std::printf("\n");
    }
  }
  std::printf("\nsummary (combined / walking+running combinations / state / pose, %%)\n");
  for (const auto& r : results) {
    std::printf("  %-33s %-10s %5.1f %5.1f %5.1f %5.1f\n", r.split.c_str(), to_string(r.method).data(),
                100 * r.confusion.combined.accuracy(), 100 * moving_accuracy(r.by_recording),
                100 * r.confusion.state.accuracy(), 100 * r.confusion.pose.accuracy());
  }
  return 0;
}

}  // namespace pdr::cli

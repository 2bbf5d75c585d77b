#include "core/offline/mode_trainer.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <stdexcept>
#include <tuple>

namespace pdr {

namespace {

bool usable(const ModeFeatureInfo& f, bool uses_gyro) { return uses_gyro || !f.needs_gyro; }

bool is_variance(std::string_view name) { return name.ends_with("_log_var"); }
// The pose geometry block, the last kModeGeometryFeatureCount features.
bool is_pose_geometry(std::string_view name) {
  const auto table = mode_feature_table();
  for (std::size_t i = kModeFeatureCount - kModeGeometryFeatureCount; i < table.size(); ++i) {
    if (table[i].name == name) return true;
  }
  return false;
}
// Which device axis a limb turns the phone about is how it sits in the hand or pocket, not the
// pose: on tyrex-attitude one walker's running pocket phone turns about its y axis, the
// other's about x, and the augmentation's half turns cannot make a share of one axis carry over.
bool is_gyro_axis_share(std::string_view name) {
  return name == "gyro_x_share" || name == "gyro_y_share" || name == "gyro_z_share";
}
bool is_magnitude(std::string_view name) { return name.starts_with("acc_norm") || name.starts_with("gyro_total"); }
bool is_orientation_free(std::string_view name) {
  if (is_pose_geometry(name)) return false;  // made for the pose stage, not in the older sets
  for (std::string_view part : {"acc_norm", "gyro_norm", "gyro_total", "gravity_"}) {
    if (name.starts_with(part)) return true;
  }
  return false;
}

// Evenly spaced subset of at most `cap` of the windows of each mode (state, pose or none).
std::vector<const LabelledWindow*> balanced(const std::vector<const LabelledWindow*>& windows, std::size_t cap) {
  std::map<std::pair<int, int>, std::vector<const LabelledWindow*>> by_mode;
  for (const auto* w : windows) by_mode[{int(w->state), w->pose ? int(*w->pose) : -1}].push_back(w);
  std::vector<const LabelledWindow*> out;
  for (const auto& [mode, list] : by_mode) {
    const std::size_t take = std::min(cap, list.size());
    for (std::size_t i = 0; i < take; ++i) out.push_back(list[i * list.size() / take]);
  }
  return out;
}

SampleMatrix matrix(const std::vector<const LabelledWindow*>& windows, const std::vector<std::size_t>& features) {
  SampleMatrix x(Eigen::Index(windows.size()), Eigen::Index(features.size()));
  for (std::size_t r = 0; r < windows.size(); ++r) {
    for (std::size_t c = 0; c < features.size(); ++c)
      x(Eigen::Index(r), Eigen::Index(c)) = windows[r]->features[features[c]];
  }
  return x;
}

SvmClassifier train_state_svm(const std::vector<const LabelledWindow*>& windows,
                              const std::vector<std::size_t>& features, const SvmSettings& settings) {
  LabelVector states;
  for (const auto* w : windows) states.push_back(int(w->state));
  return SvmClassifier::train(matrix(windows, features), states, settings);
}

std::map<MovementState, DecisionTree> train_pose_trees(const std::vector<const LabelledWindow*>& windows,
                                                       const std::vector<std::size_t>& features,
                                                       const DecisionTreeSettings& settings) {
  std::map<MovementState, std::vector<const LabelledWindow*>> by_state;
  for (const auto* w : windows) {
    if (w->pose) by_state[w->state].push_back(w);
  }
  std::map<MovementState, DecisionTree> trees;
  for (const auto& [state, list] : by_state) {
    LabelVector poses;
    for (const auto* w : list) poses.push_back(int(*w->pose));
    trees.emplace(state, DecisionTree::train(matrix(list, features), poses, settings));
  }
  return trees;
}

ModeClassifierSet train_set(const std::vector<const LabelledWindow*>& all, bool uses_gyro,
                            const ModeTrainingSettings& s) {
  const auto windows = balanced(all, s.max_windows_per_mode);
  ModeClassifierSet set;
  set.uses_gyro = uses_gyro;
  set.state_features = state_feature_indices(s.state_features, uses_gyro);
  set.pose_features = pose_feature_indices(s.pose_features, uses_gyro);
  set.state_svm = train_state_svm(windows, set.state_features, s.state_svm);
  set.pose_trees = train_pose_trees(windows, set.pose_features, s.pose_tree);
  return set;
}

// What each stage's training depends on: candidates that share it share the trained stage.
std::string state_stage_key(const ModeTrainingSettings& s) {
  return nlohmann::json{s.state_features, s.state_svm.c, s.state_svm.gamma, s.state_svm.seed, s.max_windows_per_mode}
      .dump();
}
std::string pose_stage_key(const ModeTrainingSettings& s) {
  return nlohmann::json{s.pose_features, s.pose_tree.max_depth, s.pose_tree.min_samples_leaf,
                        s.pose_tree.min_samples_split, s.max_windows_per_mode}
      .dump();
}

// Number of correct combined modes of every candidate on the held-out windows `test`, trained
// on `train`: classify_mode_window's decision rule, classify_state then classify_pose (gyro
// set for windows with a gyroscope when the training has any), with each distinct stage
// trained once and shared by the candidates.
std::vector<std::size_t> fold_correct(const std::vector<const LabelledWindow*>& train,
                                      const std::vector<const LabelledWindow*>& test,
                                      std::span<const ModeTrainingSettings> candidates) {
  std::vector<const LabelledWindow*> gyro_train;
  for (const auto* w : train) {
    if (w->has_gyro) gyro_train.push_back(w);
  }
  std::vector<bool> test_uses_gyro;
  for (const auto* w : test) test_uses_gyro.push_back(w->has_gyro && !gyro_train.empty());
  std::vector<std::size_t> correct(candidates.size(), 0);
  for (const bool uses_gyro : {false, true}) {
    if (std::find(test_uses_gyro.begin(), test_uses_gyro.end(), uses_gyro) == test_uses_gyro.end()) continue;
    std::map<std::size_t, std::vector<const LabelledWindow*>> balanced_by_cap;
    std::map<std::string, std::vector<MovementState>> states_by_key;  // per test window
    std::map<std::string, std::map<MovementState, DecisionTree>> trees_by_key;
    for (std::size_t c = 0; c < candidates.size(); ++c) {
      const ModeTrainingSettings& s = candidates[c];
      auto cap = balanced_by_cap.find(s.max_windows_per_mode);
      if (cap == balanced_by_cap.end()) {
        cap = balanced_by_cap
                  .emplace(s.max_windows_per_mode, balanced(uses_gyro ? gyro_train : train, s.max_windows_per_mode))
                  .first;
      }
      const auto& windows = cap->second;
      auto states = states_by_key.find(state_stage_key(s));
      if (states == states_by_key.end()) {
        const auto features = state_feature_indices(s.state_features, uses_gyro);
        const SvmClassifier svm = train_state_svm(windows, features, s.state_svm);
        std::vector<MovementState> predicted;
        for (const auto* w : test) predicted.push_back(MovementState(classify_state(svm, features, w->features).label));
        states = states_by_key.emplace(state_stage_key(s), std::move(predicted)).first;
      }
      const auto features = pose_feature_indices(s.pose_features, uses_gyro);
      auto trees = trees_by_key.find(pose_stage_key(s));
      if (trees == trees_by_key.end())
        trees = trees_by_key.emplace(pose_stage_key(s), train_pose_trees(windows, features, s.pose_tree)).first;
      for (std::size_t i = 0; i < test.size(); ++i) {
        if (test_uses_gyro[i] != uses_gyro) continue;
        const MovementState state = states->second[i];
        const Pose pose = classify_pose(trees->second, state, features, test[i]->features).pose;
        correct[c] += MotionMode{state, pose} == MotionMode{test[i]->state, *test[i]->pose};
      }
    }
  }
  return correct;
}

// First of the highest accuracy.
std::size_t most_accurate(std::span<const ModeCvScore> scores) {
  std::size_t best = 0;
  for (std::size_t c = 1; c < scores.size(); ++c) {
    if (scores[c].accuracy() > scores[best].accuracy()) best = c;
  }
  return best;
}

}  // namespace

std::vector<std::size_t> state_feature_indices(StateFeatureSet set, bool uses_gyro) {
  std::vector<std::size_t> out;
  const auto table = mode_feature_table();
  for (std::size_t i = 0; i < table.size(); ++i) {
    const auto& f = table[i];
    const bool time_wanted = f.time_domain && (set == StateFeatureSet::AllTimeAndCadence ||
                                               is_orientation_free(f.name) || is_variance(f.name));
    const bool cadence = !f.time_domain && is_magnitude(f.name);  // the spectra of |acc| and of the gyro total
    if ((time_wanted || cadence) && usable(f, uses_gyro)) out.push_back(i);
  }
  return out;
}

std::vector<std::size_t> pose_feature_indices(PoseFeatureSet set, bool uses_gyro) {
  std::vector<std::size_t> out;
  const auto table = mode_feature_table();
  for (std::size_t i = 0; i < table.size(); ++i) {
    const auto& f = table[i];
    bool wanted = false;
    switch (set) {
      case PoseFeatureSet::SpectrumAndVariances: wanted = !f.time_domain || is_variance(f.name); break;
      case PoseFeatureSet::OrientationFree: wanted = is_orientation_free(f.name); break;
      case PoseFeatureSet::GeometryAndCadence:
        wanted = (is_pose_geometry(f.name) && !is_gyro_axis_share(f.name)) || f.name == "gravity_x_abs_cos" ||
                 (is_magnitude(f.name) && (!f.time_domain || is_variance(f.name)));
        wanted = wanted && !f.name.ends_with("_log_band_4_10");
        break;
    }
    if (wanted && usable(f, uses_gyro)) out.push_back(i);
  }
  return out;
}

std::string_view to_string(StateFeatureSet set) {
  switch (set) {
    case StateFeatureSet::AllTimeAndCadence: return "all-time-domain+cadence";
    case StateFeatureSet::OrientationFreeAndCadence: return "orientation-free+cadence";
  }
  return "?";
}

std::string_view to_string(PoseFeatureSet set) {
  switch (set) {
    case PoseFeatureSet::SpectrumAndVariances: return "spectrum+variances";
    case PoseFeatureSet::OrientationFree: return "orientation-free";
    case PoseFeatureSet::GeometryAndCadence: return "geometry+cadence";
  }
  return "?";
}

ModeModel train_mode_model(std::span<const LabelledWindow> windows, const ModeTrainingSettings& settings) {
  if (windows.empty()) throw std::invalid_argument("mode training: no labelled windows");
  std::vector<const LabelledWindow*> all, gyro;
  std::set<std::pair<int, int>> combos;
  for (const auto& w : windows) {
    if (!mode_features_finite(w.features))
      throw std::invalid_argument("mode training: non-finite features in " + w.source);
    all.push_back(&w);
    if (w.has_gyro) gyro.push_back(&w);
    if (w.pose) combos.insert({int(w.state), int(*w.pose)});
  }
  ModeModel model;
  model.acc_only = train_set(all, false, settings);
  if (!gyro.empty()) model.with_gyro = train_set(gyro, true, settings);
  for (const auto& [state, pose] : combos) model.combinations_seen.push_back({MovementState(state), Pose(pose)});
  return model;
}

std::vector<ModeCvScore> cross_validate_mode_settings(std::span<const LabelledWindow> windows,
                                                      const std::vector<std::string>& groups,
                                                      std::span<const ModeTrainingSettings> candidates) {
  if (groups.size() != windows.size()) throw std::invalid_argument("cross-validation: one group per window");
  for (const auto& w : windows) {
    if (!mode_features_finite(w.features))
      throw std::invalid_argument("cross-validation: non-finite features in " + w.source);
  }
  std::vector<ModeTrainingSettings> without_probability(candidates.begin(), candidates.end());
  for (auto& c : without_probability) c.state_svm.probability = false;
  const std::set<std::string> distinct(groups.begin(), groups.end());
  std::vector<ModeCvScore> scores(candidates.size());
  for (const auto& held_out : distinct) {
    std::vector<const LabelledWindow*> train, test;
    for (std::size_t i = 0; i < windows.size(); ++i) {
      if (groups[i] != held_out) {
        train.push_back(&windows[i]);
      } else if (windows[i].pose && !windows[i].augmented) {
        test.push_back(&windows[i]);
      }
    }
    if (train.empty() || test.empty()) continue;
    const auto correct = fold_correct(train, test, without_probability);
    for (std::size_t c = 0; c < candidates.size(); ++c) {
      scores[c].correct += correct[c];
      scores[c].windows += test.size();
    }
  }
  return scores;
}

std::vector<ModeTrainingSettings> mode_settings_grid() {
  std::vector<ModeTrainingSettings> grid;
  for (auto state_features : {StateFeatureSet::AllTimeAndCadence, StateFeatureSet::OrientationFreeAndCadence}) {
    // No pose set with the signed axis means: they are one walker's grip, and a selection
    // inside one walker's sessions cannot see that they do not carry over.
    for (auto pose_features : {PoseFeatureSet::OrientationFree, PoseFeatureSet::GeometryAndCadence}) {
      for (double c : {1.0, 10.0}) {
        for (double gamma : {0.01, 0.04}) {  // on standardised features: 1/100 and 1/25
          for (int depth : {3, 4, 8}) {      // shallow trees carry over to another walker better
            ModeTrainingSettings s;
            s.state_features = state_features;
            s.pose_features = pose_features;
            s.state_svm.c = c;
            s.state_svm.gamma = gamma;
            s.pose_tree.max_depth = depth;
            grid.push_back(s);
          }
        }
      }
    }
  }
  return grid;
}

double ModeCvScore::accuracy() const { return windows ? double(correct) / double(windows) : 0.0; }

double ModeCvScore::standard_error() const {
  const double p = accuracy();
  return windows ? std::sqrt(p * (1 - p) / double(windows)) : 0.0;
}

std::size_t one_standard_error_choice(std::span<const ModeTrainingSettings> candidates,
                                      std::span<const ModeCvScore> scores) {
  if (candidates.empty() || candidates.size() != scores.size())
    throw std::invalid_argument("selection: one score per candidate");
  const std::size_t best = most_accurate(scores);
  const double floor = scores[best].accuracy() - scores[best].standard_error();
  // Most regularised first: smaller C, then a wider kernel (smaller gamma), then a shallower tree.
  auto simpler = [&](std::size_t a, std::size_t b) {
    const auto key = [&](std::size_t i) {
      return std::tuple(candidates[i].state_svm.c, candidates[i].state_svm.gamma, candidates[i].pose_tree.max_depth);
    };
    if (key(a) != key(b)) return key(a) < key(b);
    return scores[a].accuracy() > scores[b].accuracy();
  };
  std::size_t chosen = best;
  for (std::size_t c = 0; c < scores.size(); ++c) {
    if (scores[c].accuracy() >= floor && simpler(c, chosen)) chosen = c;
  }
  return chosen;
}

ModeSelection select_mode_settings(std::span<const LabelledWindow> windows, const std::vector<std::string>& groups) {
  const auto grid = mode_settings_grid();
  const auto scores = cross_validate_mode_settings(windows, groups, grid);
  const std::size_t chosen = one_standard_error_choice(grid, scores);
  return {grid[chosen], scores[chosen], scores[most_accurate(scores)], grid.size()};
}

nlohmann::json to_json(const ModeSelection& selection) {
  return {{"rule", "one standard error: the most regularised candidate within one standard error of the best"},
          {"candidates", selection.candidates},
          {"chosen_accuracy", selection.chosen_score.accuracy()},
          {"best_accuracy", selection.best_score.accuracy()},
          {"best_standard_error", selection.best_score.standard_error()},
          {"scored_windows", selection.best_score.windows}};
}

nlohmann::json to_json(const ModeTrainingSettings& s) {
  return {{"state_features", to_string(s.state_features)},
          {"pose_features", to_string(s.pose_features)},
          {"svm_c", s.state_svm.c},
          {"svm_gamma", s.state_svm.gamma},
          {"svm_probability", s.state_svm.probability},
          {"tree_max_depth", s.pose_tree.max_depth},
          {"tree_min_samples_leaf", s.pose_tree.min_samples_leaf},
          {"tree_min_samples_split", s.pose_tree.min_samples_split},
          {"max_windows_per_mode", s.max_windows_per_mode}};
}

}  // namespace pdr

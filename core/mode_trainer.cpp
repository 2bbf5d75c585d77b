#include "core/mode_trainer.hpp"

#include <algorithm>
#include <map>
#include <set>
#include <stdexcept>

namespace pdr {

namespace {

bool usable(const ModeFeatureInfo& f, bool uses_gyro) { return uses_gyro || !f.needs_gyro; }

bool is_variance(std::string_view name) { return name.ends_with("_log_var"); }
bool is_mean(std::string_view name) { return name.ends_with("_mean"); }
// The pose geometry block, the last kModeGeometryFeatureCount features.
bool is_pose_geometry(std::string_view name) {
  const auto table = mode_feature_table();
  for (std::size_t i = kModeFeatureCount - kModeGeometryFeatureCount; i < table.size(); ++i) {
    if (table[i].name == name) return true;
  }
  return false;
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
    for (std::size_t c = 0; c < features.size(); ++c) x(Eigen::Index(r), Eigen::Index(c)) = windows[r]->features[features[c]];
  }
  return x;
}

ModeClassifierSet train_set(const std::vector<const LabelledWindow*>& all, bool uses_gyro, const ModeTrainingSettings& s) {
  const auto windows = balanced(all, s.max_windows_per_mode);
  ModeClassifierSet set;
  set.uses_gyro = uses_gyro;
  set.state_features = state_feature_indices(s.state_features, uses_gyro);
  set.pose_features = pose_feature_indices(s.pose_features, uses_gyro);
  LabelVector states;
  for (const auto* w : windows) states.push_back(int(w->state));
  set.state_svm = SvmClassifier::train(matrix(windows, set.state_features), states, s.state_svm);
  std::map<MovementState, std::vector<const LabelledWindow*>> by_state;
  for (const auto* w : windows) {
    if (w->pose) by_state[w->state].push_back(w);
  }
  for (const auto& [state, list] : by_state) {
    LabelVector poses;
    for (const auto* w : list) poses.push_back(int(*w->pose));
    set.pose_trees.emplace(state, DecisionTree::train(matrix(list, set.pose_features), poses, s.pose_tree));
  }
  return set;
}

}  // namespace

std::vector<std::size_t> state_feature_indices(StateFeatureSet set, bool uses_gyro) {
  std::vector<std::size_t> out;
  const auto table = mode_feature_table();
  for (std::size_t i = 0; i < table.size(); ++i) {
    const auto& f = table[i];
    const bool time_wanted = f.time_domain && (set == StateFeatureSet::AllTime || is_orientation_free(f.name) || is_variance(f.name));
    const bool cadence = set == StateFeatureSet::OrientationFreeAndCadence && !f.time_domain && f.name.starts_with("acc_norm");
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
      case PoseFeatureSet::SpectrumVariancesAndMeans: wanted = !f.time_domain || is_variance(f.name) || is_mean(f.name); break;
      case PoseFeatureSet::OrientationFree: wanted = is_orientation_free(f.name); break;
      case PoseFeatureSet::GeometryAndCadence:
        wanted = is_pose_geometry(f.name) || f.name == "gravity_x_abs_cos" ||
                 (is_magnitude(f.name) && (!f.time_domain || is_variance(f.name)));
        break;
    }
    if (wanted && usable(f, uses_gyro)) out.push_back(i);
  }
  return out;
}

std::string_view to_string(StateFeatureSet set) {
  switch (set) {
    case StateFeatureSet::AllTime: return "all-time-domain";
    case StateFeatureSet::OrientationFree: return "orientation-free";
    case StateFeatureSet::OrientationFreeAndCadence: return "orientation-free+cadence";
  }
  return "?";
}

std::string_view to_string(PoseFeatureSet set) {
  switch (set) {
    case PoseFeatureSet::SpectrumAndVariances: return "spectrum+variances";
    case PoseFeatureSet::SpectrumVariancesAndMeans: return "spectrum+variances+means";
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
    if (!mode_features_finite(w.features)) throw std::invalid_argument("mode training: non-finite features in " + w.source);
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

std::vector<double> cross_validate_mode_settings(std::span<const LabelledWindow> windows, const std::vector<std::string>& groups,
                                                 std::span<const ModeTrainingSettings> candidates) {
  if (groups.size() != windows.size()) throw std::invalid_argument("cross-validation: one group per window");
  const std::set<std::string> distinct(groups.begin(), groups.end());
  std::vector<double> accuracy;
  for (ModeTrainingSettings candidate : candidates) {
    candidate.state_svm.probability = false;
    std::size_t correct = 0, total = 0;
    for (const auto& held_out : distinct) {
      std::vector<LabelledWindow> train;
      for (std::size_t i = 0; i < windows.size(); ++i) {
        if (groups[i] != held_out) train.push_back(windows[i]);
      }
      if (train.empty()) continue;
      const ModeModel model = train_mode_model(train, candidate);
      for (std::size_t i = 0; i < windows.size(); ++i) {
        if (groups[i] != held_out || !windows[i].pose || windows[i].augmented) continue;
        const auto c = classify_mode_window(model, windows[i].features, windows[i].has_gyro);
        correct += c.mode == MotionMode{windows[i].state, *windows[i].pose};
        ++total;
      }
    }
    accuracy.push_back(total ? double(correct) / double(total) : 0.0);
  }
  return accuracy;
}

std::vector<ModeTrainingSettings> mode_settings_grid() {
  std::vector<ModeTrainingSettings> grid;
  for (auto state_features : {StateFeatureSet::AllTime, StateFeatureSet::OrientationFree, StateFeatureSet::OrientationFreeAndCadence}) {
    for (auto pose_features : {PoseFeatureSet::SpectrumVariancesAndMeans, PoseFeatureSet::OrientationFree,
                               PoseFeatureSet::GeometryAndCadence}) {
      for (double c : {1.0, 10.0}) {
        for (double gamma : {0.01, 0.04}) {  // on standardised features: 1/100 and 1/25
          for (int depth : {3, 4, 8}) {  // shallow trees carry over to another walker better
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

ModeSelection select_mode_settings(std::span<const LabelledWindow> windows, const std::vector<std::string>& groups) {
  const auto grid = mode_settings_grid();
  const auto accuracy = cross_validate_mode_settings(windows, groups, grid);
  const std::size_t best = std::size_t(std::max_element(accuracy.begin(), accuracy.end()) - accuracy.begin());
  return {grid[best], accuracy[best], grid.size()};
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

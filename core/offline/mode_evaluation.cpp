#include "core/offline/mode_evaluation.hpp"

#include <algorithm>
#include <map>
#include <numeric>
#include <optional>
#include <set>
#include <stdexcept>

#include "core/mode_vote.hpp"

namespace pdr {

namespace {

int mode_label(const MotionMode& m) { return int(m.state) * int(std::size(kAllPoses)) + int(m.pose); }
MotionMode mode_of(int label) {
  const int poses = int(std::size(kAllPoses));
  return {MovementState(label / poses), Pose(label % poses)};
}

std::vector<std::size_t> all_features(bool uses_gyro) {
  std::vector<std::size_t> out;
  const auto table = mode_feature_table();
  for (std::size_t i = 0; i < table.size(); ++i) {
    if (uses_gyro || !table[i].needs_gyro) out.push_back(i);
  }
  return out;
}

// A baseline the way train_mode_model builds the proposed model: one classifier on the
// accelerometer features of every training window, one on all features of the windows with a
// gyroscope (when there are any). Each test window goes to the gyro one when it has a
// gyroscope, as in the recogniser: one window whose gyroscope starts late must not take the
// gyroscope away from the rest.
template <class Classifier, class Settings>
std::vector<MotionMode> train_and_predict_baseline(const std::vector<LabelledWindow>& posed,
                                                   std::span<const LabelledWindow> test, const Settings& settings) {
  struct Set {
    std::vector<std::size_t> features;
    Classifier classifier;
  };
  auto train_set = [&](bool uses_gyro) -> std::optional<Set> {
    std::vector<const LabelledWindow*> windows;
    for (const auto& w : posed) {
      if (w.has_gyro || !uses_gyro) windows.push_back(&w);
    }
    if (windows.empty()) return std::nullopt;
    const auto features = all_features(uses_gyro);
    SampleMatrix x(Eigen::Index(windows.size()), Eigen::Index(features.size()));
    LabelVector y;
    for (std::size_t r = 0; r < windows.size(); ++r) {
      for (std::size_t c = 0; c < features.size(); ++c)
        x(Eigen::Index(r), Eigen::Index(c)) = windows[r]->features[features[c]];
      y.push_back(mode_label({windows[r]->state, *windows[r]->pose}));
    }
    return Set{features, Classifier::train(x, y, settings)};
  };
  const std::optional<Set> acc_only = train_set(false), with_gyro = train_set(true);
  std::vector<MotionMode> out;
  for (const auto& w : test) {
    if (!w.pose || w.augmented) continue;
    const Set& set = (w.has_gyro && with_gyro) ? *with_gyro : *acc_only;
    Eigen::VectorXd x(Eigen::Index(set.features.size()));
    for (std::size_t c = 0; c < set.features.size(); ++c) x[Eigen::Index(c)] = w.features[set.features[c]];
    out.push_back(mode_of(set.classifier.predict(x).label));
  }
  return out;
}

ConfusionMatrix matrix(const std::vector<std::string>& labels,
                       const std::vector<std::pair<std::string, std::string>>& pairs) {
  ConfusionMatrix m;
  m.labels = labels;
  m.counts.assign(labels.size(), std::vector<int>(labels.size(), 0));
  auto index = [&](const std::string& name) {
    return std::size_t(std::find(labels.begin(), labels.end(), name) - labels.begin());
  };
  for (const auto& [t, p] : pairs) ++m.counts[index(t)][index(p)];
  return m;
}

}  // namespace

std::string_view to_string(ModeMethod method) {
  switch (method) {
    case ModeMethod::SvmTrees: return "svm+trees";
    case ModeMethod::FlatSvm: return "flat-svm";
    case ModeMethod::Knn: return "knn";
    case ModeMethod::Mlp: return "mlp";
  }
  return "?";
}

std::vector<MotionMode> train_and_predict(ModeMethod method, std::span<const LabelledWindow> train,
                                          std::span<const LabelledWindow> test, const ModeMethodSettings& settings,
                                          std::vector<double>* pose_probabilities) {
  std::vector<LabelledWindow> posed;
  for (const auto& w : train) {
    if (w.pose) posed.push_back(w);
  }
  if (posed.empty()) throw std::invalid_argument("mode evaluation: no training window has a pose");
  const auto sure = [&](std::vector<MotionMode> modes) {
    if (pose_probabilities) pose_probabilities->insert(pose_probabilities->end(), modes.size(), 1.0);
    return modes;
  };
  switch (method) {
    case ModeMethod::SvmTrees: {
      const ModeModel model = train_mode_model(posed, settings.proposed);
      std::vector<MotionMode> out;
      for (const auto& w : test) {
        if (!w.pose || w.augmented) continue;
        const ModeClassification c = classify_mode_window(model, w.features, w.has_gyro);
        out.push_back(c.mode);
        if (pose_probabilities) pose_probabilities->push_back(c.pose_prob);
      }
      return out;
    }
    case ModeMethod::FlatSvm: return sure(train_and_predict_baseline<SvmClassifier>(posed, test, settings.flat_svm));
    case ModeMethod::Knn: return sure(train_and_predict_baseline<KnnClassifier>(posed, test, settings.knn));
    case ModeMethod::Mlp: return sure(train_and_predict_baseline<MlpClassifier>(posed, test, settings.mlp));
  }
  return {};
}

int ConfusionMatrix::total() const {
  int n = 0;
  for (const auto& row : counts) {
    for (int c : row) n += c;
  }
  return n;
}

double ConfusionMatrix::accuracy() const {
  int diagonal = 0;
  for (std::size_t i = 0; i < counts.size(); ++i) diagonal += counts[i][i];
  const int n = total();
  return n ? double(diagonal) / n : 0.0;
}

double ConfusionMatrix::class_accuracy(std::size_t row) const {
  int n = 0;
  for (int c : counts.at(row)) n += c;
  return n ? double(counts[row][row]) / n : 0.0;
}

ModeConfusion confusion(std::span<const MotionMode> truth, std::span<const MotionMode> predicted) {
  if (truth.size() != predicted.size()) throw std::invalid_argument("confusion: truth and prediction differ in length");
  std::set<int> modes;
  for (const auto* list : {&truth, &predicted}) {
    for (const auto& m : *list) modes.insert(mode_label(m));
  }
  std::vector<std::string> mode_names, state_names, pose_names;
  for (int m : modes) mode_names.push_back(to_string(mode_of(m)));
  for (auto s : kAllStates) state_names.emplace_back(to_string(s));
  for (auto p : kAllPoses) pose_names.emplace_back(to_string(p));
  std::vector<std::pair<std::string, std::string>> combined, state, pose;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    combined.emplace_back(to_string(truth[i]), to_string(predicted[i]));
    state.emplace_back(to_string(truth[i].state), to_string(predicted[i].state));
    pose.emplace_back(to_string(truth[i].pose), to_string(predicted[i].pose));
  }
  return {matrix(mode_names, combined), matrix(state_names, state), matrix(pose_names, pose)};
}

std::vector<RecordingScore> walking_running_scores_by_recording(std::span<const MotionMode> truth,
                                                                std::span<const MotionMode> predicted,
                                                                std::span<const std::string> recordings) {
  if (truth.size() != predicted.size() || truth.size() != recordings.size()) {
    throw std::invalid_argument(
        "walking_running_scores_by_recording: truth, prediction and recordings differ in length");
  }
  std::vector<RecordingScore> scores;
  std::vector<std::map<int, int>> wrong;  // per score: mode label -> windows given it wrongly
  for (std::size_t i = 0; i < truth.size(); ++i) {
    if (truth[i].state != MovementState::Walking && truth[i].state != MovementState::Running) continue;
    auto it = std::find_if(scores.begin(), scores.end(),
                           [&](const RecordingScore& s) { return s.recording == recordings[i]; });
    if (it == scores.end()) {
      RecordingScore score;
      score.recording = recordings[i];
      scores.push_back(std::move(score));
      wrong.emplace_back();
      it = scores.end() - 1;
    }
    ++it->windows;
    if (predicted[i] == truth[i]) {
      ++it->correct;
    } else {
      ++wrong[std::size_t(it - scores.begin())][mode_label(predicted[i])];
    }
  }
  for (std::size_t k = 0; k < scores.size(); ++k) {
    for (const auto& [label, n] : wrong[k]) {  // ascending label: the first of equals wins
      if (n > scores[k].most_confused_windows) {
        scores[k].most_confused_with = mode_of(label);
        scores[k].most_confused_windows = n;
      }
    }
  }
  return scores;
}

std::vector<MotionMode> smoothed_by_recording(std::span<const MotionMode> predicted,
                                              std::span<const double> pose_probabilities,
                                              std::span<const std::string> recordings, std::span<const double> t_s,
                                              const ModeSmoothing& smoothing) {
  if (predicted.size() != recordings.size() || predicted.size() != t_s.size() ||
      (!pose_probabilities.empty() && pose_probabilities.size() != predicted.size())) {
    throw std::invalid_argument(
        "smoothed_by_recording: predictions, probabilities, recordings and times differ in length");
  }
  std::vector<std::size_t> order(predicted.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return recordings[a] != recordings[b] ? recordings[a] < recordings[b] : t_s[a] < t_s[b];
  });
  std::vector<MotionMode> smoothed(predicted.size());
  ModeVote vote(smoothing.vote_windows, smoothing.min_pose_prob);
  for (std::size_t k = 0; k < order.size(); ++k) {
    const std::size_t i = order[k];
    if (k > 0) {
      const std::size_t previous = order[k - 1];
      if (recordings[previous] != recordings[i] || !(t_s[i] - t_s[previous] <= smoothing.max_gap_s)) vote.reset();
    }
    smoothed[i] = vote.add(predicted[i], pose_probabilities.empty() ? 1.0 : pose_probabilities[i]);
  }
  return smoothed;
}

}  // namespace pdr

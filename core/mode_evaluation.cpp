#include "core/mode_evaluation.hpp"

#include <algorithm>
#include <set>
#include <stdexcept>

namespace pdr {

namespace {

int mode_label(const MotionMode& m) { return int(m.state) * int(std::size(kAllPoses)) + int(m.pose); }
MotionMode mode_of(int label) {
  const int poses = int(std::size(kAllPoses));
  return {MovementState(label / poses), Pose(label % poses)};
}

std::string mode_name(const MotionMode& m) { return std::string(to_string(m.state)) + "/" + std::string(to_string(m.pose)); }

std::vector<std::size_t> all_features(bool uses_gyro) {
  std::vector<std::size_t> out;
  const auto table = mode_feature_table();
  for (std::size_t i = 0; i < table.size(); ++i) {
    if (uses_gyro || !table[i].needs_gyro) out.push_back(i);
  }
  return out;
}

template <class Classifier>
std::vector<MotionMode> predict_all(const Classifier& classifier, std::span<const LabelledWindow> test,
                                    const std::vector<std::size_t>& features) {
  std::vector<MotionMode> out;
  Eigen::VectorXd x(Eigen::Index(features.size()));
  for (const auto& w : test) {
    if (!w.pose || w.augmented) continue;
    for (std::size_t c = 0; c < features.size(); ++c) x[Eigen::Index(c)] = w.features[features[c]];
    out.push_back(mode_of(classifier.predict(x).label));
  }
  return out;
}

ConfusionMatrix matrix(const std::vector<std::string>& labels, const std::vector<std::pair<std::string, std::string>>& pairs) {
  ConfusionMatrix m;
  m.labels = labels;
  m.counts.assign(labels.size(), std::vector<int>(labels.size(), 0));
  auto index = [&](const std::string& name) { return std::size_t(std::find(labels.begin(), labels.end(), name) - labels.begin()); };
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
                                          std::span<const LabelledWindow> test, const ModeMethodSettings& settings) {
  const bool uses_gyro = std::all_of(test.begin(), test.end(), [](const LabelledWindow& w) { return w.has_gyro; }) &&
                         std::all_of(train.begin(), train.end(), [](const LabelledWindow& w) { return w.has_gyro; });
  std::vector<LabelledWindow> posed;
  for (const auto& w : train) {
    if (w.pose) posed.push_back(w);
  }
  if (posed.empty()) throw std::invalid_argument("mode evaluation: no training window has a pose");
  if (method == ModeMethod::SvmTrees) {
    const ModeModel model = train_mode_model(posed, settings.proposed);
    std::vector<MotionMode> out;
    for (const auto& w : test) {
      if (w.pose && !w.augmented) out.push_back(classify_mode_window(model, w.features, uses_gyro).mode);
    }
    return out;
  }
  const auto features = all_features(uses_gyro);
  SampleMatrix x(Eigen::Index(posed.size()), Eigen::Index(features.size()));
  LabelVector y;
  for (std::size_t r = 0; r < posed.size(); ++r) {
    for (std::size_t c = 0; c < features.size(); ++c) x(Eigen::Index(r), Eigen::Index(c)) = posed[r].features[features[c]];
    y.push_back(mode_label({posed[r].state, *posed[r].pose}));
  }
  switch (method) {
    case ModeMethod::FlatSvm: return predict_all(SvmClassifier::train(x, y, settings.flat_svm), test, features);
    case ModeMethod::Knn: return predict_all(KnnClassifier::train(x, y, settings.knn), test, features);
    case ModeMethod::Mlp: return predict_all(MlpClassifier::train(x, y, settings.mlp), test, features);
    case ModeMethod::SvmTrees: break;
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
  for (int m : modes) mode_names.push_back(mode_name(mode_of(m)));
  for (auto s : kAllStates) state_names.emplace_back(to_string(s));
  for (auto p : kAllPoses) pose_names.emplace_back(to_string(p));
  std::vector<std::pair<std::string, std::string>> combined, state, pose;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    combined.emplace_back(mode_name(truth[i]), mode_name(predicted[i]));
    state.emplace_back(to_string(truth[i].state), to_string(predicted[i].state));
    pose.emplace_back(to_string(truth[i].pose), to_string(predicted[i].pose));
  }
  return {matrix(mode_names, combined), matrix(state_names, state), matrix(pose_names, pose)};
}

}  // namespace pdr

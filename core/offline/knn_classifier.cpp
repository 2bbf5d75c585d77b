#include "core/offline/knn_classifier.hpp"

#include <algorithm>
#include <map>
#include <numeric>
#include <stdexcept>

namespace pdr {

KnnClassifier KnnClassifier::train(const SampleMatrix& samples, const LabelVector& labels,
                                   const KnnSettings& settings) {
  if (samples.rows() == 0) throw std::invalid_argument("knn: no training samples");
  if (std::size_t(samples.rows()) != labels.size())
    throw std::invalid_argument("knn: samples and labels differ in count");
  if (!samples.allFinite()) throw std::invalid_argument("knn: non-finite training sample");
  if (settings.k < 1) throw std::invalid_argument("knn: k must be at least 1");
  KnnClassifier knn;
  knn.scaler_ = FeatureScaler::fit(samples);
  knn.scaled_ = knn.scaler_.apply_rows(samples);
  knn.labels_ = labels;
  knn.k_ = std::min<int>(settings.k, int(samples.rows()));
  return knn;
}

ClassPrediction KnnClassifier::predict(const Eigen::Ref<const Eigen::VectorXd>& features) const {
  if (features.size() != scaled_.cols()) throw std::invalid_argument("knn: wrong feature count");
  const Eigen::VectorXd q = scaler_.apply(features);
  const Eigen::VectorXd dist = (scaled_.rowwise() - q.transpose()).rowwise().squaredNorm();
  std::vector<int> order(static_cast<std::size_t>(dist.size()));
  std::iota(order.begin(), order.end(), 0);
  std::partial_sort(order.begin(), order.begin() + k_, order.end(),
                    [&](int a, int b) { return dist[a] < dist[b] || (dist[a] == dist[b] && a < b); });
  std::map<int, int> votes;
  for (int i = 0; i < k_; ++i) ++votes[labels_[std::size_t(order[std::size_t(i)])]];
  int best_votes = 0;
  for (const auto& [label, v] : votes) best_votes = std::max(best_votes, v);
  for (int i = 0; i < k_; ++i) {  // the nearest neighbour among the tied winners decides
    const int label = labels_[std::size_t(order[std::size_t(i)])];
    if (votes[label] == best_votes) return {label, double(best_votes) / k_};
  }
  return {};
}

}  // namespace pdr

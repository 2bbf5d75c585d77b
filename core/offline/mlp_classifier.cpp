#include "core/offline/mlp_classifier.hpp"

#include <cmath>
#include <map>
#include <random>
#include <stdexcept>

namespace pdr {

namespace {

// Adam state for one parameter block.
struct Adam {
  Eigen::MatrixXd m, v;
  explicit Adam(Eigen::Index rows, Eigen::Index cols) : m(Eigen::MatrixXd::Zero(rows, cols)), v(m) {}
  void step(Eigen::Ref<Eigen::MatrixXd> param, const Eigen::MatrixXd& grad, double rate, int t) {
    constexpr double beta1 = 0.9, beta2 = 0.999, eps = 1e-8;
    m = beta1 * m + (1 - beta1) * grad;
    v = beta2 * v + (1 - beta2) * grad.cwiseProduct(grad);
    const double c1 = 1 - std::pow(beta1, t), c2 = 1 - std::pow(beta2, t);
    param.array() -= rate * (m.array() / c1) / ((v.array() / c2).sqrt() + eps);
  }
};

Eigen::MatrixXd softmax_columns(const Eigen::MatrixXd& logits) {
  Eigen::MatrixXd p = (logits.rowwise() - logits.colwise().maxCoeff()).array().exp();
  return p.array().rowwise() / p.colwise().sum().array();
}

}  // namespace

MlpClassifier MlpClassifier::train(const SampleMatrix& samples, const LabelVector& labels,
                                   const MlpSettings& settings) {
  if (samples.rows() == 0) throw std::invalid_argument("mlp: no training samples");
  if (std::size_t(samples.rows()) != labels.size())
    throw std::invalid_argument("mlp: samples and labels differ in count");
  if (!samples.allFinite()) throw std::invalid_argument("mlp: non-finite training sample");
  if (settings.hidden_units < 1 || settings.epochs < 0) throw std::invalid_argument("mlp: bad settings");

  MlpClassifier mlp;
  std::map<int, int> dense;
  for (int l : labels) dense.emplace(l, 0);
  for (auto& [label, index] : dense) {
    index = int(mlp.class_labels_.size());
    mlp.class_labels_.push_back(label);
  }
  const Eigen::Index n = samples.rows(), d = samples.cols(), h = settings.hidden_units;
  const Eigen::Index k = Eigen::Index(mlp.class_labels_.size());
  mlp.scaler_ = FeatureScaler::fit(samples);
  const Eigen::MatrixXd x = mlp.scaler_.apply_rows(samples).transpose();  // d x n
  Eigen::MatrixXd target = Eigen::MatrixXd::Zero(k, n);
  for (Eigen::Index i = 0; i < n; ++i) target(dense[labels[std::size_t(i)]], i) = 1;

  // Glorot-uniform start from a fixed generator (uniform_real_distribution is not specified
  // bit for bit across libraries; the raw mt19937 output is).
  std::mt19937 rng(settings.seed);
  auto uniform = [&](double limit) { return limit * (2 * (double(rng()) / double(std::mt19937::max())) - 1); };
  mlp.w1_ = Eigen::MatrixXd::NullaryExpr(h, d, [&] { return uniform(std::sqrt(6.0 / double(d + h))); });
  mlp.w2_ = Eigen::MatrixXd::NullaryExpr(k, h, [&] { return uniform(std::sqrt(6.0 / double(h + k))); });
  mlp.b1_ = Eigen::VectorXd::Zero(h);
  mlp.b2_ = Eigen::VectorXd::Zero(k);
  Adam a_w1(h, d), a_w2(k, h), a_b1(h, 1), a_b2(k, 1);
  for (int t = 1; t <= settings.epochs; ++t) {
    const Eigen::MatrixXd hidden = ((mlp.w1_ * x).colwise() + mlp.b1_).array().tanh();
    const Eigen::MatrixXd p = softmax_columns((mlp.w2_ * hidden).colwise() + mlp.b2_);
    const Eigen::MatrixXd d_logits = (p - target) / double(n);
    const Eigen::MatrixXd d_hidden = (mlp.w2_.transpose() * d_logits).array() * (1 - hidden.array().square());
    a_w2.step(mlp.w2_, d_logits * hidden.transpose() + settings.l2 * mlp.w2_, settings.learning_rate, t);
    a_b2.step(mlp.b2_, d_logits.rowwise().sum(), settings.learning_rate, t);
    a_w1.step(mlp.w1_, d_hidden * x.transpose() + settings.l2 * mlp.w1_, settings.learning_rate, t);
    a_b1.step(mlp.b1_, d_hidden.rowwise().sum(), settings.learning_rate, t);
  }
  return mlp;
}

ClassPrediction MlpClassifier::predict(const Eigen::Ref<const Eigen::VectorXd>& features) const {
  if (features.size() != scaler_.size()) throw std::invalid_argument("mlp: wrong feature count");
  const Eigen::VectorXd hidden = (w1_ * scaler_.apply(features) + b1_).array().tanh();
  const Eigen::VectorXd p = softmax_columns(w2_ * hidden + b2_);
  Eigen::Index best = 0;
  p.maxCoeff(&best);
  return {class_labels_[std::size_t(best)], p[best]};
}

}  // namespace pdr

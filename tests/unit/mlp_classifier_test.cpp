#include "core/offline/mlp_classifier.hpp"

#include <gtest/gtest.h>

#include "tests/support/classifier_test_data.hpp"

using namespace pdr;

TEST(MlpClassifierTest, LearnsBlobsDeterministically) {
  const auto train = test::three_blobs(60, 0.7, 13), test_set = test::three_blobs(60, 0.7, 14);
  const auto mlp = MlpClassifier::train(train.x, train.y, {});
  EXPECT_GT(test::accuracy(mlp, test_set), 0.97);
  const auto again = MlpClassifier::train(train.x, train.y, {});
  EXPECT_EQ(mlp.predict(Eigen::Vector3d(2, 2, 0)).probability, again.predict(Eigen::Vector3d(2, 2, 0)).probability);
  EXPECT_GT(mlp.predict(Eigen::Vector3d(0, 4, 1)).probability, 0.9);
}

TEST(MlpClassifierTest, LearnsXorWhichNoLinearModelCan) {
  SampleMatrix x(4, 2);
  x << 0, 0, 1, 1, 0, 1, 1, 0;
  const LabelVector y{0, 0, 1, 1};
  const auto mlp =
      MlpClassifier::train(x, y, {.hidden_units = 8, .epochs = 2000, .learning_rate = 0.02, .l2 = 0, .seed = 1});
  for (Eigen::Index r = 0; r < 4; ++r) EXPECT_EQ(mlp.predict(x.row(r).transpose()).label, y[std::size_t(r)]) << r;
}

#include "core/offline/knn_classifier.hpp"

#include <gtest/gtest.h>

#include "tests/support/classifier_test_data.hpp"

using namespace pdr;

TEST(KnnClassifierTest, VotesAmongNearestNeighbours) {
  SampleMatrix x(5, 1);
  x << 0, 1, 2, 10, 11;
  const LabelVector y{1, 1, 1, 2, 2};
  const auto knn = KnnClassifier::train(x, y, {.k = 3});
  const auto near_two = knn.predict(Eigen::VectorXd::Constant(1, 9));
  EXPECT_EQ(near_two.label, 2);  // 10, 11 and 2: two votes of three
  EXPECT_NEAR(near_two.probability, 2.0 / 3, 1e-12);
  EXPECT_EQ(knn.predict(Eigen::VectorXd::Constant(1, 1)).label, 1);
  const auto blobs = test::three_blobs(50, 0.7, 11);
  EXPECT_GT(test::accuracy(KnnClassifier::train(blobs.x, blobs.y, {}), test::three_blobs(50, 0.7, 12)), 0.97);
  EXPECT_THROW(KnnClassifier::train(x, y, {.k = 0}), std::invalid_argument);
}

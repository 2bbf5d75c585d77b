#include "core/mode_model.hpp"

#include <gtest/gtest.h>

#include "tests/support/mode_test_data.hpp"

using namespace pdr;

namespace {

const ModeModel& synthetic_model() {
  static const ModeModel model = [] {
    auto windows = test::synthetic_windows(16, 1);
    const auto acc_only = test::synthetic_windows(16, 3, false);
    windows.insert(windows.end(), acc_only.begin(), acc_only.end());
    return train_mode_model(windows, test::quick_settings());
  }();
  return model;
}

void expect_error(const std::string& text, const std::string& fragment) {
  try {
    parse_mode_model(text);
    ADD_FAILURE() << "accepted a model that should mention '" << fragment << "'";
  } catch (const ModeModelError& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

}  // namespace

TEST(ModeModelTest, ClassifiesHeldOutSyntheticWindowsWithAndWithoutGyro) {
  const auto& model = synthetic_model();
  ASSERT_TRUE(model.with_gyro.has_value());
  EXPECT_EQ(model.combinations_seen.size(), std::size(test::kSyntheticModes));
  for (bool gyro : {true, false}) {
    int correct = 0, total = 0;
    for (const auto& w : test::synthetic_windows(6, 7, gyro)) {
      const auto c = classify_mode_window(model, w.features, gyro);
      correct += c.mode == MotionMode{w.state, *w.pose};
      ++total;
      EXPECT_GE(c.state_prob, 0.0);
      EXPECT_LE(c.state_prob, 1.0);
    }
    EXPECT_GE(correct, total - 1) << "gyro " << gyro;
  }
}

TEST(ModeModelTest, RoundTripIsExactAndDeterministic) {
  const std::string text = serialize_mode_model(synthetic_model());
  const ModeModel back = parse_mode_model(text);
  EXPECT_EQ(serialize_mode_model(back), text);
  for (const auto& w : test::synthetic_windows(4, 9)) {
    const auto a = classify_mode_window(synthetic_model(), w.features, true),
               b = classify_mode_window(back, w.features, true);
    EXPECT_EQ(a.mode, b.mode);
    EXPECT_NEAR(a.state_prob, b.state_prob, 1e-4);
  }
}

TEST(ModeModelTest, CorruptOrMismatchedFilesGiveClearErrors) {
  const std::string text = serialize_mode_model(synthetic_model());
  expect_error(text.substr(0, text.size() / 2), "not valid JSON");
  expect_error("{}", "not a motion-mode model");
  auto j = nlohmann::json::parse(text);
  auto edit = [&](auto change) {
    auto copy = j;
    change(copy);
    return copy.dump();
  };
  expect_error(edit([](auto& m) { m["format_version"] = 99; }), "format version 99");
  expect_error(edit([](auto& m) { m["window_frames"] = 128; }), "differ from this build");
  expect_error(edit([](auto& m) { m["acc_only"]["state_features"][0] = "acc_q_mean"; }),
               "unknown feature 'acc_q_mean'");
  expect_error(edit([](auto& m) { m["acc_only"]["state_features"].push_back("gyro_x_mean"); }), "gyro feature");
  expect_error(edit([](auto& m) { m["with_gyro"]["state_svm"]["rho"] = nlohmann::json::array(); }),
               "with_gyro.state_svm");
  expect_error(edit([](auto& m) { m["with_gyro"]["pose_trees"]["Flying"] = m["with_gyro"]["pose_trees"]["Walking"]; }),
               "unknown state 'Flying'");
  expect_error(edit([](auto& m) { m["combinations_seen"][0] = {"Walking", "Purse"}; }), "unknown mode");
}

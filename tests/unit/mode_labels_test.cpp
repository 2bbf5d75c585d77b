#include "protocol/mode_labels.hpp"

#include <gtest/gtest.h>

#include "protocol/recording_formats.hpp"

using namespace pdr;
using protocol::FormatError;
using protocol::parse_mode_labels;

TEST(ModeLabelsTest, ParsesSpansSortedWithOptionalPose) {
  const auto spans =
      parse_mode_labels("# walk then stand\n\n20,30.5,still\r\n0,20,Walking,Pocket\n30.5,40,Upstairs,-\n", "l.csv");
  ASSERT_EQ(spans.size(), 3u);
  EXPECT_EQ(spans[0].start_s, 0);
  EXPECT_EQ(spans[0].pose, Pose::Pocket);
  EXPECT_EQ(spans[1].state, MovementState::Still);
  EXPECT_FALSE(spans[1].pose.has_value());
  EXPECT_EQ(spans[2].end_s, 40);
  EXPECT_FALSE(spans[2].pose.has_value());
}

TEST(ModeLabelsTest, MalformedLinesNameFileAndLine) {
  const char* bad[] = {"0,1\n",
                       "0,x,Walking\n",
                       "5,1,Walking\n",
                       "0,1,Flying\n",
                       "0,1,Walking,Purse\n",
                       "0,nan,Walking\n",
                       "0,10,Walking\n5,20,Still\n"};
  for (const char* text : bad) {
    try {
      parse_mode_labels(text, "labels.csv");
      ADD_FAILURE() << "accepted: " << text;
    } catch (const FormatError& e) {
      EXPECT_EQ(e.file, "labels.csv");
      EXPECT_GE(e.line, 1u) << text;
    }
  }
}

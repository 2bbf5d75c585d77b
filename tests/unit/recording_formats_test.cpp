#include "protocol/recording_formats.hpp"

#include <gtest/gtest.h>

#include <string>
#include <utility>
#include <vector>

using namespace pdr::protocol;

namespace {

Source folder(std::vector<std::string> names) {
  Source s{"rec", true, {}};
  for (auto& n : names) s.files.push_back({std::move(n), ""});
  return s;
}

Source file(std::string content) { return Source{"rec.txt", false, {{"rec.txt", std::move(content)}}}; }

}  // namespace

TEST(RecordingFormatsTest, DetectsFormatsFromFileNamesAndFirstLines) {
  EXPECT_EQ(detect_format(folder({"accelerometer.txt", "groundtruth.csv"})), "tyrex-attitude");
  EXPECT_EQ(detect_format(folder({"stepcounter.csv", "accelerometer.csv"})), "oxford-steps");
  EXPECT_EQ(detect_format(file("% LogFile created by the 'GetSensorData' App\n%\nACCE;0.1;2.0;0;0;9.8;3\n")),
            "ipin-logfile");
  EXPECT_EQ(detect_format(file("\nACCE;0.1;2.0;0;0;9.8;3\n")), "ipin-logfile");
  EXPECT_EQ(detect_format(file("pdr-recording 1\n#device: x\n")), "pdr-recording");
}

TEST(RecordingFormatsTest, UnknownOrEmptyInputNamesTheSource) {
  try {
    detect_format(folder({"readme.md"}));
    FAIL();
  } catch (const FormatError& e) {
    EXPECT_EQ(e.file, "rec");
    EXPECT_NE(std::string(e.what()).find("unknown folder format"), std::string::npos);
  }
  try {
    detect_format(file(" \n\n"));
    FAIL();
  } catch (const FormatError& e) {
    EXPECT_EQ(e.file, "rec.txt");
    EXPECT_EQ(std::string(e.what()), "rec.txt: empty file");
  }
  try {
    detect_format(file("%header\n1,2,3\n"));
    FAIL();
  } catch (const FormatError& e) {
    EXPECT_EQ(e.line, 2u);
  }
  EXPECT_THROW(detect_format(file("%only a header\n")), FormatError);
  EXPECT_THROW(detect_format(Source{"two", false, {{"a", "x"}, {"b", "y"}}}), FormatError);
}

TEST(RecordingFormatsTest, ARecordingWithoutAccelerometerIsRejected) {
  EXPECT_THROW(parse_recording(file("% h\nGYRO;0.1;2.0;0;0;0;3\n")), FormatError);
}

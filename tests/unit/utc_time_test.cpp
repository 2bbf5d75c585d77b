#include "protocol/utc_time.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using pdr::protocol::iso_utc;
using pdr::protocol::parse_utc;

// Known instants: the epoch, a leap day, the last second ISO 8601 writes with four digits.
TEST(UtcTimeTest, IsoTextOfKnownInstants) {
  EXPECT_EQ(iso_utc(0), "1970-01-01T00:00:00.000Z");
  EXPECT_EQ(iso_utc(951782400.25), "2000-02-29T00:00:00.250Z");
  EXPECT_EQ(iso_utc(1798204849.125), "2026-12-25T13:20:49.125Z");
  EXPECT_EQ(iso_utc(pdr::protocol::kMaxUnixS), "9999-12-31T23:59:59.000Z");
  // Rounded to the millisecond as a whole: never a second of "59.1000".
  EXPECT_EQ(iso_utc(59.9996), "1970-01-01T00:01:00.000Z");
  for (double bad : {-1.0, pdr::protocol::kMaxUnixS + 1, std::nan(""), std::numeric_limits<double>::infinity()}) {
    EXPECT_FALSE(iso_utc(bad)) << bad;
  }
}

TEST(UtcTimeTest, ParsesIsoWithItsZoneAndUnixSeconds) {
  EXPECT_EQ(parse_utc("2026-12-25T13:20:49Z"), 1798204849.0);
  EXPECT_EQ(parse_utc("2026-12-25T13:20:49.125Z"), 1798204849.125);
  EXPECT_EQ(parse_utc("2026-12-25T14:20:49+01:00"), 1798204849.0);
  EXPECT_EQ(parse_utc("2026-12-25T08:20:49-05:00"), 1798204849.0);
  EXPECT_EQ(parse_utc("2000-02-29T00:00:00Z"), 951782400.0);
  EXPECT_EQ(parse_utc("1798204849.5"), 1798204849.5);
  EXPECT_EQ(parse_utc("0"), 0.0);
  // What iso_utc writes reads back.
  EXPECT_EQ(parse_utc(*iso_utc(1798204849.125)), 1798204849.125);
}

TEST(UtcTimeTest, RefusesTimesWithoutAZoneAndImpossibleDates) {
  for (const char* bad :
       {"", "2026-12-25T13:20:49", "2026-12-25", "2026-02-29T00:00:00Z", "2026-13-01T00:00:00Z", "2026-12-25T24:00:00Z",
        "2026-12-25T13:60:00Z", "2026-12-25T13:20:49.Z", "2026-12-25T13:20:49Zjunk", "1969-12-31T23:59:59Z", "-1",
        "nan", "inf", "1e400", "yesterday", "2026-12-25T13:20:49+1:00"}) {
    EXPECT_FALSE(parse_utc(bad)) << bad;
  }
}

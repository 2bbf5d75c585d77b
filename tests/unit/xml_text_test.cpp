#include "protocol/xml_text.hpp"

#include <gtest/gtest.h>

TEST(XmlTextTest, EscapesTheFiveReservedCharactersAndNothingElse) {
  EXPECT_EQ(pdr::protocol::xml_text(R"(<a href="x">Tom & 'Jerry'</a>)"),
            "&lt;a href=&quot;x&quot;&gt;Tom &amp; &apos;Jerry&apos;&lt;/a&gt;");
  EXPECT_EQ(pdr::protocol::xml_text("Café 3 m"), "Café 3 m");
  EXPECT_EQ(pdr::protocol::xml_text(""), "");
}

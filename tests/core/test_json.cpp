#include <gtest/gtest.h>

#include <string>

#include "ffmpc/core/json.hpp"

namespace {

TEST(JsonString, QuotesPlainText) {
  EXPECT_EQ(ffmpc::json_string("contact"), "\"contact\"");
}

TEST(JsonString, EscapesQuotesBackslashesAndControlCharacters) {
  EXPECT_EQ(ffmpc::json_string("a\"b\\c"), "\"a\\\"b\\\\c\"");
  EXPECT_EQ(ffmpc::json_string("l1\nl2\tx\r"), "\"l1\\nl2\\tx\\r\"");
  EXPECT_EQ(ffmpc::json_string(std::string("\x01\x1f", 2)), "\"\\u0001\\u001f\"");
}

TEST(JsonString, KeepsUtf8AndEmbeddedNul) {
  EXPECT_EQ(ffmpc::json_string("λ_z"), "\"λ_z\"");
  EXPECT_EQ(ffmpc::json_string(std::string("a\0b", 3)), "\"a\\u0000b\"");
}

}  // namespace

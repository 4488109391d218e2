#include <gtest/gtest.h>

#include <cstdlib>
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

namespace {

using ffmpc::JsonValue;
using ffmpc::parse_json;

// What json_string writes, parse_json reads back.
TEST(ParseJson, ReadsWhatTheWritersWrite) {
  const std::string text = "{\"name\": " + ffmpc::json_string("a\"b\\c\n\x01λ") +
                           ", \"list\": [1, -2.5e-3, true, false, null, []], \"empty\": {}}";
  auto v = parse_json(text, "x.json");
  ASSERT_TRUE(v) << v.error().to_string();
  ASSERT_NE(v->find("name"), nullptr);
  EXPECT_EQ(*v->find("name")->string(), "a\"b\\c\n\x01λ");
  const JsonValue::Array& list = *v->find("list")->array();
  ASSERT_EQ(list.size(), 6U);
  EXPECT_EQ(*list[0].number(), 1.0);
  EXPECT_EQ(*list[1].number(), -2.5e-3);
  EXPECT_TRUE(*list[2].boolean());
  EXPECT_FALSE(*list[3].boolean());
  EXPECT_TRUE(list[4].is_null());
  EXPECT_TRUE(list[5].array()->empty());
  EXPECT_TRUE(v->find("empty")->object()->empty());
  EXPECT_EQ(v->find("missing"), nullptr);
  EXPECT_EQ(list[0].find("x"), nullptr);  // not an object
}

// A number in its shortest round-trip form reads back to the same double: the tables of a
// merged study equal a one-machine run's to the last digit.
TEST(ParseJson, NumbersReadBackToTheSameDouble) {
  for (const char* text :
       {"0.1", "1.4000000000000001", "2.2250738585072014e-308", "-1e+300", "12.256789012345678"}) {
    auto v = parse_json(text, "n.json");
    ASSERT_TRUE(v) << text;
    EXPECT_EQ(*v->number(), std::strtod(text, nullptr)) << text;
  }
}

TEST(ParseJson, ErrorsNameTheFileLineAndColumn) {
  const auto error = [](const std::string& text) {
    auto v = parse_json(text, "bad.json");
    EXPECT_FALSE(v) << text;
    return v ? std::string() : v.error().to_string();
  };
  EXPECT_EQ(error("{\n  \"a\": [1,\n  }"), "bad.json:3:3: error: invalid JSON: expected a value");
  EXPECT_EQ(error("{\"a\": 1, \"a\": 2}"),
            "bad.json:1:10: error: invalid JSON: the key \"a\" is repeated");
  EXPECT_EQ(error("[1] 2"),
            "bad.json:1:5: error: invalid JSON: unexpected text after the JSON value");
  EXPECT_EQ(error("\"open"),
            "bad.json:1:6: error: invalid JSON: a string without its closing quote");
  EXPECT_EQ(error("1."), "bad.json:1:3: error: invalid JSON: expected a digit after '.'");
  EXPECT_EQ(error(""), "bad.json:1:1: error: invalid JSON: unexpected end of the file");
  // Deep nesting is refused, not a stack overflow.
  EXPECT_NE(error(std::string(100000, '[')).find("nested too deeply"), std::string::npos);
}

}  // namespace

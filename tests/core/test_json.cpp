#include "ffmpc/core/json.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

namespace {

using ffmpc::Json;

// Objects list their keys in the order the writer added them, not sorted.
TEST(DumpJson, KeepsTheInsertionOrderOfKeys) {
  Json o;
  o["zeta"] = 1;
  o["alpha"] = 2;
  o["mid"] = {{"b", 1}, {"a", 2}};
  const std::string text = ffmpc::dump_json(o, -1);
  EXPECT_EQ(text, R"({"zeta":1,"alpha":2,"mid":{"b":1,"a":2}})");  // json-by-hand: exact text
}

TEST(DumpJson, WritesNanAndInfinitiesAsNull) {
  const Json a = {std::nan(""), std::numeric_limits<double>::infinity(),
                  -std::numeric_limits<double>::infinity(), 1.5};
  EXPECT_EQ(ffmpc::dump_json(a, -1), "[null,null,null,1.5]");
}

// A path of arbitrary bytes (Linux allows any but '/' and NUL) still makes valid JSON: each
// invalid byte becomes U+FFFD, the rest is kept.
TEST(DumpJson, ReplacesInvalidUtf8SoThatTheTextParses) {
  const std::string path = "/tmp/run\xff\xfe-\xc3(x/\xce\xbb";  // 0xff 0xfe, a cut 2-byte, λ
  const std::string text = ffmpc::dump_json(Json{{"file", path}});
  auto back = ffmpc::parse_json(text, "t.json");
  ASSERT_TRUE(back) << back.error().to_string();
  EXPECT_EQ((*back)["file"].get<std::string>(),
            "/tmp/run\xef\xbf\xbd\xef\xbf\xbd-\xef\xbf\xbd(x/\xce\xbb");
}

TEST(DumpJson, EscapesQuotesBackslashesAndControlCharacters) {
  EXPECT_EQ(ffmpc::dump_json(Json(std::string("a\"b\\c\n\x01\0z", 9)), -1),
            R"("a\"b\\c\n\u0001\u0000z")");
}

// A number in its shortest round-trip form reads back to the same double: the tables of a
// merged study equal a one-machine run's to the last digit.
TEST(ParseJson, NumbersReadBackToTheSameDouble) {
  for (const double x : {0.1, 1.4000000000000001, 2.2250738585072014e-308, -1e300,
                         12.256789012345678, 1.0 / 3.0, 5e-324}) {
    auto v = ffmpc::parse_json(ffmpc::dump_json(Json(x)), "n.json");
    ASSERT_TRUE(v);
    EXPECT_EQ(v->get<double>(), x) << ffmpc::dump_json(Json(x));
  }
}

TEST(ParseJson, ReadsBackWhatItWroteWithTheSameKeyOrder) {
  const Json o = {{"name", "a\"b\\c\n\x01λ"},
                  {"list", {1, -2.5e-3, true, false, nullptr, Json::array()}},
                  {"empty", Json::object()}};
  auto v = ffmpc::parse_json(ffmpc::dump_json(o), "x.json");
  ASSERT_TRUE(v) << v.error().to_string();
  EXPECT_EQ(*v, o);
  EXPECT_EQ(ffmpc::dump_json(*v), ffmpc::dump_json(o));
}

TEST(ParseJson, ErrorsNameTheFileLineAndColumn) {
  const auto error = [](const std::string& text) {
    auto v = ffmpc::parse_json(text, "bad.json");
    EXPECT_FALSE(v) << text;
    return v ? std::string() : v.error().to_string();
  };
  EXPECT_EQ(error("{\n  \"a\": [1,\n  }"),  // json-by-hand: broken on purpose
            "bad.json:3:3: error: invalid JSON: syntax error while parsing value - unexpected "
            "'}'; expected '[', '{', or a literal");
  EXPECT_EQ(error("[1] 2"),
            "bad.json:1:5: error: invalid JSON: syntax error while parsing value - unexpected "
            "number literal; expected end of input");
  EXPECT_NE(error("\"open").find("bad.json:1:5: error: invalid JSON: syntax error while parsing "
                                 "value - invalid string: missing closing quote"),
            std::string::npos);
  EXPECT_NE(error("").find("bad.json:1:1: error: invalid JSON"), std::string::npos);
  // Deep nesting is a parse of its own stack, not a recursion that overflows ours.
  EXPECT_NE(error(std::string(100000, '[')).find("bad.json:1:"), std::string::npos);
}

TEST(ReadJson, NamesAFileThatCannotBeRead) {
  auto v = ffmpc::read_json("/nonexistent/summary.json");
  ASSERT_FALSE(v);
  EXPECT_NE(v.error().to_string().find("/nonexistent/summary.json"), std::string::npos);
}

TEST(WriteJson, WritesTheTextAndANewline) {
  const auto file = std::filesystem::temp_directory_path() / "ffmpc-test-write-json.json";
  ASSERT_TRUE(ffmpc::write_json(file, Json{{"a", 1}}));
  std::ifstream in(file);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(text, "{\n  \"a\": 1\n}\n");  // json-by-hand: the exact text write_json gives
  auto back = ffmpc::read_json(file);
  ASSERT_TRUE(back);
  EXPECT_EQ((*back)["a"], 1);
  std::filesystem::remove(file);
}

}  // namespace

// The JSON front end of the readers (core/json_text.h): every refusal becomes one located
// error (syntax, depth, overflowing numbers, repeated keys), never an exception.
#include "core/json_text.h"

#include <gtest/gtest.h>

#include <string>

namespace headmotion::internal {
namespace {

TEST(JsonLineColumn, CountsLinesAndBytesFromOne) {
  const std::string text = "ab\ncd\n\nx";
  EXPECT_EQ(JsonLineColumn(text, 0), "line 1, column 1");
  EXPECT_EQ(JsonLineColumn(text, 1), "line 1, column 2");
  EXPECT_EQ(JsonLineColumn(text, 2), "line 1, column 3");  // The newline itself.
  EXPECT_EQ(JsonLineColumn(text, 3), "line 2, column 1");
  EXPECT_EQ(JsonLineColumn(text, 7), "line 4, column 1");
  EXPECT_EQ(JsonLineColumn(text, 1000), "line 4, column 2");  // Clamped to the end.
  EXPECT_EQ(JsonLineColumn("", 0), "line 1, column 1");
}

TEST(JsonLineColumn, CrlfAndLoneCrEndLinesAsLfDoes) {
  EXPECT_EQ(JsonLineColumn("ab\r\ncd", 4), "line 2, column 1");
  EXPECT_EQ(JsonLineColumn("ab\rcd", 4), "line 2, column 2");
  EXPECT_EQ(JsonLineColumn("a\r\r\nb", 4), "line 3, column 1");
}

TEST(ParseJson, ParsesDocumentsOfEveryKind) {
  Result<nlohmann::json> doc = ParseJson(R"({"a": [1, 2.5, "x", null, true], "b": {}})", "f");
  ASSERT_TRUE(doc.ok()) << doc.error().ToString();
  EXPECT_EQ((*doc)["a"][1].get<double>(), 2.5);
  EXPECT_TRUE((*doc)["b"].is_object());
  for (const char* text : {"[]", "{}", "3", "\"s\"", "null", " \n[1]\n "}) {
    EXPECT_TRUE(ParseJson(text, "f").ok()) << text;
  }
}

TEST(ParseJson, SyntaxErrorsNameTheFileLineAndColumn) {
  Result<nlohmann::json> r = ParseJson("{\n  \"a\": 1,\n  \"b\" 2\n}", "take.json");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::kFormat);
  EXPECT_EQ(r.error().file, "take.json");
  EXPECT_EQ(r.error().location, "line 3, column 7");  // The '2' where ':' belongs.
  EXPECT_EQ(r.error().message.rfind("JSON syntax error", 0), 0u) << r.error().message;
  EXPECT_EQ(r.error().ToString().find('\n'), std::string::npos);
}

TEST(ParseJson, EveryMalformedTextIsAnErrorNotAnException) {
  for (const char* text : {"", "   ", "{", "}", "[1,", "[1 2]", "{\"a\"}", "{\"a\":}", "{a: 1}",
                           "[1,]", "'x'", "tru", "nul", "[\"unterminated]", "01", "1.", "-",
                           "[1] [2]", "{\"a\": 1,}", "\"\\x\""}) {
    Result<nlohmann::json> r = ParseJson(text, "bad.json");
    ASSERT_FALSE(r.ok()) << "'" << text << "'";
    EXPECT_EQ(r.error().code, ErrorCode::kFormat) << text;
    EXPECT_EQ(r.error().file, "bad.json") << text;
    EXPECT_FALSE(r.error().location.empty()) << text;
  }
}

TEST(ParseJson, TheLabelNamesTheTextInMessages) {
  JsonParseOptions options;
  options.label = "manifest";
  Result<nlohmann::json> r = ParseJson("[1,", "m.json", options);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().message.rfind("manifest syntax error", 0), 0u) << r.error().message;
}

TEST(ParseJson, NestingDeeperThanTheLimitIsRefusedBeforeParsing) {
  JsonParseOptions options;
  options.max_depth = 3;
  EXPECT_TRUE(ParseJson("[[[1]]]", "f", options).ok());
  EXPECT_TRUE(ParseJson("[[[1]], [[2]], {\"a\": [3]}]", "f", options).ok());
  Result<nlohmann::json> r = ParseJson("[[{\"a\": [1]}]]", "f", options);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().location, "line 1, column 9");  // The fourth opening bracket.
  EXPECT_NE(r.error().message.find("deeper than 3 levels"), std::string::npos);
  // Brackets inside strings, escaped quotes included, do not count.
  EXPECT_TRUE(ParseJson(R"(["[[[[", "\"{{{{"])", "f", options).ok());
  // The default limit stops a hostile file long before the parser's own recursion does.
  const std::string deep = std::string(100000, '[') + std::string(100000, ']');
  Result<nlohmann::json> hostile = ParseJson(deep, "f");
  ASSERT_FALSE(hostile.ok());
  EXPECT_EQ(hostile.error().location, "line 1, column 65");
}

TEST(ParseJson, NumbersOutOfRangeAreLocatedByTheirToken) {
  Result<nlohmann::json> r = ParseJson("{\n \"fps\": 1e999\n}", "f.json");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::kFormat);
  EXPECT_EQ(r.error().location, "line 2, column 9");
  EXPECT_NE(r.error().message.find("overflow"), std::string::npos) << r.error().message;
}

TEST(ParseJson, RepeatedKeysAreRefusedOnlyWhenAsked) {
  const std::string text = R"({"a": 1, "b": {"a": 2, "c": 3}, "a": 4})";
  Result<nlohmann::json> lenient = ParseJson(text, "f");
  ASSERT_TRUE(lenient.ok());
  EXPECT_EQ((*lenient)["a"], 4);  // nlohmann keeps the last.
  JsonParseOptions strict;
  strict.refuse_duplicate_keys = true;
  Result<nlohmann::json> r = ParseJson(text, "f.json", strict);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().file, "f.json");
  EXPECT_NE(r.error().message.find("key 'a' appears twice"), std::string::npos);
  EXPECT_EQ(r.error().location, "line 1, column 33");  // The second "a" of the outer object.
  // Keys are compared decoded; a colon inside a key is part of it.
  Result<nlohmann::json> escaped = ParseJson("{\"a:b\": 1,\n \"a\\u003ab\": 2}", "f", strict);
  ASSERT_FALSE(escaped.ok());
  EXPECT_EQ(escaped.error().location, "line 2, column 2");
  EXPECT_NE(escaped.error().message.find("key 'a:b' appears twice"), std::string::npos);
  // The same key in sibling or nested objects is no repetition.
  EXPECT_TRUE(ParseJson(R"({"a": {"a": 1}, "b": [{"x": 1}, {"x": 2}]})", "f", strict).ok());
}

TEST(ParseJson, ANulByteIsRefusedWhereItIs) {
  // nlohmann's parser would stop at the NUL and return the 1 before it.
  const std::string text("1\0{\"a\": 1, \"a\": 2}", 19);
  JsonParseOptions strict;
  strict.refuse_duplicate_keys = true;
  for (const JsonParseOptions& options : {JsonParseOptions{}, strict}) {
    Result<nlohmann::json> r = ParseJson(text, "n.json", options);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().location, "line 1, column 2");
    EXPECT_NE(r.error().message.find("NUL byte"), std::string::npos) << r.error().message;
  }
}

TEST(ParseJson, ByteBaseLocatesErrorsInsideAContainer) {
  JsonParseOptions options;
  options.byte_base = 1000;
  Result<nlohmann::json> r = ParseJson("[1, x]", "scene.glb", options);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().location, "byte 1004");
  options.max_depth = 1;
  Result<nlohmann::json> deep = ParseJson("[[1]]", "scene.glb", options);
  ASSERT_FALSE(deep.ok());
  EXPECT_EQ(deep.error().location, "byte 1001");
}

}  // namespace
}  // namespace headmotion::internal

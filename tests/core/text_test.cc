// The text helpers of core/text.h: whole-string number parsing (one case per refused input),
// the shortest round-trip formatting, trimming, splitting and case folding.
#include "headmotion/core/text.h"

#include <gtest/gtest.h>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace headmotion {
namespace {

TEST(ParseDouble, AcceptsWholeFiniteNumbers) {
  EXPECT_EQ(ParseDouble("0"), 0.0);
  EXPECT_EQ(ParseDouble("-0.5"), -0.5);
  EXPECT_EQ(ParseDouble("+2.25"), 2.25);
  EXPECT_EQ(ParseDouble("1e-3"), 1e-3);
  EXPECT_EQ(ParseDouble("1E3"), 1000.0);
  EXPECT_EQ(ParseDouble(".5"), 0.5);
  EXPECT_EQ(ParseDouble("  7.0\t\n"), 7.0);  // Surrounding white space is not part of it.
  EXPECT_EQ(ParseDouble("1.7976931348623157e308"), std::numeric_limits<double>::max());
}

TEST(ParseDouble, RefusesEverythingElse) {
  for (const char* text :
       {"",    "   ", "+",    "-",        "abc",   "1.5x",   "x1.5", "1 2", "1,5", "0x10", "nan",
        "NaN", "inf", "-inf", "infinity", "1e999", "-1e999", "++1",  "1e",  "e5",  "."}) {
    EXPECT_FALSE(ParseDouble(text).has_value()) << "'" << text << "'";
  }
}

TEST(ParseInt, AcceptsWholeBaseTenIntegers) {
  EXPECT_EQ(ParseInt("0"), 0);
  EXPECT_EQ(ParseInt("-17"), -17);
  EXPECT_EQ(ParseInt("+42"), 42);
  EXPECT_EQ(ParseInt(" 12 "), 12);
  EXPECT_EQ(ParseInt("007"), 7);  // Leading zeros are decimal, not octal.
  EXPECT_EQ(ParseInt("9223372036854775807"), std::numeric_limits<long long>::max());
  EXPECT_EQ(ParseInt("-9223372036854775808"), std::numeric_limits<long long>::min());
}

TEST(ParseInt, RefusesFractionsOverflowAndGarbage) {
  for (const char* text : {"", " ", "+", "-", "1.0", "1e3", "12a", "a12", "0x1f", "1 000",
                           "9223372036854775808", "-9223372036854775809", "++3"}) {
    EXPECT_FALSE(ParseInt(text).has_value()) << "'" << text << "'";
  }
}

TEST(FormatDouble, GivesTheShortestTextOfPrintfG) {
  EXPECT_EQ(FormatDouble(0.25), "0.25");
  EXPECT_EQ(FormatDouble(1e-5), "1e-05");
  EXPECT_EQ(FormatDouble(-3.0), "-3");
  EXPECT_EQ(FormatDouble(120.0), "120");
  EXPECT_EQ(FormatDouble(1.0 / 3.0), "0.333333333");
  EXPECT_EQ(FormatDouble(1.0 / 3.0, 3), "0.333");
  EXPECT_EQ(FormatDouble(123456.0, 2), "1.2e+05");
  // The same text as %.*g for a spread of magnitudes and digit counts.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> mantissa(-10.0, 10.0);
  std::uniform_int_distribution<int> exponent(-12, 12);
  std::uniform_int_distribution<int> digits(1, 17);
  for (int i = 0; i < 500; ++i) {
    const double value = mantissa(rng) * std::pow(10.0, exponent(rng));
    const int d = digits(rng);
    char expected[64];
    std::snprintf(expected, sizeof expected, "%.*g", d, value);
    EXPECT_EQ(FormatDouble(value, d), expected) << value << " with " << d << " digits";
  }
}

// FormatGeneral formats fixed notation from the exact binary value itself: it must give
// std::to_chars's text for every double and digit count, including those whose rounding is
// decided by the last bit, the ties, the powers of ten it may round up to, and the values
// it leaves to std::to_chars (exponent notation, subnormals, infinities).
TEST(FormatGeneral, GivesStdToCharsTextForEveryKindOfValue) {
  auto check = [](double value, int digits) {
    char want[64], got[kMaxGeneralChars];
    char* want_end =
        std::to_chars(want, want + sizeof want, value, std::chars_format::general, digits).ptr;
    char* got_end = FormatGeneral(value, digits, got);
    ASSERT_EQ(std::string(got, got_end), std::string(want, want_end))
        << std::hexfloat << value << " with " << digits << " digits";
  };
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> log_magnitude(-8.0, 20.0);
  std::uniform_int_distribution<int> digits(1, 17);
  for (int i = 0; i < 200000; ++i) {
    const double value = std::pow(10.0, log_magnitude(rng));
    check((i & 1) ? -value : value, digits(rng));
    check(static_cast<float>(value), digits(rng));  // The tracker's floats, widened.
  }
  for (int k = 0; k < 100000; ++k) check(0.02083333333333 + k / 120.0, 10);  // Frame times.
  // Exact ties (dyadic values with few digits), the neighbours of powers of ten, and the
  // values just below a rounding up to the next power.
  for (int i = 1; i < 4000; ++i) {
    for (int d = 1; d <= 17; ++d) {
      check(i / 8.0, d);
      check(i / 1024.0, d);
    }
  }
  for (int k = -10; k <= 20; ++k) {
    const double power = std::pow(10.0, k);
    for (int d = 1; d <= 17; ++d) {
      for (double v : {power, std::nextafter(power, 0.0), std::nextafter(power, 1e300),
                       0.95 * power, 0.9999999 * power, 9.5 * power, 0.5 * power}) {
        check(v, d);
        check(-v, d);
      }
    }
  }
  for (double v :
       {0.0, -0.0, 5e-324, 2.2250738585072014e-308, 1e-300, 1e300, 1.7976931348623157e308,
        std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
        std::numeric_limits<double>::quiet_NaN(), 0.0001, 0.00009999999999, 123456.0}) {
    for (int d = 1; d <= 17; ++d) check(v, d);
  }
}

TEST(FormatDouble, SeventeenDigitsRoundTripThroughParseDouble) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> value(-1e6, 1e6);
  for (int i = 0; i < 1000; ++i) {
    const double x = value(rng);
    EXPECT_EQ(ParseDouble(FormatDouble(x, 17)), x);
  }
}

TEST(Trim, RemovesWhiteSpaceAtBothEndsOnly) {
  EXPECT_EQ(Trim("  a b \t\r\n"), "a b");
  EXPECT_EQ(Trim("x"), "x");
  EXPECT_EQ(Trim(""), "");
  EXPECT_EQ(Trim(" \t\n\v\f\r"), "");
  const std::string_view text = "  inner  ";
  const std::string_view trimmed = Trim(text);
  EXPECT_EQ(trimmed.data(), text.data() + 2);  // A view into the text, not a copy.
}

TEST(Split, KeepsEmptyFieldsAndTheLastOne) {
  using V = std::vector<std::string_view>;
  EXPECT_EQ(Split("a,b,c", ','), (V{"a", "b", "c"}));
  EXPECT_EQ(Split("a,,c,", ','), (V{"a", "", "c", ""}));
  EXPECT_EQ(Split(",", ','), (V{"", ""}));
  EXPECT_EQ(Split("", ','), (V{""}));
  EXPECT_EQ(Split("no separator", ','), (V{"no separator"}));
  EXPECT_EQ(Split("a b", ' '), (V{"a", "b"}));
}

TEST(SplitLines, EndsLinesAtLfCrlfAndLoneCr) {
  using V = std::vector<std::string_view>;
  EXPECT_EQ(SplitLines("a\nb\r\nc\rd"), (V{"a", "b", "c", "d"}));
  EXPECT_EQ(SplitLines("a\r\n"), (V{"a", ""}));
  EXPECT_EQ(SplitLines("a\r\r\nb"), (V{"a", "", "b"}));
  EXPECT_EQ(SplitLines("\n\r"), (V{"", "", ""}));
  EXPECT_EQ(SplitLines(""), (V{""}));
}

TEST(ToLower, FoldsAsciiLettersOnly) {
  EXPECT_EQ(ToLower("BVH File.C3D"), "bvh file.c3d");
  EXPECT_EQ(ToLower("already lower 123"), "already lower 123");
  EXPECT_EQ(ToLower(""), "");
  EXPECT_EQ(ToLower("\xC3\x89T\xC3\x89"), "\xC3\x89t\xC3\x89");  // UTF-8 bytes pass through.
}

TEST(EndsWith, ComparesTheExactSuffix) {
  EXPECT_TRUE(EndsWith("take.bvh", ".bvh"));
  EXPECT_TRUE(EndsWith("take.bvh", ""));
  EXPECT_TRUE(EndsWith(".bvh", ".bvh"));
  EXPECT_FALSE(EndsWith("take.BVH", ".bvh"));  // Case matters; callers lower first.
  EXPECT_FALSE(EndsWith("bvh", ".bvh"));
  EXPECT_FALSE(EndsWith("", "x"));
}

}  // namespace
}  // namespace headmotion

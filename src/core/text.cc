#include "headmotion/core/text.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>

namespace headmotion {

std::optional<double> ParseDouble(std::string_view text) {
  text = Trim(text);
  if (text.empty()) return std::nullopt;
  if (text.front() == '+') text.remove_prefix(1);
  double value = 0.0;
  auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || ptr != text.data() + text.size() || !std::isfinite(value)) {
    return std::nullopt;
  }
  return value;
}

std::optional<long long> ParseInt(std::string_view text) {
  text = Trim(text);
  if (text.empty()) return std::nullopt;
  if (text.front() == '+') text.remove_prefix(1);
  long long value = 0;
  auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || ptr != text.data() + text.size()) return std::nullopt;
  return value;
}

namespace {

__extension__ typedef unsigned __int128 U128;  // GCC's and Clang's, on 64-bit targets.

// 10^0 .. 10^19, all that 64 bits hold.
constexpr std::array<uint64_t, 20> kPowersOfTen = [] {
  std::array<uint64_t, 20> powers{};
  uint64_t power = 1;
  for (uint64_t& p : powers) {
    p = power;
    power *= 10;  // Wraps after the last, unused.
  }
  return powers;
}();

// `digits` significant digits of |value| as n (10^(digits - 1) <= n < 10^digits) and the
// decimal exponent e of its first digit, rounded from the exact binary value, ties to even,
// as printf rounds; false where fixed notation does not apply (-4 <= e < digits) or the
// value's scale is beyond 128-bit arithmetic (left to std::to_chars).
bool FixedDigits(uint64_t bits, int digits, uint64_t* n, int* e) {
  const int biased = static_cast<int>((bits >> 52) & 0x7ff);
  const uint64_t m = (bits & ((uint64_t{1} << 52) - 1)) | (uint64_t{1} << 52);
  const int shift = 1075 - biased;  // |value| = m * 2^-shift
  if (biased == 0 || biased == 0x7ff || shift <= 0 || shift >= 128) return false;
  // |value| lies in [2^b, 2^(b + 1)) with b = biased - 1023, so its exponent is
  // floor(b log10 2) or one more; a wrong guess shows in the count of q's digits.
  int exponent = ((biased - 1023) * 1233) >> 12;
  for (int guess = 0; guess < 3; ++guess) {
    const int k = digits - 1 - exponent;  // q = |value| * 10^k has `digits` digits.
    if (exponent < -4 || exponent >= digits || k > 19) return false;
    const U128 product = static_cast<U128>(m) * kPowersOfTen[k];
    U128 q = product >> shift;
    if (q >= kPowersOfTen[digits]) {
      ++exponent;
      continue;
    }
    if (q < kPowersOfTen[digits - 1]) {
      --exponent;
      continue;
    }
    const U128 rest = product - (q << shift), half = U128{1} << (shift - 1);
    if (rest > half || (rest == half && (q & 1) != 0)) ++q;
    if (q == kPowersOfTen[digits]) {  // Rounded up to the next power of ten.
      q = kPowersOfTen[digits - 1];
      if (++exponent >= digits) return false;
    }
    *n = static_cast<uint64_t>(q);
    *e = exponent;
    return true;
  }
  return false;
}

}  // namespace

char* FormatGeneral(double value, int digits, char* out) {
  const int p = std::clamp(digits, 1, 17);
  uint64_t bits = 0;
  std::memcpy(&bits, &value, sizeof bits);
  const bool negative = (bits >> 63) != 0;
  if ((bits << 1) == 0) {  // +-0
    if (negative) *out++ = '-';
    *out++ = '0';
    return out;
  }
  uint64_t n = 0;
  int e = 0;
  if (!FixedDigits(bits, p, &n, &e)) {
    return std::to_chars(out, out + kMaxGeneralChars, value, std::chars_format::general, p).ptr;
  }
  char digit[20];
  for (int i = p - 1; i >= 0; --i) {
    digit[i] = static_cast<char>('0' + n % 10);
    n /= 10;
  }
  // Fixed notation with p - 1 - e decimals, without trailing zeros (nor a bare point).
  const int whole = e + 1;  // Digits before the point (none when e < 0).
  int last = p - 1;
  while (last >= std::max(whole, 1) && digit[last] == '0') --last;
  if (negative) *out++ = '-';
  if (whole <= 0) {
    *out++ = '0';
    *out++ = '.';
    for (int i = 0; i < -whole; ++i) *out++ = '0';
    return std::copy(digit, digit + last + 1, out);
  }
  out = std::copy(digit, digit + whole, out);
  if (last >= whole) {
    *out++ = '.';
    out = std::copy(digit + whole, digit + last + 1, out);
  }
  return out;
}

std::string FormatDouble(double value, int digits) {
  // Same text as printf's %.*g, several times faster (no locale, no parsing of a format).
  if (digits > 17) {
    char buffer[64];
    auto [end, ec] =
        std::to_chars(buffer, buffer + sizeof buffer, value, std::chars_format::general, digits);
    if (ec != std::errc()) return "nan";
    return std::string(buffer, end);
  }
  char buffer[kMaxGeneralChars];
  return std::string(buffer, FormatGeneral(value, digits, buffer));
}

std::string_view Trim(std::string_view text) {
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.front()))) {
    text.remove_prefix(1);
  }
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back()))) {
    text.remove_suffix(1);
  }
  return text;
}

std::vector<std::string_view> Split(std::string_view text, char separator) {
  std::vector<std::string_view> parts;
  size_t start = 0;
  while (true) {
    size_t end = text.find(separator, start);
    if (end == std::string_view::npos) {
      parts.push_back(text.substr(start));
      return parts;
    }
    parts.push_back(text.substr(start, end - start));
    start = end + 1;
  }
}

std::vector<std::string_view> SplitLines(std::string_view text) {
  std::vector<std::string_view> lines;
  size_t start = 0;
  for (size_t i = 0; i < text.size(); ++i) {
    if (text[i] != '\n' && text[i] != '\r') continue;
    lines.push_back(text.substr(start, i - start));
    if (text[i] == '\r' && i + 1 < text.size() && text[i + 1] == '\n') ++i;
    start = i + 1;
  }
  lines.push_back(text.substr(start));
  return lines;
}

std::string ToLower(std::string_view text) {
  std::string out(text);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

bool EndsWith(std::string_view text, std::string_view suffix) {
  return text.size() >= suffix.size() && text.substr(text.size() - suffix.size()) == suffix;
}

namespace {

// Length of the well-formed UTF-8 sequence starting at text[i] (0 when it is not one).
size_t Utf8Length(std::string_view text, size_t i) {
  const auto b = static_cast<unsigned char>(text[i]);
  size_t n = 0;
  if (b >= 0xC2 && b <= 0xDF)
    n = 2;
  else if (b >= 0xE0 && b <= 0xEF)
    n = 3;
  else if (b >= 0xF0 && b <= 0xF4)
    n = 4;
  else
    return 0;
  if (i + n > text.size()) return 0;
  for (size_t k = 1; k < n; ++k) {
    if ((static_cast<unsigned char>(text[i + k]) & 0xC0) != 0x80) return 0;
  }
  return n;
}

}  // namespace

std::string EscapeForTerminal(std::string_view text) {
  static const char kHex[] = "0123456789abcdef";
  std::string out;
  out.reserve(text.size());
  for (size_t i = 0; i < text.size();) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c >= 0x20 && c < 0x7F) {
      out += static_cast<char>(c);
      ++i;
      continue;
    }
    if (c >= 0x80) {
      if (const size_t n = Utf8Length(text, i); n > 0) {
        out.append(text.substr(i, n));
        i += n;
        continue;
      }
    }
    switch (c) {
      case '\n':
        out += "\\n";
        break;
      case '\r':
        out += "\\r";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        out += "\\x";
        out += kHex[c >> 4];
        out += kHex[c & 15];
    }
    ++i;
  }
  return out;
}

std::string FormatByteSize(uint64_t bytes) {
  if (bytes < 1024) return std::to_string(bytes) + " bytes";
  const char* units[] = {"KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
  double value = static_cast<double>(bytes);
  int unit = -1;
  while (value >= 1024.0 && unit < 5) {
    value /= 1024.0;
    ++unit;
  }
  return FormatDouble(value, 3) + " " + units[unit];
}

std::string FormatOctalMode(unsigned mode) {
  char buffer[16];
  std::snprintf(buffer, sizeof buffer, "%04o", mode & 07777u);
  return buffer;
}

}  // namespace headmotion

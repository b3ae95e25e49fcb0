// headmotion core: small text helpers shared by the readers and writers.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace headmotion {

// Parses a whole string as a finite double ("1e-3", "-0.5"); nullopt on anything else.
std::optional<double> ParseDouble(std::string_view text);
// Parses a whole string as a base-10 integer; nullopt on anything else or on overflow.
std::optional<long long> ParseInt(std::string_view text);
// Formats a double with up to `digits` significant digits, shortest form ("0.25", "1e-05").
std::string FormatDouble(double value, int digits = 9);
// Writes FormatDouble's text for `digits` in [1, 17] (printf's %.*g, as std::to_chars with
// chars_format::general writes it) at `out`, which has room for kMaxGeneralChars, and
// returns its end.
// The numbers writers print most (fixed notation, up to 17 digits) are formatted from the
// exact binary value in integer arithmetic, about twice as fast as std::to_chars.
constexpr int kMaxGeneralChars = 32;
char* FormatGeneral(double value, int digits, char* out);
std::string_view Trim(std::string_view text);
std::vector<std::string_view> Split(std::string_view text, char separator);
// The lines of a text ended by LF, CRLF or a lone CR (classic Mac OS), without their ends; a
// text that ends with a line end gives an empty last line, as Split does.
std::vector<std::string_view> SplitLines(std::string_view text);
std::string ToLower(std::string_view text);
bool EndsWith(std::string_view text, std::string_view suffix);
// Text safe to print on one terminal line: control characters and bytes that are not UTF-8
// are written as escapes ("\n", "\t", "\x1b").
std::string EscapeForTerminal(std::string_view text);
// A byte count for people: "512 bytes", "1.5 MiB", "4 GiB".
std::string FormatByteSize(uint64_t bytes);
// File permission bits as chmod writes them: "0644".
std::string FormatOctalMode(unsigned mode);

}  // namespace headmotion

// Quoting pieces of an input file in messages; not part of the public API.
#pragma once

#include <string>
#include <string_view>

namespace headmotion::motion::internal {

// `text` as a short, printable token: at most 40 bytes (then "..."), and every control byte
// (below 0x20, and 0x7f) written as \xNN, so that a message never carries raw control
// characters or a whole line of a hostile file. UTF-8 names stay readable.
std::string PrintableToken(std::string_view text);
// PrintableToken in single quotes.
std::string QuoteToken(std::string_view text);

}  // namespace headmotion::motion::internal

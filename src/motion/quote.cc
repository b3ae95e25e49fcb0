#include "motion/quote.h"

namespace headmotion::motion::internal {

std::string PrintableToken(std::string_view text) {
  constexpr size_t kMax = 40;
  std::string out;
  for (char c : text.substr(0, kMax)) {
    auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || u == 0x7f) {
      static const char* kHex = "0123456789abcdef";
      out += "\\x";
      out += kHex[u >> 4];
      out += kHex[u & 15];
    } else {
      out += c;
    }
  }
  if (text.size() > kMax) out += "...";
  return out;
}

std::string QuoteToken(std::string_view text) { return "'" + PrintableToken(text) + "'"; }

}  // namespace headmotion::motion::internal

// Locating JSON errors for the readers that use nlohmann-json (motion JSON, glTF).
#pragma once

#include <algorithm>
#include <string>
#include <string_view>

namespace headmotion::motion::internal {

// "line L, column C" (1-based, columns count bytes) of a byte offset in `text`.
inline std::string JsonLineColumn(std::string_view text, size_t offset) {
  offset = std::min(offset, text.size());
  size_t line = 1, column = 1;
  for (size_t i = 0; i < offset; ++i) {
    if (text[i] == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
  }
  return "line " + std::to_string(line) + ", column " + std::to_string(column);
}

// Byte offset of an error nlohmann reports without one (a number out of range): the token
// it quotes, found in the text; npos when it quotes none or the token is not there.
inline size_t JsonTokenOffset(std::string_view text, const std::string& what) {
  const size_t open = what.find('\'');
  const size_t close = open == std::string::npos ? open : what.find('\'', open + 1);
  if (close == std::string::npos || close == open + 1) return std::string::npos;
  return text.find(std::string_view(what).substr(open + 1, close - open - 1));
}

}  // namespace headmotion::motion::internal

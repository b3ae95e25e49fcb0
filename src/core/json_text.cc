#include "core/json_text.h"

#include <algorithm>
#include <set>
#include <string>
#include <vector>

namespace headmotion::internal {
namespace {

using nlohmann::json;

// Offset of the first bracket that opens level max_depth + 1; npos when nesting stays within.
size_t TooDeepAt(std::string_view text, int max_depth) {
  int depth = 0;
  bool in_string = false;
  for (size_t i = 0; i < text.size(); ++i) {
    const char ch = text[i];
    if (in_string) {
      if (ch == '\\') {
        ++i;
      } else if (ch == '"') {
        in_string = false;
      }
    } else if (ch == '"') {
      in_string = true;
    } else if (ch == '{' || ch == '[') {
      if (++depth > max_depth) return i;
    } else if (ch == '}' || ch == ']') {
      --depth;
    }
  }
  return std::string_view::npos;
}

// Byte offset of an error nlohmann reports without one (a number out of range): the token it
// quotes, found in the text; npos when it quotes none or the token is not there.
size_t QuotedTokenOffset(std::string_view text, const std::string& what) {
  const size_t open = what.find('\'');
  const size_t close = open == std::string::npos ? open : what.find('\'', open + 1);
  if (close == std::string::npos || close == open + 1) return std::string::npos;
  return text.find(std::string_view(what).substr(open + 1, close - open - 1));
}

struct RepeatedKey {
  size_t at = std::string_view::npos;  // Offset of the key's opening quote.
  std::string key;                     // Decoded.
};

// The first key that repeats a key of its own object, in a text that is valid JSON; `at` is
// npos when there is none. Keys are compared decoded, so "a" and "\u0061" are the same key.
RepeatedKey FindRepeatedKey(std::string_view text) {
  struct Open {
    bool object;
    std::set<std::string> keys;
  };
  std::vector<Open> open;
  bool expect_key = false;
  for (size_t i = 0; i < text.size(); ++i) {
    const char ch = text[i];
    if (ch == '"') {
      const size_t start = i;
      for (++i; i < text.size() && text[i] != '"'; ++i) {
        if (text[i] == '\\') ++i;
      }
      if (expect_key && !open.empty() && open.back().object) {
        const std::string_view raw = text.substr(start, std::min(i + 1, text.size()) - start);
        const json decoded = json::parse(raw, nullptr, /*allow_exceptions=*/false);
        std::string key = decoded.is_string() ? decoded.get<std::string>()
                                              : std::string(raw.substr(1, raw.size() - 2));
        if (!open.back().keys.insert(key).second) return {start, std::move(key)};
      }
      expect_key = false;
    } else if (ch == '{' || ch == '[') {
      open.push_back({ch == '{', {}});
      expect_key = ch == '{';
    } else if (ch == '}' || ch == ']') {
      if (!open.empty()) open.pop_back();
      expect_key = false;
    } else if (ch == ',') {
      expect_key = !open.empty() && open.back().object;
    }
  }
  return {};
}

}  // namespace

std::string JsonLineColumn(std::string_view text, size_t offset) {
  offset = std::min(offset, text.size());
  size_t line = 1, column = 1;
  for (size_t i = 0; i < offset; ++i) {
    // LF, CRLF and a lone CR each end a line.
    if (text[i] == '\n' || (text[i] == '\r' && (i + 1 >= text.size() || text[i + 1] != '\n'))) {
      ++line;
      column = 1;
    } else if (text[i] == '\r') {
      // The CR of a CRLF: the LF ends the line.
    } else {
      ++column;
    }
  }
  return "line " + std::to_string(line) + ", column " + std::to_string(column);
}

Result<json> ParseJson(std::string_view text, const std::string& file,
                       const JsonParseOptions& options) {
  auto where = [&](size_t offset) {
    return options.byte_base ? "byte " + std::to_string(*options.byte_base + offset)
                             : JsonLineColumn(text, offset);
  };
  if (const size_t deep = TooDeepAt(text, options.max_depth); deep != std::string_view::npos) {
    return MakeError(
        ErrorCode::kFormat, file, where(deep),
        options.label + " nests deeper than " + std::to_string(options.max_depth) + " levels");
  }
  // JSON has no place for a NUL byte, and nlohmann's parser takes one for the end of the text
  // (so "1\0garbage" would read as 1).
  if (const size_t nul = text.find('\0'); nul != std::string_view::npos) {
    return MakeError(ErrorCode::kFormat, file, where(nul),
                     options.label + " text holds a NUL byte, which JSON does not allow");
  }
  json doc;
  try {
    doc = json::parse(text.begin(), text.end());
  } catch (const json::parse_error& e) {
    // e.byte is 1-based and points just past the offending character.
    std::string what = e.what();
    const size_t cut = what.find("syntax error");
    if (cut != std::string::npos) what = what.substr(cut);
    return MakeError(ErrorCode::kFormat, file, where(e.byte > 0 ? e.byte - 1 : 0),
                     options.label + " " + what);
  } catch (const json::exception& e) {
    // Numbers out of range come without an offset; their quoted token gives it.
    const size_t at = QuotedTokenOffset(text, e.what());
    return MakeError(ErrorCode::kFormat, file,
                     at == std::string::npos ? options.label + " text" : where(at),
                     options.label + ": " + e.what());
  }
  if (options.refuse_duplicate_keys) {
    if (const RepeatedKey repeated = FindRepeatedKey(text); repeated.at != std::string_view::npos) {
      return MakeError(ErrorCode::kFormat, file, where(repeated.at),
                       "key '" + repeated.key + "' appears twice in one object");
    }
  }
  return doc;
}

}  // namespace headmotion::internal

// Parsing JSON text for the readers built on nlohmann-json (corpus manifest, motion JSON,
// glTF): syntax errors, numbers out of range, nesting deeper than a limit and repeated keys all
// become one located error instead of an exception.
#pragma once

#include <cstddef>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>

#include "headmotion/core/result.h"

namespace headmotion::internal {

struct JsonParseOptions {
  // Names the text in messages: "<label> syntax error ...", "<label>: number overflow ...".
  std::string label = "JSON";
  // Deeper nesting of objects and arrays is refused before parsing; real files nest a few
  // levels.
  int max_depth = 64;
  // nlohmann keeps the last of repeated keys silently; a reader whose files are written by
  // hand refuses them as ambiguous.
  bool refuse_duplicate_keys = false;
  // Errors point at "line L, column C" of the text, or, when set, at "byte N" with N counted
  // from this offset (JSON held inside a binary container).
  std::optional<size_t> byte_base;
};

// "line L, column C" (1-based, columns count bytes) of a byte offset in `text`.
std::string JsonLineColumn(std::string_view text, size_t offset);

// Parses `text` (read from `file`, named in errors) as one JSON document.
Result<nlohmann::json> ParseJson(std::string_view text, const std::string& file,
                                 const JsonParseOptions& options = {});

}  // namespace headmotion::internal

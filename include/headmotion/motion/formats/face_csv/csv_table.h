// headmotion motion: the small CSV table reader behind the face-tracker importers.
//
// RFC 4180 style: comma-separated, a header row, fields optionally in double quotes ("" for a
// quote inside), LF or CRLF line ends, a UTF-8 byte-order mark ignored, blank lines skipped.
// Header names are trimmed (OpenFace writes ", pose_Rx") and looked up by name, never by
// position; every error names the line and the column:
//
//   Result<CsvTable> table = ParseCsv(text, "take.csv");
//   Result<size_t> yaw = table->RequireColumn("HeadYaw");
//   Result<double> v = table->Number(0, *yaw);   // "take.csv: line 2, column HeadYaw: ..."
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "headmotion/core/result.h"

namespace headmotion::motion {

struct CsvTable {
  std::string source;               // File name for error messages.
  std::vector<std::string> header;  // Trimmed column names.
  std::vector<std::vector<std::string>> rows;
  std::vector<int64_t> row_lines;  // 1-based line on which each row starts.

  // Column index by name: trimmed, case-insensitive. nullopt if absent.
  std::optional<size_t> Column(std::string_view name) const;
  // As Column, but a located error if the column is absent or its name is not unique.
  Result<size_t> RequireColumn(std::string_view name) const;
  // Cell (row, column) as a finite number, or an error naming line and column.
  Result<double> Number(size_t row, size_t column) const;
  // Cell as an integer.
  Result<long long> Integer(size_t row, size_t column) const;
  // "line 12, column HeadYaw"
  std::string Location(size_t row, size_t column) const;
};

// Parses the whole text. Limits guard against hostile input: at most `max_columns` columns.
Result<CsvTable> ParseCsv(std::string_view text, const std::string& source,
                          size_t max_columns = 100000);

// Reads a file whole and parses it.
Result<CsvTable> ReadCsvFile(const std::string& path);

}  // namespace headmotion::motion

#include "headmotion/motion/formats/face_csv/csv_table.h"

#include <cmath>

#include "headmotion/core/atomic_file.h"
#include "headmotion/core/text.h"
#include "motion/quote.h"

namespace headmotion::motion {

std::optional<size_t> CsvTable::Column(std::string_view name) const {
  std::string wanted = ToLower(Trim(name));
  for (size_t i = 0; i < header.size(); ++i) {
    if (ToLower(header[i]) == wanted) return i;
  }
  return std::nullopt;
}

Result<size_t> CsvTable::RequireColumn(std::string_view name) const {
  std::string wanted = ToLower(Trim(name));
  std::optional<size_t> found;
  for (size_t i = 0; i < header.size(); ++i) {
    if (ToLower(header[i]) != wanted) continue;
    if (found) {
      return MakeError(ErrorCode::kFormat, source, "line 1, column " + std::string(name),
                       "column name appears more than once in the header");
    }
    found = i;
  }
  if (!found) {
    return MakeError(ErrorCode::kNotFound, source, "line 1",
                     "no column '" + std::string(name) + "' in the header");
  }
  return *found;
}

std::string CsvTable::Location(size_t row, size_t column) const {
  std::string loc = "line " + std::to_string(row < row_lines.size() ? row_lines[row] : 0);
  if (column < header.size()) loc += ", column " + header[column];
  return loc;
}

Result<double> CsvTable::Number(size_t row, size_t column) const {
  const std::string& cell = rows[row][column];
  std::optional<double> v = ParseDouble(cell);
  if (!v) {
    return MakeError(ErrorCode::kFormat, source, Location(row, column),
                     internal::QuoteToken(cell) + " is not a finite number");
  }
  return *v;
}

Result<long long> CsvTable::Integer(size_t row, size_t column) const {
  const std::string& cell = rows[row][column];
  std::optional<long long> v = ParseInt(cell);
  if (!v) {
    // Some writers print integral columns as "12.0".
    std::optional<double> d = ParseDouble(cell);
    // The range first: converting a double outside long long's range is undefined.
    if (d && std::abs(*d) < 1e15 && *d == static_cast<double>(static_cast<long long>(*d))) {
      return static_cast<long long>(*d);
    }
    return MakeError(ErrorCode::kFormat, source, Location(row, column),
                     internal::QuoteToken(cell) + " is not an integer");
  }
  return *v;
}

Result<CsvTable> ParseCsv(std::string_view text, const std::string& source, size_t max_columns) {
  CsvTable table;
  table.source = source;
  if (text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);

  int64_t line = 1;
  size_t i = 0;
  bool have_header = false;
  while (i < text.size()) {
    // One record; it may span lines inside quotes.
    int64_t record_line = line;
    std::vector<std::string> fields;
    std::vector<bool> was_quoted;
    std::string field;
    bool quoted = false;       // The current field started with a quote.
    bool after_quote = false;  // Inside a quoted field, just after its closing quote.
    bool record_done = false;
    while (i < text.size() && !record_done) {
      char c = text[i];
      if (quoted && !after_quote) {
        if (c == '"') {
          if (i + 1 < text.size() && text[i + 1] == '"') {
            field += '"';
            i += 2;
            continue;
          }
          after_quote = true;
          ++i;
          continue;
        }
        if (c == '\n') ++line;
        field += c;
        ++i;
        continue;
      }
      if (c == ',') {
        fields.push_back(std::move(field));
        was_quoted.push_back(quoted);
        field.clear();
        quoted = after_quote = false;
        if (fields.size() > max_columns) {
          return MakeError(ErrorCode::kFormat, source, "line " + std::to_string(record_line),
                           "more than " + std::to_string(max_columns) + " columns");
        }
        ++i;
        continue;
      }
      if (c == '\r' && i + 1 < text.size() && text[i + 1] == '\n') {
        ++i;
        continue;
      }
      // LF, CRLF (above) and a lone CR (classic Mac OS exports) all end a record.
      if (c == '\n' || c == '\r') {
        ++line;
        ++i;
        record_done = true;
        continue;
      }
      if (after_quote) {
        if (c == ' ' || c == '\t') {
          ++i;
          continue;
        }
        return MakeError(
            ErrorCode::kFormat, source, "line " + std::to_string(line),
            "text after a closing quote in field " + std::to_string(fields.size() + 1));
      }
      if (c == '"' && Trim(field).empty()) {
        field.clear();
        quoted = true;
        ++i;
        continue;
      }
      field += c;
      ++i;
    }
    if (quoted && !after_quote) {
      return MakeError(ErrorCode::kFormat, source, "line " + std::to_string(record_line),
                       "quoted field is not closed before the end of the file");
    }
    fields.push_back(std::move(field));
    was_quoted.push_back(quoted);
    if (fields.size() == 1 && !quoted && Trim(fields[0]).empty()) continue;  // blank line
    for (size_t k = 0; k < fields.size(); ++k) {
      if (!was_quoted[k]) fields[k] = std::string(Trim(fields[k]));
    }
    if (!have_header) {
      table.header = std::move(fields);
      have_header = true;
      continue;
    }
    if (fields.size() != table.header.size()) {
      return MakeError(ErrorCode::kFormat, source, "line " + std::to_string(record_line),
                       "row has " + std::to_string(fields.size()) + " fields, the header has " +
                           std::to_string(table.header.size()));
    }
    table.rows.push_back(std::move(fields));
    table.row_lines.push_back(record_line);
  }
  if (!have_header) return MakeError(ErrorCode::kFormat, source, "line 1", "empty file");
  return table;
}

Result<CsvTable> ReadCsvFile(const std::string& path) {
  Result<std::string> text = ReadFileBytes(path);
  if (!text) return text.error();
  return ParseCsv(*text, path);
}

}  // namespace headmotion::motion

#include "cli_args.h"

#include <cmath>
#include <limits>

#include "command.h"
#include "headmotion/core/text.h"
#include "headmotion/live/sender.h"

namespace headmotion::cli {
namespace {

bool AllDigits(std::string_view s) {
  if (s.empty()) return false;
  for (char c : s) {
    if (c < '0' || c > '9') return false;
  }
  return true;
}

}  // namespace

CLI::Validator WholeNumber(long long lo, long long hi) {
  const std::string range = std::to_string(lo) + " to " + std::to_string(hi);
  return CLI::Validator(
      [lo, hi, range](std::string& text) -> std::string {
        std::string_view digits = text;
        if (!digits.empty() && (digits.front() == '-' || digits.front() == '+')) {
          digits.remove_prefix(1);
        }
        const std::optional<long long> v = AllDigits(digits) ? ParseInt(text) : std::nullopt;
        if (!v || *v < lo || *v > hi) {
          return "'" + EscapeForTerminal(text) + "' is not a whole number from " + range;
        }
        return {};
      },
      "INT in " + range);
}

CLI::Validator Unsigned64() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        std::string_view digits = text;
        if (!digits.empty() && digits.front() == '+') digits.remove_prefix(1);
        bool ok = AllDigits(digits) && digits.size() <= 20;
        if (ok && digits.size() == 20) ok = digits <= std::string_view("18446744073709551615");
        if (!ok) {
          return "'" + EscapeForTerminal(text) +
                 "' is not a whole number from 0 to 18446744073709551615";
        }
        return {};
      },
      "UINT64");
}

CLI::Validator Number(double lo, double hi) {
  std::string range;
  if (hi == std::numeric_limits<double>::infinity()) {
    range = "a number of at least " + FormatDouble(lo, 6);
  } else {
    range = "a number from " + FormatDouble(lo, 6) + " to " + FormatDouble(hi, 6);
  }
  return CLI::Validator(
      [lo, hi, range](std::string& text) -> std::string {
        const std::optional<double> v = ParseDouble(text);
        if (!v || *v < lo || *v > hi) return "'" + EscapeForTerminal(text) + "' is not " + range;
        return {};
      },
      "NUMBER");
}

int CheckFiles(const std::vector<FileUse>& files) {
  Status distinct = CheckDistinctFiles(files);
  return distinct ? 0 : ReportError(distinct.error());
}

Result<ReadableInput> OpenAudioArgument(const std::string& path) {
  return ReadableInput::Open(path, kMaxAudioStreamBytes);
}

void AddSenderOutputs(const std::vector<std::string>& urls, std::vector<FileUse>& files) {
  for (const std::string& url : urls) {
    Result<live::SenderUrl> parsed = live::ParseSenderUrl(url);
    if (parsed && parsed->scheme == live::Scheme::kJsonl && parsed->path != "-") {
      files.push_back({parsed->path, "the output (--send " + url + ")", true});
    }
  }
}

}  // namespace headmotion::cli

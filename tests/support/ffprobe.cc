#include "support/ffprobe.h"

#include <cstdio>
#include <cstdlib>
#include <sstream>

namespace headmotion::testing {

namespace {

// `text` as one single-quoted shell word, whatever it contains.
std::string ShellQuoted(const std::string& text) {
  std::string quoted = "'";
  for (char c : text) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

}  // namespace

bool HaveFfmpeg() { return std::system("ffmpeg -version > /dev/null 2>&1") == 0; }

std::map<std::string, std::string> Ffprobe(const std::filesystem::path& file) {
  std::map<std::string, std::string> fields;
  const std::string cmd =
      "ffprobe -v error -show_entries "
      "stream=codec_type,codec_name,nb_frames,duration,width,height,pix_fmt:"
      "format=duration -of flat " +
      ShellQuoted(file.string());
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) return fields;
  std::string output;
  char buffer[4096];
  for (size_t n; (n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0;) output.append(buffer, n);
  pclose(pipe);
  // The flat writer prints one `key=value` per line, strings in double quotes.
  std::istringstream lines(output);
  for (std::string line; std::getline(lines, line);) {
    const size_t eq = line.find('=');
    if (eq == std::string::npos) continue;
    std::string key = line.substr(0, eq), value = line.substr(eq + 1);
    if (value.size() >= 2 && value.front() == '"' && value.back() == '"') {
      value = value.substr(1, value.size() - 2);
    }
    // "streams.stream.0.codec_type" -> "stream.0.codec_type"
    if (key.rfind("streams.", 0) == 0) key.erase(0, 8);
    fields[key] = value;
  }
  return fields;
}

}  // namespace headmotion::testing

// Shared helpers for the test suite.
#pragma once

#include <filesystem>
#include <numbers>
#include <string>
#include <vector>

namespace headmotion::testing {

// Absolute path of a file under ../shared (the reference data), e.g. "pitch/fda_ue/rl001.wav".
std::string SharedPath(const std::string& relative);
// True when the shared reference folder is present; tests on real data skip otherwise.
bool HaveShared();
// The LibriVox clip of Debian's pocketsphinx-testdata that the demo and the CLI tests use;
// tests skip when the package is not installed.
inline constexpr const char* kLibriVoxClip =
    "/usr/share/pocketsphinx/test/data/librivox/sense_and_sensibility_01_austen_64kb-0870.wav";
inline constexpr double kPi = std::numbers::pi;
inline constexpr double kRadiansPerDegree = kPi / 180.0;
inline constexpr double kDegreesPerRadian = 180.0 / kPi;

// True when the process has no child left, running or unreaped: what a test of code that runs
// child processes (ffmpeg, a shell) checks after each run.
bool NoChildProcesses();

// A fresh, empty folder unique to the calling test; removed when the process exits cleanly.
std::filesystem::path TempDir();

struct CommandResult {
  int exit_code = -1;
  std::string out;  // stdout
  std::string err;  // stderr
};
// Runs the headmotion CLI with `args` (no shell involved) and captures its output.
CommandResult RunCli(const std::vector<std::string>& args);
// The same with standard input read from `stdin_path` (a file or a FIFO).
CommandResult RunCliWithInput(const std::vector<std::string>& args, const std::string& stdin_path);
// The built headmotion binary.
std::string CliPath();

std::string ReadFile(const std::filesystem::path& path);
// Every file in `dir` whose name starts with '.': the temporaries a write leaves behind.
std::vector<std::string> HiddenFiles(const std::filesystem::path& dir);
void WriteFile(const std::filesystem::path& path, const std::string& bytes);

}  // namespace headmotion::testing

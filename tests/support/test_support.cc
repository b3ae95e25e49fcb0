#include "support/test_support.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <fstream>
#include <sstream>

namespace headmotion::testing {
namespace fs = std::filesystem;

std::string SharedPath(const std::string& relative) {
  return (fs::path(HEADMOTION_SHARED_DIR) / relative).lexically_normal().string();
}

bool HaveShared() { return fs::is_directory(HEADMOTION_SHARED_DIR); }

fs::path TempDir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string name = info ? std::string(info->test_suite_name()) + "." + info->name() : "test";
  for (char& c : name) {
    if (c == '/') c = '_';
  }
  fs::path dir = fs::temp_directory_path() / ("headmotion-test-" + std::to_string(getpid())) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<std::string> HiddenFiles(const fs::path& dir) {
  std::vector<std::string> hidden;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().filename().string().front() == '.') hidden.push_back(e.path().string());
  }
  return hidden;
}

void WriteFile(const fs::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

std::string CliPath() { return HEADMOTION_CLI_PATH; }

bool NoChildProcesses() {
  int status;
  return waitpid(-1, &status, WNOHANG) == -1 && errno == ECHILD;
}

CommandResult RunCli(const std::vector<std::string>& args) { return RunCliWithInput(args, ""); }

CommandResult RunCliWithInput(const std::vector<std::string>& args, const std::string& stdin_path) {
  CommandResult result;
  fs::path dir = fs::temp_directory_path() / ("headmotion-cli-" + std::to_string(getpid()));
  fs::create_directories(dir);
  static int counter = 0;
  std::string tag = std::to_string(counter++);
  fs::path out_path = dir / ("out" + tag), err_path = dir / ("err" + tag);
  pid_t pid = fork();
  if (pid == 0) {
    FILE* o = std::freopen(out_path.c_str(), "w", stdout);
    FILE* e = std::freopen(err_path.c_str(), "w", stderr);
    if (!o || !e) _exit(127);
    if (!stdin_path.empty() && !std::freopen(stdin_path.c_str(), "r", stdin)) _exit(127);
    std::vector<char*> argv;
    std::string cli = HEADMOTION_CLI_PATH;
    argv.push_back(cli.data());
    std::vector<std::string> copy = args;
    for (auto& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(cli.c_str(), argv.data());
    _exit(127);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  result.out = ReadFile(out_path);
  result.err = ReadFile(err_path);
  fs::remove(out_path);
  fs::remove(err_path);
  return result;
}

}  // namespace headmotion::testing

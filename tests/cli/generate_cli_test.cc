// `headmotion generate man|bash-completion`: the manual page and the completion script follow
// the command line's own definitions, the page is valid roff, and bash completes with the
// script as a user's shell would.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "support/test_support.h"

namespace headmotion {
namespace {

namespace fs = std::filesystem;
using testing::CommandResult;
using testing::RunCli;

// Runs a shell command line, capturing its standard output and exit status.
CommandResult Shell(const std::string& command) {
  CommandResult r;
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return r;
  char buffer[4096];
  for (size_t n; (n = fread(buffer, 1, sizeof buffer, pipe)) > 0;) r.out.append(buffer, n);
  const int status = pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

// The long options `headmotion COMMAND --help` lists.
std::vector<std::string> HelpOptions(const std::vector<std::string>& command) {
  std::vector<std::string> args = command;
  args.push_back("--help");
  const CommandResult help = RunCli(args);
  // Option lines start with the option's names: "  -o,--output TEXT  ...".
  std::vector<std::string> options;
  std::istringstream lines(help.out);
  for (std::string line; std::getline(lines, line);) {
    const size_t start = line.find_first_not_of(' ');
    if (start == std::string::npos || line[start] != '-') continue;
    std::istringstream names(line.substr(start, line.find(' ', start) - start));
    for (std::string name; std::getline(names, name, ',');) {
      if (name.rfind("--", 0) == 0) options.push_back(name);
    }
  }
  return options;
}

std::string RoffDashes(const std::string& text) {
  std::string out;
  for (char c : text) out += c == '-' ? std::string("\\-") : std::string(1, c);
  return out;
}

TEST(GenerateCliTest, TheManualPageListsEveryCommandAndOption) {
  const CommandResult man = RunCli({"generate", "man"});
  ASSERT_EQ(man.exit_code, 0) << man.err;
  EXPECT_EQ(man.out.find(".TH HEADMOTION 1"), man.out.find('\n') + 1) << man.out.substr(0, 200);
  const std::vector<std::vector<std::string>> commands = {
      {"synth"}, {"live"},        {"pitch"},      {"import"},     {"inspect"},
      {"play"},  {"render"},      {"eval"},       {"plot-pitch"}, {"plot-motion"},
      {"db"},    {"db", "build"}, {"db", "info"}, {"version"},    {"generate"}};
  for (const std::vector<std::string>& command : commands) {
    std::string title = ".SS \"headmotion";
    for (const std::string& word : command) title += " " + RoffDashes(word);
    EXPECT_NE(man.out.find(title), std::string::npos) << title;
    for (const std::string& option : HelpOptions(command)) {
      if (option == "--help" || option == "--help-all") continue;
      // ".B \-o, \-\-output \fITEXT\fR": the long name first or after the short one.
      const std::string name = RoffDashes(option);
      EXPECT_TRUE(man.out.find(".B " + name) != std::string::npos ||
                  man.out.find(", " + name) != std::string::npos)
          << option;
    }
  }
  // A help text's own backslash or leading dot cannot break the page: groff reads it without
  // a warning (but for lines too long to justify, which is typesetting, not markup).
  const fs::path page = testing::TempDir() / "headmotion.1";
  testing::WriteFile(page, man.out);
  if (Shell("command -v groff >/dev/null").exit_code != 0) GTEST_SKIP() << "no groff";
  const CommandResult rendered =
      Shell("groff -man -Tutf8 -ww -Wbreak '" + page.string() + "' 2>&1 >/dev/null");
  EXPECT_EQ(rendered.exit_code, 0);
  EXPECT_TRUE(rendered.out.empty()) << rendered.out;
  const CommandResult text =
      Shell("groff -man -Tascii -P-cbou '" + page.string() + "' 2>/dev/null");
  EXPECT_NE(text.out.find("headmotion synth"), std::string::npos);
  EXPECT_NE(text.out.find("--sample-format"), std::string::npos);
}

// What bash offers for the last word of `line` (bash words; "" for an empty one), with the
// script sourced into a plain shell. Empty when it offers nothing (file names are then
// bash's own default).
std::string Complete(const fs::path& script, const std::string& line) {
  const std::string command = "bash --norc --noprofile -c 'source \"" + script.string() +
                              "\"; COMP_WORDS=(" + line +
                              "); COMP_CWORD=$((${#COMP_WORDS[@]} - 1)); _headmotion; "
                              "for w in \"${COMPREPLY[@]}\"; do echo \"$w\"; done'";
  return Shell(command).out;
}

TEST(GenerateCliTest, BashCompletesCommandsOptionsAndChoices) {
  const CommandResult script = RunCli({"generate", "bash-completion"});
  ASSERT_EQ(script.exit_code, 0) << script.err;
  const fs::path path = testing::TempDir() / "headmotion";
  testing::WriteFile(path, script.out);
  ASSERT_EQ(Shell("bash -n '" + path.string() + "' 2>&1").exit_code, 0);

  EXPECT_EQ(Complete(path, "headmotion sy"), "synth\n");
  EXPECT_EQ(Complete(path, "headmotion pl"), "play\nplot-motion\nplot-pitch\n");
  EXPECT_EQ(Complete(path, "headmotion db b"), "build\n");
  EXPECT_EQ(Complete(path, "headmotion synth speech.wav --sample-f"), "--sample-format\n");
  EXPECT_EQ(Complete(path, "headmotion synth - --sample-format \"\""), "s16le\nf32le\n");
  EXPECT_EQ(Complete(path, "headmotion db build manifest.json --no-m"), "--no-mirror\n");
  EXPECT_EQ(Complete(path, "headmotion live --li"), "--list-devices\n");
  // A file argument is left to bash's own file-name completion.
  EXPECT_EQ(Complete(path, "headmotion synth spe"), "");
}

TEST(GenerateCliTest, AnUnknownKindIsRefused) {
  const CommandResult r = RunCli({"generate", "zsh"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("zsh"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty());
}

}  // namespace
}  // namespace headmotion

#include <algorithm>
#include <iostream>
#include <map>
#include <string_view>

#include "command.h"
#include "headmotion/core/file_safety.h"
#include "headmotion/core/text.h"

namespace headmotion::cli {

std::vector<CommandEntry>& CommandTable() {
  static std::vector<CommandEntry> table;
  return table;
}

CommandRegistrar::CommandRegistrar(std::string name, CommandSetup setup) {
  CommandTable().push_back({std::move(name), std::move(setup)});
}

namespace {
// What the running command works on, for the one message that has no Error to carry it.
std::string g_command;
std::string g_subject;
}  // namespace

void SetSubject(const std::string& subject) { g_subject = subject; }

int ReportError(const Error& error) {
  std::cerr << "headmotion: error: " << error.ToString() << "\n";
  return error.code == ErrorCode::kInvalidArgument ? 2 : 1;
}

void ReportWarning(const std::string& message) {
  std::cerr << "headmotion: warning: " << EscapeForTerminal(message) << "\n";
}

}  // namespace headmotion::cli

int main(int argc, char** argv) {
  using namespace headmotion::cli;
  CLI::App app{"headmotion: natural head motion for talking characters from speech audio"};
  app.set_version_flag("--version", std::string("headmotion ") + HEADMOTION_VERSION);
  app.require_subcommand(1);
  app.footer(
      "Outputs are written to a temporary file and renamed into place when complete; an "
      "output that is an input or another output, or a read-only file (no write permission "
      "for you, or mode 0444), is never overwritten. Symlinks are followed; devices and FIFOs "
      "are written directly. Ctrl-C leaves no temporary file. Details: docs/files.md.");

  // Commands in a stable order, whatever the static-initialisation order was.
  auto entries = CommandTable();
  std::sort(entries.begin(), entries.end(),
            [](const CommandEntry& a, const CommandEntry& b) { return a.name < b.name; });
  // A first word that names no command is said to be one (CLI11 alone would ask for a
  // subcommand, as if none had been given).
  const bool named = argc > 1 && argv[1][0] != '-';
  const auto is_named = [&](const CommandEntry& entry) { return named && entry.name == argv[1]; };
  if (named && std::none_of(entries.begin(), entries.end(), is_named)) {
    std::string names;
    for (const auto& entry : entries) names += (names.empty() ? "" : ", ") + entry.name;
    std::cerr << "headmotion: error: unknown command '" << headmotion::EscapeForTerminal(argv[1])
              << "' (commands: " << names << "; headmotion --help)\n";
    return 2;
  }
  // The command named is the only one whose options are made (all of them took a
  // millisecond of every run), unless it describes them all (`generate`: the manual page
  // and the completion script); without one (--help, --version) every command is listed.
  const bool all = !named || std::string_view(argv[1]) == "generate";
  std::map<std::string, CommandRunner> runners;
  for (const auto& entry : entries) {
    if (all || is_named(entry)) runners[entry.name] = entry.setup(app);
  }
  // Temporary files are removed and child processes ended on SIGINT and SIGTERM.
  headmotion::InstallInterruptCleanup();

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "headmotion: error: " << headmotion::EscapeForTerminal(e.what()) << "\n";
    return 2;
  }
  for (const CLI::App* sub : app.get_subcommands()) {
    auto it = runners.find(sub->get_name());
    if (it != runners.end()) {
      g_command = sub->get_name();
      // The first argument that is not an option, until the command names its file itself.
      for (int i = 2; i < argc && g_subject.empty(); ++i) {
        if (argv[i][0] != '-') g_subject = argv[i];
      }
      try {
        return it->second();
      } catch (const std::bad_alloc&) {
        std::cerr << "headmotion: error: " << headmotion::EscapeForTerminal(g_subject)
                  << ": out of memory (" << g_command << ")\n";
        return 1;
      } catch (const std::exception& e) {
        std::cerr << "headmotion: error: " << headmotion::EscapeForTerminal(g_subject) << ": "
                  << headmotion::EscapeForTerminal(e.what()) << " (" << g_command << ")\n";
        return 1;
      }
    }
  }
  return 2;
}

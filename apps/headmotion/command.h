// The CLI's command table. Each subcommand lives in its own file and registers itself:
//
//   namespace { int Run(const PitchArgs& a); }
//   HM_REGISTER_COMMAND(pitch, [](CLI::App& app) {
//     auto* sub = app.add_subcommand("pitch", "Extract the pitch contour of a recording");
//     ...
//     return [args] { return Run(*args); };   // runs when the subcommand is chosen
//   });
//
// Commands stay thin: arguments -> one library call -> exit code. Errors are printed by
// ReportError as exactly one line on stderr.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

#include "headmotion/core/result.h"

namespace headmotion::cli {

using CommandRunner = std::function<int()>;
using CommandSetup = std::function<CommandRunner(CLI::App&)>;

struct CommandEntry {
  std::string name;
  CommandSetup setup;
};

std::vector<CommandEntry>& CommandTable();

struct CommandRegistrar {
  CommandRegistrar(std::string name, CommandSetup setup);
};

// Prints "headmotion: error: <error>" on stderr; returns the exit code for the error.
int ReportError(const Error& error);
// Prints "headmotion: warning: <message>" on stderr (control characters escaped).
void ReportWarning(const std::string& message);
// The file the command is working on, named by the message of an out-of-memory failure (the
// one failure that carries no Error); set by commands as they move from file to file.
void SetSubject(const std::string& subject);

}  // namespace headmotion::cli

#define HM_REGISTER_COMMAND(name, setup) \
  static const ::headmotion::cli::CommandRegistrar hm_command_##name(#name, setup)

// For a subcommand whose name is not an identifier ("plot-pitch"): `id` names the registrar,
// `name` (a string) must equal the name given to add_subcommand.
#define HM_REGISTER_NAMED_COMMAND(id, name, setup) \
  static const ::headmotion::cli::CommandRegistrar hm_command_##id(name, setup)

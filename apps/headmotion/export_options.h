// Options shared by the commands that write head motion (`import`, `synth`): the output
// format follows the extension of -o (see motion/export.h).
#pragma once

#include <CLI/CLI.hpp>
#include <string>

#include "headmotion/core/result.h"
#include "headmotion/motion/export.h"

namespace headmotion::cli {

struct ExportArgs {
  // --joint and --parent land here; the library's defaults are the options' defaults.
  motion::ExportOptions options;
  bool no_translation = false;
  std::string rotation_order = motion::RotationOrderName(motion::ExportOptions{}.rotation_order);
};

// Adds --no-translation, --joint, --parent, --rotation-order to `command`.
void AddExportOptions(CLI::App* command, ExportArgs* args);

Result<motion::ExportOptions> ToExportOptions(const ExportArgs& args);

// Fails when the extension names no supported format.
Status CheckMotionOutput(const std::string& path);

}  // namespace headmotion::cli

// Options shared by the commands that write head motion (`import`, and later `synth`): the
// output format follows the extension of -o (see motion/export.h).
#pragma once

#include <CLI/CLI.hpp>
#include <string>

#include "headmotion/core/result.h"
#include "headmotion/motion/export.h"

namespace headmotion::cli {

struct ExportArgs {
  bool no_translation = false;
  std::string joint = "head";
  std::string parent = "neck";
  std::string rotation_order = "YXZ";
};

// Adds --no-translation, --joint, --parent, --rotation-order to `command`.
void AddExportOptions(CLI::App* command, ExportArgs* args);

Result<motion::ExportOptions> ToExportOptions(const ExportArgs& args);

}  // namespace headmotion::cli

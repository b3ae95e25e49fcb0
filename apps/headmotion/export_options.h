// Options shared by the commands that write head motion (`import`, `synth`): the output
// format follows the extension of -o (see motion/export.h).
#pragma once

#include <CLI/CLI.hpp>
#include <memory>
#include <string>

#include "headmotion/core/result.h"
#include "headmotion/motion/export.h"

namespace headmotion::cli {

struct ExportArgs {
  // --joint and --parent land here; the library's defaults are the options' defaults.
  motion::ExportOptions options;
  bool no_translation = false;
  std::string rotation_order = motion::RotationOrderName(motion::ExportOptions{}.rotation_order);
  // --target-rig FILE and --neck-share F; with a rig, --joint and --parent (when given) name
  // its head and neck bones.
  std::string target_rig;
  double neck_share = 0.0;
  CLI::Option* joint = nullptr;
  CLI::Option* parent = nullptr;
};

// The rig of --target-rig (read once), with --joint / --parent / --neck-share as retarget
// options; null rig without --target-rig.
struct TargetRigArgs {
  std::string path;
  double neck_share = 0.0;
  std::string head, neck;
};
// Adds --target-rig, --joint, --parent, --neck-share (for `play`, which writes no file).
void AddTargetRigOptions(CLI::App* command, TargetRigArgs* args);
Result<std::shared_ptr<const motion::Rig>> ReadTargetRig(const TargetRigArgs& args,
                                                         motion::RetargetOptions* retarget);

// Adds --no-translation, --joint, --parent, --rotation-order, --target-rig, --neck-share.
void AddExportOptions(CLI::App* command, ExportArgs* args);

Result<motion::ExportOptions> ToExportOptions(const ExportArgs& args);

// Fails when the extension names no supported format, or one the target rig (if any) is not
// written in.
Status CheckMotionOutput(const std::string& path, const motion::ExportOptions& options = {});
// For an output whose format is named (--format livelink-csv for any path, or -o - for
// standard output): fails on an unknown name, or one the target rig (if any) is not written
// in (livelink-csv takes no rig).
Status CheckNamedFormatOutput(const std::string& path, const std::string& format_name,
                              const motion::ExportOptions& options);

}  // namespace headmotion::cli

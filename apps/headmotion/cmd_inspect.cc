// `headmotion inspect FILE [--json]`: what a capture file holds, before importing it.
#include <algorithm>
#include <cstdio>
#include <iostream>
#include <memory>

#include "command.h"
#include "headmotion/core/text.h"
#include "headmotion/motion/import.h"
#include "headmotion/motion/rotation.h"
#include "motion_options.h"

namespace headmotion::cli {
namespace {

void PrintItems(const motion::InspectReport& report) {
  // What the items are depends on the format.
  std::string label = "items";
  if (report.format == "bvh" || report.format == "smplx-npz") label = "joints";
  if (report.format == "c3d") label = "markers";
  if (report.format == "gltf") label = "nodes";
  if (report.format == "motion-json") label = "fields";
  if (report.format == "3dmm-mat" || EndsWith(report.format, "csv")) label = "columns";
  label += ":";
  label.resize(std::max<size_t>(label.size() + 1, 10), ' ');
  std::cout << label << report.items.size() << " (* = head candidate)\n";
  std::string line = "  ";
  for (size_t i = 0; i < report.items.size(); ++i) {
    const std::string item = EscapeForTerminal(report.items[i]);  // Names from the file.
    bool head = false;
    for (const std::string& h : report.head_items) head = head || h == report.items[i];
    std::string word = item + (head ? "*" : "") + (i + 1 < report.items.size() ? "," : "");
    if (line.size() + word.size() + 1 > 100 && line.size() > 2) {
      std::cout << line << "\n";
      line = "  ";
    }
    line += (line.size() > 2 ? " " : "") + word;
  }
  if (line.size() > 2) std::cout << line << "\n";
}

struct InspectArgs {
  MotionArgs motion;
  bool json = false;
};

int Run(const InspectArgs& inspect) {
  const MotionArgs& args = inspect.motion;
  Result<motion::ImportOptions> options = ToImportOptions(args);
  if (!options) return ReportError(options.error());
  Result<motion::InspectReport> report = motion::InspectMotionFile(args.input, *options);
  if (!report) return ReportError(report.error());
  const motion::InspectReport& r = *report;
  if (inspect.json) {
    std::cout << motion::InspectReportToJson(r, args.input);
    return 0;
  }
  std::cout << "file:     " << EscapeForTerminal(args.input) << "\n";
  std::cout << "format:   " << r.format << "\n";
  std::cout << "frames:   " << r.frames << "\n";
  if (r.fps > 0.0) {
    std::cout << "fps:      " << FormatDouble(r.fps, 6) << "\n";
    std::cout << "duration: " << FormatDouble(static_cast<double>(r.frames) / r.fps, 6) << " s\n";
  } else {
    std::cout << "fps:      unknown\n";
  }
  PrintItems(r);
  if (r.has_angles) {
    std::cout << "gaps:     " << r.gap_frames << " frames\n";
    constexpr double k = motion::kDegreesPerRadian;
    std::cout << "head rotation (degrees):      min       max       std\n";
    auto row = [&](const char* name, double lo, double hi, double sd) {
      char buffer[128];
      std::snprintf(buffer, sizeof buffer, "  %-6s %22.2f %9.2f %9.2f\n", name, lo * k, hi * k,
                    sd * k);
      std::cout << buffer;
    };
    row("yaw", r.min_angles.yaw, r.max_angles.yaw, r.std_angles.yaw);
    row("pitch", r.min_angles.pitch, r.max_angles.pitch, r.std_angles.pitch);
    row("roll", r.min_angles.roll, r.max_angles.roll, r.std_angles.roll);
  } else {
    std::cout << "head rotation: not available (see the notes)\n";
  }
  if (!r.notes.empty()) {
    std::cout << "notes:\n";
    for (const std::string& note : r.notes) std::cout << "  - " << EscapeForTerminal(note) << "\n";
  }
  return 0;
}

}  // namespace
}  // namespace headmotion::cli

HM_REGISTER_COMMAND(inspect, [](CLI::App& app) -> headmotion::cli::CommandRunner {
  auto args = std::make_shared<headmotion::cli::InspectArgs>();
  auto* sub = app.add_subcommand("inspect",
                                 "Show what a capture file holds: frames, rate, "
                                 "joints or markers, gaps, head rotation ranges");
  headmotion::cli::AddMotionOptions(sub, &args->motion);
  sub->add_flag("--json", args->json,
                "Print the report as one JSON object (docs/formats/import.md)");
  return [args] { return headmotion::cli::Run(*args); };
});

// `headmotion import MOTION -o OUT`: capture file -> head track, written in the format of OUT's
// extension (.csv, .bvh, .json, .gltf, .glb; "-" writes CSV to stdout).
// `headmotion import MANIFEST.json --take ID -o OUT`: a take of a corpus manifest, with the
// import options the manifest gives for it.
#include <iostream>
#include <memory>

#include "command.h"
#include "export_options.h"
#include "headmotion/core/text.h"
#include "headmotion/corpus/manifest.h"
#include "headmotion/motion/export.h"
#include "headmotion/motion/import.h"
#include "motion_options.h"

namespace headmotion::cli {
namespace {

struct ImportArgs {
  MotionArgs motion;
  ExportArgs output_options;
  std::string take;
  std::string output;
};

Result<motion::HeadTrack> ImportTake(const std::string& manifest_path, const std::string& id) {
  Result<corpus::Manifest> manifest = corpus::ReadManifest(manifest_path);
  if (!manifest) return manifest.error();
  const corpus::Take* take = manifest->Find(id);
  if (!take) {
    std::string ids;
    for (const corpus::Take& t : manifest->takes) ids += (ids.empty() ? "" : ", ") + t.id;
    return MakeError(ErrorCode::kNotFound, manifest_path, "",
                     "no take '" + id + "' (takes: " + ids + ")");
  }
  return corpus::ImportTakeMotion(*manifest, *take);
}

int Run(const ImportArgs& args) {
  Result<motion::ImportOptions> options = ToImportOptions(args.motion);
  if (!options) return ReportError(options.error());
  Result<motion::ExportOptions> export_options = ToExportOptions(args.output_options);
  if (!export_options) return ReportError(export_options.error());
  // The output's format is checked before the (possibly long) import.
  motion::OutputFormat format = motion::OutputFormat::kCsv;
  if (args.output != "-") {
    Result<motion::OutputFormat> by_extension = motion::OutputFormatFromPath(args.output);
    if (!by_extension) return ReportError(by_extension.error());
    format = *by_extension;
  }
  Result<motion::HeadTrack> track = args.take.empty()
                                        ? motion::ImportHeadTrack(args.motion.input, *options)
                                        : ImportTake(args.motion.input, args.take);
  if (!track) return ReportError(track.error());
  Status written = motion::WriteHeadTrack(*track, args.output, format, *export_options);
  if (!written) return ReportError(written.error());
  // After the write, so that a failing run prints exactly one line.
  for (const std::string& note : track->info.notes) ReportWarning(args.motion.input + ": " + note);
  if (args.output != "-") {
    std::cout << "imported " << track->size() << " frames (" << FormatDouble(track->fps, 6)
              << " fps, " << FormatDouble(track->duration_s(), 6) << " s) of " << track->info.format
              << " head motion, head " << track->info.head << " relative to "
              << track->info.reference << " -> " << args.output << " ("
              << motion::OutputFormatName(format) << ")\n";
  }
  return 0;
}

}  // namespace
}  // namespace headmotion::cli

HM_REGISTER_COMMAND(import, [](CLI::App& app) -> headmotion::cli::CommandRunner {
  auto args = std::make_shared<headmotion::cli::ImportArgs>();
  auto* sub = app.add_subcommand("import",
                                 "Import head motion from a capture file and write it as "
                                 "CSV, BVH, JSON, glTF or GLB (by the output's extension)");
  headmotion::cli::AddMotionOptions(sub, &args->motion);
  sub->add_option("--take", args->take,
                  "MOTION is a corpus manifest: import this take with the manifest's options");
  sub->add_option("-o,--output", args->output,
                  "Output: .csv, .bvh, .json, .gltf or .glb ('-' writes CSV to stdout)")
      ->required();
  headmotion::cli::AddExportOptions(sub, &args->output_options);
  return [args] { return headmotion::cli::Run(*args); };
});

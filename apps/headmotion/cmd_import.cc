// `headmotion import MOTION -o OUT`: capture file -> head track, written in the format of OUT's
// extension (.csv, .bvh, .json, .gltf, .glb; "-" writes CSV to stdout).
// `headmotion import MANIFEST.json --take ID -o OUT`: a take of a corpus manifest, with the
// import options the manifest gives for it.
#include <iostream>
#include <memory>

#include "cli_args.h"
#include "command.h"
#include "export_options.h"
#include "headmotion/core/atomic_file.h"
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
  std::string output_format;  // Empty: by -o's extension.
};

std::string TakeIds(const corpus::Manifest& manifest) {
  std::string ids;
  for (const corpus::Take& t : manifest.takes) ids += (ids.empty() ? "" : ", ") + t.id;
  return ids;
}

Result<motion::HeadTrack> ImportTake(const std::string& manifest_path, const std::string& id,
                                     const std::string& output) {
  Result<corpus::Manifest> manifest = corpus::ReadManifest(manifest_path);
  if (!manifest) return manifest.error();
  const corpus::Take* take = manifest->Find(id);
  if (!take) {
    return MakeError(ErrorCode::kNotFound, manifest_path, "",
                     "no take '" + id + "' (takes: " + TakeIds(*manifest) + ")");
  }
  HM_RETURN_IF_ERROR(CheckDistinctFiles({{manifest_path, "the manifest", false},
                                         {take->motion_path, "the take's motion", false},
                                         {output, "the output (-o)", true}}));
  HM_RETURN_IF_ERROR(CheckWritable(output));
  return corpus::ImportTakeMotion(*manifest, *take);
}

// A corpus manifest given without --take: ask for the take rather than fail on its format.
Status RefuseManifestWithoutTake(const std::string& path) {
  if (!EndsWith(ToLower(path), ".json")) return Status::Ok();
  Result<corpus::Manifest> manifest = corpus::ReadManifest(path);
  if (!manifest) return Status::Ok();  // Not a manifest: the motion readers say what it is.
  return MakeError(ErrorCode::kInvalidArgument, path, "",
                   "is a corpus manifest: name the take to import with --take ID (takes: " +
                       TakeIds(*manifest) + ")");
}

int Run(const ImportArgs& args) {
  Result<motion::ImportOptions> options = ToImportOptions(args.motion);
  if (!options) return ReportError(options.error());
  Result<motion::ExportOptions> export_options = ToExportOptions(args.output_options);
  if (!export_options) return ReportError(export_options.error());
  // The output's format is checked before the (possibly long) import.
  motion::OutputFormat format = motion::OutputFormat::kCsv;
  if (!args.output_format.empty()) {
    Result<motion::OutputFormat> named = motion::ParseOutputFormat(args.output_format);
    if (!named) return ReportError(named.error());
    format = *named;
  } else if (args.output != "-") {
    Result<motion::OutputFormat> by_extension = motion::OutputFormatFromPath(args.output);
    if (!by_extension) return ReportError(by_extension.error());
    format = *by_extension;
  }
  if (export_options->target_rig) {
    Result<motion::RetargetSetup> setup = motion::CheckRigOutput(*export_options, format);
    if (!setup) return ReportError(setup.error());
  }
  std::vector<FileUse> files = {{args.motion.input, "the input", false},
                                {args.output, "the output (-o)", true}};
  if (!args.output_options.target_rig.empty()) {
    files.push_back({args.output_options.target_rig, "the target rig (--target-rig)", false});
  }
  if (int refused = CheckFiles(files)) return refused;
  if (args.take.empty()) {
    if (Status ok = CheckWritable(args.output); !ok) return ReportError(ok.error());
    if (Status ok = RefuseManifestWithoutTake(args.motion.input); !ok) {
      return ReportError(ok.error());
    }
  }
  Result<motion::HeadTrack> track = args.take.empty()
                                        ? motion::ImportHeadTrack(args.motion.input, *options)
                                        : ImportTake(args.motion.input, args.take, args.output);
  if (!track) return ReportError(track.error());
  Status written = motion::WriteHeadTrack(*track, args.output, format, *export_options);
  if (!written) return ReportError(written.error());
  // After the write, so that a failing run prints exactly one line.
  for (const std::string& note : track->info.notes) ReportWarning(args.motion.input + ": " + note);
  if (args.output != "-") {
    std::cout << "imported " << track->size() << " frames (" << FormatDouble(track->fps, 6)
              << " fps, " << FormatDouble(track->duration_s(), 6) << " s) of " << track->info.format
              << " head motion, head " << EscapeForTerminal(track->info.head) << " relative to "
              << EscapeForTerminal(track->info.reference) << " -> "
              << EscapeForTerminal(args.output) << " (" << motion::OutputFormatName(format)
              << ")\n";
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
  sub->add_option("--output-format", args->output_format,
                  "Output format whatever -o's extension: csv, bvh, json, gltf, glb, "
                  "livelink-csv (Epic's Live Link Face CSV for Unreal's MetaHuman tools)");
  headmotion::cli::AddExportOptions(sub, &args->output_options);
  return [args] { return headmotion::cli::Run(*args); };
});

#include "export_options.h"

namespace headmotion::cli {

void AddExportOptions(CLI::App* command, ExportArgs* args) {
  command->add_flag("--no-translation", args->no_translation,
                    "Write the head rotation only, without its translation");
  args->joint = command
                    ->add_option("--joint", args->options.joint_name,
                                 "Head joint / node name in BVH, glTF and JSON; with "
                                 "--target-rig, the rig's head bone (default: found by name)")
                    ->capture_default_str();
  args->parent = command
                     ->add_option("--parent", args->options.parent_name,
                                  "Name of its parent joint / node; with --target-rig, the "
                                  "rig's neck bone (default: the head bone's parent)")
                     ->capture_default_str();
  command->add_option("--target-rig", args->target_rig,
                      "Write the motion onto this character's skeleton (.bvh, .gltf, .glb: a "
                      "Mixamo, Ready Player Me, VRM... rig), on its head (and neck) bone in "
                      "the bone's own rest frame; the output is .bvh for a BVH rig, .gltf or "
                      ".glb for a glTF one");
  command
      ->add_option("--neck-share", args->neck_share,
                   "With --target-rig: part of the rotation the neck carries (0..1; the head "
                   "keeps the whole rotation in world space)")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  command
      ->add_option("--rotation-order", args->rotation_order,
                   "Euler order of BVH channels and JSON angles: XYZ, XZY, YXZ (yaw, pitch, "
                   "roll), YZX, ZXY, ZYX")
      ->capture_default_str();
}

Result<motion::ExportOptions> ToExportOptions(const ExportArgs& args) {
  motion::ExportOptions options = args.options;
  options.translation = !args.no_translation;
  Result<motion::RotationOrder> order = motion::ParseRotationOrder(args.rotation_order);
  if (!order) return order.error();
  options.rotation_order = *order;
  if (!args.target_rig.empty()) {
    TargetRigArgs rig;
    rig.path = args.target_rig;
    rig.neck_share = args.neck_share;
    if (args.joint && args.joint->count() > 0) rig.head = args.options.joint_name;
    if (args.parent && args.parent->count() > 0) rig.neck = args.options.parent_name;
    Result<std::shared_ptr<const motion::Rig>> read = ReadTargetRig(rig, &options.retarget);
    if (!read) return read.error();
    options.target_rig = *read;
  } else if (args.neck_share != 0.0) {
    return MakeError(ErrorCode::kInvalidArgument, "", "--neck-share",
                     "needs --target-rig (the two-joint skeleton has no neck motion)");
  }
  Status valid = motion::ValidateExportOptions(options);
  if (!valid) return valid.error();
  return options;
}

void AddTargetRigOptions(CLI::App* command, TargetRigArgs* args) {
  command->add_option("--target-rig", args->path,
                      "Also send the local rotations of this character's head (and neck) bone "
                      "(.bvh, .gltf, .glb), in the bones' own rest frames, as \"bones\" in "
                      "jsonl and WebSocket poses");
  command->add_option("--joint", args->head,
                      "With --target-rig: the rig's head bone (default: found by name)");
  command->add_option("--parent", args->neck,
                      "With --target-rig: the rig's neck bone (default: the head's parent)");
  command
      ->add_option("--neck-share", args->neck_share,
                   "With --target-rig: part of the rotation the neck carries (0..1)")
      ->check(CLI::Range(0.0, 1.0));
}

Result<std::shared_ptr<const motion::Rig>> ReadTargetRig(const TargetRigArgs& args,
                                                         motion::RetargetOptions* retarget) {
  Result<motion::Rig> rig = motion::ReadRig(args.path, args.head);
  if (!rig) return rig.error();
  retarget->head = args.head;
  retarget->neck = args.neck;
  retarget->neck_share = args.neck_share;
  // Resolved now, so that a misnamed bone fails before any work.
  Result<motion::RetargetSetup> setup = motion::ResolveRetarget(*rig, *retarget);
  if (!setup) return setup.error();
  return std::make_shared<const motion::Rig>(std::move(*rig));
}

Status CheckMotionOutput(const std::string& path, const motion::ExportOptions& options) {
  Result<motion::OutputFormat> format = motion::OutputFormatFromPath(path);
  if (!format) return format.error();
  if (options.target_rig) {
    Result<motion::RetargetSetup> setup = motion::CheckRigOutput(options, *format);
    if (!setup) return setup.error();
  }
  return Status::Ok();
}

Status CheckNamedFormatOutput(const std::string& path, const std::string& format_name,
                              const motion::ExportOptions& options) {
  Result<motion::OutputFormat> format = motion::ParseOutputFormat(format_name);
  if (!format) return format.error();
  if (options.target_rig) {
    Result<motion::RetargetSetup> setup = motion::CheckRigOutput(options, *format);
    if (!setup) return setup.error();
  }
  if (path.empty()) return MakeError(ErrorCode::kInvalidArgument, "", "-o", "empty output path");
  return Status::Ok();
}

}  // namespace headmotion::cli

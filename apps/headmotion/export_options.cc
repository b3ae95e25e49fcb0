#include "export_options.h"

namespace headmotion::cli {

void AddExportOptions(CLI::App* command, ExportArgs* args) {
  command->add_flag("--no-translation", args->no_translation,
                    "Write the head rotation only, without its translation");
  command->add_option("--joint", args->joint, "Head joint / node name in BVH, glTF and JSON")
      ->capture_default_str();
  command->add_option("--parent", args->parent, "Name of its parent joint / node")
      ->capture_default_str();
  command
      ->add_option("--rotation-order", args->rotation_order,
                   "Euler order of BVH channels and JSON angles: XYZ, XZY, YXZ (yaw, pitch, "
                   "roll), YZX, ZXY, ZYX")
      ->capture_default_str();
}

Result<motion::ExportOptions> ToExportOptions(const ExportArgs& args) {
  motion::ExportOptions options;
  options.translation = !args.no_translation;
  options.joint_name = args.joint;
  options.parent_name = args.parent;
  Result<motion::RotationOrder> order = motion::ParseRotationOrder(args.rotation_order);
  if (!order) return order.error();
  options.rotation_order = *order;
  Status valid = motion::ValidateExportOptions(options);
  if (!valid) return valid.error();
  return options;
}

}  // namespace headmotion::cli

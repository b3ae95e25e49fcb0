#include "export_options.h"

namespace headmotion::cli {

void AddExportOptions(CLI::App* command, ExportArgs* args) {
  command->add_flag("--no-translation", args->no_translation,
                    "Write the head rotation only, without its translation");
  command
      ->add_option("--joint", args->options.joint_name,
                   "Head joint / node name in BVH, glTF and JSON")
      ->capture_default_str();
  command->add_option("--parent", args->options.parent_name, "Name of its parent joint / node")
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
  Status valid = motion::ValidateExportOptions(options);
  if (!valid) return valid.error();
  return options;
}

Status CheckMotionOutput(const std::string& path) {
  Result<motion::OutputFormat> format = motion::OutputFormatFromPath(path);
  return format ? Status::Ok() : Status(format.error());
}

}  // namespace headmotion::cli

#include "motion_options.h"

namespace headmotion::cli {

void AddMotionOptions(CLI::App* command, MotionArgs* args) {
  command
      ->add_option(
          "MOTION", args->input,
          "Motion file (BVH, C3D, SMPL-X .npz, 3DMM .mat, CSV, motion JSON, glTF/GLB, or a "
          "video)")
      ->required();
  command
      ->add_option("--format", args->format,
                   "auto|bvh|c3d|smplx-npz|3dmm-mat|arkit-csv|openface-csv|head-track-csv|"
                   "motion-json|gltf|video")
      ->capture_default_str();
  command->add_option("--reference", args->reference,
                      "Joint the head orientation is relative to, or 'world' (default: the "
                      "nearest spine/chest joint above the head)");
  command->add_option("--head", args->head,
                      "Head joint or glTF node (default: Head or the closest match)");
  command->add_option("--markers", args->markers, "Head markers for C3D, e.g. LFHD,RFHD,LBHD,RBHD")
      ->delimiter(',');
  command->add_option("--frame-time", args->frame_time_s,
                      "Frame time in seconds, replacing the file's (BVH 'Frame Time')");
  command->add_option("--fps", args->fps, "Frame rate for files that do not state one");
}

Result<motion::ImportOptions> ToImportOptions(const MotionArgs& args) {
  motion::ImportOptions options;
  Result<motion::MotionFormat> format = motion::ParseMotionFormat(args.format);
  if (!format) return format.error();
  options.format = *format;
  options.reference = args.reference;
  options.head = args.head;
  options.markers = args.markers;
  if (args.frame_time_s && !(*args.frame_time_s > 0.0)) {
    return MakeError(ErrorCode::kInvalidArgument, "--frame-time must be a positive duration");
  }
  if (args.fps && !(*args.fps > 0.0)) {
    return MakeError(ErrorCode::kInvalidArgument, "--fps must be a positive rate");
  }
  options.frame_time_s = args.frame_time_s;
  options.fps = args.fps;
  return options;
}

}  // namespace headmotion::cli

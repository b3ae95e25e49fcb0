// headmotion motion: glTF 2.0 node animation (.gltf text with embedded buffer, .glb binary),
// written and read with tinygltf (docs/formats/export.md).
//
//   Result<std::string> glb = FormatGltf(track, ExportOptions{}, /*binary=*/true);
//   GltfReadOptions read;                         // default: node "head" or the first
//   Result<HeadTrack> again = ReadGltfHeadTrack("take.glb", read);   // rotation-animated one
//
// glTF is right-handed, +Y up, and a model faces +Z: the canonical head frame of head_track.h
// is glTF's frame, so node rotations are the track's quaternions (stored x, y, z, w) and
// translations its metres. One keyframe per frame, LINEAR interpolation, times in seconds on
// the track's timeline (start_time_s + i / fps).
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "headmotion/core/result.h"
#include "headmotion/motion/export_options.h"
#include "headmotion/motion/head_track.h"
#include "headmotion/motion/rig.h"

namespace headmotion::motion {

// glTF bytes: JSON text with the buffer as a base64 data URI, or (binary) a .glb container.
// Fails on a track that does not Validate or has invalid frames.
Result<std::string> FormatGltf(const HeadTrack& track, const ExportOptions& options, bool binary);

struct GltfReadOptions {
  // Node whose animation is read (case-insensitive). Empty: the node named "head" if it has a
  // rotation channel, else the first node any animation rotates.
  std::string node;
  // Frame rate. Empty: the rate the file states (headmotion's animation extras), else the
  // keyframe spacing, which must then be even.
  std::optional<double> fps;
  // Folder of the .gltf, where external buffers (plain file names only) may be read from.
  // Empty: external files are refused; only embedded data URIs and the .glb chunk are read.
  std::string base_dir;
};

// What a glTF file holds, for `headmotion inspect`.
struct GltfSummary {
  bool binary = false;
  std::vector<std::string> nodes;          // Node names (unnamed nodes as "node N").
  std::vector<std::string> rotated_nodes;  // Nodes with a rotation channel.
  std::vector<std::string> animations;     // Animation names (unnamed as "animation N").
};

// Parses .gltf text or .glb bytes (told apart by the "glTF" magic). `file_name` names the
// source in errors, which carry the glTF object concerned ("animations[0].samplers[1]").
Result<HeadTrack> ParseGltfHeadTrack(std::string_view bytes, const std::string& file_name = "",
                                     const GltfReadOptions& options = {});
Result<GltfSummary> SummarizeGltf(std::string_view bytes, const std::string& file_name = "",
                                  const std::string& base_dir = "");
// Reads the file; external buffers next to a .gltf are allowed (base_dir is set from path).
Result<HeadTrack> ReadGltfHeadTrack(const std::string& path, GltfReadOptions options = {});

// The node hierarchy of a glTF file as a target rig (rig.h): every node with its rest
// transform (translation, rotation, scale or a matrix without shear), the skins' joints and
// the default scene's roots. Animations, meshes and images are not read.
Result<Rig> ParseGltfRig(std::string_view bytes, const std::string& file_name = "",
                         const std::string& base_dir = "");
Result<Rig> ReadGltfRig(const std::string& path);

// glTF bytes of `rig`'s nodes (rest transforms, its skins' joints with inverse bind matrices
// from the rest pose; no meshes) with one animation: the head's (and, with a neck share, the
// neck's) local rotation per frame, retargeted from `track` (RetargetPose).
Result<std::string> FormatGltfRigMotion(const HeadTrack& track, const Rig& rig,
                                        const RetargetSetup& setup, const ExportOptions& options,
                                        bool binary);

}  // namespace headmotion::motion

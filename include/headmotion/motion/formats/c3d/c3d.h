// headmotion motion: raw C3D motion-capture files (reader and writer).
//
// A C3D file is a 512-byte header, a parameter section of 512-byte blocks (groups such as
// POINT and ANALOG holding typed, dimensioned parameters) and a data section holding, per
// frame, every 3D point (x, y, z, residual word) followed by the frame's analog samples.
// Numbers follow the processor type stated in the parameter section: Intel (little-endian
// IEEE), DEC (little-endian integers, VAX F floats) or MIPS (big-endian IEEE). Points are
// stored as scaled int16 (POINT:SCALE > 0) or as floats (POINT:SCALE < 0).
//
// This layer is format-only: ImportC3d (import.h) turns head markers into a HeadTrack.
//
//   Result<C3dFile> file = ReadC3d("trial.c3d");
//   if (!file) return file.error();                // located: byte offset or parameter
//   Result<int64_t> lfhd = FindC3dLabel(file->labels, "LFHD");   // "Subject:LFHD" matches
//   const C3dPoint& p = file->point(/*frame=*/0, *lfhd);
//   if (p.valid()) Use(p.x, p.y, p.z);             // in POINT:UNITS (usually mm)
//
//   C3dWriteSpec spec;                              // fixtures, conversions
//   spec.labels = {"A", "B"}; spec.frame_count = 10; spec.points = ...;
//   HM_RETURN_IF_ERROR(WriteC3d("out.c3d", spec));  // atomic
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "headmotion/core/result.h"
#include "headmotion/motion/head_track.h"
#include "headmotion/motion/import.h"

namespace headmotion::motion {

// Byte 4 of the parameter section header.
enum class C3dProcessor : uint8_t { kIntel = 84, kDec = 85, kMips = 86 };
// "Intel", "DEC", "MIPS".
const char* C3dProcessorName(C3dProcessor processor);

// Parameter element types; the value is the element size in bytes (char is -1).
enum class C3dType : int8_t { kChar = -1, kByte = 1, kInt16 = 2, kFloat = 4 };

// The 512-byte header, decoded with the file's processor type. Counts are unsigned 16-bit.
struct C3dHeader {
  int parameter_block = 2;        // 1-based block of the parameter section.
  int point_count = 0;            // 3D points per frame.
  int analog_per_frame = 0;       // Analog samples per 3D frame, all channels together.
  int first_frame = 1;            // 1-based number of the first frame.
  int last_frame = 0;             // Number of the last frame (frames >= 65535 need POINT:FRAMES).
  int max_interpolation_gap = 0;  // Frames.
  float scale = -1.0f;            // Point scale; < 0 means float storage.
  int data_start_block = 0;       // 1-based block where the data section starts.
  int analog_samples_per_frame = 0;  // Analog samples per channel per 3D frame.
  float frame_rate = 0.0f;           // 3D frame rate (Hz).
};

struct C3dGroup {
  int id = 0;  // Positive group number (stored negated in the file).
  std::string name;
  std::string description;
  bool locked = false;
};

struct C3dParameter {
  std::string group;  // Group name, e.g. "POINT".
  std::string name;   // Parameter name, e.g. "LABELS".
  std::string description;
  C3dType type = C3dType::kInt16;
  bool locked = false;
  std::vector<int> dimensions;  // Empty for a scalar. Fortran order: the first varies fastest.
  std::vector<double> numbers;  // Byte (signed), int16 (signed) or float values.
  std::string chars;            // Char values, raw.
  int64_t offset = 0;           // Byte offset of the record in the file (0 when built in code).

  int64_t element_count() const;
  // The i-th numeric value; nullopt past the end or for char parameters.
  std::optional<double> Number(size_t i = 0) const;
  // Like Number() but reads negative int16/byte values as unsigned (counts above 32767).
  std::optional<double> Unsigned(size_t i = 0) const;
  // A char parameter split into strings of dimensions[0] characters, each trimmed.
  std::vector<std::string> Strings() const;

  // Builders used by the writer and by tests.
  static C3dParameter Int16(std::string group, std::string name, std::vector<double> values,
                            std::vector<int> dimensions = {});
  static C3dParameter Float(std::string group, std::string name, std::vector<double> values,
                            std::vector<int> dimensions = {});
  // Strings padded with spaces to a common width (at least `min_width`), dimensions [width, n].
  static C3dParameter Text(std::string group, std::string name,
                           const std::vector<std::string>& values, int min_width = 1);
};

// One 3D sample. residual < 0 marks a missing sample (the residual word was negative).
struct C3dPoint {
  float x = 0.0f, y = 0.0f, z = 0.0f;  // POINT:UNITS.
  float residual = -1.0f;              // POINT:UNITS; low byte of the residual word x |scale|.
  uint8_t cameras = 0;                 // Camera bit mask (high byte of the residual word).
  bool valid() const { return residual >= 0.0f; }
};

struct C3dReadOptions {
  bool read_points = true;   // Decode the 3D points (header and parameters are always read).
  bool read_analog = false;  // Keep the analog samples (raw values, unscaled).
};

struct C3dFile {
  C3dProcessor processor = C3dProcessor::kIntel;
  C3dHeader header;
  std::vector<C3dGroup> groups;
  std::vector<C3dParameter> parameters;  // File order.

  // Resolved from the header and the POINT/ANALOG/TRIAL parameters:
  int64_t point_count = 0;
  int64_t analog_per_frame = 0;
  int64_t first_frame = 1;
  int64_t frame_count = 0;
  double point_rate = 0.0;   // Hz.
  double point_scale = 0.0;  // POINT:SCALE (the header's when absent).
  bool float_storage = true;
  std::string point_units;          // POINT:UNITS, "mm" when absent.
  int64_t data_offset = 0;          // Byte offset of the data section.
  std::vector<std::string> labels;  // POINT:LABELS, LABELS2, ... trimmed; one per point.

  std::vector<C3dPoint> points;    // frame_count * point_count, frame after frame.
  std::vector<float> analog;       // frame_count * analog_per_frame when read_analog.
  std::vector<std::string> notes;  // Inconsistencies tolerated while reading.

  const C3dParameter* Find(std::string_view group, std::string_view name) const;
  const C3dPoint& point(int64_t frame, int64_t index) const {
    return points[static_cast<size_t>(frame * point_count + index)];
  }
};

// Reads a file. Every offset and size is checked against the file length; errors name the
// byte offset or the parameter concerned.
Result<C3dFile> ReadC3d(const std::string& path, const C3dReadOptions& options = {});
// Parses bytes already in memory; `name` is used in error messages.
Result<C3dFile> ParseC3d(std::string_view bytes, const std::string& name,
                         const C3dReadOptions& options = {});

// Index of the label that names `marker`: an exact (case-insensitive) match, or else a label
// whose part after the last ':' matches (Nexus "Subject:LFHD"). kNotFound when none matches,
// kInvalidArgument when several subjects carry the marker.
Result<int64_t> FindC3dLabel(const std::vector<std::string>& labels, std::string_view marker);
// The label without its subject prefix ("Subject:LFHD" -> "LFHD").
std::string_view StripC3dSubject(std::string_view label);

// What WriteC3d writes: the POINT (and ANALOG) groups are generated from these fields.
struct C3dWriteSpec {
  C3dProcessor processor = C3dProcessor::kIntel;
  // > 0: int16 storage, coordinates = integers x point_scale; < 0: float storage. |scale| is
  // the residual unit in both cases.
  double point_scale = -0.1;
  double point_rate = 100.0;  // Hz.
  std::string point_units = "mm";
  int64_t first_frame = 1;
  int64_t frame_count = 0;
  std::vector<std::string> labels;  // One per point.
  std::vector<C3dPoint> points;     // frame_count * labels.size(), frame after frame.
  int analog_channels = 0;
  int analog_samples_per_frame = 1;  // Per channel per 3D frame.
  std::vector<float> analog;  // frame_count * channels * samples_per_frame (int16 range if int).
  // Labels per POINT:LABELS parameter; further labels go to LABELS2, LABELS3, ... (<= 255).
  int labels_per_parameter = 255;
  // Further parameters (groups created as needed). POINT/ANALOG names generated above win.
  std::vector<C3dParameter> extra_parameters;
};

// ImportC3d (import.h) on a file already read: head markers -> HeadTrack. `path` names the
// source in errors and in the track's info.
Result<HeadTrack> HeadTrackFromC3d(const C3dFile& file, const std::string& path,
                                   const ImportOptions& options);

// The file's bytes; fails on values that the chosen storage cannot represent.
Result<std::string> EncodeC3d(const C3dWriteSpec& spec);
// Encodes and writes atomically.
Status WriteC3d(const std::string& path, const C3dWriteSpec& spec);

}  // namespace headmotion::motion

// headmotion motion: NumPy .npy arrays and .npz archives (the container of SMPL-X takes).
//
// A .npy file is a magic string, a version, a Python-literal header dictionary (dtype, memory
// order, shape) and the raw array bytes; a .npz file is a zip archive of .npy entries. The
// reader checks every size against the bytes it was given and reports errors located by file,
// entry and byte offset:
//
//   Result<NpzArchive> npz = NpzArchive::Open("take.npz");
//   Result<NpyArray> poses = npz->Read("poses");           // entry "poses.npy"
//   Result<std::vector<double>> values = NpyToDoubles(*poses);  // C order, any numeric dtype
//
// Writers (EncodeNpy, EncodeNpz) produce the same containers, for fixtures and round trips.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "headmotion/core/result.h"

namespace headmotion::motion {

// One element type as written in a .npy header's `descr`, e.g. "<f4", ">i8", "|b1", "<U7".
struct NpyDtype {
  char byte_order = '<';  // '<' little, '>' big, '|' not applicable ('=' is read as '<').
  char kind = 'f';        // 'b' bool, 'i' signed, 'u' unsigned, 'f' float, 'U' UCS-4, 'S' bytes.
  int64_t item_size = 4;  // Bytes per element (for 'U': 4 per character).

  std::string Descr() const;  // Back to the header form, e.g. "<f4".
  bool is_numeric() const { return kind == 'b' || kind == 'i' || kind == 'u' || kind == 'f'; }
};

// Parses a `descr` string; fails on structured, object, complex or unknown types.
Result<NpyDtype> ParseNpyDtype(std::string_view descr);

struct NpyArray {
  NpyDtype dtype;
  bool fortran_order = false;
  std::vector<int64_t> shape;  // Empty for a 0-d (scalar) array.
  std::string data;            // Raw element bytes, exactly element_count() * item_size.
  int64_t data_offset = 0;     // Where the data starts in the .npy bytes (for error locations).

  int64_t element_count() const;
  std::string ShapeString() const;  // "(1906, 165)", "()", "(300,)".
};

// Where an array came from, for error messages: the file and, inside an .npz, the entry name.
struct NpySource {
  std::string file;
  std::string entry;  // Empty for a plain .npy file.
};

// Parses one .npy image (versions 1.0, 2.0, 3.0). The data size must match the shape exactly.
Result<NpyArray> ParseNpy(std::string_view bytes, const NpySource& source);
Result<NpyArray> ReadNpyFile(const std::string& path);

// Numeric elements converted to double in C (row-major) order, whatever the stored order and
// byte order. Fails on non-numeric dtypes.
Result<std::vector<double>> NpyToDoubles(const NpyArray& array, const NpySource& source);
// The text of a 0-d or 1-element 'U' or 'S' array (trailing NULs removed; UCS-4 > 0x7f as '?').
Result<std::string> NpyToString(const NpyArray& array, const NpySource& source);

// Error location text: "entry poses.npy, byte 128" or "byte 128".
std::string NpyLocation(const NpySource& source, int64_t byte_offset);

// A .npz archive held in memory (files are read whole; their size bounds every allocation).
class NpzArchive {
 public:
  static Result<NpzArchive> Open(const std::string& path);
  // `source_name` names the buffer in error messages.
  static Result<NpzArchive> FromBuffer(std::string bytes, const std::string& source_name);

  NpzArchive(NpzArchive&&) noexcept;
  NpzArchive& operator=(NpzArchive&&) noexcept;
  ~NpzArchive();

  const std::string& source_name() const { return source_name_; }
  // Entry names as stored, e.g. "poses.npy".
  const std::vector<std::string>& entries() const { return entries_; }
  // True if `key` ("poses") or `key.npy` is an entry.
  bool Has(const std::string& key) const;
  // Reads and parses entry `key` ("poses" or "poses.npy"); kNotFound if absent.
  Result<NpyArray> Read(const std::string& key) const;
  // The stored bytes of an entry.
  Result<std::string> ReadEntryBytes(const std::string& entry_name) const;

 private:
  struct Impl;
  NpzArchive(std::unique_ptr<Impl> impl, std::string source_name, std::vector<std::string> entries);
  std::string EntryName(const std::string& key) const;

  std::unique_ptr<Impl> impl_;
  std::string source_name_;
  std::vector<std::string> entries_;
};

// Writes a version 1.0 .npy image; `raw_data` must hold exactly the elements of `shape`.
std::string EncodeNpy(const NpyDtype& dtype, const std::vector<int64_t>& shape,
                      std::string_view raw_data, bool fortran_order = false);
// Little-endian helpers for the common element types.
std::string EncodeNpyFloat32(const std::vector<int64_t>& shape, const std::vector<float>& values);
std::string EncodeNpyFloat64(const std::vector<int64_t>& shape, const std::vector<double>& values);
std::string EncodeNpyInt32(const std::vector<int64_t>& shape, const std::vector<int32_t>& values);

struct NpzEntry {
  std::string name;   // e.g. "poses.npy"
  std::string bytes;  // The entry's content, usually an EncodeNpy image.
};
// Builds a zip archive in memory (stored or deflated entries).
Result<std::string> EncodeNpz(const std::vector<NpzEntry>& entries, bool compress = false);

}  // namespace headmotion::motion

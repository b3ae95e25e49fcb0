// headmotion archive: a checksummed, versioned binary container of named typed sections.
//
// Binary artefacts of the pipeline (the motion database) are stored as one archive file: a
// 64-byte header (the caller's 8-byte magic and format version, a byte-order mark, the file size,
// checksums), a section table and the sections, each starting on a 64-byte boundary. Every byte
// of the file is covered by a CRC-32 or must be zero padding, so any corrupted byte is detected
// when the file is opened. The layout is described in docs/formats/archive.md.
//
//   ArchiveWriter writer(kDbMagic, /*format_version=*/2);
//   HM_RETURN_IF_ERROR(writer.Add("pitch", std::span<const float>(pitch)));
//   HM_RETURN_IF_ERROR(writer.AddText("build", parameters_json));
//   HM_RETURN_IF_ERROR(writer.Write("motion.hmdb"));          // atomic: temp file + rename
//
//   const ArchiveFormat format{.magic = kDbMagic, .description = "headmotion database",
//                              .min_version = 2, .max_version = 2};
//   Result<Archive> db = Archive::Open("motion.hmdb", format);  // validates everything
//   HM_RETURN_IF_ERROR(db->Require("pitch", ElementType::kF32));
//   Result<std::span<const float>> pitch = db->Get<float>("pitch");
//
// Spans and string views returned by an Archive point into its read-only mapping of the file
// (page aligned) or its own 64-byte aligned copy, and stay valid while the Archive lives,
// including after it is moved.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "headmotion/core/result.h"

namespace headmotion::archive {

// Fixed sizes of the layout (docs/formats/archive.md).
inline constexpr size_t kMagicSize = 8;
inline constexpr size_t kHeaderSize = 64;
inline constexpr size_t kTableEntrySize = 48;
inline constexpr size_t kSectionAlignment = 64;
inline constexpr size_t kMaxNameLength = 16;
// Version of the container layout itself, independent of the caller's format version.
inline constexpr uint32_t kLayoutVersion = 1;

// What a section holds. The numeric codes are stored in the file and never change.
enum class ElementType : uint8_t {
  kU8 = 1,
  kF32 = 2,
  kF64 = 3,
  kI32 = 4,
  kI64 = 5,
  kU32 = 6,
  kU64 = 7,
  kBytes = 8,  // Opaque bytes.
  kText = 9,   // UTF-8 text without NUL characters, e.g. JSON build parameters.
};

// "u8", "f32", ..., "bytes", "text"; "unknown" for any other value.
const char* ElementTypeName(ElementType type);
// Bytes per element (1 for bytes and text); 0 for an unknown type.
size_t ElementSize(ElementType type);

// The element type of each C++ type that a numeric section can hold.
template <typename T>
struct ElementTypeOf;
template <>
struct ElementTypeOf<uint8_t> {
  static constexpr ElementType value = ElementType::kU8;
};
template <>
struct ElementTypeOf<float> {
  static constexpr ElementType value = ElementType::kF32;
};
template <>
struct ElementTypeOf<double> {
  static constexpr ElementType value = ElementType::kF64;
};
template <>
struct ElementTypeOf<int32_t> {
  static constexpr ElementType value = ElementType::kI32;
};
template <>
struct ElementTypeOf<int64_t> {
  static constexpr ElementType value = ElementType::kI64;
};
template <>
struct ElementTypeOf<uint32_t> {
  static constexpr ElementType value = ElementType::kU32;
};
template <>
struct ElementTypeOf<uint64_t> {
  static constexpr ElementType value = ElementType::kU64;
};

// The checksum used throughout the layout: CRC-32 (ISO-HDLC / zlib polynomial) of `bytes`.
uint32_t Checksum(std::string_view bytes);

// A section name is 1 to 16 printable ASCII characters without spaces (0x21 to 0x7e).
bool IsValidSectionName(std::string_view name);

// Collects named sections in memory and writes them as one archive file.
class ArchiveWriter {
 public:
  // `magic` must be exactly kMagicSize bytes (a programmer error otherwise). A magic ending in
  // "\r\n\x1a\n" (as PNG does) lets the reader recognise files damaged by a text-mode transfer.
  ArchiveWriter(std::string_view magic, uint32_t format_version);

  // Each Add copies its data. Fails (kInvalidArgument) on an invalid or duplicate name.
  Status Add(std::string_view name, std::span<const uint8_t> values);
  Status Add(std::string_view name, std::span<const float> values);
  Status Add(std::string_view name, std::span<const double> values);
  Status Add(std::string_view name, std::span<const int32_t> values);
  Status Add(std::string_view name, std::span<const int64_t> values);
  Status Add(std::string_view name, std::span<const uint32_t> values);
  Status Add(std::string_view name, std::span<const uint64_t> values);
  Status AddBytes(std::string_view name, std::string_view bytes);
  // Also fails (kInvalidArgument) if `text` is not valid UTF-8 or contains a NUL character.
  Status AddText(std::string_view name, std::string_view text);

  size_t section_count() const { return sections_.size(); }

  // The complete file image.
  std::string Encode() const;
  // Writes the file atomically (core/atomic_file.h): on failure no file is left at `path`.
  Status Write(const std::string& path) const;

 private:
  struct PendingSection {
    std::string name;
    ElementType type;
    uint64_t count;
    std::string data;
  };
  Status AddSection(std::string_view name, ElementType type, uint64_t count, std::string data);
  // Header and section table of the file, with every checksum filled in.
  std::string EncodeHeaderAndTable() const;

  std::string magic_;
  uint32_t format_version_;
  std::vector<PendingSection> sections_;
};

// What a reader accepts. Versions in [min_version, max_version] are read; others are refused
// with a message naming the file's version and the supported range.
struct ArchiveFormat {
  std::string_view magic;                    // Exactly kMagicSize bytes.
  std::string_view description = "archive";  // For messages: "not a <description> (wrong magic)".
  uint32_t min_version = 1;                  // Oldest format version this build still reads.
  uint32_t max_version = 1;                  // Newest format version this build reads.
};

// How Archive::Open brings the file into memory.
struct OpenOptions {
  // true: map the file read-only (pages come straight from the page cache, no copy; falls back
  // to reading when the file cannot be mapped). The file must then not be truncated or
  // rewritten in place while the Archive lives; files written by ArchiveWriter or AtomicFile
  // are replaced by rename, which leaves a mapped file intact. false: read the file into owned
  // memory, immune to later changes of the file (slower on large files).
  bool memory_map = true;
};

// One entry of the section table, as validated.
struct SectionInfo {
  std::string name;
  ElementType type = ElementType::kBytes;
  uint64_t count = 0;      // Elements (bytes for kBytes and kText).
  uint64_t offset = 0;     // Byte offset of the data in the file (a multiple of 64).
  uint64_t byte_size = 0;  // count * ElementSize(type).
  uint32_t checksum = 0;   // CRC-32 of the data.
};

// A validated, read-only archive held in memory.
class Archive {
 public:
  // Maps (or reads) the whole file and validates it before returning: magic, byte order,
  // header and table checksums, layout and format version, file size, every section's bounds,
  // alignment, size, type, name (valid, unique), that sections do not overlap, that padding is
  // zero, every section's checksum and that text sections are valid UTF-8. Errors name the
  // file and the byte offset or section.
  static Result<Archive> Open(const std::string& path, const ArchiveFormat& format,
                              const OpenOptions& options = {});
  // The same validation on an in-memory image (copied); `name` stands for the file in messages.
  static Result<Archive> FromBytes(std::string_view bytes, const ArchiveFormat& format,
                                   const std::string& name = "<memory>");

  const std::string& path() const { return path_; }
  uint32_t format_version() const { return format_version_; }
  uint64_t file_size() const { return size_; }
  // True when the data is a read-only mapping of the file rather than a copy.
  bool is_mapped() const { return data_.get_deleter().mapped; }
  // The whole validated file image (e.g. to save an archive built in memory).
  std::span<const std::byte> image() const { return {data_.get(), static_cast<size_t>(size_)}; }
  // In file order.
  const std::vector<SectionInfo>& sections() const { return sections_; }
  // nullptr when there is no section of that name.
  const SectionInfo* Find(std::string_view name) const;
  bool Has(std::string_view name) const { return Find(name) != nullptr; }

  // Fails (kNotFound) if the section is missing or (kFormat) if it holds another type, naming
  // the file and section: for the sections a format cannot do without.
  Status Require(std::string_view name, ElementType type) const;

  // The elements of a numeric section; T is one of the ElementTypeOf types (uint8_t, float,
  // double, int32_t, int64_t, uint32_t, uint64_t). Fails like Require.
  template <typename T>
  Result<std::span<const T>> Get(std::string_view name) const;
  Result<std::span<const std::byte>> Bytes(std::string_view name) const;
  Result<std::string_view> Text(std::string_view name) const;

 private:
  // Releases either a mapping (munmap of `size` bytes) or a 64-byte aligned allocation.
  // (No member initialisers: they would keep unique_ptr from seeing it as default
  // constructible inside the still incomplete Archive.)
  struct Release {
    size_t size;
    bool mapped;
    void operator()(std::byte* p) const;
  };
  using Buffer = std::unique_ptr<std::byte[], Release>;
  static Buffer Allocate(size_t size);
  static Result<Archive> Validate(Buffer buffer, uint64_t size, const std::string& path,
                                  const ArchiveFormat& format);
  Result<const SectionInfo*> Lookup(std::string_view name, ElementType type) const;

  std::string path_;
  Buffer data_;
  uint64_t size_ = 0;
  uint32_t format_version_ = 0;
  std::vector<SectionInfo> sections_;
  std::map<std::string, size_t, std::less<>> index_;
};

extern template Result<std::span<const uint8_t>> Archive::Get<uint8_t>(std::string_view) const;
extern template Result<std::span<const float>> Archive::Get<float>(std::string_view) const;
extern template Result<std::span<const double>> Archive::Get<double>(std::string_view) const;
extern template Result<std::span<const int32_t>> Archive::Get<int32_t>(std::string_view) const;
extern template Result<std::span<const int64_t>> Archive::Get<int64_t>(std::string_view) const;
extern template Result<std::span<const uint32_t>> Archive::Get<uint32_t>(std::string_view) const;
extern template Result<std::span<const uint64_t>> Archive::Get<uint64_t>(std::string_view) const;

}  // namespace headmotion::archive

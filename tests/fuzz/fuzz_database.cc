// Fuzzes the database loader behind the archive's checksums: the input is a list of edits
// (section, byte offset, value) applied to a small valid database, re-encoded with correct
// checksums, so every structural check of Database::Load is reachable. A database that loads
// is then read through every accessor.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "database/sections.h"
#include "headmotion/database/database.h"
#include "support/synthetic_database.h"

namespace {

using namespace headmotion;

struct Seed {
  std::vector<archive::SectionInfo> sections;
  std::vector<std::string> data;
};

const Seed& GetSeed() {
  static const Seed seed = [] {
    const database::AnalyzedTake a = testing::SyntheticTake("a", 4.0, 0);
    const database::AnalyzedTake b = testing::SyntheticTake("b", 3.0, 1, 1.0, 1.3);
    database::BuildParams params;
    params.mirror = false;
    Result<database::Database> db = database::AssembleDatabase({&a, &b}, params, {});
    HM_ASSERT(db.ok());
    Seed s;
    std::span<const std::byte> image = db->archive().image();
    for (const archive::SectionInfo& info : db->archive().sections()) {
      s.sections.push_back(info);
      s.data.emplace_back(reinterpret_cast<const char*>(image.data()) + info.offset,
                          info.byte_size);
    }
    return s;
  }();
  return seed;
}

template <typename T>
std::vector<T> As(const std::string& d) {
  std::vector<T> v(d.size() / sizeof(T));
  if (!v.empty()) std::memcpy(v.data(), d.data(), v.size() * sizeof(T));
  return v;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const Seed& seed = GetSeed();
  std::vector<std::string> sections = seed.data;
  // Records of 6 bytes: section, 4-byte offset (little endian), value. A value of 0xFF with the
  // offset's top bit set truncates the section at the offset instead.
  for (size_t i = 0; i + 6 <= size; i += 6) {
    std::string& target = sections[data[i] % sections.size()];
    uint32_t offset = 0;
    std::memcpy(&offset, data + i + 1, 4);
    if (target.empty()) continue;
    if ((offset & 0x80000000U) != 0 && data[i + 5] == 0xFF) {
      target.resize((offset & 0x7FFFFFFFU) % target.size());
    } else {
      target[offset % target.size()] = static_cast<char>(data[i + 5]);
    }
  }
  archive::ArchiveWriter writer(database::kMagic, database::kFormatVersion);
  for (size_t k = 0; k < sections.size(); ++k) {
    const archive::SectionInfo& info = seed.sections[k];
    std::string& d = sections[k];
    const size_t element = archive::ElementSize(info.type);
    d.resize(d.size() / element * element);
    Status added = Status::Ok();
    switch (info.type) {
      case archive::ElementType::kText:
        added = writer.AddText(info.name, d);
        break;
      case archive::ElementType::kU8:
        added = writer.Add(info.name, std::span<const uint8_t>(As<uint8_t>(d)));
        break;
      case archive::ElementType::kF32:
        added = writer.Add(info.name, std::span<const float>(As<float>(d)));
        break;
      case archive::ElementType::kF64:
        added = writer.Add(info.name, std::span<const double>(As<double>(d)));
        break;
      case archive::ElementType::kI64:
        added = writer.Add(info.name, std::span<const int64_t>(As<int64_t>(d)));
        break;
      default:
        HM_ASSERT(false);
    }
    if (!added) return 0;  // E.g. text that is no longer valid UTF-8.
  }
  Result<archive::Archive> a =
      archive::Archive::FromBytes(writer.Encode(), database::ArchiveFormatOf(), "fuzz.hmdb");
  if (!a) return 0;
  Result<database::Database> db = database::Database::FromArchive(std::move(*a));
  if (!db) return 0;
  double sink = 0.0;
  for (size_t s = 0; s < db->segment_count(); ++s) {
    const database::SegmentRecord seg = db->segment(s);
    for (float v : db->contour(s)) sink += v;
    sink += db->start_boundary(s).pose.rotation.w() + db->end_boundary(s).angular_velocity.x();
    for (int64_t i = seg.begin; i < seg.end; ++i) {
      sink += db->pose(static_cast<size_t>(seg.take), i).translation.y();
      sink += db->f0_hz(static_cast<size_t>(seg.take), i);
    }
  }
  for (size_t p = 0; p < db->phrase_count(); ++p) sink += db->normalized_phrase_features(p)[0];
  return sink == 12345.678 ? 1 : 0;
}

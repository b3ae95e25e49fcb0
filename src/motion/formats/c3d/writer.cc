#include <algorithm>
#include <cmath>
#include <cstring>
#include <set>
#include <utility>

#include "headmotion/core/atomic_file.h"
#include "headmotion/core/text.h"
#include "headmotion/motion/formats/c3d/c3d.h"
#include "motion/formats/c3d/codec.h"

namespace headmotion::motion {
namespace {

constexpr size_t kBlockSize = c3d_codec::kBlockBytes;

Error Invalid(const std::string& field, const std::string& message) {
  return MakeError(ErrorCode::kInvalidArgument, "", field, message);
}

class Encoder {
 public:
  explicit Encoder(C3dProcessor processor) : processor_(processor) {}

  void Byte(unsigned v) {
    out_.push_back(static_cast<char>(static_cast<unsigned char>(v & 0xffu)));
  }
  void U16(uint16_t v) {
    unsigned char b[2];
    c3d_codec::EncodeU16(v, b, processor_);
    Append(b, 2);
  }
  void I16(int16_t v) {
    unsigned char b[2];
    c3d_codec::EncodeI16(v, b, processor_);
    Append(b, 2);
  }
  bool F32(double v) {
    unsigned char b[4];
    if (!c3d_codec::EncodeF32(v, b, processor_)) return false;
    Append(b, 4);
    return true;
  }
  void Bytes(std::string_view s) { out_.append(s); }
  void PutU16At(size_t at, uint16_t v) {
    unsigned char b[2];
    c3d_codec::EncodeU16(v, b, processor_);
    std::memcpy(out_.data() + at, b, 2);
  }
  void PadTo(size_t size) {
    if (out_.size() < size) out_.append(size - out_.size(), '\0');
  }
  std::string& bytes() { return out_; }
  size_t size() const { return out_.size(); }

 private:
  void Append(const unsigned char* b, size_t n) {
    for (size_t i = 0; i < n; ++i) out_.push_back(static_cast<char>(b[i]));
  }
  C3dProcessor processor_;
  std::string out_;
};

std::string Key(const std::string& group, const std::string& name) {
  return ToLower(group) + ":" + ToLower(name);
}

// Encodes one record's name: 1..127 characters, stored as a signed length (negative = locked).
Status CheckName(const std::string& name, const std::string& field) {
  if (name.empty() || name.size() > 127) {
    return Invalid(field, "names must have 1 to 127 characters");
  }
  return Status::Ok();
}

Status EncodeParameter(const C3dParameter& p, int group_id, bool last, Encoder& e) {
  std::string field = "parameter " + p.group + ":" + p.name;
  HM_RETURN_IF_ERROR(CheckName(p.name, field));
  if (p.dimensions.size() > 7) return Invalid(field, "at most 7 dimensions");
  int64_t elements = 1;
  for (int d : p.dimensions) {
    if (d < 0 || d > 255) return Invalid(field, "dimensions must be 0 to 255");
    elements *= d;
  }
  auto count = static_cast<int64_t>(p.type == C3dType::kChar ? p.chars.size() : p.numbers.size());
  if (count != elements) {
    return Invalid(field, std::to_string(count) + " values for dimensions holding " +
                              std::to_string(elements));
  }
  if (p.description.size() > 255) return Invalid(field, "description longer than 255 bytes");
  int64_t element_bytes = std::abs(static_cast<int>(p.type));
  int64_t after_offset = 2 + static_cast<int64_t>(p.dimensions.size()) + elements * element_bytes +
                         1 + static_cast<int64_t>(p.description.size());
  if (after_offset + 2 > 32767) return Invalid(field, "record larger than 32 KiB");
  int length = static_cast<int>(p.name.size());
  e.Byte(static_cast<unsigned>(p.locked ? -length : length));
  e.Byte(static_cast<unsigned>(group_id));
  e.Bytes(p.name);
  e.I16(last ? int16_t{0} : static_cast<int16_t>(after_offset + 2));
  e.Byte(static_cast<unsigned>(static_cast<int>(p.type)));
  e.Byte(static_cast<unsigned>(p.dimensions.size()));
  for (int d : p.dimensions) e.Byte(static_cast<unsigned>(d));
  if (p.type == C3dType::kChar) {
    e.Bytes(p.chars);
  } else {
    for (double v : p.numbers) {
      if (p.type == C3dType::kFloat) {
        if (!e.F32(v)) return Invalid(field, "value " + FormatDouble(v) + " is not representable");
        continue;
      }
      double lo = p.type == C3dType::kByte ? -128.0 : -32768.0;
      double hi = p.type == C3dType::kByte ? 255.0 : 65535.0;
      if (!(v >= lo && v <= hi) || v != std::floor(v)) {
        return Invalid(field, "value " + FormatDouble(v) + " does not fit the integer type");
      }
      auto i = static_cast<int64_t>(v);
      if (p.type == C3dType::kByte) {
        e.Byte(static_cast<unsigned>(i & 0xff));
      } else {
        e.U16(static_cast<uint16_t>(i & 0xffff));  // Values above 32767 wrap: unsigned counts.
      }
    }
  }
  e.Byte(static_cast<unsigned>(p.description.size()));
  e.Bytes(p.description);
  return Status::Ok();
}

struct GroupEntry {
  std::string name;
  int id = 0;
};

Result<std::string> EncodeParameters(const std::vector<GroupEntry>& groups,
                                     const std::vector<C3dParameter>& parameters,
                                     C3dProcessor processor) {
  Encoder e(processor);
  e.Byte(1);
  e.Byte(0x50);
  e.Byte(0);  // Block count, set below.
  e.Byte(static_cast<unsigned>(processor));
  for (const GroupEntry& g : groups) {
    HM_RETURN_IF_ERROR(CheckName(g.name, "group " + g.name));
    e.Byte(static_cast<unsigned>(g.name.size()));
    e.Byte(static_cast<unsigned>(-g.id));
    e.Bytes(g.name);
    e.I16(3);  // Offset field, description length byte (0): the next record follows.
    e.Byte(0);
  }
  for (size_t i = 0; i < parameters.size(); ++i) {
    const C3dParameter& p = parameters[i];
    int id = 0;
    for (const GroupEntry& g : groups) {
      if (ToLower(g.name) == ToLower(p.group)) id = g.id;
    }
    HM_RETURN_IF_ERROR(EncodeParameter(p, id, i + 1 == parameters.size(), e));
  }
  size_t blocks = (e.size() + 1 + kBlockSize - 1) / kBlockSize;  // +1: room for a 0 terminator.
  if (blocks > 255) return Invalid("parameters", "the parameter section exceeds 255 blocks");
  e.PadTo(blocks * kBlockSize);
  e.bytes()[2] = static_cast<char>(static_cast<unsigned char>(blocks));
  return std::move(e.bytes());
}

Status CheckSpec(const C3dWriteSpec& s) {
  if (s.processor != C3dProcessor::kIntel && s.processor != C3dProcessor::kDec &&
      s.processor != C3dProcessor::kMips) {
    return Invalid("processor", "unknown processor type");
  }
  if (!std::isfinite(s.point_scale) || s.point_scale == 0.0) {
    return Invalid("point_scale", "must be finite and non-zero");
  }
  if (!(s.point_rate > 0.0) || !std::isfinite(s.point_rate)) {
    return Invalid("point_rate", "must be positive");
  }
  if (s.frame_count < 0 || s.frame_count > 4294967295LL) {
    return Invalid("frame_count", "out of range");
  }
  if (s.first_frame < 1 || s.first_frame > 65535) return Invalid("first_frame", "1 to 65535");
  if (s.labels.size() > 65535) return Invalid("labels", "at most 65535 points");
  if (s.points.size() != static_cast<size_t>(s.frame_count) * s.labels.size()) {
    return Invalid("points", "expected frame_count x labels.size() samples");
  }
  if (s.analog_channels < 0 || s.analog_samples_per_frame < 1 ||
      static_cast<int64_t>(s.analog_channels) * s.analog_samples_per_frame > 65535) {
    return Invalid("analog_channels", "channels x samples per frame must be 0 to 65535");
  }
  int64_t per_frame = static_cast<int64_t>(s.analog_channels) * s.analog_samples_per_frame;
  if (static_cast<int64_t>(s.analog.size()) != per_frame * s.frame_count) {
    return Invalid("analog", "expected frame_count x channels x samples_per_frame values");
  }
  if (s.labels_per_parameter < 1 || s.labels_per_parameter > 255) {
    return Invalid("labels_per_parameter", "1 to 255");
  }
  return Status::Ok();
}

}  // namespace

Result<std::string> EncodeC3d(const C3dWriteSpec& s) {
  HM_RETURN_IF_ERROR(CheckSpec(s));
  const bool float_storage = s.point_scale < 0.0;
  const auto point_count = static_cast<int64_t>(s.labels.size());
  const int64_t analog_per_frame =
      static_cast<int64_t>(s.analog_channels) * s.analog_samples_per_frame;

  std::vector<GroupEntry> groups = {{"POINT", 1}, {"ANALOG", 2}};
  std::vector<C3dParameter> params;
  params.push_back(C3dParameter::Int16("POINT", "USED", {static_cast<double>(point_count)}));
  params.push_back(C3dParameter::Float("POINT", "SCALE", {s.point_scale}));
  params.push_back(C3dParameter::Float("POINT", "RATE", {s.point_rate}));
  params.push_back(C3dParameter::Int16("POINT", "DATA_START", {0.0}));
  size_t data_start_index = params.size() - 1;
  if (s.frame_count <= 65535) {
    params.push_back(C3dParameter::Int16("POINT", "FRAMES", {static_cast<double>(s.frame_count)}));
  } else {
    params.push_back(C3dParameter::Float("POINT", "FRAMES", {static_cast<double>(s.frame_count)}));
  }
  params.push_back(C3dParameter::Text("POINT", "UNITS", {s.point_units}));
  auto per = static_cast<size_t>(s.labels_per_parameter);
  for (size_t start = 0, k = 1; start < s.labels.size() || k == 1; start += per, ++k) {
    size_t end = std::min(s.labels.size(), start + per);
    std::vector<std::string> chunk(s.labels.begin() + static_cast<std::ptrdiff_t>(start),
                                   s.labels.begin() + static_cast<std::ptrdiff_t>(end));
    for (const std::string& label : chunk) {
      if (label.size() > 255) return Invalid("labels", "label longer than 255 characters");
    }
    params.push_back(
        C3dParameter::Text("POINT", k == 1 ? "LABELS" : "LABELS" + std::to_string(k), chunk, 4));
  }
  params.push_back(C3dParameter::Int16("ANALOG", "USED", {static_cast<double>(s.analog_channels)}));
  params.push_back(C3dParameter::Float(
      "ANALOG", "RATE", {s.point_rate * static_cast<double>(s.analog_samples_per_frame)}));
  if (s.analog_channels > 0) {
    params.push_back(C3dParameter::Float("ANALOG", "GEN_SCALE", {1.0}));
    auto n = static_cast<size_t>(s.analog_channels);
    params.push_back(
        C3dParameter::Float("ANALOG", "SCALE", std::vector<double>(n, 1.0), {static_cast<int>(n)}));
    params.push_back(C3dParameter::Int16("ANALOG", "OFFSET", std::vector<double>(n, 0.0),
                                         {static_cast<int>(n)}));
  }
  std::set<std::string> generated;
  for (const C3dParameter& p : params) generated.insert(Key(p.group, p.name));
  for (const C3dParameter& p : s.extra_parameters) {
    if (generated.count(Key(p.group, p.name)) != 0) continue;
    HM_RETURN_IF_ERROR(CheckName(p.group, "parameter " + p.group + ":" + p.name));
    bool known = false;
    for (const GroupEntry& g : groups) known = known || ToLower(g.name) == ToLower(p.group);
    if (!known) {
      if (groups.size() >= 127) return Invalid("extra_parameters", "at most 127 groups");
      groups.push_back({p.group, static_cast<int>(groups.size()) + 1});
    }
    params.push_back(p);
  }

  // The data start depends on the section's size, which does not depend on its value.
  Result<std::string> section = EncodeParameters(groups, params, s.processor);
  if (!section) return section.error();
  size_t data_start_block = 2 + section->size() / kBlockSize;
  if (data_start_block > 65535) return Invalid("parameters", "data start beyond block 65535");
  params[data_start_index].numbers = {static_cast<double>(data_start_block)};
  section = EncodeParameters(groups, params, s.processor);
  if (!section) return section.error();

  Encoder e(s.processor);
  const auto last_frame = std::min<int64_t>(s.first_frame + s.frame_count - 1, 65535);
  e.Byte(2);
  e.Byte(0x50);
  e.U16(static_cast<uint16_t>(point_count));
  e.U16(static_cast<uint16_t>(analog_per_frame));
  e.U16(static_cast<uint16_t>(s.first_frame));
  e.U16(static_cast<uint16_t>(std::max<int64_t>(last_frame, 0)));
  e.U16(10);  // Maximum interpolation gap.
  if (!e.F32(s.point_scale)) return Invalid("point_scale", "not representable");
  e.U16(static_cast<uint16_t>(data_start_block));
  e.U16(static_cast<uint16_t>(s.analog_samples_per_frame));
  if (!e.F32(s.point_rate)) return Invalid("point_rate", "not representable");
  e.PadTo(kBlockSize);
  e.Bytes(*section);

  const double unit = std::fabs(s.point_scale);
  for (int64_t f = 0; f < s.frame_count; ++f) {
    for (int64_t i = 0; i < point_count; ++i) {
      const C3dPoint& p = s.points[static_cast<size_t>(f * point_count + i)];
      std::string field =
          "frame " + std::to_string(f) + ", point " + s.labels[static_cast<size_t>(i)];
      int64_t word = -1;
      if (p.valid()) {
        // Camera masks are kept to 7 bits so that the word stays non-negative as an int16.
        int64_t residual = std::clamp<int64_t>(std::llround(p.residual / unit), 0, 255);
        word = (int64_t{p.cameras & 0x7f} << 8) | residual;
      }
      double coords[3] = {p.valid() ? p.x : 0.0, p.valid() ? p.y : 0.0, p.valid() ? p.z : 0.0};
      if (float_storage) {
        for (double c : coords) {
          if (!e.F32(c))
            return Invalid(field, "coordinate " + FormatDouble(c) + " not representable");
        }
        e.F32(static_cast<double>(word));
      } else {
        for (double c : coords) {
          double q = std::round(c / s.point_scale);
          if (!(q >= -32768.0 && q <= 32767.0)) {
            return Invalid(field, "coordinate " + FormatDouble(c) +
                                      " exceeds the int16 range at scale " +
                                      FormatDouble(s.point_scale));
          }
          e.I16(static_cast<int16_t>(q));
        }
        e.I16(static_cast<int16_t>(word));
      }
    }
    for (int64_t a = 0; a < analog_per_frame; ++a) {
      double v = s.analog[static_cast<size_t>(f * analog_per_frame + a)];
      std::string field = "frame " + std::to_string(f) + ", analog sample " + std::to_string(a);
      if (float_storage) {
        if (!e.F32(v)) return Invalid(field, "value not representable");
      } else {
        double q = std::round(v);
        if (!(q >= -32768.0 && q <= 32767.0)) return Invalid(field, "exceeds the int16 range");
        e.I16(static_cast<int16_t>(q));
      }
    }
  }
  e.PadTo((e.size() + kBlockSize - 1) / kBlockSize * kBlockSize);
  return std::move(e.bytes());
}

Status WriteC3d(const std::string& path, const C3dWriteSpec& spec) {
  Result<std::string> bytes = EncodeC3d(spec);
  if (!bytes) return bytes.error().InFile(path);
  return WriteFileAtomic(path, *bytes, /*binary=*/true);
}

}  // namespace headmotion::motion

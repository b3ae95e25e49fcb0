#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>

#include "headmotion/core/atomic_file.h"
#include "headmotion/core/text.h"
#include "headmotion/motion/formats/c3d/c3d.h"
#include "motion/formats/c3d/codec.h"

namespace headmotion::motion {
namespace {

constexpr int kMaxDimensions = 7;
constexpr double kMaxRateHz = 1e6;  // Faster "frame rates" are corrupt words, not captures.

std::string Upper(std::string_view s) {
  std::string out(s);
  for (char& c : out) {
    if (c >= 'a' && c <= 'z') c = static_cast<char>(c - 'a' + 'A');
  }
  return out;
}

std::string Hex(unsigned value) {
  static const char* kDigits = "0123456789abcdef";
  std::string s = "0x";
  s += kDigits[(value >> 4) & 0xfu];
  s += kDigits[value & 0xfu];
  return s;
}

class C3dParser {
 public:
  C3dParser(std::string_view bytes, const std::string& name, const C3dReadOptions& options)
      : bytes_(bytes), name_(name), options_(options), size_(static_cast<int64_t>(bytes.size())) {}

  Result<C3dFile> Run() {
    HM_RETURN_IF_ERROR(ReadHeader());
    HM_RETURN_IF_ERROR(ReadParameters());
    HM_RETURN_IF_ERROR(ResolveLayout());
    if (options_.read_points || options_.read_analog) HM_RETURN_IF_ERROR(ReadData());
    return std::move(file_);
  }

 private:
  Error Fail(int64_t offset, const std::string& message) const {
    return MakeError(ErrorCode::kFormat, name_, "byte " + std::to_string(offset), message);
  }
  Error FailParameter(const C3dParameter& p, const std::string& message) const {
    return MakeError(
        ErrorCode::kFormat, name_,
        "parameter " + p.group + ":" + p.name + " (byte " + std::to_string(p.offset) + ")",
        message);
  }
  Error FailData(const std::string& field, const std::string& message) const {
    return MakeError(ErrorCode::kFormat, name_, field, message);
  }

  // All reads below are on ranges the caller has checked against size_.
  unsigned Byte(int64_t off) const {
    unsigned char b;
    std::memcpy(&b, bytes_.data() + off, 1);
    return b;
  }
  int SignedByte(int64_t off) const {
    unsigned b = Byte(off);
    return b >= 128 ? static_cast<int>(b) - 256 : static_cast<int>(b);
  }
  uint16_t U16(int64_t off) const {
    unsigned char b[2];
    std::memcpy(b, bytes_.data() + off, 2);
    return c3d_codec::DecodeU16(b, file_.processor);
  }
  int16_t I16(int64_t off) const {
    unsigned char b[2];
    std::memcpy(b, bytes_.data() + off, 2);
    return c3d_codec::DecodeI16(b, file_.processor);
  }
  double F32(int64_t off) const {
    unsigned char b[4];
    std::memcpy(b, bytes_.data() + off, 4);
    return c3d_codec::DecodeF32(b, file_.processor);
  }
  std::string Text(int64_t off, int64_t n) const {
    return std::string(bytes_.substr(static_cast<size_t>(off), static_cast<size_t>(n)));
  }

  Status ReadHeader() {
    if (size_ < c3d_codec::kBlockBytes) {
      return Fail(size_, "truncated header: the file has " + std::to_string(size_) +
                             " bytes, a C3D header needs 512");
    }
    if (Byte(1) != 0x50) {
      return Fail(1, "not a C3D file: byte 1 is " + Hex(Byte(1)) + ", expected 0x50");
    }
    C3dHeader& h = file_.header;
    h.parameter_block = static_cast<int>(Byte(0));
    if (h.parameter_block == 0) return Fail(0, "the parameter section block number is 0");
    param_start_ = (h.parameter_block - 1) * c3d_codec::kBlockBytes;
    if (param_start_ + 4 > size_) {
      return Fail(0, "the parameter section (block " + std::to_string(h.parameter_block) +
                         ", byte " + std::to_string(param_start_) +
                         ") lies past the end of the file (" + std::to_string(size_) + " bytes)");
    }
    unsigned processor = Byte(param_start_ + 3);
    if (processor < 84 || processor > 86) {
      return Fail(param_start_ + 3, "unknown processor type " + std::to_string(processor) +
                                        " (expected 84 Intel, 85 DEC or 86 MIPS)");
    }
    file_.processor = static_cast<C3dProcessor>(processor);
    int64_t blocks = Byte(param_start_ + 2);
    if (blocks == 0) return Fail(param_start_ + 2, "the parameter section has 0 blocks");
    param_end_ = param_start_ + blocks * c3d_codec::kBlockBytes;
    if (param_end_ > size_) {
      return Fail(param_start_ + 2, "the parameter section of " + std::to_string(blocks) +
                                        " blocks ends at byte " + std::to_string(param_end_) +
                                        ", past the end of the file (" + std::to_string(size_) +
                                        " bytes)");
    }
    h.point_count = U16(2);
    h.analog_per_frame = U16(4);
    h.first_frame = U16(6);
    h.last_frame = U16(8);
    h.max_interpolation_gap = U16(10);
    h.scale = static_cast<float>(F32(12));
    h.data_start_block = U16(16);
    h.analog_samples_per_frame = U16(18);
    h.frame_rate = static_cast<float>(F32(20));
    return Status::Ok();
  }

  // The parameter section: a 4-byte header, then group and parameter records, each linked to
  // the next by a 16-bit offset; a zero name length or a zero offset ends the list.
  Status ReadParameters() {
    std::map<int, std::string> group_names;
    struct Pending {
      int group_id;
      C3dParameter parameter;
    };
    std::vector<Pending> pending;
    int64_t pos = param_start_ + 4;
    while (pos + 2 <= param_end_) {
      int name_length = SignedByte(pos);
      int id = SignedByte(pos + 1);
      if (name_length == 0) break;
      if (id == 0) return Fail(pos + 1, "parameter record with group number 0");
      int64_t n = std::abs(name_length);
      int64_t offset_pos = pos + 2 + n;
      if (offset_pos + 2 > param_end_) {
        return Fail(pos, "a parameter record runs past the end of the parameter section (byte " +
                             std::to_string(param_end_) + ")");
      }
      std::string name = Upper(Trim(Text(pos + 2, n)));
      int offset = I16(offset_pos);
      if (offset < 0) {
        return Fail(offset_pos, "record " + name + " has a negative offset to the next record");
      }
      int64_t next = offset == 0 ? -1 : offset_pos + offset;
      if (next > param_end_) {
        return Fail(offset_pos, "record " + name + " points to byte " + std::to_string(next) +
                                    ", past the end of the parameter section (byte " +
                                    std::to_string(param_end_) + ")");
      }
      int64_t cursor = offset_pos + 2;
      auto need = [&](int64_t bytes, const std::string& what) -> Status {
        if (cursor + bytes > param_end_) {
          return Fail(cursor, "reading " + what + " of " + name +
                                  " would pass the end of the parameter section (byte " +
                                  std::to_string(param_end_) + ")");
        }
        return Status::Ok();
      };
      // The next record must not start inside this one: this also guarantees progress.
      auto check_next = [&]() -> Status {
        if (next >= 0 && next < cursor) {
          return Fail(offset_pos, "the offset of record " + name + " points inside the record");
        }
        return Status::Ok();
      };
      std::string description;
      auto read_description = [&]() -> Status {
        // The description is optional in practice: some writers end the record early.
        if (cursor + 1 > param_end_ || (next >= 0 && cursor + 1 > next)) return Status::Ok();
        int64_t length = Byte(cursor);
        ++cursor;
        HM_RETURN_IF_ERROR(need(length, "the description"));
        description = Text(cursor, length);
        cursor += length;
        return Status::Ok();
      };
      if (id < 0) {
        HM_RETURN_IF_ERROR(check_next());
        HM_RETURN_IF_ERROR(read_description());
        C3dGroup group;
        group.id = -id;
        group.name = name;
        group.description = std::string(Trim(description));
        group.locked = name_length < 0;
        if (group_names.count(group.id) != 0) {
          file_.notes.push_back("group number " + std::to_string(group.id) +
                                " is used twice; the first name is kept");
        } else {
          group_names[group.id] = name;
        }
        file_.groups.push_back(std::move(group));
      } else {
        C3dParameter p;
        p.name = name;
        p.offset = pos;
        p.locked = name_length < 0;
        HM_RETURN_IF_ERROR(need(2, "the type"));
        int type = SignedByte(cursor);
        int dims = static_cast<int>(Byte(cursor + 1));
        if (type != -1 && type != 1 && type != 2 && type != 4) {
          return Fail(cursor, "parameter " + name + " has unknown type " + std::to_string(type));
        }
        if (dims > kMaxDimensions) {
          return Fail(cursor + 1, "parameter " + name + " has " + std::to_string(dims) +
                                      " dimensions (at most 7)");
        }
        p.type = static_cast<C3dType>(type);
        cursor += 2;
        HM_RETURN_IF_ERROR(need(dims, "the dimensions"));
        int64_t elements = 1;
        for (int d = 0; d < dims; ++d) {
          int size = static_cast<int>(Byte(cursor + d));
          p.dimensions.push_back(size);
          elements *= size;  // <= 255^7: no overflow in 64 bits.
        }
        cursor += dims;
        int64_t element_bytes = std::abs(type);
        HM_RETURN_IF_ERROR(need(elements * element_bytes, "the values"));
        if (p.type == C3dType::kChar) {
          p.chars = Text(cursor, elements);
        } else {
          p.numbers.reserve(static_cast<size_t>(elements));
          for (int64_t e = 0; e < elements; ++e) {
            int64_t at = cursor + e * element_bytes;
            double v = type == 1   ? static_cast<double>(SignedByte(at))
                       : type == 2 ? static_cast<double>(I16(at))
                                   : F32(at);
            p.numbers.push_back(v);
          }
        }
        cursor += elements * element_bytes;
        HM_RETURN_IF_ERROR(check_next());
        HM_RETURN_IF_ERROR(read_description());
        p.description = std::string(Trim(description));
        pending.push_back({id, std::move(p)});
      }
      if (next < 0) break;
      pos = next;
    }
    for (Pending& item : pending) {
      auto it = group_names.find(item.group_id);
      if (it == group_names.end()) {
        file_.notes.push_back("parameter " + item.parameter.name + " belongs to group number " +
                              std::to_string(item.group_id) + ", which is not defined");
      } else {
        item.parameter.group = it->second;
      }
      file_.parameters.push_back(std::move(item.parameter));
    }
    return Status::Ok();
  }

  // A numeric scalar parameter or nullopt; Fails on a char parameter or an empty one.
  Result<std::optional<double>> Scalar(std::string_view group, std::string_view name,
                                       bool as_unsigned) const {
    const C3dParameter* p = file_.Find(group, name);
    if (p == nullptr) return std::optional<double>();
    std::optional<double> v = as_unsigned ? p->Unsigned(0) : p->Number(0);
    if (!v) return FailParameter(*p, "expected a number");
    return v;
  }

  Status ResolveLayout() {
    C3dFile& f = file_;
    const C3dHeader& h = f.header;

    Result<std::optional<double>> used = Scalar("POINT", "USED", true);
    if (!used) return used.error();
    f.point_count = h.point_count;
    if (used->has_value()) {
      auto n = static_cast<int64_t>(**used);
      if (n != h.point_count) {
        f.notes.push_back("POINT:USED (" + std::to_string(n) + ") differs from the header (" +
                          std::to_string(h.point_count) + "); POINT:USED is used");
      }
      f.point_count = n;
    }

    Result<std::optional<double>> scale = Scalar("POINT", "SCALE", false);
    if (!scale) return scale.error();
    f.point_scale = scale->value_or(static_cast<double>(h.scale));
    if (!std::isfinite(f.point_scale) || f.point_scale == 0.0) {
      std::string text = FormatDouble(f.point_scale);
      if (const C3dParameter* p = f.Find("POINT", "SCALE")) {
        return FailParameter(*p, "the point scale is " + text + "; it must be finite and non-zero");
      }
      return Fail(12, "the header point scale is " + text + "; it must be finite and non-zero");
    }
    if (scale->has_value() && std::signbit(**scale) != std::signbit(h.scale)) {
      f.notes.push_back("POINT:SCALE and the header scale differ in sign; POINT:SCALE is used");
    }
    f.float_storage = f.point_scale < 0.0;

    Result<std::optional<double>> rate = Scalar("POINT", "RATE", false);
    if (!rate) return rate.error();
    f.point_rate = rate->value_or(static_cast<double>(h.frame_rate));
    if (!(f.point_rate > 0.0) || !(f.point_rate <= kMaxRateHz)) {
      std::string text = "the frame rate is " + FormatDouble(f.point_rate) +
                         " Hz; it must be positive and at most 1e6 Hz";
      if (const C3dParameter* p = f.Find("POINT", "RATE")) return FailParameter(*p, text);
      return Fail(20, text);
    }

    // Frame range: the header holds 16-bit numbers; longer trials state the count in
    // POINT:FRAMES or the 32-bit TRIAL:ACTUAL_START_FIELD / ACTUAL_END_FIELD pairs.
    f.first_frame = h.first_frame;
    int64_t header_frames = h.last_frame >= h.first_frame ? h.last_frame - h.first_frame + 1 : 0;
    f.frame_count = header_frames;
    Result<std::optional<double>> frames = Scalar("POINT", "FRAMES", true);
    if (!frames) return frames.error();
    if (frames->has_value()) {
      double v = **frames;
      if (!(v >= 0.0) || v > 4294967295.0) {
        return FailParameter(*f.Find("POINT", "FRAMES"),
                             "the frame count " + FormatDouble(v) + " is out of range");
      }
      auto n = static_cast<int64_t>(v);
      if (n != header_frames) {
        if (header_frames == 0 || n > 65535) {
          f.frame_count = n;
        } else {
          f.notes.push_back("POINT:FRAMES (" + std::to_string(n) + ") differs from the header (" +
                            std::to_string(header_frames) + " frames); the header is used");
        }
      }
    }
    const C3dParameter* trial_start = f.Find("TRIAL", "ACTUAL_START_FIELD");
    const C3dParameter* trial_end = f.Find("TRIAL", "ACTUAL_END_FIELD");
    if (trial_start && trial_end && trial_start->numbers.size() >= 2 &&
        trial_end->numbers.size() >= 2) {
      auto field = [](const C3dParameter& p) {
        return static_cast<int64_t>(*p.Unsigned(0)) + (static_cast<int64_t>(*p.Unsigned(1)) << 16);
      };
      int64_t first = field(*trial_start), last = field(*trial_end);
      if (last >= first && last - first + 1 > 65535 && f.frame_count <= 65535) {
        f.first_frame = first;
        f.frame_count = last - first + 1;
      }
    }

    f.analog_per_frame = h.analog_per_frame;
    if (const C3dParameter* analog_used = f.Find("ANALOG", "USED")) {
      std::optional<double> channels = analog_used->Unsigned(0);
      // Whole channel counts only: a fractional or absurd value must not reach the modulo.
      if (channels && *channels >= 1.0 && *channels <= 65535.0 &&
          h.analog_per_frame % static_cast<int>(*channels) != 0) {
        f.notes.push_back("the header's " + std::to_string(h.analog_per_frame) +
                          " analog samples per frame are not a multiple of ANALOG:USED (" +
                          FormatDouble(*channels) + ")");
      }
    }

    if (h.data_start_block == 0) return Fail(16, "the data section block number is 0");
    f.data_offset = (static_cast<int64_t>(h.data_start_block) - 1) * c3d_codec::kBlockBytes;
    if (f.data_offset < param_end_) {
      return Fail(16, "the data section (block " + std::to_string(h.data_start_block) +
                          ") starts inside the parameter section, which ends at byte " +
                          std::to_string(param_end_));
    }
    Result<std::optional<double>> data_start = Scalar("POINT", "DATA_START", true);
    if (!data_start) return data_start.error();
    if (data_start->has_value() && static_cast<int64_t>(**data_start) != h.data_start_block) {
      f.notes.push_back("POINT:DATA_START (" + FormatDouble(**data_start) +
                        ") differs from the header (" + std::to_string(h.data_start_block) +
                        "); the header is used");
    }
    int64_t word = f.float_storage ? 4 : 2;
    frame_bytes_ = (f.point_count * 4 + f.analog_per_frame) * word;
    int64_t available = size_ - f.data_offset;
    if (available < 0) {
      return Fail(16, "the data section starts at byte " + std::to_string(f.data_offset) +
                          ", past the end of the file (" + std::to_string(size_) + " bytes)");
    }
    if (frame_bytes_ > 0 && f.frame_count > available / frame_bytes_) {
      return Fail(f.data_offset, "the data section of " + std::to_string(f.frame_count) +
                                     " frames x " + std::to_string(frame_bytes_) + " bytes needs " +
                                     std::to_string(f.frame_count * frame_bytes_) +
                                     " bytes, the file has " + std::to_string(available) +
                                     " after byte " + std::to_string(f.data_offset));
    }

    // Labels: POINT:LABELS holds the first 255, LABELS2, LABELS3, ... the rest.
    for (int k = 1;; ++k) {
      std::string pname = k == 1 ? "LABELS" : "LABELS" + std::to_string(k);
      const C3dParameter* p = f.Find("POINT", pname);
      if (p == nullptr) break;
      if (p->type != C3dType::kChar) return FailParameter(*p, "labels must be characters");
      for (std::string& s : p->Strings()) f.labels.push_back(std::move(s));
    }
    if (static_cast<int64_t>(f.labels.size()) > f.point_count) {
      f.labels.resize(static_cast<size_t>(f.point_count));
    }
    if (static_cast<int64_t>(f.labels.size()) < f.point_count) {
      f.notes.push_back("only " + std::to_string(f.labels.size()) + " labels for " +
                        std::to_string(f.point_count) + " points; the others are unnamed");
      f.labels.resize(static_cast<size_t>(f.point_count));
    }
    f.point_units = "mm";
    if (const C3dParameter* units = f.Find("POINT", "UNITS")) {
      std::vector<std::string> s = units->Strings();
      if (!s.empty() && !s[0].empty()) f.point_units = s[0];
    }
    return Status::Ok();
  }

  Status ReadData() {
    C3dFile& f = file_;
    int64_t word = f.float_storage ? 4 : 2;
    double residual_unit = std::fabs(f.point_scale);
    int64_t non_finite = 0;
    if (frame_bytes_ == 0) return Status::Ok();  // No points, no analog: nothing to decode.
    if (options_.read_points) f.points.resize(static_cast<size_t>(f.frame_count * f.point_count));
    if (options_.read_analog) {
      f.analog.resize(static_cast<size_t>(f.frame_count * f.analog_per_frame));
    }
    for (int64_t frame = 0; frame < f.frame_count; ++frame) {
      int64_t base = f.data_offset + frame * frame_bytes_;
      if (options_.read_points) {
        for (int64_t i = 0; i < f.point_count; ++i) {
          int64_t at = base + i * 4 * word;
          C3dPoint& p = f.points[static_cast<size_t>(frame * f.point_count + i)];
          double x, y, z;
          int64_t residual_word;
          if (f.float_storage) {
            x = F32(at);
            y = F32(at + 4);
            z = F32(at + 8);
            // The fourth value is the residual word stored as a float.
            double w = F32(at + 12);
            residual_word =
                !std::isfinite(w) || w < 0.0 ? -1 : static_cast<int64_t>(std::min(w, 65535.0));
          } else {
            x = I16(at) * f.point_scale;
            y = I16(at + 2) * f.point_scale;
            z = I16(at + 4) * f.point_scale;
            residual_word = I16(at + 6);
          }
          p.x = static_cast<float>(x);
          p.y = static_cast<float>(y);
          p.z = static_cast<float>(z);
          if (residual_word < 0) {
            p.residual = -1.0f;
            p.cameras = 0;
            continue;
          }
          if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
            ++non_finite;
            p.residual = -1.0f;
            continue;
          }
          p.residual =
              static_cast<float>(static_cast<double>(residual_word & 0xff) * residual_unit);
          p.cameras = static_cast<uint8_t>((residual_word >> 8) & 0xff);
        }
      }
      if (options_.read_analog) {
        int64_t at = base + f.point_count * 4 * word;
        for (int64_t a = 0; a < f.analog_per_frame; ++a) {
          double v = f.float_storage ? F32(at + a * 4) : static_cast<double>(I16(at + a * 2));
          f.analog[static_cast<size_t>(frame * f.analog_per_frame + a)] = static_cast<float>(v);
        }
      }
    }
    if (non_finite > 0) {
      f.notes.push_back(std::to_string(non_finite) +
                        " samples with non-finite coordinates were marked missing");
    }
    return Status::Ok();
  }

  std::string_view bytes_;
  std::string name_;
  C3dReadOptions options_;
  int64_t size_ = 0;
  int64_t param_start_ = 0;
  int64_t param_end_ = 0;
  int64_t frame_bytes_ = 0;
  C3dFile file_;
};

bool EqualsIgnoreCase(std::string_view a, std::string_view b) {
  return a.size() == b.size() && Upper(a) == Upper(b);
}

}  // namespace

const char* C3dProcessorName(C3dProcessor processor) {
  switch (processor) {
    case C3dProcessor::kIntel:
      return "Intel";
    case C3dProcessor::kDec:
      return "DEC";
    case C3dProcessor::kMips:
      return "MIPS";
  }
  return "unknown";
}

int64_t C3dParameter::element_count() const {
  int64_t n = 1;
  for (int d : dimensions) n *= d;
  return n;
}

std::optional<double> C3dParameter::Number(size_t i) const {
  if (type == C3dType::kChar || i >= numbers.size()) return std::nullopt;
  return numbers[i];
}

std::optional<double> C3dParameter::Unsigned(size_t i) const {
  std::optional<double> v = Number(i);
  if (!v || *v >= 0.0) return v;
  if (type == C3dType::kInt16) return *v + 65536.0;
  if (type == C3dType::kByte) return *v + 256.0;
  return v;
}

std::vector<std::string> C3dParameter::Strings() const {
  std::vector<std::string> out;
  if (type != C3dType::kChar) return out;
  if (dimensions.empty()) {
    out.emplace_back(Trim(chars));
    return out;
  }
  size_t width = static_cast<size_t>(dimensions[0]);
  if (width == 0) return out;
  for (size_t at = 0; at + width <= chars.size(); at += width) {
    std::string s = chars.substr(at, width);
    // Some writers pad with NULs instead of spaces.
    size_t nul = s.find('\0');
    if (nul != std::string::npos) s.resize(nul);
    out.emplace_back(Trim(s));
  }
  return out;
}

C3dParameter C3dParameter::Int16(std::string group, std::string name, std::vector<double> values,
                                 std::vector<int> dimensions) {
  C3dParameter p;
  p.group = std::move(group);
  p.name = std::move(name);
  p.type = C3dType::kInt16;
  p.numbers = std::move(values);
  p.dimensions = std::move(dimensions);
  if (p.dimensions.empty() && p.numbers.size() != 1) {
    p.dimensions = {static_cast<int>(p.numbers.size())};
  }
  return p;
}

C3dParameter C3dParameter::Float(std::string group, std::string name, std::vector<double> values,
                                 std::vector<int> dimensions) {
  C3dParameter p =
      Int16(std::move(group), std::move(name), std::move(values), std::move(dimensions));
  p.type = C3dType::kFloat;
  return p;
}

C3dParameter C3dParameter::Text(std::string group, std::string name,
                                const std::vector<std::string>& values, int min_width) {
  C3dParameter p;
  p.group = std::move(group);
  p.name = std::move(name);
  p.type = C3dType::kChar;
  size_t width = static_cast<size_t>(std::max(min_width, 1));
  for (const std::string& v : values) width = std::max(width, v.size());
  for (const std::string& v : values) {
    p.chars += v;
    p.chars.append(width - v.size(), ' ');
  }
  p.dimensions = {static_cast<int>(width), static_cast<int>(values.size())};
  return p;
}

const C3dParameter* C3dFile::Find(std::string_view group, std::string_view name) const {
  for (const C3dParameter& p : parameters) {
    if (EqualsIgnoreCase(p.group, group) && EqualsIgnoreCase(p.name, name)) return &p;
  }
  return nullptr;
}

std::string_view StripC3dSubject(std::string_view label) {
  size_t colon = label.rfind(':');
  return colon == std::string_view::npos ? label : Trim(label.substr(colon + 1));
}

Result<int64_t> FindC3dLabel(const std::vector<std::string>& labels, std::string_view marker) {
  std::string_view want = Trim(marker);
  for (size_t i = 0; i < labels.size(); ++i) {
    if (EqualsIgnoreCase(Trim(labels[i]), want)) return static_cast<int64_t>(i);
  }
  std::vector<size_t> hits;
  for (size_t i = 0; i < labels.size(); ++i) {
    if (EqualsIgnoreCase(StripC3dSubject(labels[i]), StripC3dSubject(want))) hits.push_back(i);
  }
  if (hits.empty()) {
    return MakeError(ErrorCode::kNotFound, "marker " + std::string(want) + " is not in the file");
  }
  if (hits.size() > 1) {
    std::string names;
    for (size_t i : hits) names += (names.empty() ? "" : ", ") + labels[i];
    return MakeError(ErrorCode::kInvalidArgument, "marker " + std::string(want) +
                                                      " is ambiguous (" + names +
                                                      "); name it with its subject prefix");
  }
  return static_cast<int64_t>(hits[0]);
}

Result<C3dFile> ParseC3d(std::string_view bytes, const std::string& name,
                         const C3dReadOptions& options) {
  return C3dParser(bytes, name, options).Run();
}

Result<C3dFile> ReadC3d(const std::string& path, const C3dReadOptions& options) {
  Result<std::string> bytes = ReadFileBytes(path);
  if (!bytes) return bytes.error();
  return ParseC3d(*bytes, path, options);
}

}  // namespace headmotion::motion

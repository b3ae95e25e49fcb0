// glTF 2.0 input: the rotation (and translation) animation of one node as a head track.
//
// tinygltf parses the file; before it runs, the container and the JSON are checked here so
// that malformed input gets a located error (byte offset, line and column) and cannot reach
// tinygltf's recursive value parser with unbounded nesting. Everything read from the model
// afterwards (indices, accessor ranges, strides) is checked against the buffers' real sizes.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>

#include "core/json_text.h"
#include "headmotion/core/atomic_file.h"
#include "headmotion/core/text.h"
#include "headmotion/motion/formats/gltf/gltf.h"
#include "headmotion/motion/frame_rate.h"
#include "motion/formats/gltf/tinygltf.h"
#include "motion/quote.h"

namespace headmotion::motion {
namespace {

namespace gltf = headmotion_tinygltf;
namespace fs = std::filesystem;

// glTF files of real scenes nest a few levels; far deeper nesting is an attack on recursive
// parsers.
constexpr int kMaxJsonDepth = 64;
// External buffers larger than this are refused (a motion file needs kilobytes).
constexpr uintmax_t kMaxExternalBuffer = uintmax_t{1} << 30;

uint32_t ReadU32(std::string_view bytes, size_t at) {
  unsigned char b[4];
  std::memcpy(b, bytes.data() + at, 4);
  return static_cast<uint32_t>(b[0]) | static_cast<uint32_t>(b[1]) << 8 |
         static_cast<uint32_t>(b[2]) << 16 | static_cast<uint32_t>(b[3]) << 24;
}

struct Container {
  bool binary = false;
  std::string_view json;   // The JSON text (whole file, or the GLB's JSON chunk).
  size_t json_offset = 0;  // Where it starts in the file.
};

Result<Container> SplitContainer(std::string_view bytes, const std::string& file) {
  auto fail = [&](size_t at, const std::string& message) {
    return MakeError(ErrorCode::kFormat, file, "byte " + std::to_string(at), message);
  };
  if (bytes.size() > std::numeric_limits<uint32_t>::max()) {
    return MakeError(ErrorCode::kUnsupported, file, "", "glTF files of 4 GiB or more are not read");
  }
  Container c;
  if (bytes.size() < 4 || bytes.substr(0, 4) != "glTF") {
    c.json = bytes;
    return c;
  }
  c.binary = true;
  if (bytes.size() < 20) return fail(bytes.size(), "GLB ends inside its 20-byte header");
  const uint32_t version = ReadU32(bytes, 4), length = ReadU32(bytes, 8),
                 json_length = ReadU32(bytes, 12), json_type = ReadU32(bytes, 16);
  if (version != 2) {
    return MakeError(ErrorCode::kUnsupported, file, "byte 4",
                     "GLB version " + std::to_string(version) + " (only version 2 is read)");
  }
  if (length > bytes.size()) {
    return fail(8, "GLB length " + std::to_string(length) + " exceeds the file's " +
                       std::to_string(bytes.size()) + " bytes (truncated file?)");
  }
  if (length < 20) return fail(8, "GLB length " + std::to_string(length) + " is below 20");
  if (json_type != 0x4E4F534A) return fail(16, "first GLB chunk is not JSON");
  if (json_length == 0 || json_length > length - 20) {
    return fail(12, "JSON chunk length " + std::to_string(json_length) +
                        " does not fit in the GLB length " + std::to_string(length));
  }
  if (json_length % 4 != 0) return fail(12, "JSON chunk length is not a multiple of 4");
  const size_t next = 20 + static_cast<size_t>(json_length);
  if (next < length) {
    if (length - next < 8) return fail(next, "GLB ends inside a chunk header");
    const uint32_t bin_length = ReadU32(bytes, next), bin_type = ReadU32(bytes, next + 4);
    if (bin_type != 0x004E4942) return fail(next + 4, "second GLB chunk is not BIN");
    if (bin_length > length - next - 8) {
      return fail(next, "BIN chunk length " + std::to_string(bin_length) +
                            " runs past the GLB length " + std::to_string(length));
    }
    if (bin_length % 4 != 0) return fail(next, "BIN chunk length is not a multiple of 4");
  }
  c.json = bytes.substr(20, json_length);
  c.json_offset = 20;
  return c;
}

// The index and size fields headmotion reads, by array: each must be an integer >= 0 where
// present. tinygltf silently keeps its default for a negative or fractional value, which
// would surface much later as a misleading symptom (garbage rotations, a failed decode).
struct FieldList {
  const char* array;
  std::initializer_list<const char*> fields;
};
constexpr FieldList kIndexFields[] = {
    {"accessors", {"bufferView", "byteOffset", "count", "componentType"}},
    {"bufferViews", {"buffer", "byteOffset", "byteLength", "byteStride"}},
    {"buffers", {"byteLength"}},
    {"nodes", {"mesh", "skin", "camera"}},
};

bool IsIndex(const nlohmann::json& v) {
  return v.is_number_unsigned() || (v.is_number_integer() && v.get<int64_t>() >= 0);
}

std::string ShortValue(const nlohmann::json& v) {
  return internal::PrintableToken(v.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
}

// Bytes a base64 payload decodes to (padding excluded); nullopt if it is not base64.
std::optional<size_t> Base64Length(std::string_view text) {
  size_t symbols = 0, padding = 0;
  for (char c : text) {
    if (c == '=') {
      ++padding;
    } else if (padding == 0 &&
               (std::isalnum(static_cast<unsigned char>(c)) || c == '+' || c == '/')) {
      ++symbols;
    } else {
      return std::nullopt;
    }
  }
  if (padding > 2 || (symbols + padding) % 4 == 1) return std::nullopt;
  return symbols * 6 / 8;
}

// The fields tinygltf would misread, and buffers whose byteLength disagrees with their data
// URI, as errors naming the object, the field and its value.
Status CheckFields(const nlohmann::json& root, const std::string& file) {
  if (!root.is_object()) return {};
  auto fail = [&](const std::string& where, const std::string& message) {
    return MakeError(ErrorCode::kFormat, file, where, message);
  };
  for (const FieldList& list : kIndexFields) {
    auto array = root.find(list.array);
    if (array == root.end() || !array->is_array()) continue;
    for (size_t i = 0; i < array->size(); ++i) {
      const nlohmann::json& object = (*array)[i];
      if (!object.is_object()) continue;
      const std::string at = std::string(list.array) + "[" + std::to_string(i) + "]";
      for (const char* field : list.fields) {
        auto v = object.find(field);
        if (v != object.end() && !IsIndex(*v)) {
          return fail(at + "." + field, "is " + ShortValue(*v) + ": must be an integer >= 0");
        }
      }
    }
  }
  if (auto nodes = root.find("nodes"); nodes != root.end() && nodes->is_array()) {
    for (size_t i = 0; i < nodes->size(); ++i) {
      const nlohmann::json& node = (*nodes)[i];
      if (!node.is_object() || !node.contains("children") || !node["children"].is_array()) continue;
      const nlohmann::json& children = node["children"];
      for (size_t k = 0; k < children.size(); ++k) {
        if (!IsIndex(children[k])) {
          return fail("nodes[" + std::to_string(i) + "].children[" + std::to_string(k) + "]",
                      "is " + ShortValue(children[k]) + ": must be a node index >= 0");
        }
      }
    }
  }
  if (auto buffers = root.find("buffers"); buffers != root.end() && buffers->is_array()) {
    for (size_t i = 0; i < buffers->size(); ++i) {
      const nlohmann::json& buffer = (*buffers)[i];
      if (!buffer.is_object() || !buffer.contains("uri") || !buffer["uri"].is_string() ||
          !buffer.contains("byteLength") || !IsIndex(buffer["byteLength"])) {
        continue;
      }
      const std::string& uri = buffer["uri"].get_ref<const std::string&>();
      const size_t comma = uri.find(',');
      if (uri.rfind("data:", 0) != 0 || comma == std::string::npos ||
          uri.substr(0, comma).find(";base64") == std::string::npos) {
        continue;
      }
      std::optional<size_t> bytes = Base64Length(std::string_view(uri).substr(comma + 1));
      const std::string at = "buffers[" + std::to_string(i) + "]";
      if (!bytes) return fail(at + ".uri", "the data URI's payload is not base64");
      const auto stated = buffer["byteLength"].get<uint64_t>();
      if (stated != *bytes) {
        return fail(at + ".byteLength", "is " + std::to_string(stated) +
                                            " but the data URI holds " + std::to_string(*bytes) +
                                            " bytes");
      }
    }
  }
  return {};
}

// Checks JSON syntax, nesting depth and the fields of CheckFields; syntax errors carry the
// line and column (text) or the byte offset (GLB).
Status CheckJson(const Container& c, const std::string& file) {
  headmotion::internal::JsonParseOptions options;
  options.label = "glTF JSON";
  options.max_depth = kMaxJsonDepth;
  if (c.binary) options.byte_base = c.json_offset;
  // Parsed here for the located error; tinygltf parses again for its model.
  Result<nlohmann::json> parsed = headmotion::internal::ParseJson(c.json, file, options);
  if (!parsed) return parsed.error();
  return CheckFields(*parsed, file);
}

// External files for a .gltf: plain names in its own folder only.
struct FileAccess {
  fs::path folder;  // Absolute and normal; empty: nothing external is read.
  std::string refused;
};

bool Allowed(const std::string& path, const FileAccess& access) {
  if (access.folder.empty() || path.empty()) return false;
  std::error_code ec;
  fs::path candidate = fs::absolute(fs::path(path), ec);
  if (ec) return false;
  candidate = candidate.lexically_normal();
  return candidate.parent_path() == access.folder && fs::is_regular_file(candidate, ec);
}

bool FileExists(const std::string& path, void* user_data) {
  auto* access = static_cast<FileAccess*>(user_data);
  if (Allowed(path, *access)) return true;
  if (access->refused.empty()) access->refused = path;
  return false;
}

std::string ExpandFilePath(const std::string& path, void*) { return path; }

bool ReadWholeFile(std::vector<unsigned char>* out, std::string* err, const std::string& path,
                   void* user_data) {
  auto* access = static_cast<FileAccess*>(user_data);
  if (!Allowed(path, *access)) {
    if (err) *err = "not read: outside the .gltf's folder";
    return false;
  }
  std::error_code ec;
  const uintmax_t size = fs::file_size(path, ec);
  if (ec || size > kMaxExternalBuffer) {
    if (err) *err = ec ? ec.message() : "larger than 1 GiB";
    return false;
  }
  Result<std::string> bytes = ReadFileBytes(path);
  if (!bytes) {
    if (err) *err = bytes.error().message;
    return false;
  }
  out->assign(bytes->begin(), bytes->end());
  return true;
}

bool WriteWholeFile(std::string* err, const std::string&, const std::vector<unsigned char>&,
                    void*) {
  if (err) *err = "the glTF reader writes no files";
  return false;
}

// Images are not decoded: a motion file needs none.
bool SkipImage(gltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*,
               int, void*) {
  return true;
}

std::string FirstLine(std::string text) {
  size_t end = text.find_first_of("\r\n");
  if (end != std::string::npos) {
    // tinygltf lists several problems one per line; the first is the cause.
    std::string rest = text.substr(end);
    text.resize(end);
    if (rest.find_first_not_of("\r\n ") != std::string::npos) text += " (and more)";
  }
  // Data URIs can be megabytes long: keep their head only.
  for (size_t at = text.find(";base64,"); at != std::string::npos;
       at = text.find(";base64,", at + 1)) {
    const size_t begin = at + 8, stop = std::min(text.find(' ', begin), text.size());
    if (stop - begin > 16) text.replace(begin + 8, stop - begin - 8, "...");
  }
  if (text.size() > 300) text = text.substr(0, 300) + "...";
  return std::string(Trim(text));
}

// glTF nodes form strict trees (glTF 2.0, 3.5.3): every child index names a node, no node
// has two parents, and no node is its own ancestor. A cycle would send any walk up or down
// the hierarchy round for ever.
Status CheckNodeTree(const gltf::Model& m, const std::string& file) {
  const size_t n = m.nodes.size();
  std::vector<int> parent(n, -1);
  for (size_t p = 0; p < n; ++p) {
    for (int child : m.nodes[p].children) {
      const std::string at = "nodes[" + std::to_string(p) + "].children";
      if (child < 0 || static_cast<size_t>(child) >= n) {
        return MakeError(ErrorCode::kFormat, file, at,
                         "node " + std::to_string(child) + " does not exist (the file has " +
                             std::to_string(n) + ")");
      }
      int& slot = parent[static_cast<size_t>(child)];
      if (slot >= 0) {
        return MakeError(ErrorCode::kFormat, file, at,
                         "node " + std::to_string(child) + " is already a child of node " +
                             std::to_string(slot) + ": a node has at most one parent");
      }
      slot = static_cast<int>(p);
    }
  }
  // With one parent each, a cycle is a chain of parents that comes back to where it started.
  // 0: not yet seen, 1: on the chain being walked, 2: known to reach a root.
  std::vector<uint8_t> state(n, 0);
  std::vector<size_t> chain;
  for (size_t start = 0; start < n; ++start) {
    chain.clear();
    size_t at = start;
    while (state[at] == 0) {
      state[at] = 1;
      chain.push_back(at);
      if (parent[at] < 0) break;
      at = static_cast<size_t>(parent[at]);
    }
    // Stopped at a node of this walk that has a parent: the walk went round.
    if (state[at] == 1 && parent[at] >= 0) {
      return MakeError(
          ErrorCode::kFormat, file, "nodes[" + std::to_string(at) + "]",
          "node " + std::to_string(at) + " is its own ancestor: the children lists form a cycle");
    }
    for (size_t k : chain) state[k] = 2;
  }
  return {};
}

struct Loaded {
  gltf::Model model;
  bool binary = false;
};

Result<Loaded> Load(std::string_view bytes, const std::string& file, const std::string& base_dir) {
  Result<Container> container = SplitContainer(bytes, file);
  if (!container) return container.error();
  HM_RETURN_IF_ERROR(CheckJson(*container, file));
  FileAccess access;
  if (!base_dir.empty()) {
    std::error_code ec;
    fs::path folder = fs::absolute(fs::path(base_dir), ec);
    if (!ec) access.folder = (folder / "x").lexically_normal().parent_path();
  }
  Loaded loaded;
  loaded.binary = container->binary;
  std::string err, warn;
  bool ok = false;
  try {
    gltf::TinyGLTF loader;
    loader.SetImageLoader(&SkipImage, nullptr);
    loader.SetFsCallbacks(
        gltf::FsCallbacks{&FileExists, &ExpandFilePath, &ReadWholeFile, &WriteWholeFile, &access});
    const auto* data = reinterpret_cast<const unsigned char*>(bytes.data());
    const auto size = static_cast<unsigned int>(bytes.size());
    ok = container->binary
             ? loader.LoadBinaryFromMemory(&loaded.model, &err, &warn, data, size, base_dir)
             : loader.LoadASCIIFromString(&loaded.model, &err, &warn, bytes.data(), size, base_dir);
  } catch (const std::exception& e) {
    ok = false;
    err = e.what();
  }
  if (!ok) {
    std::string message = "glTF: " + FirstLine(err.empty() ? "the loader failed" : err);
    if (!access.refused.empty()) {
      message += " (external file " + internal::QuoteToken(access.refused) +
                 " not read: only plain file names next to a .gltf are)";
    }
    return MakeError(ErrorCode::kFormat, file,
                     container->binary ? "GLB JSON chunk" : "JSON content", message);
  }
  HM_RETURN_IF_ERROR(CheckNodeTree(loaded.model, file));
  return loaded;
}

std::string NodeName(const gltf::Model& m, int node) {
  const std::string& name = m.nodes[static_cast<size_t>(node)].name;
  return name.empty() ? "node " + std::to_string(node) : name;
}

std::string AnimationName(const gltf::Model& m, size_t a) {
  const std::string& name = m.animations[a].name;
  return name.empty() ? "animation " + std::to_string(a) : name;
}

std::string List(const std::vector<std::string>& names) {
  std::string out;
  for (size_t i = 0; i < names.size(); ++i) {
    if (i == 24) return out + ", ...";
    out += (i ? ", " : "") + internal::PrintableToken(names[i]);
  }
  return out.empty() ? "none" : out;
}

// A channel of one animation that targets an existing node.
struct ChannelRef {
  size_t animation = 0;
  size_t channel = 0;
};

std::vector<ChannelRef> Channels(const gltf::Model& m, int node, const char* path) {
  std::vector<ChannelRef> out;
  for (size_t a = 0; a < m.animations.size(); ++a) {
    const auto& channels = m.animations[a].channels;
    for (size_t c = 0; c < channels.size(); ++c) {
      if (channels[c].target_node == node && channels[c].target_path == path) out.push_back({a, c});
    }
  }
  return out;
}

class Extractor {
 public:
  Extractor(const gltf::Model& model, const std::string& file) : m_(model), file_(file) {}

  Error Fail(const std::string& where, const std::string& message,
             ErrorCode code = ErrorCode::kFormat) const {
    return MakeError(code, file_, where, message);
  }

  // Values of an accessor as doubles, `type` components per element; integer components
  // only when normalized (as glTF allows for rotations), mapped to [-1, 1] or [0, 1].
  Result<std::vector<double>> Read(int index, int type, bool allow_normalized) const {
    const std::string where = "accessors[" + std::to_string(index) + "]";
    if (index < 0 || static_cast<size_t>(index) >= m_.accessors.size()) {
      return Fail(where, "accessor does not exist (the file has " +
                             std::to_string(m_.accessors.size()) + ")");
    }
    const gltf::Accessor& a = m_.accessors[static_cast<size_t>(index)];
    const int components = type == TINYGLTF_TYPE_SCALAR ? 1 : type == TINYGLTF_TYPE_VEC3 ? 3 : 4;
    if (a.type != type) {
      return Fail(where, "element type " + std::to_string(a.type) + " where " +
                             (components == 1   ? "SCALAR"
                              : components == 3 ? "VEC3"
                                                : "VEC4") +
                             " is needed");
    }
    if (a.sparse.isSparse)
      return Fail(where, "sparse accessors are not read", ErrorCode::kUnsupported);
    size_t component_size = 0;
    switch (a.componentType) {
      case TINYGLTF_COMPONENT_TYPE_FLOAT:
        component_size = 4;
        break;
      case TINYGLTF_COMPONENT_TYPE_BYTE:
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
        component_size = 1;
        break;
      case TINYGLTF_COMPONENT_TYPE_SHORT:
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
        component_size = 2;
        break;
      default:
        return Fail(where, "component type " + std::to_string(a.componentType) +
                               " is not allowed for animation data");
    }
    const bool is_float = a.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT;
    if (!is_float && !(allow_normalized && a.normalized)) {
      return Fail(where, "integer components must be normalized rotations");
    }
    if (a.count == 0) return Fail(where, "holds no elements");
    if (a.bufferView < 0 || static_cast<size_t>(a.bufferView) >= m_.bufferViews.size()) {
      return Fail(where, "has no valid bufferView");
    }
    const gltf::BufferView& view = m_.bufferViews[static_cast<size_t>(a.bufferView)];
    const std::string view_at = "bufferViews[" + std::to_string(a.bufferView) + "]";
    if (view.buffer < 0 || static_cast<size_t>(view.buffer) >= m_.buffers.size()) {
      return Fail(view_at, "buffer " + std::to_string(view.buffer) + " does not exist");
    }
    const std::vector<unsigned char>& data = m_.buffers[static_cast<size_t>(view.buffer)].data;
    if (view.byteOffset > data.size() || view.byteLength > data.size() - view.byteOffset) {
      return Fail(view_at, "bytes " + std::to_string(view.byteOffset) + " + " +
                               std::to_string(view.byteLength) + " run past the buffer's " +
                               std::to_string(data.size()));
    }
    const size_t element = component_size * static_cast<size_t>(components);
    const size_t stride = view.byteStride ? view.byteStride : element;
    if (stride < element) return Fail(view_at, "byteStride is smaller than one element");
    // count <= byteLength bounds every product below.
    if (a.count > view.byteLength || a.byteOffset > view.byteLength ||
        (a.count - 1) > (view.byteLength - a.byteOffset) / stride ||
        (a.count - 1) * stride + element > view.byteLength - a.byteOffset) {
      return Fail(where, std::to_string(a.count) + " elements from byte " +
                             std::to_string(a.byteOffset) + " run past " + view_at + " (" +
                             std::to_string(view.byteLength) + " bytes)");
    }
    std::vector<double> values;
    values.reserve(a.count * static_cast<size_t>(components));
    const unsigned char* base = data.data() + view.byteOffset + a.byteOffset;
    for (size_t i = 0; i < a.count; ++i) {
      const unsigned char* e = base + i * stride;
      for (int k = 0; k < components; ++k) {
        const unsigned char* p = e + static_cast<size_t>(k) * component_size;
        uint32_t bits = 0;
        for (size_t b = 0; b < component_size; ++b) bits |= static_cast<uint32_t>(p[b]) << (8 * b);
        double v = 0.0;
        switch (a.componentType) {
          case TINYGLTF_COMPONENT_TYPE_FLOAT: {
            float f = 0.0f;
            std::memcpy(&f, &bits, sizeof f);
            v = f;
            break;
          }
          case TINYGLTF_COMPONENT_TYPE_BYTE:
            v = std::max(static_cast<int8_t>(bits) / 127.0, -1.0);
            break;
          case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
            v = bits / 255.0;
            break;
          case TINYGLTF_COMPONENT_TYPE_SHORT:
            v = std::max(static_cast<int16_t>(bits) / 32767.0, -1.0);
            break;
          default:
            v = bits / 65535.0;
            break;
        }
        if (!std::isfinite(v)) {
          return Fail(where, "element " + std::to_string(i) + " is not finite");
        }
        values.push_back(v);
      }
    }
    return values;
  }

  struct Sampled {
    std::vector<double> times;
    std::vector<double> values;  // One element per time.
    std::string where;           // "animations[a].samplers[s]".
    int input = -1;
  };

  Result<Sampled> Sample(const ChannelRef& ref, int type) const {
    const gltf::Animation& animation = m_.animations[ref.animation];
    const gltf::AnimationChannel& channel = animation.channels[ref.channel];
    const std::string channel_at = "animations[" + std::to_string(ref.animation) + "].channels[" +
                                   std::to_string(ref.channel) + "]";
    if (channel.sampler < 0 || static_cast<size_t>(channel.sampler) >= animation.samplers.size()) {
      return Fail(channel_at, "sampler " + std::to_string(channel.sampler) + " does not exist");
    }
    const gltf::AnimationSampler& sampler =
        animation.samplers[static_cast<size_t>(channel.sampler)];
    Sampled s;
    s.where = "animations[" + std::to_string(ref.animation) + "].samplers[" +
              std::to_string(channel.sampler) + "]";
    s.input = sampler.input;
    Result<std::vector<double>> times = Read(sampler.input, TINYGLTF_TYPE_SCALAR, false);
    if (!times) return times.error();
    s.times = std::move(*times);
    for (size_t i = 1; i < s.times.size(); ++i) {
      if (!(s.times[i] > s.times[i - 1])) {
        return Fail(s.where, "keyframe " + std::to_string(i) + " at " + FormatDouble(s.times[i]) +
                                 " s does not follow the previous one");
      }
    }
    Result<std::vector<double>> values =
        Read(sampler.output, type, /*allow_normalized=*/type == TINYGLTF_TYPE_VEC4);
    if (!values) return values.error();
    const size_t width = type == TINYGLTF_TYPE_VEC4 ? 4 : 3;
    const size_t n = s.times.size(), count = values->size() / width;
    if (sampler.interpolation == "CUBICSPLINE") {
      // In-tangent, value, out-tangent per keyframe: the values are exact at the keyframes.
      if (count != 3 * n) {
        return Fail(s.where, "CUBICSPLINE output holds " + std::to_string(count) +
                                 " elements for " + std::to_string(n) +
                                 " keyframes (needs 3 each)");
      }
      for (size_t i = 0; i < n; ++i) {
        const auto first = values->begin() + static_cast<std::ptrdiff_t>((3 * i + 1) * width);
        s.values.insert(s.values.end(), first, first + static_cast<std::ptrdiff_t>(width));
      }
    } else if (sampler.interpolation == "LINEAR" || sampler.interpolation == "STEP" ||
               sampler.interpolation.empty()) {
      if (count != n) {
        return Fail(s.where, "output holds " + std::to_string(count) + " elements for " +
                                 std::to_string(n) + " keyframes");
      }
      s.values = std::move(*values);
    } else {
      return Fail(s.where, "unknown interpolation " + internal::QuoteToken(sampler.interpolation));
    }
    return s;
  }

 private:
  const gltf::Model& m_;
  std::string file_;
};

// The rate and start stated in headmotion's animation extras, when present.
struct Timeline {
  std::optional<double> fps, start_time_s;
};

Result<Timeline> ReadTimeline(const gltf::Model& m, size_t a, const std::string& file) {
  Timeline t;
  const gltf::Value& extras = m.animations[a].extras;
  if (!extras.IsObject() || !extras.Has("headmotion")) return t;
  const gltf::Value& ours = extras.Get("headmotion");
  const std::string where = "animations[" + std::to_string(a) + "].extras.headmotion";
  if (!ours.IsObject()) return MakeError(ErrorCode::kFormat, file, where, "is not an object");
  for (const char* key : {"fps", "start_time_s"}) {
    if (!ours.Has(key)) continue;
    const gltf::Value& v = ours.Get(key);
    if (!v.IsNumber() || !std::isfinite(v.GetNumberAsDouble())) {
      return MakeError(ErrorCode::kFormat, file, where + "." + key, "is not a finite number");
    }
    (std::string(key) == "fps" ? t.fps : t.start_time_s) = v.GetNumberAsDouble();
  }
  if (t.fps) {
    HM_RETURN_IF_ERROR(CheckFrameRate(*t.fps, ErrorCode::kFormat, file, where + ".fps"));
  }
  return t;
}

struct Choice {
  int node = -1;
  ChannelRef rotation;
};

Result<Choice> ChooseNode(const gltf::Model& m, const std::string& wanted,
                          const std::string& file) {
  std::vector<std::string> names, rotated;
  for (size_t i = 0; i < m.nodes.size(); ++i) {
    const int node = static_cast<int>(i);
    names.push_back(NodeName(m, node));
    if (!Channels(m, node, "rotation").empty()) rotated.push_back(names.back());
  }
  auto rotation_of = [&](int node) { return Channels(m, node, "rotation"); };
  Choice choice;
  if (!wanted.empty()) {
    for (size_t i = 0; i < m.nodes.size() && choice.node < 0; ++i) {
      if (ToLower(m.nodes[i].name) == ToLower(wanted)) choice.node = static_cast<int>(i);
    }
    if (choice.node < 0) {
      return MakeError(ErrorCode::kNotFound, file, "nodes",
                       "no node named '" + wanted + "' (nodes: " + List(names) + ")");
    }
    if (rotation_of(choice.node).empty()) {
      return MakeError(
          ErrorCode::kData, file, "nodes[" + std::to_string(choice.node) + "]",
          "node '" + wanted + "' has no rotation animation (rotated nodes: " + List(rotated) + ")");
    }
  } else {
    for (size_t i = 0; i < m.nodes.size() && choice.node < 0; ++i) {
      if (ToLower(m.nodes[i].name) == "head" && !rotation_of(static_cast<int>(i)).empty()) {
        choice.node = static_cast<int>(i);
      }
    }
    for (size_t a = 0; a < m.animations.size() && choice.node < 0; ++a) {
      for (const gltf::AnimationChannel& c : m.animations[a].channels) {
        if (c.target_path == "rotation" && c.target_node >= 0 &&
            static_cast<size_t>(c.target_node) < m.nodes.size()) {
          choice.node = c.target_node;
          break;
        }
      }
    }
    if (choice.node < 0) {
      return MakeError(ErrorCode::kData, file, "animations",
                       "no animation rotates a node (nodes: " + List(names) +
                           "): the file holds no head motion");
    }
  }
  choice.rotation = rotation_of(choice.node).front();
  return choice;
}

Result<HeadTrack> Extract(const gltf::Model& m, const std::string& file,
                          const GltfReadOptions& options) {
  Result<Choice> choice = ChooseNode(m, options.node, file);
  if (!choice) return choice.error();
  const int node = choice->node;
  const size_t a = choice->rotation.animation;
  Extractor x(m, file);
  Result<Extractor::Sampled> rotation = x.Sample(choice->rotation, TINYGLTF_TYPE_VEC4);
  if (!rotation) return rotation.error();
  const std::vector<double>& times = rotation->times;
  const size_t n = times.size();

  HeadTrack track;
  track.rotations.reserve(n);
  for (size_t i = 0; i < n; ++i) {
    const double* v = rotation->values.data() + 4 * i;
    Eigen::Quaterniond q(v[3], v[0], v[1], v[2]);
    const double norm = q.norm();
    // 32-bit floats and 8-bit normalized integers leave the norm near, not at, 1.
    if (std::abs(norm - 1.0) > 0.01) {
      return x.Fail(rotation->where, "rotation at keyframe " + std::to_string(i) +
                                         " is not a unit quaternion (norm " + FormatDouble(norm) +
                                         ")");
    }
    track.rotations.push_back(Eigen::Quaterniond(q.coeffs() / norm));
  }
  // Translation from the same animation, on the same keyframes.
  for (const ChannelRef& ref : Channels(m, node, "translation")) {
    if (ref.animation != a) continue;
    Result<Extractor::Sampled> translation = x.Sample(ref, TINYGLTF_TYPE_VEC3);
    if (!translation) return translation.error();
    if (translation->times.size() != n) {
      return x.Fail(translation->where, "translation has " +
                                            std::to_string(translation->times.size()) +
                                            " keyframes, the rotation " + std::to_string(n));
    }
    for (size_t i = 0; i < n; ++i) {
      if (std::abs(translation->times[i] - times[i]) > 1e-6 * std::max(1.0, std::abs(times[i]))) {
        return x.Fail(translation->where, "translation keyframe " + std::to_string(i) +
                                              " is not at the rotation keyframe's time");
      }
      const double* v = translation->values.data() + 3 * i;
      track.translations_m.emplace_back(v[0], v[1], v[2]);
    }
    break;
  }

  // Timeline: the stated rate, else the keyframe spacing, which must be even.
  Result<Timeline> stated = ReadTimeline(m, a, file);
  if (!stated) return stated.error();
  double fps = 0.0;
  if (stated->fps) {
    fps = *stated->fps;
  } else if (n >= 2) {
    fps = static_cast<double>(n - 1) / (times.back() - times.front());
    // 32-bit keyframe times blur integer rates (30 becomes 29.9999996).
    if (std::abs(fps - std::round(fps)) <= 1e-5 * fps) fps = std::round(fps);
  } else if (options.fps) {
    fps = *options.fps;
  } else {
    return x.Fail(rotation->where,
                  "a single keyframe does not give the frame rate; state it (--fps)",
                  ErrorCode::kData);
  }
  if (std::string why = FrameRateProblem(fps); !stated->fps && !why.empty()) {
    return x.Fail(rotation->where, "the keyframe spacing gives " + why, ErrorCode::kData);
  }
  double start = times.front();
  const double frame = 1.0 / fps;
  auto tolerance = [&](double t) { return 0.01 * frame + 4.0 * std::abs(t) * 0x1p-24; };
  if (stated->start_time_s) {
    if (std::abs(*stated->start_time_s - start) > tolerance(start)) {
      return x.Fail("animations[" + std::to_string(a) + "].extras.headmotion.start_time_s",
                    "start " + FormatDouble(*stated->start_time_s) +
                        " s disagrees with the first keyframe at " + FormatDouble(start) + " s");
    }
    start = *stated->start_time_s;
  }
  for (size_t i = 0; i < n; ++i) {
    const double expected = start + static_cast<double>(i) * frame;
    if (std::abs(times[i] - expected) > tolerance(expected)) {
      return x.Fail(rotation->where,
                    "keyframe " + std::to_string(i) + " at " + FormatDouble(times[i]) +
                        " s breaks the even spacing (expected " + FormatDouble(expected) +
                        " s at " + FormatDouble(fps) +
                        " fps): one keyframe per frame is read; bake the animation at a "
                        "constant rate before exporting it",
                    ErrorCode::kData);
    }
  }
  track.fps = fps;
  if (options.fps) {
    HM_RETURN_IF_ERROR(CheckFrameRate(*options.fps, ErrorCode::kInvalidArgument, "", "option fps"));
    track.fps = *options.fps;
  }
  track.start_time_s = start;

  track.info.source_file = file;
  track.info.format = "gltf";
  track.info.head = NodeName(m, node);
  track.info.reference = "world";
  for (size_t p = 0; p < m.nodes.size(); ++p) {
    const std::vector<int>& children = m.nodes[p].children;
    if (std::find(children.begin(), children.end(), node) == children.end()) continue;
    track.info.reference = NodeName(m, static_cast<int>(p));
    if (!Channels(m, static_cast<int>(p), "rotation").empty()) {
      track.info.notes.push_back("parent node '" + track.info.reference +
                                 "' is animated too; the head rotation is read relative to it");
    }
    break;
  }
  if (m.animations.size() > 1) {
    track.info.notes.push_back("the file holds " + std::to_string(m.animations.size()) +
                               " animations; read '" + AnimationName(m, a) + "'");
  }
  return track;
}

}  // namespace

Result<HeadTrack> ParseGltfHeadTrack(std::string_view bytes, const std::string& file_name,
                                     const GltfReadOptions& options) {
  Result<Loaded> loaded = Load(bytes, file_name, options.base_dir);
  if (!loaded) return loaded.error();
  Result<HeadTrack> track = Extract(loaded->model, file_name, options);
  if (!track) return track.error();
  Status valid = Validate(*track);
  if (!valid) return valid.error().InFile(file_name);
  return track;
}

Result<GltfSummary> SummarizeGltf(std::string_view bytes, const std::string& file_name,
                                  const std::string& base_dir) {
  Result<Loaded> loaded = Load(bytes, file_name, base_dir);
  if (!loaded) return loaded.error();
  const gltf::Model& m = loaded->model;
  GltfSummary summary;
  summary.binary = loaded->binary;
  for (size_t i = 0; i < m.nodes.size(); ++i) {
    const int node = static_cast<int>(i);
    summary.nodes.push_back(NodeName(m, node));
    if (!Channels(m, node, "rotation").empty()) summary.rotated_nodes.push_back(NodeName(m, node));
  }
  for (size_t a = 0; a < m.animations.size(); ++a)
    summary.animations.push_back(AnimationName(m, a));
  return summary;
}

Result<Rig> ParseGltfRig(std::string_view bytes, const std::string& file_name,
                         const std::string& base_dir) {
  Result<Loaded> loaded = Load(bytes, file_name, base_dir);
  if (!loaded) return loaded.error();
  const gltf::Model& m = loaded->model;
  if (m.nodes.empty()) {
    return MakeError(ErrorCode::kData, file_name, "nodes", "the target rig has no nodes");
  }
  Rig rig;
  rig.file_name = file_name;
  rig.format = RigFormat::kGltf;
  rig.facing = "glTF: +Y up, the front faces +Z";
  rig.joints.resize(m.nodes.size());
  for (size_t i = 0; i < m.nodes.size(); ++i) {
    const gltf::Node& node = m.nodes[i];
    RigJoint& joint = rig.joints[i];
    joint.name = NodeName(m, static_cast<int>(i));
    const std::string at = "nodes[" + std::to_string(i) + "]";
    auto bad = [&](const char* field, const std::string& why) {
      return MakeError(ErrorCode::kFormat, file_name, at + "." + field, why);
    };
    auto finite = [](const std::vector<double>& v) {
      return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
    };
    if (!node.matrix.empty()) {
      if (node.matrix.size() != 16 || !finite(node.matrix)) {
        return bad("matrix", "must be 16 finite numbers");
      }
      Eigen::Matrix4d matrix;
      for (int k = 0; k < 16; ++k) matrix(k % 4, k / 4) = node.matrix[static_cast<size_t>(k)];
      const Eigen::Matrix3d linear = matrix.topLeftCorner<3, 3>();
      Eigen::Vector3d scale(linear.col(0).norm(), linear.col(1).norm(), linear.col(2).norm());
      if (!(scale.minCoeff() > 0.0) || linear.determinant() <= 0.0) {
        return bad("matrix", "is not a rotation with positive scales");
      }
      const Eigen::Matrix3d rotation = linear * scale.cwiseInverse().asDiagonal();
      if (!(rotation.transpose() * rotation).isIdentity(1e-5)) {
        return bad("matrix", "holds a shear: a bone's rest needs rotation, translation, scale");
      }
      joint.rest_rotation = Eigen::Quaterniond(rotation).normalized();
      joint.rest_translation = matrix.topRightCorner<3, 1>();
      joint.rest_scale = scale;
    } else {
      if (!node.rotation.empty()) {
        const std::vector<double>& r = node.rotation;
        if (r.size() != 4 || !finite(r)) return bad("rotation", "must be 4 finite numbers");
        Eigen::Quaterniond q(r[3], r[0], r[1], r[2]);
        if (std::abs(q.norm() - 1.0) > 0.01) return bad("rotation", "is not a unit quaternion");
        joint.rest_rotation = q.normalized();
      }
      if (!node.translation.empty()) {
        const std::vector<double>& t = node.translation;
        if (t.size() != 3 || !finite(t)) return bad("translation", "must be 3 finite numbers");
        joint.rest_translation = Eigen::Vector3d(t[0], t[1], t[2]);
      }
      if (!node.scale.empty()) {
        const std::vector<double>& s = node.scale;
        if (s.size() != 3 || !finite(s)) return bad("scale", "must be 3 finite numbers");
        joint.rest_scale = Eigen::Vector3d(s[0], s[1], s[2]);
      }
    }
    for (int child : node.children)
      rig.joints[static_cast<size_t>(child)].parent = static_cast<int>(i);
  }
  for (size_t s = 0; s < m.skins.size(); ++s) {
    std::vector<int> joints;
    for (int j : m.skins[s].joints) {
      if (j < 0 || static_cast<size_t>(j) >= m.nodes.size()) {
        return MakeError(ErrorCode::kFormat, file_name, "skins[" + std::to_string(s) + "].joints",
                         "node " + std::to_string(j) + " does not exist");
      }
      joints.push_back(j);
    }
    rig.skins.push_back(std::move(joints));
  }
  const int scene = m.defaultScene >= 0 ? m.defaultScene : 0;
  if (static_cast<size_t>(scene) < m.scenes.size()) {
    for (int root : m.scenes[static_cast<size_t>(scene)].nodes) {
      if (root >= 0 && static_cast<size_t>(root) < m.nodes.size() &&
          rig.joints[static_cast<size_t>(root)].parent < 0) {
        rig.roots.push_back(root);
      }
    }
  }
  if (rig.roots.empty()) {
    for (size_t i = 0; i < rig.joints.size(); ++i) {
      if (rig.joints[i].parent < 0) rig.roots.push_back(static_cast<int>(i));
    }
  }
  return rig;
}

Result<Rig> ReadGltfRig(const std::string& path) {
  Result<std::string> bytes = ReadFileBytes(path);
  if (!bytes) return bytes.error();
  std::string base_dir = fs::path(path).parent_path().string();
  if (base_dir.empty()) base_dir = ".";
  return ParseGltfRig(*bytes, path, base_dir);
}

Result<HeadTrack> ReadGltfHeadTrack(const std::string& path, GltfReadOptions options) {
  Result<std::string> bytes = ReadFileBytes(path);
  if (!bytes) return bytes.error();
  if (options.base_dir.empty()) {
    options.base_dir = fs::path(path).parent_path().string();
    if (options.base_dir.empty()) options.base_dir = ".";
  }
  return ParseGltfHeadTrack(*bytes, path, options);
}

}  // namespace headmotion::motion

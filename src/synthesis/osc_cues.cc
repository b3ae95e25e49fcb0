// The OSC cue reader: oscpack splits a datagram into messages and arguments (and throws on one
// that is malformed), the addresses and arguments are mapped to a cue object checked as a JSON
// line's (CueFromJson).
#include "headmotion/synthesis/osc_cues.h"

#include <oscpack/osc/OscReceivedElements.h>

#include <cmath>
#include <cstdint>
#include <exception>
#include <nlohmann/json.hpp>
#include <optional>

namespace headmotion::synthesis {
namespace {

using nlohmann::json;

// Bundles inside bundles deeper than this are refused (a datagram could nest thousands).
constexpr int kMaxBundleDepth = 8;

// The positional fields of one kind's address: `required` of them must be given.
struct Layout {
  std::string_view kind;
  std::vector<std::string_view> fields;
  size_t required = 0;
};

const std::vector<Layout>& Layouts() {
  static const std::vector<Layout> layouts = {
      {"nod", {"strength", "duration_s"}, 0},
      {"shake", {"strength", "duration_s"}, 0},
      {"tilt", {"strength", "duration_s"}, 0},
      {"still", {"duration_s", "strength"}, 1},
      {"look_at", {"yaw_deg", "pitch_deg", "duration_s", "strength"}, 2},
  };
  return layouts;
}

Error OscError(const std::string& source, const std::string& where, const std::string& message) {
  return MakeError(ErrorCode::kData, source, where, message);
}

std::string Usage(const Layout& layout, bool at) {
  std::string text = std::string(kOscCuePrefix) + std::string(layout.kind) + (at ? "/at" : "");
  if (at) text += " time_s";
  for (size_t i = 0; i < layout.fields.size(); ++i) {
    text += i < layout.required ? " " : " [";
    text += layout.fields[i];
  }
  text += std::string(layout.fields.size() - layout.required, ']');
  return text;
}

std::string AddressList() {
  std::string list;
  for (const Layout& l : Layouts()) {
    list += (list.empty() ? "" : ", ") + std::string(kOscCuePrefix) + std::string(l.kind);
  }
  return list + ", each also with /at";
}

std::optional<double> NumberOf(const osc::ReceivedMessageArgument& a) {
  if (a.IsFloat()) return static_cast<double>(a.AsFloatUnchecked());
  if (a.IsDouble()) return a.AsDoubleUnchecked();
  if (a.IsInt32()) return static_cast<double>(a.AsInt32Unchecked());
  return std::nullopt;
}

Result<Cue> CueOfMessage(const osc::ReceivedMessage& m, double now_s, const std::string& source) {
  const std::string address(m.AddressPattern());
  std::string_view name(m.AddressPattern());
  if (name.substr(0, kOscCuePrefix.size()) != kOscCuePrefix) {
    return OscError(source, address, "unknown address (" + AddressList() + ")");
  }
  name.remove_prefix(kOscCuePrefix.size());
  const bool at = name.size() > 3 && name.substr(name.size() - 3) == "/at";
  if (at) name.remove_suffix(3);
  const Layout* layout = nullptr;
  for (const Layout& l : Layouts()) {
    if (name == l.kind) layout = &l;
  }
  if (!layout) return OscError(source, address, "unknown address (" + AddressList() + ")");
  const size_t offset = at ? 1 : 0;
  const size_t count = m.ArgumentCount();
  if (count < offset + layout->required || count > offset + layout->fields.size()) {
    return OscError(source, address,
                    std::to_string(count) + " argument" + (count == 1 ? "" : "s") + "; expected " +
                        Usage(*layout, at));
  }
  json object = {{"kind", std::string(layout->kind)}, {"time_s", now_s}};
  size_t i = 0;
  for (auto a = m.ArgumentsBegin(); a != m.ArgumentsEnd(); ++a, ++i) {
    const std::string_view field = i < offset ? "time_s" : layout->fields[i - offset];
    const std::optional<double> v = NumberOf(*a);
    if (!v) {
      return OscError(source, address,
                      "argument " + std::to_string(i + 1) + " (" + std::string(field) +
                          ") must be a number (f, d or i), not '" + std::string(1, a->TypeTag()) +
                          "'");
    }
    if (!std::isfinite(*v)) {
      return OscError(
          source, address,
          "argument " + std::to_string(i + 1) + " (" + std::string(field) + ") must be finite");
    }
    object[std::string(field)] = *v;
  }
  Result<Cue> cue = CueFromJson(object, address, source);
  if (!cue) return cue.error();
  return cue;
}

// oscpack reads some argument types past the end of a malformed message (a blob whose size
// field is negative), so a message is checked here first: an address and type tags, each
// null-terminated within the packet, and only numeric arguments (f, d, i) that fit in it.
Status CheckNumericMessage(const char* data, size_t size, const std::string& source) {
  const std::string_view bytes(data, size);
  const size_t address_end = bytes.find('\0');
  if (address_end == std::string_view::npos) {
    return OscError(source, "", "not an OSC packet: the address is not terminated");
  }
  const std::string address(bytes.substr(0, address_end));
  const size_t tags_begin = (address_end / 4 + 1) * 4;
  if (tags_begin >= size || data[tags_begin] != ',') {
    return OscError(source, address, "not an OSC message: no type tags");
  }
  const size_t tags_end = bytes.find('\0', tags_begin);
  if (tags_end == std::string_view::npos) {
    return OscError(source, address, "not an OSC message: the type tags are not terminated");
  }
  size_t needed = (tags_end / 4 + 1) * 4;
  for (size_t i = tags_begin + 1; i < tags_end; ++i) {
    const char tag = data[i];
    if (tag != 'f' && tag != 'd' && tag != 'i') {
      return OscError(source, address,
                      "argument " + std::to_string(i - tags_begin) +
                          " must be a number (f, d or i), not '" + std::string(1, tag) + "'");
    }
    needed += tag == 'd' ? 8 : 4;
  }
  if (needed > size) return OscError(source, address, "not an OSC message: arguments cut short");
  return Status::Ok();
}

// oscpack walks a bundle's elements by their size fields and loops forever on a negative one,
// so the elements are checked here first: "#bundle\0", an 8-byte time tag, then elements of a
// positive size, a multiple of 4, each within the bundle.
Status CheckBundle(const char* data, size_t size, const std::string& source) {
  constexpr size_t kHeader = 16;
  if (size < kHeader || std::string_view(data, 8) != std::string_view("#bundle\0", 8)) {
    return OscError(source, "", "not an OSC packet: a bundle without its header");
  }
  for (size_t at = kHeader; at < size;) {
    if (size - at < 4) return OscError(source, "", "not an OSC packet: a bundle element cut short");
    const auto* b = reinterpret_cast<const unsigned char*>(data + at);
    const uint32_t element =
        (uint32_t{b[0]} << 24) | (uint32_t{b[1]} << 16) | (uint32_t{b[2]} << 8) | uint32_t{b[3]};
    if (element == 0 || element % 4 != 0 || element > size - at - 4) {
      return OscError(source, "",
                      "not an OSC packet: a bundle element of " + std::to_string(element) +
                          " bytes (a positive multiple of 4 within the bundle)");
    }
    at += 4 + element;
  }
  return Status::Ok();
}

Status AddPacket(const char* data, osc::osc_bundle_element_size_t size, bool bundle, int depth,
                 double now_s, const std::string& source, std::vector<Cue>& out) {
  if (!bundle) {
    HM_RETURN_IF_ERROR(CheckNumericMessage(data, static_cast<size_t>(size), source));
    const osc::ReceivedMessage message{osc::ReceivedPacket(data, size)};
    Result<Cue> cue = CueOfMessage(message, now_s, source);
    if (!cue) return cue.error();
    out.push_back(std::move(*cue));
    return Status::Ok();
  }
  if (depth >= kMaxBundleDepth) {
    return OscError(source, "", "bundles nested deeper than " + std::to_string(kMaxBundleDepth));
  }
  HM_RETURN_IF_ERROR(CheckBundle(data, static_cast<size_t>(size), source));
  const osc::ReceivedBundle b{osc::ReceivedPacket(data, size)};
  for (auto e = b.ElementsBegin(); e != b.ElementsEnd(); ++e) {
    if (e->Size() == 0) return OscError(source, "", "a bundle element of 0 bytes");
    HM_RETURN_IF_ERROR(
        AddPacket(e->Contents(), e->Size(), e->IsBundle(), depth + 1, now_s, source, out));
  }
  return Status::Ok();
}

}  // namespace

Result<std::vector<Cue>> ParseOscCues(std::string_view packet, double now_s,
                                      const std::string& source) {
  std::vector<Cue> cues;
  try {
    if (packet.empty() || packet.size() % 4 != 0 || packet.size() > 0x7FFFFFFCu) {
      return OscError(source, "",
                      "not an OSC packet (" + std::to_string(packet.size()) +
                          " bytes; a packet is a non-zero multiple of 4)");
    }
    const osc::ReceivedPacket p(packet.data(), packet.size());
    HM_RETURN_IF_ERROR(AddPacket(p.Contents(), p.Size(), p.IsBundle(), 0, now_s, source, cues));
  } catch (const std::exception& e) {
    return OscError(source, "", std::string("not an OSC packet: ") + e.what());
  }
  return cues;
}

}  // namespace headmotion::synthesis

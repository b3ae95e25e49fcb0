// BVH output: structure checks and a tab-indented writer.
#include <charconv>
#include <cmath>
#include <string>

#include "headmotion/core/atomic_file.h"
#include "headmotion/motion/formats/bvh/bvh.h"

namespace headmotion::motion {
namespace {

Error Invalid(const BvhFile& file, const std::string& message) {
  return MakeError(ErrorCode::kInvalidArgument, file.file_name, "", message);
}

void AppendFixed(std::string& out, double value, int decimals) {
  char buffer[400];
  auto [ptr, ec] =
      std::to_chars(buffer, buffer + sizeof buffer, value, std::chars_format::fixed, decimals);
  if (ec != std::errc()) {
    // Only magnitudes beyond ~1e390 overflow the buffer; fall back on exponent notation.
    auto r = std::to_chars(buffer, buffer + sizeof buffer, value, std::chars_format::scientific,
                           decimals);
    ptr = r.ptr;
  }
  // "-0.000000" reads back as 0 anyway; write it without the sign for tidier files.
  std::string_view text(buffer, static_cast<size_t>(ptr - buffer));
  if (text.front() == '-' && text.find_first_not_of("-0.") == std::string_view::npos) {
    text.remove_prefix(1);
  }
  out += text;
}

void AppendShortest(std::string& out, double value) {
  char buffer[64];
  auto [ptr, ec] = std::to_chars(buffer, buffer + sizeof buffer, value);
  out.append(buffer, ptr);
}

}  // namespace

Status CheckBvhFile(const BvhFile& file) {
  if (file.joints.empty()) return Invalid(file, "BVH has no joints");
  if (file.joints[0].parent != -1) return Invalid(file, "the first joint must be a ROOT");
  if (file.channel_count < 0) return Invalid(file, "negative channel count");
  int next_channel = 0;
  std::vector<bool> has_children(file.joints.size(), false);
  for (size_t i = 0; i < file.joints.size(); ++i) {
    const BvhJoint& j = file.joints[i];
    std::string label = "joint " + std::to_string(i) + " ('" + j.name + "')";
    if (j.parent < -1 || j.parent >= static_cast<int>(i)) {
      return Invalid(file, label + ": parent must precede the joint");
    }
    if (j.parent >= 0) {
      if (file.joints[j.parent].end_site) return Invalid(file, label + ": parent is an End Site");
      has_children[j.parent] = true;
    } else if (j.end_site) {
      return Invalid(file, label + ": an End Site cannot be a ROOT");
    }
    if (!j.offset.allFinite()) return Invalid(file, label + ": OFFSET is not finite");
    if (j.end_site) {
      if (!j.channels.empty()) return Invalid(file, label + ": an End Site has no channels");
      continue;
    }
    if (j.name.empty() || j.name.find_first_of("\r\n{}") != std::string::npos ||
        j.name.front() == ' ' || j.name.back() == ' ' || j.name.front() == '\t' ||
        j.name.back() == '\t') {
      return Invalid(file, label +
                               ": name must be non-empty, single-line, without braces "
                               "or surrounding blanks");
    }
    if (j.channels.size() > 6) return Invalid(file, label + ": more than 6 channels");
    for (size_t a = 0; a < j.channels.size(); ++a) {
      if (static_cast<int>(j.channels[a]) > 5) return Invalid(file, label + ": bad channel");
      for (size_t b = 0; b < a; ++b) {
        if (j.channels[a] == j.channels[b]) return Invalid(file, label + ": channel repeats");
      }
    }
    if (j.first_channel != next_channel) {
      return Invalid(file, label + ": channel columns must follow joint order (expected column " +
                               std::to_string(next_channel) + ")");
    }
    next_channel += static_cast<int>(j.channels.size());
  }
  if (next_channel != file.channel_count) {
    return Invalid(file, "channel_count " + std::to_string(file.channel_count) +
                             " differs from the joints' " + std::to_string(next_channel) +
                             " channels");
  }
  if (file.channel_count > 0 && file.values.size() % static_cast<size_t>(file.channel_count)) {
    return Invalid(file, "values do not fill whole frame rows");
  }
  if (file.channel_count == 0 && !file.values.empty()) {
    return Invalid(file, "values given but no joint has channels");
  }
  for (size_t k = 0; k < file.values.size(); ++k) {
    if (!std::isfinite(file.values[k])) {
      return Invalid(file, "frame value " + std::to_string(k) + " is not finite");
    }
  }
  if (!(file.frame_time_s >= 0.0) || !std::isfinite(file.frame_time_s)) {
    return Invalid(file, "frame time must be finite and >= 0");
  }
  return Status::Ok();
}

namespace {

Status CheckWrite(const BvhFile& file, const BvhWriteOptions& options) {
  HM_RETURN_IF_ERROR(CheckBvhFile(file));
  if (options.decimals < 0 || options.decimals > 17) {
    return MakeError(ErrorCode::kInvalidArgument, "BVH decimals must be within 0..17");
  }
  return Status::Ok();
}

}  // namespace

Result<std::string> FormatBvhHeader(const BvhFile& file, int64_t frames,
                                    const BvhWriteOptions& options) {
  HM_RETURN_IF_ERROR(CheckWrite(file, options));
  std::string out = "HIERARCHY\n";
  std::vector<int> open;  // Joints whose '}' is not written yet, innermost last.
  auto indent = [&](size_t depth) { out.append(depth, '\t'); };
  auto close_until = [&](int parent) {
    while (!open.empty() && open.back() != parent) {
      open.pop_back();
      indent(open.size());
      out += "}\n";
    }
  };
  for (size_t i = 0; i < file.joints.size(); ++i) {
    const BvhJoint& j = file.joints[i];
    close_until(j.parent);
    indent(open.size());
    if (j.end_site) {
      out += "End Site\n";
    } else {
      out += (j.parent < 0 ? "ROOT " : "JOINT ") + j.name + "\n";
    }
    indent(open.size());
    out += "{\n";
    open.push_back(static_cast<int>(i));
    indent(open.size());
    out += "OFFSET";
    for (int a = 0; a < 3; ++a) {
      out += ' ';
      AppendFixed(out, j.offset[a], options.decimals);
    }
    out += '\n';
    if (!j.end_site) {
      indent(open.size());
      out += "CHANNELS " + std::to_string(j.channels.size());
      for (BvhChannel c : j.channels) {
        out += ' ';
        out += BvhChannelName(c);
      }
      out += '\n';
    }
  }
  close_until(-1);
  out += "MOTION\nFrames: " + std::to_string(frames) + "\nFrame Time: ";
  AppendShortest(out, file.frame_time_s);
  out += '\n';
  return out;
}

Result<std::string> FormatBvhFrames(const BvhFile& file, const BvhWriteOptions& options) {
  HM_RETURN_IF_ERROR(CheckWrite(file, options));
  std::string out;
  for (int64_t f = 0; f < file.frames(); ++f) {
    const double* row = file.frame(f);
    for (int c = 0; c < file.channel_count; ++c) {
      if (c) out += ' ';
      AppendFixed(out, row[c], options.decimals);
    }
    out += '\n';
  }
  return out;
}

Result<std::string> FormatBvh(const BvhFile& file, const BvhWriteOptions& options) {
  Result<std::string> header = FormatBvhHeader(file, file.frames(), options);
  if (!header) return header.error();
  Result<std::string> rows = FormatBvhFrames(file, options);
  if (!rows) return rows.error();
  return *header + *rows;
}

Status WriteBvh(const BvhFile& file, const std::string& path, const BvhWriteOptions& options) {
  Result<std::string> text = FormatBvh(file, options);
  if (!text) {
    Error error = text.error();
    error.file = path;  // The output is what failed, whatever the source was called.
    return error;
  }
  return WriteFileAtomic(path, *text);
}

}  // namespace headmotion::motion

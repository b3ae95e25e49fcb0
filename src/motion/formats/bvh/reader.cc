// BVH parsing: a byte-level lexer with line/column tracking, an iterative (stack-based)
// hierarchy parser so that deeply nested input cannot exhaust the call stack, and a
// line-oriented frame table reader.
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>

#include "headmotion/core/atomic_file.h"
#include "headmotion/core/text.h"
#include "headmotion/motion/formats/bvh/bvh.h"
#include "headmotion/motion/frame_rate.h"
#include "motion/quote.h"

namespace headmotion::motion {
namespace {

bool IsSpace(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v';
}

struct Token {
  std::string_view text;  // Empty at end of input.
  int line = 0;
  int column = 0;
  size_t offset = 0;
  bool end() const { return text.empty(); }
};

std::string Quote(std::string_view text) { return internal::QuoteToken(text); }

std::string At(int line, int column) {
  return "line " + std::to_string(line) + ", column " + std::to_string(column);
}

class Lexer {
 public:
  explicit Lexer(std::string_view text) : text_(text) {
    // A UTF-8 byte-order mark is not content.
    if (text_.substr(0, 3) == "\xEF\xBB\xBF") {
      pos_ = 3;
      line_start_ = 3;
    }
  }

  Token Next() {
    SkipSpace();
    Token t = Here();
    if (pos_ >= text_.size()) return t;
    size_t start = pos_;
    if (text_[pos_] == '{' || text_[pos_] == '}') {
      ++pos_;
    } else {
      while (pos_ < text_.size() && !IsSpace(text_[pos_]) && text_[pos_] != '{' &&
             text_[pos_] != '}') {
        ++pos_;
      }
    }
    t.text = text_.substr(start, pos_ - start);
    return t;
  }

  // The rest of the current line, stopping before a brace, trimmed (joint names may hold
  // spaces). Leaves the position after it.
  Token RestOfLine() {
    while (pos_ < text_.size() && (text_[pos_] == ' ' || text_[pos_] == '\t')) ++pos_;
    Token t = Here();
    size_t start = pos_;
    while (pos_ < text_.size() && text_[pos_] != '\n' && text_[pos_] != '\r' &&
           text_[pos_] != '{' && text_[pos_] != '}') {
      ++pos_;
    }
    t.text = Trim(text_.substr(start, pos_ - start));
    return t;
  }

  // Moves to the start of the next line (after the current line's line break).
  void SkipLine() {
    while (pos_ < text_.size() && text_[pos_] != '\n' && text_[pos_] != '\r') ++pos_;
    SkipLineBreak();
  }

  // Returns the next line's content without its line break; false at end of input.
  bool NextLine(std::string_view* line_text, int* line_number, size_t* line_offset) {
    if (pos_ >= text_.size()) return false;
    *line_number = line_;
    *line_offset = pos_;
    size_t end = text_.find_first_of("\r\n", pos_);
    if (end == std::string_view::npos) end = text_.size();
    *line_text = text_.substr(pos_, end - pos_);
    pos_ = end;
    SkipLineBreak();
    return true;
  }

  int line() const { return line_; }
  int column() const { return static_cast<int>(pos_ - line_start_) + 1; }
  size_t size() const { return text_.size(); }
  size_t pos() const { return pos_; }

 private:
  Token Here() const {
    Token t;
    t.line = line_;
    t.column = column();
    t.offset = pos_;
    return t;
  }
  // A line ends at "\n", at "\r\n" (Windows) or at a lone "\r" (classic Mac OS): files
  // from all three are met in the wild.
  void Advance() {
    const char c = text_[pos_++];
    if (c == '\n' || (c == '\r' && (pos_ >= text_.size() || text_[pos_] != '\n'))) {
      ++line_;
      line_start_ = pos_;
    }
  }
  // Steps over one line break ("\n", "\r\n" or "\r") if the position is at one.
  void SkipLineBreak() {
    if (pos_ >= text_.size()) return;
    if (text_[pos_] == '\r' && pos_ + 1 < text_.size() && text_[pos_ + 1] == '\n') Advance();
    if (text_[pos_] == '\n' || text_[pos_] == '\r') Advance();
  }
  void SkipSpace() {
    while (pos_ < text_.size() && IsSpace(text_[pos_])) Advance();
  }

  std::string_view text_;
  size_t pos_ = 0;
  int line_ = 1;
  size_t line_start_ = 0;
};

std::optional<BvhChannel> ParseChannel(std::string_view text) {
  std::string lower = ToLower(text);
  static const char* kNames[] = {"xposition", "yposition", "zposition",
                                 "xrotation", "yrotation", "zrotation"};
  for (int i = 0; i < 6; ++i) {
    if (lower == kNames[i]) return static_cast<BvhChannel>(i);
  }
  return std::nullopt;
}

class BvhParser {
 public:
  BvhParser(std::string_view text, std::string file_name)
      : lex_(text), file_name_(std::move(file_name)) {}

  Result<BvhFile> Parse() {
    bvh_.file_name = file_name_;
    Token t = lex_.Next();
    if (t.text != "HIERARCHY") {
      return t.end()
                 ? Fail(t, "file is empty: a BVH file starts with HIERARCHY")
                 // Not BVH at all: said without quoting the file, which may be anything.
                 : Fail(t, "not a BVH file (it does not start with HIERARCHY)");
    }
    HM_RETURN_IF_ERROR(ParseHierarchy());
    HM_RETURN_IF_ERROR(ParseMotion());
    return std::move(bvh_);
  }

 private:
  Error Fail(const Token& t, const std::string& message) const {
    return MakeError(ErrorCode::kFormat, file_name_, At(t.line, t.column), message);
  }
  Error Fail(int line, int column, const std::string& message) const {
    return MakeError(ErrorCode::kFormat, file_name_, At(line, column), message);
  }

  std::string JointLabel(int index) const {
    const BvhJoint& j = bvh_.joints[index];
    if (j.end_site) {
      return "End Site of '" + bvh_.joints[j.parent].name + "' (line " + std::to_string(j.line) +
             ")";
    }
    return "joint '" + j.name + "' (line " + std::to_string(j.line) + ")";
  }

  Result<double> Number(const std::string& what) {
    Token t = lex_.Next();
    if (t.end()) return Fail(t, "file ends where " + what + " was expected");
    std::optional<double> v = ParseDouble(t.text);
    if (!v) return Fail(t, what + ": " + Quote(t.text) + " is not a finite number");
    return *v;
  }

  // Opens a joint after its keyword; returns the new joint's index.
  Result<int> OpenJoint(const Token& keyword, int parent, bool end_site) {
    BvhJoint joint;
    joint.parent = parent;
    joint.end_site = end_site;
    joint.line = keyword.line;
    if (end_site) {
      Token site = lex_.Next();
      if (site.text != "Site") {
        return Fail(site, "expected 'Site' after 'End', found " +
                              (site.end() ? std::string("end of file") : Quote(site.text)));
      }
    } else {
      Token name = lex_.RestOfLine();
      if (name.text.empty()) {
        return Fail(name, std::string(keyword.text) + " has no name");
      }
      joint.name = std::string(name.text);
    }
    Token brace = lex_.Next();
    if (brace.text != "{") {
      return Fail(brace, "expected '{' after " + std::string(keyword.text) + " " +
                             (end_site ? std::string("Site") : Quote(joint.name)) + ", found " +
                             (brace.end() ? std::string("end of file") : Quote(brace.text)));
    }
    // An End Site's (empty) channel list starts at the next free column.
    joint.first_channel = bvh_.channel_count;
    bvh_.joints.push_back(std::move(joint));
    return static_cast<int>(bvh_.joints.size()) - 1;
  }

  Status ParseOffset(int index, const Token& keyword) {
    if (has_offset_[index]) return Fail(keyword, "second OFFSET in " + JointLabel(index));
    for (int axis = 0; axis < 3; ++axis) {
      Result<double> v = Number("OFFSET value " + std::to_string(axis + 1) + " of 3");
      if (!v) return v.error();
      bvh_.joints[index].offset[axis] = *v;
    }
    has_offset_[index] = true;
    return Status::Ok();
  }

  Status ParseChannels(int index, const Token& keyword) {
    if (bvh_.joints[index].end_site) {
      return Fail(keyword, "an End Site has no CHANNELS");
    }
    if (has_channels_[index]) return Fail(keyword, "second CHANNELS in " + JointLabel(index));
    Token count_token = lex_.Next();
    std::optional<long long> count = ParseInt(count_token.text);
    if (count_token.end() || !count || *count < 0 || *count > 6) {
      return Fail(count_token,
                  "CHANNELS needs a channel count from 0 to 6, found " +
                      (count_token.end() ? std::string("end of file") : Quote(count_token.text)));
    }
    std::vector<BvhChannel> channels;
    for (long long i = 0; i < *count; ++i) {
      Token name = lex_.Next();
      std::optional<BvhChannel> c = ParseChannel(name.text);
      if (!c) {
        std::string found = name.end() ? std::string("end of file") : Quote(name.text);
        return Fail(name, "CHANNELS " + std::to_string(*count) + " lists only " +
                              std::to_string(i) + " channel(s): expected a channel name " +
                              "(Xposition ... Zrotation), found " + found);
      }
      for (BvhChannel earlier : channels) {
        if (earlier == *c) {
          return Fail(name, "channel " + std::string(BvhChannelName(*c)) + " repeats in " +
                                JointLabel(index));
        }
      }
      channels.push_back(*c);
    }
    BvhJoint& j = bvh_.joints[index];
    j.channels = std::move(channels);
    j.first_channel = bvh_.channel_count;
    bvh_.channel_count += static_cast<int>(j.channels.size());
    has_channels_[index] = true;
    return Status::Ok();
  }

  Status ParseHierarchy() {
    std::vector<int> stack;  // Open joints, innermost last.
    while (true) {
      Token t = lex_.Next();
      if (stack.empty()) {
        if (t.text == "ROOT") {
          Result<int> j = OpenJoint(t, -1, false);
          if (!j) return j.error();
          has_offset_.push_back(false);
          has_channels_.push_back(false);
          stack.push_back(*j);
          continue;
        }
        if (t.text == "MOTION") {
          if (bvh_.joints.empty()) return Fail(t, "HIERARCHY declares no ROOT joint");
          return Status::Ok();
        }
        if (t.end()) {
          return Fail(t, bvh_.joints.empty() ? "file ends before the first ROOT joint"
                                             : "file ends before the MOTION section");
        }
        if (t.text == "}") return Fail(t, "unbalanced '}': no joint is open");
        return Fail(t, "unknown keyword " + Quote(t.text) + ": expected ROOT or MOTION");
      }
      int current = stack.back();
      if (t.end()) {
        return Fail(t, "file ends inside " + JointLabel(current) + ": missing '}'");
      }
      if (t.text == "OFFSET") {
        HM_RETURN_IF_ERROR(ParseOffset(current, t));
      } else if (t.text == "CHANNELS") {
        HM_RETURN_IF_ERROR(ParseChannels(current, t));
      } else if (t.text == "JOINT" || t.text == "End") {
        bool end_site = t.text == "End";
        if (bvh_.joints[current].end_site) {
          return Fail(t, "an End Site cannot have children");
        }
        if (!has_offset_[current] || !has_channels_[current]) {
          return Fail(t, JointLabel(current) + " needs OFFSET and CHANNELS before its children");
        }
        Result<int> j = OpenJoint(t, current, end_site);
        if (!j) return j.error();
        has_offset_.push_back(false);
        has_channels_.push_back(end_site);
        stack.push_back(*j);
      } else if (t.text == "}") {
        if (!has_offset_[current]) return Fail(t, JointLabel(current) + " has no OFFSET");
        if (!has_channels_[current]) return Fail(t, JointLabel(current) + " has no CHANNELS");
        stack.pop_back();
      } else if (t.text == "{") {
        return Fail(t, "unbalanced '{' inside " + JointLabel(current));
      } else if (t.text == "MOTION" || t.text == "ROOT") {
        return Fail(t, Quote(t.text) + " inside " + JointLabel(current) + ": missing '}'");
      } else {
        return Fail(t, "unknown keyword " + Quote(t.text) + " in " + JointLabel(current) +
                           ": expected OFFSET, CHANNELS, JOINT, End Site or '}'");
      }
    }
  }

  // Accepts "Word:" or "Word :" and returns the token after which the value follows.
  Status ExpectLabel(std::string_view word, const std::string& what) {
    Token t = lex_.Next();
    std::string with_colon = std::string(word) + ":";
    if (t.text == with_colon) return Status::Ok();
    if (t.text == word) {
      Token colon = lex_.Next();
      if (colon.text == ":") return Status::Ok();
      return Fail(colon, "expected ':' after " + std::string(word));
    }
    return Fail(t, "expected '" + what + "' in the MOTION section, found " +
                       (t.end() ? std::string("end of file") : Quote(t.text)));
  }

  Status ParseMotion() {
    HM_RETURN_IF_ERROR(ExpectLabel("Frames", "Frames:"));
    Token count = lex_.Next();
    std::optional<long long> frames = ParseInt(count.text);
    if (count.end() || !frames || *frames < 0) {
      return Fail(count, "Frames: needs a frame count >= 0, found " +
                             (count.end() ? std::string("end of file") : Quote(count.text)));
    }
    bvh_.declared_frames = *frames;
    bvh_.declared_frames_line = count.line;
    Token frame_word = lex_.Next();
    if (frame_word.text != "Frame") {
      return Fail(frame_word,
                  "expected 'Frame Time:' after the frame count, found " +
                      (frame_word.end() ? std::string("end of file") : Quote(frame_word.text)));
    }
    HM_RETURN_IF_ERROR(ExpectLabel("Time", "Frame Time:"));
    Token time = lex_.Next();
    std::optional<double> frame_time = ParseDouble(time.text);
    if (time.end() || !frame_time || *frame_time < 0.0) {
      return Fail(time, "Frame Time: needs a duration in seconds >= 0, found " +
                            (time.end() ? std::string("end of file") : Quote(time.text)));
    }
    bvh_.frame_time_s = *frame_time;
    if (*frame_time == 0.0) {
      bvh_.notes.push_back("Frame Time is 0 in the header: the frame rate is unknown");
    } else if (std::string why = FrameTimeProblem(*frame_time); !why.empty()) {
      return Fail(time, "Frame Time: " + why);
    }
    lex_.SkipLine();
    return ParseRows();
  }

  Status ParseRows() {
    const auto cc = static_cast<size_t>(bvh_.channel_count);
    // Each value needs at least two bytes (a digit and a separator): bounds the reservation
    // by the file size whatever the header claims.
    size_t remaining = lex_.size() - lex_.pos();
    size_t declared = static_cast<size_t>(
        std::min<long long>(bvh_.declared_frames, static_cast<long long>(remaining)));
    if (cc > 0) bvh_.values.reserve(std::min(declared * cc, remaining / 2 + cc));
    std::string_view line;
    int line_number = 0;
    size_t line_offset = 0;
    while (lex_.NextLine(&line, &line_number, &line_offset)) {
      size_t pos = 0;
      size_t row_begin = bvh_.values.size();
      size_t count = 0;
      auto column = [&](size_t p) { return static_cast<int>(p) + 1; };
      while (true) {
        while (pos < line.size() && IsSpace(line[pos])) ++pos;
        if (pos >= line.size()) break;
        size_t start = pos;
        while (pos < line.size() && !IsSpace(line[pos])) ++pos;
        std::string_view word = line.substr(start, pos - start);
        if (count == cc) {
          return Fail(line_number, column(start),
                      "frame row " + std::to_string(frames_read_ + 1) + " has more than " +
                          std::to_string(cc) + " values (the CHANNELS lists give " +
                          std::to_string(cc) + ")");
        }
        std::optional<double> v = ParseDouble(word);
        if (!v) {
          return Fail(line_number, column(start),
                      Quote(word) + " is not a finite number (frame row " +
                          std::to_string(frames_read_ + 1) + ", " + ChannelLabel(count) + ")");
        }
        bvh_.values.push_back(*v);
        ++count;
      }
      if (count == 0) continue;  // Blank lines are not frames.
      if (count != cc) {
        bvh_.values.resize(row_begin);
        return Fail(line_number, column(line.size()),
                    "frame row " + std::to_string(frames_read_ + 1) + " has " +
                        std::to_string(count) + " values, expected " + std::to_string(cc) +
                        " (the file may be truncated)");
      }
      ++frames_read_;
    }
    if (bvh_.declared_frames != frames_read_) {
      bvh_.notes.push_back("header says Frames: " + std::to_string(bvh_.declared_frames) +
                           " but the file holds " + std::to_string(frames_read_) + " frame rows");
    }
    return Status::Ok();
  }

  std::string ChannelLabel(size_t column) const {
    for (const BvhJoint& j : bvh_.joints) {
      auto first = static_cast<size_t>(j.first_channel);
      if (column >= first && column < first + j.channels.size()) {
        return "channel " + std::to_string(column + 1) + ": " + j.name + " " +
               BvhChannelName(j.channels[column - first]);
      }
    }
    return "channel " + std::to_string(column + 1);
  }

  Lexer lex_;
  std::string file_name_;
  BvhFile bvh_;
  std::vector<bool> has_offset_, has_channels_;
  int64_t frames_read_ = 0;
};

}  // namespace

const char* BvhChannelName(BvhChannel channel) {
  switch (channel) {
    case BvhChannel::kXposition:
      return "Xposition";
    case BvhChannel::kYposition:
      return "Yposition";
    case BvhChannel::kZposition:
      return "Zposition";
    case BvhChannel::kXrotation:
      return "Xrotation";
    case BvhChannel::kYrotation:
      return "Yrotation";
    case BvhChannel::kZrotation:
      return "Zrotation";
  }
  return "?";
}

int BvhChannelAxis(BvhChannel channel) { return static_cast<int>(channel) % 3; }

bool IsBvhRotation(BvhChannel channel) { return static_cast<int>(channel) >= 3; }

Result<BvhFile> ParseBvh(std::string_view text, const std::string& file_name) {
  return BvhParser(text, file_name).Parse();
}

Result<BvhFile> ReadBvh(const std::string& path) {
  Result<std::string> text = ReadFileBytes(path);
  if (!text) return text.error();
  return ParseBvh(*text, path);
}

}  // namespace headmotion::motion

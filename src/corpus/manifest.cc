#include "headmotion/corpus/manifest.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "core/json_text.h"
#include "headmotion/core/atomic_file.h"
#include "headmotion/core/text.h"
#include "headmotion/motion/formats/video/video.h"

namespace headmotion::corpus {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

class Validator {
 public:
  explicit Validator(std::string file) : file_(std::move(file)) {}

  Error Fail(const std::string& field, const std::string& message,
             ErrorCode code = ErrorCode::kFormat) const {
    return MakeError(code, file_, field, message);
  }

  static const char* TypeName(const json& v) {
    if (v.is_null()) return "null";
    if (v.is_boolean()) return "a boolean";
    if (v.is_number()) return "a number";
    if (v.is_string()) return "a string";
    if (v.is_array()) return "an array";
    return "an object";
  }

  Result<std::string> String(const json& v, const std::string& field, bool non_empty) const {
    if (!v.is_string()) return Fail(field, std::string("expected a string, found ") + TypeName(v));
    std::string s = v.get<std::string>();
    if (non_empty && Trim(s).empty()) return Fail(field, "must not be empty");
    return s;
  }

  Result<double> Number(const json& v, const std::string& field) const {
    if (!v.is_number()) return Fail(field, std::string("expected a number, found ") + TypeName(v));
    double d = v.get<double>();
    if (!std::isfinite(d)) return Fail(field, "must be finite");
    return d;
  }

  Result<double> Positive(const json& v, const std::string& field) const {
    Result<double> d = Number(v, field);
    if (!d) return d;
    if (!(*d > 0.0)) return Fail(field, "must be positive, found " + FormatDouble(*d));
    return d;
  }

  Result<int64_t> Integer(const json& v, const std::string& field) const {
    if (!v.is_number_integer()) {
      return Fail(field, std::string("expected an integer, found ") + TypeName(v));
    }
    if (v.is_number_unsigned() && v.get<uint64_t>() > static_cast<uint64_t>(INT64_MAX)) {
      return Fail(field, "integer out of range");
    }
    return v.get<int64_t>();
  }

  // [begin, begin + 3]: a column range of exactly three columns.
  Result<int> ColumnRange(const json& v, const std::string& field) const {
    if (!v.is_array() || v.size() != 2) return Fail(field, "expected [begin, end]");
    Result<int64_t> begin = Integer(v[0], field + "[0]");
    if (!begin) return begin.error();
    Result<int64_t> end = Integer(v[1], field + "[1]");
    if (!end) return end.error();
    if (*begin < 0 || *begin > 1000000 || *end != *begin + 3) {
      return Fail(field, "expected three columns [begin, begin + 3], found [" +
                             std::to_string(*begin) + ", " + std::to_string(*end) + "]");
    }
    return static_cast<int>(*begin);
  }

 private:
  std::string file_;
};

std::string Resolve(const std::string& folder, const std::string& relative) {
  fs::path p(relative);
  if (p.is_absolute()) return p.lexically_normal().string();
  return (fs::path(folder) / p).lexically_normal().string();
}

Status ParseOptions(const Validator& v, const json& options, const std::string& field,
                    motion::ImportOptions* out) {
  if (!options.is_object()) {
    return v.Fail(field, std::string("expected an object, found ") + Validator::TypeName(options));
  }
  for (const auto& [key, value] : options.items()) {
    const std::string f = field + "." + key;
    if (key == "fps") {
      Result<double> d = v.Positive(value, f);
      if (!d) return d.error();
      out->fps = *d;
    } else if (key == "frame_time") {
      Result<double> d = v.Positive(value, f);
      if (!d) return d.error();
      out->frame_time_s = *d;
    } else if (key == "reference" || key == "head" || key == "variable") {
      Result<std::string> s = v.String(value, f, true);
      if (!s) return s.error();
      if (key == "reference") out->reference = *s;
      if (key == "head") out->head = *s;
      if (key == "variable") out->mat_variable = *s;
    } else if (key == "angle_columns") {
      Result<int> b = v.ColumnRange(value, f);
      if (!b) return b.error();
      out->angle_columns_begin = *b;
    } else if (key == "translation_columns") {
      Result<int> b = v.ColumnRange(value, f);
      if (!b) return b.error();
      out->translation_columns_begin = *b;
    } else if (key == "markers") {
      if (!value.is_array()) return v.Fail(f, "expected an array of marker names");
      out->markers.clear();
      for (size_t i = 0; i < value.size(); ++i) {
        Result<std::string> s = v.String(value[i], f + "[" + std::to_string(i) + "]", true);
        if (!s) return s.error();
        out->markers.push_back(*s);
      }
    } else if (key == "min_confidence") {
      Result<double> d = v.Number(value, f);
      if (!d) return d.error();
      if (*d < 0.0 || *d > 1.0) return v.Fail(f, "must lie in [0, 1]");
      out->min_confidence = *d;
    } else {
      return v.Fail(f,
                    "unknown option (known: fps, frame_time, reference, head, variable, "
                    "angle_columns, translation_columns, markers, min_confidence)");
    }
  }
  return Status::Ok();
}

// "style": one tag or an array of them (see Take::style for the rules).
Status ParseStyle(const Validator& v, const json& value, Take& take) {
  const std::string field = take.FieldPath("style");
  if (!value.is_string() && !value.is_array()) {
    return v.Fail(field, std::string("expected a string or an array of strings, found ") +
                             Validator::TypeName(value));
  }
  const json list = value.is_string() ? json::array({value}) : value;
  for (size_t i = 0; i < list.size(); ++i) {
    const std::string f = value.is_string() ? field : field + "[" + std::to_string(i) + "]";
    Result<std::string> tag = v.String(list[i], f, true);
    if (!tag) return tag.error();
    for (char c : *tag) {
      const bool ok = std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' ||
                      c == '.' || c == ':';
      if (!ok) return v.Fail(f, "style tags use letters, digits, '-', '_', '.' and ':'");
    }
    if (std::find(take.style.begin(), take.style.end(), *tag) != take.style.end()) {
      return v.Fail(f, "style '" + *tag + "' is given twice");
    }
    take.style.push_back(*tag);
  }
  return Status::Ok();
}

Result<Take> ParseTake(const Validator& v, const json& t, size_t index, const std::string& folder) {
  Take take;
  take.index = index;
  const std::string base = take.FieldPath();
  if (!t.is_object()) {
    return v.Fail(base, std::string("expected an object, found ") + Validator::TypeName(t));
  }
  static const std::set<std::string> kKnown = {
      "id",      "speaker",        "capture",      "audio",   "motion", "motion_format",
      "options", "audio_offset_s", "duplicate_of", "license", "source", "frames",
      "audio_s", "style"};
  for (const auto& [key, value] : t.items()) {
    (void)value;
    if (!kKnown.count(key)) return v.Fail(base + "." + key, "unknown field");
  }
  for (const char* required : {"id", "speaker", "audio", "motion", "motion_format"}) {
    if (!t.contains(required)) {
      return v.Fail(take.FieldPath(required), "required field is missing");
    }
  }
  auto str = [&](const char* key, std::string* out, bool non_empty) -> Status {
    if (!t.contains(key)) return Status::Ok();
    Result<std::string> s = v.String(t.at(key), take.FieldPath(key), non_empty);
    if (!s) return s.error();
    *out = *s;
    return Status::Ok();
  };
  HM_RETURN_IF_ERROR(str("id", &take.id, true));
  for (char c : take.id) {
    bool ok = std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.';
    if (!ok) return v.Fail(take.FieldPath("id"), "ids use letters, digits, '-', '_' and '.'");
  }
  HM_RETURN_IF_ERROR(str("speaker", &take.speaker, true));
  HM_RETURN_IF_ERROR(str("capture", &take.capture, false));
  HM_RETURN_IF_ERROR(str("audio", &take.audio, true));
  HM_RETURN_IF_ERROR(str("motion", &take.motion, true));
  HM_RETURN_IF_ERROR(str("motion_format", &take.motion_format_name, true));
  HM_RETURN_IF_ERROR(str("duplicate_of", &take.duplicate_of, true));
  HM_RETURN_IF_ERROR(str("license", &take.license, false));
  HM_RETURN_IF_ERROR(str("source", &take.source, false));

  Result<motion::MotionFormat> format = motion::ParseMotionFormat(take.motion_format_name);
  if (!format) return v.Fail(take.FieldPath("motion_format"), format.error().message);
  take.motion_format = *format;
  take.options.format = *format;
  take.audio_path = Resolve(folder, take.audio);
  take.motion_path = Resolve(folder, take.motion);

  if (t.contains("options")) {
    HM_RETURN_IF_ERROR(ParseOptions(v, t.at("options"), take.FieldPath("options"), &take.options));
  }
  if (t.contains("audio_offset_s")) {
    Result<double> d = v.Number(t.at("audio_offset_s"), take.FieldPath("audio_offset_s"));
    if (!d) return d.error();
    take.audio_offset_s = *d;
  }
  if (t.contains("frames")) {
    Result<int64_t> n = v.Integer(t.at("frames"), take.FieldPath("frames"));
    if (!n) return n.error();
    if (*n <= 0) return v.Fail(take.FieldPath("frames"), "must be positive");
    take.frames = *n;
  }
  if (t.contains("audio_s")) {
    Result<double> d = v.Positive(t.at("audio_s"), take.FieldPath("audio_s"));
    if (!d) return d.error();
    take.audio_s = *d;
  }
  if (t.contains("style")) HM_RETURN_IF_ERROR(ParseStyle(v, t.at("style"), take));
  return take;
}

}  // namespace

std::string Take::FieldPath(std::string_view field) const {
  std::string path = "takes[" + std::to_string(index) + "]";
  if (!field.empty()) path += "." + std::string(field);
  return path;
}

const Take* Manifest::Find(std::string_view id) const {
  for (const Take& t : takes) {
    if (t.id == id) return &t;
  }
  return nullptr;
}

std::vector<const Take*> Manifest::PrimaryTakes() const {
  std::vector<const Take*> out;
  for (const Take& t : takes) {
    if (t.duplicate_of.empty()) out.push_back(&t);
  }
  return out;
}

Result<Manifest> ParseManifest(std::string_view json_text, const std::string& path) {
  Validator v(path);
  internal::JsonParseOptions json_options;
  json_options.refuse_duplicate_keys = true;
  Result<json> parsed = internal::ParseJson(json_text, path, json_options);
  if (!parsed) return parsed.error();
  const json& doc = *parsed;
  if (!doc.is_object()) return v.Fail("", "expected a JSON object at the top level");

  Manifest m;
  m.path = path;
  m.folder = fs::path(path).parent_path().string();
  if (m.folder.empty()) m.folder = ".";
  if (!doc.contains("format")) return v.Fail("format", "required field is missing");
  Result<std::string> format = v.String(doc.at("format"), "format", true);
  if (!format) return format.error();
  if (*format != kManifestFormat) {
    return v.Fail("format", "this is not a headmotion corpus manifest (format '" + *format +
                                "', expected '" + kManifestFormat + "')");
  }
  if (!doc.contains("version")) return v.Fail("version", "required field is missing");
  Result<int64_t> version = v.Integer(doc.at("version"), "version");
  if (!version) return version.error();
  if (*version > kManifestVersion) {
    return v.Fail("version",
                  "manifest version " + std::to_string(*version) +
                      " is newer than this reader understands (" +
                      std::to_string(kManifestVersion) + "); update headmotion",
                  ErrorCode::kUnsupported);
  }
  if (*version < 1) return v.Fail("version", "versions start at 1");
  m.version = static_cast<int>(*version);
  for (const auto& [key, value] : doc.items()) {
    if (key == "format" || key == "version" || key == "takes") continue;
    if (key == "name" || key == "description") {
      Result<std::string> s = v.String(value, key, false);
      if (!s) return s.error();
      (key == "name" ? m.name : m.description) = *s;
      continue;
    }
    return v.Fail(key, "unknown field");
  }
  if (!doc.contains("takes")) return v.Fail("takes", "required field is missing");
  const json& takes = doc.at("takes");
  if (!takes.is_array()) {
    return v.Fail("takes", std::string("expected an array, found ") + Validator::TypeName(takes));
  }
  std::map<std::string, size_t> ids;
  for (size_t i = 0; i < takes.size(); ++i) {
    Result<Take> take = ParseTake(v, takes[i], i, m.folder);
    if (!take) return take.error();
    auto [it, inserted] = ids.emplace(take->id, i);
    if (!inserted) {
      return v.Fail(take->FieldPath("id"), "id '" + take->id + "' is already used by takes[" +
                                               std::to_string(it->second) + "]");
    }
    m.takes.push_back(std::move(*take));
  }
  for (const Take& t : m.takes) {
    if (t.duplicate_of.empty()) continue;
    if (t.duplicate_of == t.id) {
      return v.Fail(t.FieldPath("duplicate_of"), "a take cannot duplicate itself");
    }
    const Take* target = m.Find(t.duplicate_of);
    if (!target) {
      return v.Fail(t.FieldPath("duplicate_of"),
                    "refers to '" + t.duplicate_of + "', which is not a take id");
    }
    if (!target->duplicate_of.empty()) {
      return v.Fail(t.FieldPath("duplicate_of"),
                    "refers to '" + t.duplicate_of + "', itself a duplicate; name the original");
    }
  }
  return m;
}

Result<Manifest> ReadManifest(const std::string& path) {
  Result<std::string> text = ReadFileBytes(path);
  if (!text) return text.error();
  return ParseManifest(*text, path);
}

Result<Manifest> ManifestFromVideoFolder(const std::string& folder) {
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) {
    return MakeError(ErrorCode::kNotFound, folder, "", "not a folder");
  }
  std::vector<fs::path> files;
  for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
    if (it->is_regular_file(ec)) files.push_back(it->path());
  }
  if (ec) return MakeError(ErrorCode::kIo, folder, "", "cannot list: " + ec.message());
  std::sort(files.begin(), files.end());
  Manifest manifest;
  manifest.path = (fs::path(folder) / "manifest.json").string();
  manifest.folder = folder;
  std::string speaker = fs::path(folder).lexically_normal().filename().string();
  if (speaker.empty() || speaker == ".") {
    speaker = fs::absolute(folder, ec).lexically_normal().parent_path().filename().string();
  }
  if (speaker.empty()) speaker = "video";
  manifest.name = "videos in " + folder;
  for (const fs::path& file : files) {
    std::ifstream in(file, std::ios::binary);
    std::string head(512, '\0');
    in.read(head.data(), static_cast<std::streamsize>(head.size()));
    head.resize(static_cast<size_t>(std::max<std::streamsize>(0, in.gcount())));
    const std::string extension = ToLower(file.extension().string());
    static const char* kAudioExtensions[] = {".wav", ".flac", ".ogg", ".mp3", ".opus"};
    bool audio_only = false;
    for (const char* e : kAudioExtensions) audio_only = audio_only || extension == e;
    if (audio_only || !motion::LooksLikeVideo(head, extension)) continue;
    Take take;
    take.index = manifest.takes.size();
    take.id = file.stem().string();
    if (manifest.Find(take.id) != nullptr) take.id = file.filename().string();  // a.mp4, a.mkv
    take.speaker = speaker;
    take.capture = "monocular video, MediaPipe Face Mesh landmarks";
    take.motion = file.filename().string();
    take.motion_path = file.string();
    take.motion_format_name = motion::MotionFormatName(motion::MotionFormat::kVideo);
    take.motion_format = motion::MotionFormat::kVideo;
    take.options.format = take.motion_format;
    take.audio = take.motion;
    take.audio_path = take.motion_path;
    for (const char* e : kAudioExtensions) {
      fs::path beside = file;
      beside.replace_extension(e);
      if (fs::is_regular_file(beside, ec)) {
        take.audio = beside.filename().string();
        take.audio_path = beside.string();
        break;
      }
    }
    manifest.takes.push_back(std::move(take));
  }
  if (manifest.takes.empty()) {
    return MakeError(ErrorCode::kNotFound, folder, "", "no video files in the folder");
  }
  return manifest;
}

Status CheckTakeFiles(const Manifest& manifest) {
  for (const Take& t : manifest.takes) {
    for (auto [field, file] : {std::pair<const char*, const std::string*>{"audio", &t.audio_path},
                               {"motion", &t.motion_path}}) {
      std::error_code ec;
      if (!fs::is_regular_file(*file, ec)) {
        return MakeError(ErrorCode::kNotFound, manifest.path, t.FieldPath(field),
                         "no file " + *file);
      }
    }
  }
  return Status::Ok();
}

Result<motion::HeadTrack> ImportTakeMotion(const Manifest& manifest, const Take& take) {
  using motion::MotionFormat;
  Result<motion::HeadTrack> track = MakeError(ErrorCode::kInternal, "no importer ran");
  const std::string& p = take.motion_path;
  switch (take.motion_format) {
    case MotionFormat::kBvh:
      track = motion::ImportBvh(p, take.options);
      break;
    case MotionFormat::kC3d:
      track = motion::ImportC3d(p, take.options);
      break;
    case MotionFormat::kSmplxNpz:
      track = motion::ImportSmplxNpz(p, take.options);
      break;
    case MotionFormat::k3dmmMat:
      track = motion::Import3dmmMat(p, take.options);
      break;
    case MotionFormat::kArkitCsv:
      track = motion::ImportArkitCsv(p, take.options);
      break;
    case MotionFormat::kOpenFaceCsv:
      track = motion::ImportOpenFaceCsv(p, take.options);
      break;
    case MotionFormat::kHeadTrackCsv:
    case MotionFormat::kMotionJson:
    case MotionFormat::kGltf:
    case MotionFormat::kVideo:
    case MotionFormat::kAuto:
      // take.options.format names the format; the dispatcher takes it from there.
      track = motion::ImportHeadTrack(p, take.options);
      break;
  }
  if (!track) return track.error();
  if (take.frames && track->size() != *take.frames) {
    return MakeError(ErrorCode::kData, manifest.path, take.FieldPath("frames"),
                     "the manifest expects " + std::to_string(*take.frames) + " frames, " + p +
                         " holds " + std::to_string(track->size()));
  }
  track->start_time_s += take.audio_offset_s;
  if (take.audio_offset_s != 0.0) {
    track->info.notes.push_back("audio offset " + FormatDouble(take.audio_offset_s) +
                                " s from the manifest");
  }
  HM_RETURN_IF_ERROR(motion::Validate(*track));
  return track;
}

}  // namespace headmotion::corpus

#include "database/sections.h"

#include <cmath>
#include <nlohmann/json.hpp>

namespace headmotion::database {

using nlohmann::json;

archive::ArchiveFormat ArchiveFormatOf() {
  return {.magic = kMagic,
          .description = "headmotion database",
          .min_version = kMinFormatVersion,
          .max_version = kFormatVersion};
}

namespace {

// Field tables: one line per parameter, so writer and reader cannot disagree.
// `version`: the database format the fields are read from or written to.
template <typename Visit>
void VisitPitch(pitch::PitchParams& p, uint32_t version, Visit&& visit) {
  visit("time_step_s", p.time_step_s);
  visit("floor_hz", p.floor_hz);
  visit("ceiling_hz", p.ceiling_hz);
  visit("max_candidates", p.max_candidates);
  visit("silence_threshold", p.silence_threshold);
  visit("voicing_threshold", p.voicing_threshold);
  visit("octave_cost", p.octave_cost);
  visit("octave_jump_cost", p.octave_jump_cost);
  visit("voiced_unvoiced_cost", p.voiced_unvoiced_cost);
  visit("periods_per_window", p.periods_per_window);
  visit("interpolation_depth", p.interpolation_depth);
  if (version >= 2) {
    visit("speaker_range", p.speaker_range);
  } else {
    p.speaker_range = false;
  }
}

template <typename Visit>
void VisitSegmentation(prosody::SegmentationParams& p, Visit&& visit) {
  visit("floor_hz", p.floor_hz);
  visit("ceiling_hz", p.ceiling_hz);
  visit("absolute_floor_hz", p.absolute_floor_hz);
  visit("absolute_ceiling_hz", p.absolute_ceiling_hz);
  visit("range_low_quantile", p.range_low_quantile);
  visit("range_high_quantile", p.range_high_quantile);
  visit("range_margin_octaves", p.range_margin_octaves);
  visit("range_median_octaves", p.range_median_octaves);
  visit("min_range_frames", p.min_range_frames);
  visit("octave_outlier_octaves", p.octave_outlier_octaves);
  visit("outlier_window_s", p.outlier_window_s);
  visit("max_gap_s", p.max_gap_s);
  visit("min_voiced_s", p.min_voiced_s);
  visit("min_pause_s", p.min_pause_s);
  visit("max_tail_s", p.max_tail_s);
}

// Reads object fields by name, remembering the first problem.
class FieldReader {
 public:
  FieldReader(const json& object, std::string prefix, std::string path)
      : object_(object), prefix_(std::move(prefix)), path_(std::move(path)) {}

  void operator()(const char* name, double& value) {
    const json* f = Find(name);
    if (f == nullptr) return;
    if (!f->is_number() || !std::isfinite(f->get<double>())) {
      Fail(name, "must be a finite number");
      return;
    }
    value = f->get<double>();
  }
  void operator()(const char* name, int& value) {
    const json* f = Find(name);
    if (f == nullptr) return;
    if (!f->is_number_integer() || f->get<int64_t>() < INT32_MIN || f->get<int64_t>() > INT32_MAX) {
      Fail(name, "must be an integer");
      return;
    }
    value = static_cast<int>(f->get<int64_t>());
  }
  void operator()(const char* name, bool& value) {
    const json* f = Find(name);
    if (f == nullptr) return;
    if (!f->is_boolean()) {
      Fail(name, "must be true or false");
      return;
    }
    value = f->get<bool>();
  }
  void operator()(const char* name, std::vector<std::string>& value) {
    const json* f = Find(name);
    if (f == nullptr) return;
    if (!f->is_array()) {
      Fail(name, "must be an array of strings");
      return;
    }
    value.clear();
    for (const json& item : *f) {
      if (!item.is_string() || item.get<std::string>().empty()) {
        Fail(name, "must be an array of non-empty strings");
        return;
      }
      value.push_back(item.get<std::string>());
    }
  }
  void operator()(const char* name, std::string& value) {
    const json* f = Find(name);
    if (f == nullptr) return;
    if (!f->is_string()) {
      Fail(name, "must be a string");
      return;
    }
    value = f->get<std::string>();
  }
  const json* Object(const char* name) {
    const json* f = Find(name);
    if (f != nullptr && !f->is_object()) {
      Fail(name, "must be an object");
      return nullptr;
    }
    return f;
  }
  Status status() const { return error_ ? Status(*error_) : Status::Ok(); }
  void Adopt(const FieldReader& inner) {
    if (!error_ && inner.error_) error_ = inner.error_;
  }

 private:
  const json* Find(const char* name) {
    if (error_) return nullptr;
    auto it = object_.find(name);
    if (it == object_.end()) {
      Fail(name, "missing");
      return nullptr;
    }
    return &*it;
  }
  void Fail(const char* name, const std::string& what) {
    if (!error_) error_ = MakeError(ErrorCode::kCorrupt, path_, prefix_ + name, what);
  }

  const json& object_;
  std::string prefix_;
  std::string path_;
  std::optional<Error> error_;
};

Result<json> ParseObjectOrArray(std::string_view text, const std::string& path,
                                const char* section) {
  json doc = json::parse(text.begin(), text.end(), nullptr, /*allow_exceptions=*/false);
  if (doc.is_discarded()) {
    return MakeError(ErrorCode::kCorrupt, path, std::string("section ") + section,
                     "not valid JSON");
  }
  return doc;
}

}  // namespace

std::string BuildInfoToJson(const BuildInfo& info) {
  BuildInfo copy = info;
  json pitch = json::object();
  VisitPitch(copy.params.pitch, kFormatVersion,
             [&](const char* name, auto& v) { pitch[name] = v; });
  json seg = json::object();
  VisitSegmentation(copy.params.segmentation, [&](const char* name, auto& v) { seg[name] = v; });
  json doc = {
      {"format", "headmotion-database"},
      {"tool_version", info.tool_version},
      {"manifest", info.manifest},
      {"manifest_name", info.manifest_name},
      {"frame_rate_hz", info.frame_rate_hz},
      {"contour_length", info.contour_length},
      {"mirror", info.params.mirror},
      {"max_motion_gap_s", info.params.max_motion_gap_s},
      {"velocity_frames", info.params.velocity_frames},
      {"pitch", pitch},
      {"segmentation", seg},
  };
  json names = json::array();
  for (const char* n : prosody::PhraseFeatureNames()) names.push_back(n);
  doc["phrase_features"] = names;
  return doc.dump(2) + "\n";
}

Result<BuildInfo> ParseBuildInfo(std::string_view text, const std::string& path, uint32_t version) {
  Result<json> doc = ParseObjectOrArray(text, path, kBuildSection);
  if (!doc) return doc.error();
  if (!doc->is_object()) {
    return MakeError(ErrorCode::kCorrupt, path, "section build", "not a JSON object");
  }
  BuildInfo info;
  FieldReader top(*doc, "build.", path);
  top("tool_version", info.tool_version);
  top("manifest", info.manifest);
  top("manifest_name", info.manifest_name);
  top("frame_rate_hz", info.frame_rate_hz);
  top("contour_length", info.contour_length);
  top("mirror", info.params.mirror);
  top("max_motion_gap_s", info.params.max_motion_gap_s);
  top("velocity_frames", info.params.velocity_frames);
  if (const json* p = top.Object("pitch")) {
    FieldReader r(*p, "build.pitch.", path);
    VisitPitch(info.params.pitch, version, r);
    top.Adopt(r);
  }
  if (const json* s = top.Object("segmentation")) {
    FieldReader r(*s, "build.segmentation.", path);
    VisitSegmentation(info.params.segmentation, r);
    top.Adopt(r);
  }
  HM_RETURN_IF_ERROR(top.status());
  // Every stored parameter within the range its Validate accepts, the field named.
  if (Status s = info.params.Validate(); !s) {
    std::string_view field = s.error().location;
    if (field.substr(0, 6) == "field ") field.remove_prefix(6);
    return MakeError(ErrorCode::kCorrupt, path, "build." + std::string(field),
                     s.error().message);
  }
  if (info.contour_length < 1 || info.contour_length > 100000) {
    return MakeError(ErrorCode::kCorrupt, path, "build.contour_length", "out of range");
  }
  if (std::abs(info.frame_rate_hz * info.params.pitch.time_step_s - 1.0) > 1e-9) {
    return MakeError(ErrorCode::kCorrupt, path, "build.frame_rate_hz",
                     "does not match the pitch time step");
  }
  return info;
}

std::string TakesToJson(const std::vector<TakeInfo>& takes) {
  json list = json::array();
  for (const TakeInfo& t : takes) {
    list.push_back({{"id", t.id},
                    {"source_id", t.source_id},
                    {"speaker", t.speaker},
                    {"styles", t.styles},
                    {"mirrored", t.mirrored},
                    {"has_translation", t.has_translation},
                    {"audio", t.audio},
                    {"motion", t.motion},
                    {"motion_format", t.motion_format},
                    {"license", t.license},
                    {"source", t.source},
                    {"capture", t.capture}});
  }
  return list.dump(2) + "\n";
}

Result<std::vector<TakeInfo>> ParseTakes(std::string_view text, const std::string& path,
                                         uint32_t version) {
  Result<json> doc = ParseObjectOrArray(text, path, kTakesSection);
  if (!doc) return doc.error();
  if (!doc->is_array()) {
    return MakeError(ErrorCode::kCorrupt, path, "section takes", "not a JSON array");
  }
  std::vector<TakeInfo> takes;
  takes.reserve(doc->size());
  for (size_t i = 0; i < doc->size(); ++i) {
    const json& item = (*doc)[i];
    const std::string prefix = "takes[" + std::to_string(i) + "].";
    if (!item.is_object()) {
      return MakeError(ErrorCode::kCorrupt, path, prefix, "not a JSON object");
    }
    TakeInfo t;
    FieldReader r(item, prefix, path);
    r("id", t.id);
    r("source_id", t.source_id);
    r("speaker", t.speaker);
    if (version >= 3) r("styles", t.styles);
    r("mirrored", t.mirrored);
    r("has_translation", t.has_translation);
    r("audio", t.audio);
    r("motion", t.motion);
    r("motion_format", t.motion_format);
    r("license", t.license);
    r("source", t.source);
    r("capture", t.capture);
    HM_RETURN_IF_ERROR(r.status());
    if (t.id.empty()) return MakeError(ErrorCode::kCorrupt, path, prefix + "id", "empty");
    takes.push_back(std::move(t));
  }
  return takes;
}

}  // namespace headmotion::database

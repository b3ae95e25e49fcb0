#include "headmotion/synthesis/cues.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "core/json_text.h"
#include "headmotion/core/atomic_file.h"
#include "headmotion/core/text.h"
#include "headmotion/motion/head_track.h"
#include "synthesis/rotation.h"

namespace headmotion::synthesis {

using nlohmann::json;

namespace {

constexpr const char* kFields[] = {"time_s",     "kind",    "strength",
                                   "duration_s", "yaw_deg", "pitch_deg"};
constexpr double kMaxDurationS = 10.0;
constexpr double kMaxLookDeg = 60.0;
// The gesture's fade in and out, as a fraction of its span at each end.
constexpr double kGestureRamp = 0.2;
// Time constant (s) of the slow follower that keeps the motion's low frequencies under a
// blended gesture.
constexpr double kBaseFollowS = 1.0;

bool IsField(std::string_view name) {
  return std::find(std::begin(kFields), std::end(kFields), name) != std::end(kFields);
}

std::optional<CueKind> KindNamed(std::string_view name) {
  for (CueKind k :
       {CueKind::kNod, CueKind::kShake, CueKind::kTilt, CueKind::kStill, CueKind::kLookAt}) {
    if (CueKindName(k) == name) return k;
  }
  return std::nullopt;
}

Error CueError(const std::string& source, const std::string& where, std::string message) {
  return MakeError(ErrorCode::kData, source, where, std::move(message));
}

// The values of one cue, as read (nullopt: absent), checked into a Cue.
struct RawCue {
  std::optional<double> time_s, strength, duration_s, yaw_deg, pitch_deg;
  std::optional<std::string> kind;
};

Result<Cue> Checked(const RawCue& raw, const std::string& where, const std::string& source) {
  if (!raw.time_s) return CueError(source, where, "missing field 'time_s'");
  if (!raw.kind) return CueError(source, where, "missing field 'kind'");
  const std::optional<CueKind> kind = KindNamed(*raw.kind);
  if (!kind) {
    return CueError(source, where,
                    "unknown kind '" + *raw.kind + "' (nod, shake, tilt, still or look_at)");
  }
  Cue cue;
  cue.where = where;
  cue.kind = *kind;
  cue.time_s = *raw.time_s;
  const bool gesture = GestureOf(*kind) != database::GestureKind::kNone;
  const double max_strength = gesture ? 3.0 : 1.0;
  cue.strength = raw.strength.value_or(1.0);
  if (!(cue.strength >= 0.0 && cue.strength <= max_strength)) {
    return CueError(source, where,
                    "strength " + FormatDouble(cue.strength) + " outside [0, " +
                        FormatDouble(max_strength) + "] for " + std::string(CueKindName(*kind)));
  }
  cue.duration_s = raw.duration_s.value_or(0.0);
  if (!(cue.duration_s >= 0.0 && cue.duration_s <= kMaxDurationS)) {
    return CueError(source, where,
                    "duration_s " + FormatDouble(cue.duration_s) + " outside [0, 10] s");
  }
  if (*kind == CueKind::kStill && !(cue.duration_s > 0.0)) {
    return CueError(source, where, "a still cue needs a duration_s above 0 (how long to rest)");
  }
  if (*kind == CueKind::kLookAt) {
    if (!raw.yaw_deg) return CueError(source, where, "missing field 'yaw_deg' (look_at)");
    if (!raw.pitch_deg) return CueError(source, where, "missing field 'pitch_deg' (look_at)");
    cue.yaw_deg = *raw.yaw_deg;
    cue.pitch_deg = *raw.pitch_deg;
    for (double v : {cue.yaw_deg, cue.pitch_deg}) {
      if (!(std::abs(v) <= kMaxLookDeg)) {
        return CueError(source, where,
                        "look_at angle " + FormatDouble(v) + " outside [-60, 60] degrees");
      }
    }
  } else if (raw.yaw_deg || raw.pitch_deg) {
    return CueError(
        source, where,
        "yaw_deg and pitch_deg belong to look_at, not " + std::string(CueKindName(*kind)));
  }
  return cue;
}

void SortByTime(std::vector<Cue>& cues) {
  std::stable_sort(cues.begin(), cues.end(),
                   [](const Cue& a, const Cue& b) { return a.time_s < b.time_s; });
}

Result<CueList> ParseJsonCues(std::string_view text, const std::string& source) {
  internal::JsonParseOptions options;
  options.label = "cue JSON";
  options.refuse_duplicate_keys = true;
  options.max_depth = 8;
  Result<json> doc = internal::ParseJson(text, source, options);
  if (!doc) return doc.error();
  const json* list = &*doc;
  std::string prefix;
  if (doc->is_object()) {
    for (const auto& [key, value] : doc->items()) {
      if (key != "cues") return CueError(source, "/" + key, "unknown member (only \"cues\")");
    }
    auto it = doc->find("cues");
    if (it == doc->end()) return CueError(source, "", "missing member \"cues\"");
    list = &*it;
    prefix = "/cues";
  }
  if (!list->is_array()) {
    return CueError(source, prefix.empty() ? "/" : prefix, "not an array of cues");
  }
  CueList out;
  out.source = source;
  for (size_t i = 0; i < list->size(); ++i) {
    Result<Cue> cue = CueFromJson((*list)[i], prefix + "/" + std::to_string(i), source);
    if (!cue) return cue.error();
    out.cues.push_back(std::move(*cue));
  }
  SortByTime(out.cues);
  return out;
}

Result<CueList> ParseCsvCues(std::string_view text, const std::string& source) {
  const std::vector<std::string_view> lines = SplitLines(text);
  std::vector<std::string> columns;
  CueList out;
  out.source = source;
  for (size_t n = 0; n < lines.size(); ++n) {
    const std::string where = "line " + std::to_string(n + 1);
    const std::string_view line = Trim(lines[n]);
    if (line.empty() || line.front() == '#') continue;
    std::vector<std::string_view> cells = Split(line, ',');
    for (std::string_view& c : cells) c = Trim(c);
    if (columns.empty()) {
      for (std::string_view c : cells) {
        if (!IsField(c)) {
          return CueError(source, where,
                          "unknown column '" + std::string(c) +
                              "' (time_s, kind, strength, duration_s, yaw_deg, pitch_deg)");
        }
        if (std::find(columns.begin(), columns.end(), c) != columns.end()) {
          return CueError(source, where, "column '" + std::string(c) + "' given twice");
        }
        columns.emplace_back(c);
      }
      for (const char* required : {"time_s", "kind"}) {
        if (std::find(columns.begin(), columns.end(), required) == columns.end()) {
          return CueError(source, where, std::string("missing column '") + required + "'");
        }
      }
      continue;
    }
    if (cells.size() != columns.size()) {
      return CueError(source, where,
                      std::to_string(cells.size()) + " cells, the header has " +
                          std::to_string(columns.size()));
    }
    RawCue raw;
    for (size_t c = 0; c < cells.size(); ++c) {
      if (cells[c].empty()) continue;  // Absent.
      const std::string& name = columns[c];
      if (name == "kind") {
        raw.kind = std::string(cells[c]);
        continue;
      }
      const std::optional<double> v = ParseDouble(cells[c]);
      if (!v) {
        return CueError(source, where,
                        name + " '" + std::string(cells[c]) + "' is not a finite number");
      }
      if (name == "time_s") raw.time_s = v;
      if (name == "strength") raw.strength = v;
      if (name == "duration_s") raw.duration_s = v;
      if (name == "yaw_deg") raw.yaw_deg = v;
      if (name == "pitch_deg") raw.pitch_deg = v;
    }
    Result<Cue> cue = Checked(raw, where, source);
    if (!cue) return cue.error();
    out.cues.push_back(std::move(*cue));
  }
  if (columns.empty()) {
    return CueError(source, "line 1", "no header line (time_s,kind,strength,duration_s,...)");
  }
  SortByTime(out.cues);
  return out;
}

// Smooth step 0 -> 1 with zero slope at both ends.
double SmoothStep(double u) { return 1.0 - RaisedCosineDecay(u); }

double DefaultLength(CueKind kind, const CueParams& p) {
  switch (kind) {
    case CueKind::kNod:
      return p.nod_s;
    case CueKind::kShake:
      return p.shake_s;
    case CueKind::kTilt:
      return p.tilt_s;
    case CueKind::kLookAt:
      return p.look_at_move_s;
    case CueKind::kStill:
      break;
  }
  return 0.0;
}

// The rotation vector around the neutral pose of take `take`'s frame `frame`.
Eigen::Vector3d RecordedPhi(const database::Database& db, size_t take, int64_t frame) {
  const database::Pose p = db.pose(take, frame);
  return RelativeTo(p.rotation.cast<double>(), db.take(take).neutral.rotation.cast<double>());
}

// The shape of `kind` made from the database's labelled segments (empty when it has none).
GestureShape MakeShape(const database::Database& db, database::GestureKind kind, double length_s) {
  GestureShape shape;
  shape.step_s = db.build().params.pitch.time_step_s;
  std::vector<std::pair<double, int64_t>> found;  // Amplitude, segment.
  for (size_t s = 0; s < db.segment_count(); ++s) {
    const database::Gesture g = db.gesture(s);
    if (g.kind == kind) found.emplace_back(g.amplitude_rad, static_cast<int64_t>(s));
  }
  shape.recorded = static_cast<int64_t>(found.size());
  if (found.empty()) return shape;
  std::sort(found.begin(), found.end());
  const auto& [typical, segment] = found[found.size() / 2];
  shape.typical_rad = typical;
  shape.source_segment = segment;
  const database::SegmentRecord rec = db.segment(static_cast<size_t>(segment));
  const auto take = static_cast<size_t>(rec.take);
  const int64_t peak = rec.begin + db.gesture(static_cast<size_t>(segment)).peak;
  const int64_t half = std::max<int64_t>(2, std::llround(0.5 * length_s / shape.step_s));
  const int axis = database::GestureAxis(kind);
  const int64_t frames = db.take(take).frame_count;
  // The recorded axis around the peak; frames without motion hold the nearest one before.
  const int64_t n = 2 * half + 1;
  std::vector<double> v(static_cast<size_t>(n), 0.0);
  double last = RecordedPhi(db, take, peak)[axis];
  for (int64_t k = 0; k < n; ++k) {
    const int64_t i = peak - half + k;
    if (i >= 0 && i < frames && db.has_motion(take, i)) last = RecordedPhi(db, take, i)[axis];
    v[static_cast<size_t>(k)] = last;
  }
  // Detrended, then tapered to zero at both ends. A nod or a tilt is an excursion from where
  // the head was and returns to: the line between the ends is removed. A shake swings to both
  // sides of its own centre: the least-squares line is removed, so that its turning points lie
  // either side of zero and the taper's return to zero does not compete with them.
  double a = v[0], b = v[static_cast<size_t>(n - 1)];
  if (kind == database::GestureKind::kShake) {
    double su = 0.0, sv = 0.0, suu = 0.0, suv = 0.0;
    for (int64_t i = 0; i < n; ++i) {
      const double u = static_cast<double>(i) / static_cast<double>(n - 1);
      su += u;
      sv += v[static_cast<size_t>(i)];
      suu += u * u;
      suv += u * v[static_cast<size_t>(i)];
    }
    const auto count = static_cast<double>(n);
    const double slope = (count * suv - su * sv) / (count * suu - su * su);
    a = (sv - slope * su) / count;
    b = a + slope;
  }
  for (int64_t i = 0; i < n; ++i) {
    const double u = static_cast<double>(i) / static_cast<double>(n - 1);
    const double edge = std::min(u, 1.0 - u) / kGestureRamp;
    v[static_cast<size_t>(i)] = (v[static_cast<size_t>(i)] - (a + u * (b - a))) * SmoothStep(edge);
  }
  // Unit amplitude; a nod and a tilt peak positive at the middle (a tilt to the right).
  double scale =
      kind == database::GestureKind::kShake
          ? *std::max_element(v.begin(), v.end(),
                              [](double x, double y) { return std::abs(x) < std::abs(y); })
          : v[static_cast<size_t>(half)];
  if (kind == database::GestureKind::kShake) scale = std::abs(scale);
  if (std::abs(scale) < 1e-9) scale = 1.0;
  for (double& x : v) x /= scale;
  shape.values = std::move(v);
  return shape;
}

double ShapeAt(const GestureShape& shape, double u) {
  if (shape.values.empty()) return 0.0;
  const double x = std::clamp(u, 0.0, 1.0) * static_cast<double>(shape.values.size() - 1);
  const auto i = static_cast<size_t>(std::floor(x));
  const size_t j = std::min(i + 1, shape.values.size() - 1);
  const double f = x - static_cast<double>(i);
  return (1.0 - f) * shape.values[i] + f * shape.values[j];
}

// 1 inside the span, easing in and out over `ramp` of it at each end.
double Plateau(double u, double ramp) {
  if (u <= 0.0 || u >= 1.0) return 0.0;
  return SmoothStep(std::min(u, 1.0 - u) / ramp);
}

Eigen::Vector3d LookVector(const Cue& cue) {
  const Eigen::Quaterniond q = motion::FromYawPitchRoll(
      {.yaw = cue.yaw_deg * M_PI / 180.0, .pitch = cue.pitch_deg * M_PI / 180.0, .roll = 0.0});
  return cue.strength * LogRotation(q);
}

}  // namespace

std::string_view CueKindName(CueKind kind) {
  switch (kind) {
    case CueKind::kNod:
      return "nod";
    case CueKind::kShake:
      return "shake";
    case CueKind::kTilt:
      return "tilt";
    case CueKind::kStill:
      return "still";
    case CueKind::kLookAt:
      return "look_at";
  }
  return "?";
}

database::GestureKind GestureOf(CueKind kind) {
  switch (kind) {
    case CueKind::kNod:
      return database::GestureKind::kNod;
    case CueKind::kShake:
      return database::GestureKind::kShake;
    case CueKind::kTilt:
      return database::GestureKind::kTilt;
    default:
      return database::GestureKind::kNone;
  }
}

Status CueParams::Validate() const {
  auto bad = [](const char* name, const char* what) {
    return MakeError(ErrorCode::kInvalidArgument, "", std::string("cue parameter ") + name, what);
  };
  if (!(weight >= 0.0 && std::isfinite(weight))) return bad("weight", "must be finite and >= 0");
  if (!(tolerance_s >= 0.0 && tolerance_s <= 1.0))
    return bad("tolerance_s", "must lie in [0, 1] s");
  for (double d : {nod_s, shake_s, tilt_s, look_at_move_s}) {
    if (!(d >= 0.05 && d <= kMaxDurationS))
      return bad("gesture lengths", "must lie in [0.05, 10] s");
  }
  if (!(still_fade_s >= 0.0 && still_fade_s <= 2.0))
    return bad("still_fade_s", "must lie in [0, 2] s");
  if (!(present_fraction >= 0.0 && present_fraction <= 10.0)) {
    return bad("present_fraction", "must lie in [0, 10]");
  }
  return Status::Ok();
}

Result<Cue> CueFromJson(const json& object, const std::string& where, const std::string& source) {
  if (!object.is_object()) return CueError(source, where, "a cue must be a JSON object");
  RawCue raw;
  for (const auto& [key, value] : object.items()) {
    const std::string at = where + "/" + key;
    if (!IsField(key)) {
      return CueError(source, at,
                      "unknown field (time_s, kind, strength, duration_s, yaw_deg, pitch_deg)");
    }
    if (key == "kind") {
      if (!value.is_string()) return CueError(source, at, "must be a string");
      raw.kind = value.get<std::string>();
      continue;
    }
    if (!value.is_number() || !std::isfinite(value.get<double>())) {
      return CueError(source, at, "must be a finite number");
    }
    const double v = value.get<double>();
    if (key == "time_s") raw.time_s = v;
    if (key == "strength") raw.strength = v;
    if (key == "duration_s") raw.duration_s = v;
    if (key == "yaw_deg") raw.yaw_deg = v;
    if (key == "pitch_deg") raw.pitch_deg = v;
  }
  return Checked(raw, where, source);
}

Result<Cue> ParseCueLine(std::string_view text, int64_t line, const std::string& source) {
  const std::string where = "line " + std::to_string(line);
  internal::JsonParseOptions options;
  options.label = "cue JSON";
  options.refuse_duplicate_keys = true;
  options.max_depth = 8;
  Result<json> doc = internal::ParseJson(text, source, options);
  if (!doc) return CueError(source, where, doc.error().message);
  return CueFromJson(*doc, where, source);
}

Result<CueList> ParseCues(std::string_view text, const std::string& source) {
  const std::string_view body = Trim(text);
  if (!body.empty() && (body.front() == '[' || body.front() == '{')) {
    return ParseJsonCues(text, source);
  }
  return ParseCsvCues(text, source);
}

Result<CueList> ReadCuesFile(const std::string& path) {
  Result<std::string> bytes = ReadFileBytes(path);
  if (!bytes) return bytes.error();
  return ParseCues(*bytes, path);
}

CueSpan SpanOf(const Cue& cue, const CueParams& params) {
  const double d = cue.duration_s > 0.0 ? cue.duration_s : DefaultLength(cue.kind, params);
  if (cue.kind == CueKind::kStill || cue.kind == CueKind::kLookAt) {
    return {cue.time_s, cue.time_s + d};
  }
  return {cue.time_s - 0.5 * d, cue.time_s + 0.5 * d};
}

Status CheckCues(const CueList& list, double duration_s, const CueParams& params) {
  const Cue* last_gesture = nullptr;
  const Cue* last_look = nullptr;
  for (const Cue& cue : list.cues) {
    if (cue.time_s < 0.0 || cue.time_s > duration_s + 1e-9) {
      return CueError(list.source, cue.where,
                      "time_s " + FormatDouble(cue.time_s) + " s lies outside the audio (0 to " +
                          FormatDouble(duration_s, 6) + " s)");
    }
    const Cue*& last = cue.kind == CueKind::kLookAt ? last_look : last_gesture;
    if (last != nullptr && SpanOf(cue, params).begin_s < SpanOf(*last, params).end_s) {
      const CueSpan a = SpanOf(*last, params), b = SpanOf(cue, params);
      return CueError(list.source, cue.where,
                      std::string(CueKindName(cue.kind)) + " (" + FormatDouble(b.begin_s, 4) +
                          " to " + FormatDouble(b.end_s, 4) + " s) overlaps the " +
                          std::string(CueKindName(last->kind)) + " at " + last->where + " (" +
                          FormatDouble(a.begin_s, 4) + " to " + FormatDouble(a.end_s, 4) + " s)");
    }
    // Of two cues in time order, the one ending later bounds the next.
    if (last == nullptr || SpanOf(cue, params).end_s > SpanOf(*last, params).end_s) last = &cue;
  }
  return Status::Ok();
}

Result<PreparedCues> PrepareCueShapes(const database::Database& db, const CueParams& params) {
  HM_RETURN_IF_ERROR(params.Validate());
  PreparedCues out;
  out.params = params;
  out.shapes[static_cast<size_t>(database::GestureKind::kNod)] =
      MakeShape(db, database::GestureKind::kNod, params.nod_s);
  out.shapes[static_cast<size_t>(database::GestureKind::kShake)] =
      MakeShape(db, database::GestureKind::kShake, params.shake_s);
  out.shapes[static_cast<size_t>(database::GestureKind::kTilt)] =
      MakeShape(db, database::GestureKind::kTilt, params.tilt_s);
  return out;
}

Result<PreparedCues> PrepareCues(const database::Database& db, CueList cues,
                                 const CueParams& params) {
  Result<PreparedCues> out = PrepareCueShapes(db, params);
  if (!out) return out.error();
  for (const Cue& cue : cues.cues) {
    const database::GestureKind g = GestureOf(cue.kind);
    if (g == database::GestureKind::kNone) continue;
    if (out->shapes[static_cast<size_t>(g)].values.empty()) {
      return MakeError(ErrorCode::kData, cues.source, cue.where,
                       "the database (" + db.path() + ") holds no recorded " +
                           std::string(database::GestureName(g)) +
                           (db.has_gestures() ? ""
                                              : "; it was built before gestures were labelled "
                                                "(format 4): rebuild it with db build"));
    }
  }
  out->recorded.assign(cues.cues.size(), 0);
  out->list = std::move(cues);
  return out;
}

double CueNodeCost(const PreparedCues& cues, const database::Database& db, int64_t segment,
                   double begin_s, double end_s) {
  double cost = 0.0;
  const std::vector<Cue>& list = cues.list.cues;
  auto it = std::lower_bound(list.begin(), list.end(), begin_s,
                             [](const Cue& c, double t) { return c.time_s < t; });
  std::optional<database::Gesture> g;
  for (; it != list.end() && it->time_s < end_s; ++it) {
    const database::GestureKind want = GestureOf(it->kind);
    if (want == database::GestureKind::kNone) continue;
    if (!g) g = db.gesture(static_cast<size_t>(segment));
    bool fits = false;
    if (g->kind == want) {
      const database::SegmentRecord rec = db.segment(static_cast<size_t>(segment));
      const double u = (static_cast<double>(g->peak) + 0.5) / static_cast<double>(rec.length());
      fits = std::abs(begin_s + u * (end_s - begin_s) - it->time_s) <= cues.params.tolerance_s;
    }
    if (!fits) cost += cues.params.weight * it->strength;
  }
  return cost;
}

bool HasGestureCue(const PreparedCues& cues, double begin_s, double end_s) {
  for (const Cue& c : cues.list.cues) {
    if (GestureOf(c.kind) == database::GestureKind::kNone) continue;
    const CueSpan span = SpanOf(c, cues.params);
    if (span.begin_s < end_s && span.end_s > begin_s) return true;
  }
  return false;
}

void CheckRecordedGestures(const std::vector<Eigen::Vector3d>& phi, double first_time_s,
                           double step_s, PreparedCues& cues) {
  const auto n = static_cast<int64_t>(phi.size());
  cues.recorded.assign(cues.list.cues.size(), 0);
  for (size_t c = 0; c < cues.list.cues.size(); ++c) {
    const Cue& cue = cues.list.cues[c];
    const database::GestureKind want = GestureOf(cue.kind);
    if (want == database::GestureKind::kNone || n < 3) continue;
    const CueSpan span = SpanOf(cue, cues.params);
    const double tol = cues.params.tolerance_s;
    auto frame = [&](double t) {
      return std::clamp<int64_t>(std::llround((t - first_time_s) / step_s), 0, n);
    };
    const int64_t a = frame(span.begin_s - tol), b = frame(span.end_s + tol);
    if (b - a < 3) continue;
    const std::span<const Eigen::Vector3d> window(phi.data() + a, static_cast<size_t>(b - a));
    const database::Gesture g =
        database::FindGesture(want, window, step_s, frame(cue.time_s - tol) - a,
                              frame(cue.time_s + tol) + 1 - a, cues.params.gesture);
    const double asked = cue.strength * cues.shapes[static_cast<size_t>(want)].typical_rad;
    if (g.kind == want && g.amplitude_rad >= cues.params.present_fraction * asked) {
      cues.recorded[c] = 1;
    }
  }
}

CueShaper::CueShaper(const PreparedCues* cues) : prepared_(cues) {
  for (size_t c = 0; c < cues->list.cues.size(); ++c) {
    Add(cues->list.cues[c]);
    if (c < cues->recorded.size() && cues->recorded[c] != 0 && !gestures_.empty()) {
      gestures_.back().recorded = true;
    }
  }
}

void CueShaper::Add(Cue cue) {
  if (cue.kind == CueKind::kLookAt) {
    cue.time_s = std::max(cue.time_s, last_t_);
    auto at =
        std::upper_bound(looks_.begin() + static_cast<std::ptrdiff_t>(look_next_), looks_.end(),
                         cue.time_s, [](double t, const Cue& c) { return t < c.time_s; });
    looks_.insert(at, cue);
    cues_.push_back(std::move(cue));
    return;
  }
  CueSpan span = SpanOf(cue, prepared_->params);
  if (span.begin_s < last_t_) {  // Its span has begun: delayed to start with the next frame.
    const double delay = last_t_ - span.begin_s;
    cue.time_s += delay;
    span.begin_s += delay;
    span.end_s += delay;
  }
  Active a;
  a.begin_s = span.begin_s;
  a.end_s = span.end_s;
  a.cue = cue;
  gestures_.push_back(std::move(a));
  cues_.push_back(std::move(cue));
}

void CueShaper::Shape(double t, Eigen::Vector3d& phi, Eigen::Vector3d& position) {
  const double dt = std::max(0.0, t - last_t_);
  const double follow = std::isfinite(dt) ? 1.0 - std::exp(-dt / kBaseFollowS) : 1.0;
  last_t_ = t;
  const CueParams& p = prepared_->params;
  // Gestures, then still: each over its own span.
  for (Active& a : gestures_) {
    if (t < a.begin_s || t > a.end_s) continue;
    const double u = (t - a.begin_s) / std::max(1e-9, a.end_s - a.begin_s);
    if (a.cue.kind == CueKind::kStill) {
      const double fade = std::min(p.still_fade_s, (a.end_s - a.begin_s) / 3.0);
      const double ramp = fade / std::max(1e-9, a.end_s - a.begin_s);
      const double w = a.cue.strength * (ramp > 0.0 ? Plateau(u, ramp) : 1.0);
      phi *= 1.0 - w;
      position *= 1.0 - w;
      continue;
    }
    if (a.recorded) continue;
    const database::GestureKind g = GestureOf(a.cue.kind);
    const GestureShape& shape = prepared_->shapes[static_cast<size_t>(g)];
    if (shape.values.empty()) continue;
    const int axis = database::GestureAxis(g);
    if (!a.started) {
      a.started = true;
      a.base = phi;
    } else {
      a.base += follow * (phi - a.base);
    }
    const double w = Plateau(u, kGestureRamp);
    phi[axis] = a.base[axis] + (1.0 - w) * (phi[axis] - a.base[axis]) +
                a.cue.strength * shape.typical_rad * ShapeAt(shape, u);
  }
  std::erase_if(gestures_, [&](const Active& a) { return t > a.end_s; });
  // look_at: the turn toward the newest target that has begun.
  while (look_next_ < looks_.size() && looks_[look_next_].time_s <= t) {
    const Cue& cue = looks_[look_next_++];
    const CueSpan span = SpanOf(cue, p);
    look_from_ = look_now_;
    look_target_ = LookVector(cue);
    look_begin_s_ = span.begin_s;
    look_end_s_ = span.end_s;
    // A turn that ended before t (cues given for a later part of a recording) is done.
    look_now_ = look_from_ + SmoothStep((t - look_begin_s_) / (look_end_s_ - look_begin_s_)) *
                                 (look_target_ - look_from_);
  }
  if (look_next_ > 0) {
    look_now_ = look_from_ + SmoothStep((t - look_begin_s_) / (look_end_s_ - look_begin_s_)) *
                                 (look_target_ - look_from_);
  }
  if (look_now_.squaredNorm() > 0.0) phi = LogRotation(ExpRotation(look_now_) * ExpRotation(phi));
}

CueStream::CueStream() = default;
CueStream::~CueStream() = default;
CueStream::CueStream(CueStream&&) noexcept = default;
CueStream& CueStream::operator=(CueStream&&) noexcept = default;

Status CueStream::Push(const database::Database& db, Cue cue, double final_s) {
  if (!prepared_) {
    Result<PreparedCues> shapes = PrepareCueShapes(db);
    if (!shapes) return shapes.error();
    prepared_ = std::make_unique<PreparedCues>(std::move(*shapes));
    prepared_->list.source.clear();  // The caller names the cues (InFile).
    shaper_ = std::make_unique<CueShaper>(prepared_.get());
  }
  const database::GestureKind g = GestureOf(cue.kind);
  if (g != database::GestureKind::kNone &&
      prepared_->shapes[static_cast<size_t>(g)].values.empty()) {
    return MakeError(ErrorCode::kData, "", cue.where,
                     "the database (" + db.path() + ") holds no recorded " +
                         std::string(database::GestureName(g)));
  }
  // As the shaper will play it: a cue that comes late is delayed to the first frame not final.
  if (cue.kind == CueKind::kLookAt) {
    cue.time_s = std::max(cue.time_s, final_s);
  } else if (const CueSpan span = SpanOf(cue, prepared_->params); span.begin_s < final_s) {
    cue.time_s += final_s - span.begin_s;
  }
  CueList check;
  check.source = prepared_->list.source;
  for (const Cue& c : shaper_->cues()) {
    if (c.kind == CueKind::kLookAt) {
      if (cue.kind == CueKind::kLookAt) check.cues.push_back(c);
    } else if (cue.kind != CueKind::kLookAt) {
      check.cues.push_back(c);
    }
  }
  if (cue.time_s < 0.0) {
    return MakeError(ErrorCode::kData, "", cue.where,
                     "time_s " + FormatDouble(cue.time_s) + " s lies before the audio");
  }
  check.cues.push_back(cue);
  SortByTime(check.cues);
  HM_RETURN_IF_ERROR(CheckCues(check, std::numeric_limits<double>::infinity(), prepared_->params));
  shaper_->Add(std::move(cue));
  return Status::Ok();
}

void ApplyCues(PreparedCues& cues, double first_time_s, double step_s,
               std::vector<Eigen::Vector3d>& phi, std::vector<Eigen::Vector3d>& position) {
  if (cues.empty()) return;
  CheckRecordedGestures(phi, first_time_s, step_s, cues);
  CueShaper shaper(&cues);
  for (size_t i = 0; i < phi.size(); ++i) {
    shaper.Shape(first_time_s + static_cast<double>(i) * step_s, phi[i], position[i]);
  }
}

}  // namespace headmotion::synthesis

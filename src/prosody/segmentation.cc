#include "headmotion/prosody/segmentation.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "headmotion/core/text.h"

namespace headmotion::prosody {
namespace {

Error Invalid(const std::string& field, const std::string& message) {
  return MakeError(ErrorCode::kInvalidArgument, "", "field " + field, message);
}

bool Positive(double x) { return std::isfinite(x) && x > 0.0; }

// Quantile by linear interpolation between order statistics; `values` is sorted, not empty.
double Quantile(const std::vector<double>& values, double q) {
  double position = q * static_cast<double>(values.size() - 1);
  auto lower = static_cast<size_t>(std::floor(position));
  size_t upper = std::min(lower + 1, values.size() - 1);
  double w = position - static_cast<double>(lower);
  return values[lower] * (1.0 - w) + values[upper] * w;
}

double Median(std::vector<double>& values) {
  size_t mid = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(mid), values.end());
  double upper = values[mid];
  if (values.size() % 2 == 1) return upper;
  double lower =
      *std::max_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(mid));
  return 0.5 * (lower + upper);
}

Status CheckTrack(const pitch::PitchTrack& track) {
  if (track.grid.count < 0 || static_cast<size_t>(track.grid.count) != track.frames.size()) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "pitch track has " + std::to_string(track.frames.size()) +
                         " frames but its grid says " + std::to_string(track.grid.count));
  }
  if (!Positive(track.grid.step_s)) {
    return MakeError(ErrorCode::kInvalidArgument, "pitch track has no positive time step");
  }
  for (size_t i = 0; i < track.frames.size(); ++i) {
    double f0 = track.frames[i].f0_hz;
    if (!std::isfinite(f0) || f0 < 0.0) {
      return MakeError(ErrorCode::kData, "", "frame " + std::to_string(i),
                       "F0 is negative or not a number");
    }
  }
  return Status::Ok();
}

// Half-open runs [begin, end) of frames with f0 > 0.
std::vector<std::pair<int64_t, int64_t>> VoicedRuns(const std::vector<double>& f0) {
  std::vector<std::pair<int64_t, int64_t>> runs;
  auto n = static_cast<int64_t>(f0.size());
  for (int64_t i = 0; i < n;) {
    if (f0[static_cast<size_t>(i)] <= 0.0) {
      ++i;
      continue;
    }
    int64_t j = i;
    while (j < n && f0[static_cast<size_t>(j)] > 0.0) ++j;
    runs.emplace_back(i, j);
    i = j;
  }
  return runs;
}

}  // namespace

int64_t FramesOf(double seconds, double step_s) {
  if (!(seconds > 0.0) || !(step_s > 0.0)) return 0;
  return static_cast<int64_t>(std::llround(seconds / step_s));
}

Status SegmentationParams::Validate() const {
  if (!(floor_hz >= 0.0) || !std::isfinite(floor_hz)) return Invalid("floor_hz", "must be >= 0");
  if (!(ceiling_hz >= 0.0) || !std::isfinite(ceiling_hz)) {
    return Invalid("ceiling_hz", "must be >= 0");
  }
  if (floor_hz > 0.0 && ceiling_hz > 0.0 && floor_hz >= ceiling_hz) {
    return Invalid("floor_hz", "must be below ceiling_hz");
  }
  if (!Positive(absolute_floor_hz) || !Positive(absolute_ceiling_hz) ||
      absolute_floor_hz >= absolute_ceiling_hz) {
    return Invalid("absolute_floor_hz", "absolute limits must satisfy 0 < floor < ceiling");
  }
  if (!(range_low_quantile >= 0.0 && range_low_quantile < range_high_quantile &&
        range_high_quantile <= 1.0)) {
    return Invalid("range_low_quantile", "quantiles must satisfy 0 <= low < high <= 1");
  }
  if (!(range_margin_octaves >= 0.0 && range_margin_octaves <= 4.0)) {
    return Invalid("range_margin_octaves", "must lie in [0, 4]");
  }
  if (!(range_median_octaves > 0.0 && range_median_octaves <= 4.0)) {
    return Invalid("range_median_octaves", "must lie in (0, 4]");
  }
  if (min_range_frames < 1) return Invalid("min_range_frames", "must be >= 1");
  if (!Positive(octave_outlier_octaves)) return Invalid("octave_outlier_octaves", "must be > 0");
  if (!(outlier_window_s >= 0.0 && outlier_window_s <= 1.0)) {
    return Invalid("outlier_window_s", "must lie in [0, 1] s");
  }
  if (!(max_gap_s >= 0.0 && max_gap_s <= 10.0))
    return Invalid("max_gap_s", "must lie in [0, 10] s");
  if (!(min_voiced_s >= 0.0 && min_voiced_s <= 10.0)) {
    return Invalid("min_voiced_s", "must lie in [0, 10] s");
  }
  if (!(min_pause_s > max_gap_s && min_pause_s <= 100.0)) {
    return Invalid("min_pause_s", "must be longer than max_gap_s (and at most 100 s)");
  }
  if (!(max_tail_s >= min_pause_s && max_tail_s <= 100.0)) {
    return Invalid("max_tail_s", "must be at least min_pause_s (and at most 100 s)");
  }
  return Status::Ok();
}

Result<CleanPitch> CleanPitch::FromFrames(const pitch::FrameGrid& grid, std::vector<double> f0_hz,
                                          std::vector<uint8_t> flags, const PitchRange& range) {
  if (!Positive(grid.step_s) || !std::isfinite(grid.first_time_s)) {
    return MakeError(ErrorCode::kInvalidArgument, "clean pitch: grid needs a positive time step");
  }
  if (grid.count < 0 || f0_hz.size() != static_cast<size_t>(grid.count) ||
      flags.size() != f0_hz.size()) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "clean pitch: F0 and flags must have one entry per grid frame");
  }
  if (!Positive(range.floor_hz) || !Positive(range.ceiling_hz) ||
      range.floor_hz > range.ceiling_hz) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "clean pitch: range must satisfy 0 < floor <= ceiling");
  }
  // Interpolation in log F0 between in-range values stays in range up to rounding.
  const double lo = range.floor_hz * (1.0 - 1e-9), hi = range.ceiling_hz * (1.0 + 1e-9);
  for (size_t i = 0; i < f0_hz.size(); ++i) {
    double f = f0_hz[i];
    uint8_t g = flags[i];
    auto where = "frame " + std::to_string(i);
    if (!std::isfinite(f) || f < 0.0 || (f > 0.0 && (f < lo || f > hi))) {
      return MakeError(ErrorCode::kInvalidArgument, "", where,
                       "clean pitch: F0 " + FormatDouble(f) + " Hz is outside the range");
    }
    bool voiced = f > 0.0;
    if ((g & kInterpolated) && !voiced) {
      return MakeError(ErrorCode::kInvalidArgument, "", where,
                       "clean pitch: an interpolated frame must be voiced");
    }
    if ((g & kDropped) && voiced) {
      return MakeError(ErrorCode::kInvalidArgument, "", where,
                       "clean pitch: a dropped frame must be unvoiced");
    }
    if (voiced && !(g & kInterpolated) &&
        (!(g & kRawVoiced) || (g & (kOutOfRange | kOctaveOutlier)))) {
      return MakeError(ErrorCode::kInvalidArgument, "", where,
                       "clean pitch: a measured voiced frame must be raw voiced and valid");
    }
  }
  CleanPitch pitch;
  pitch.grid_ = grid;
  pitch.f0_ = std::move(f0_hz);
  pitch.flags_ = std::move(flags);
  pitch.range_ = range;
  return pitch;
}

Result<Segmentation> Segmentation::FromParts(CleanPitch pitch, std::vector<Segment> segments,
                                             std::vector<Phrase> phrases) {
  const int64_t n = pitch.size();
  auto bad = [](const std::string& where, const std::string& message) {
    return MakeError(ErrorCode::kInvalidArgument, "", where, "segmentation: " + message);
  };
  int64_t previous_end = 0;
  for (size_t s = 0; s < segments.size(); ++s) {
    const Segment& g = segments[s];
    auto where = "segment " + std::to_string(s);
    if (!(g.begin >= previous_end && g.begin < g.voiced_end && g.voiced_end <= g.end &&
          g.end <= n)) {
      return bad(where, "frames out of order or outside the track");
    }
    if (g.begin > 0 && pitch.voiced(g.begin - 1)) return bad(where, "does not start at an onset");
    for (int64_t i = g.begin; i < g.voiced_end; ++i) {
      if (!pitch.voiced(i)) return bad(where, "unvoiced frame inside the pitch segment");
    }
    for (int64_t i = g.voiced_end; i < g.end; ++i) {
      if (pitch.voiced(i)) return bad(where, "voiced frame inside the tail");
    }
    if (g.voiced_end < n && pitch.voiced(g.voiced_end)) {
      return bad(where, "pitch segment stops inside a voiced run");
    }
    previous_end = g.end;
  }
  // Every voiced frame lies in a pitch segment.
  size_t s = 0;
  for (int64_t i = 0; i < n; ++i) {
    if (!pitch.voiced(i)) continue;
    while (s < segments.size() && segments[s].voiced_end <= i) ++s;
    if (s == segments.size() || segments[s].begin > i) {
      return bad("frame " + std::to_string(i), "voiced frame outside every segment");
    }
  }
  int64_t next_segment = 0;
  for (size_t p = 0; p < phrases.size(); ++p) {
    const Phrase& ph = phrases[p];
    auto where = "phrase " + std::to_string(p);
    if (ph.first_segment != next_segment || ph.segment_count < 1 ||
        ph.segment_count > static_cast<int64_t>(segments.size()) - ph.first_segment) {
      return bad(where, "segments not covered in order");
    }
    auto first = static_cast<size_t>(ph.first_segment);
    auto last = static_cast<size_t>(ph.first_segment + ph.segment_count - 1);
    if (ph.begin != segments[first].begin || ph.end != segments[last].end) {
      return bad(where, "frames differ from its segments");
    }
    for (size_t k = first; k < last; ++k) {
      if (segments[k].end != segments[k + 1].begin) {
        return bad(where, "segment " + std::to_string(k) + " does not reach the next onset");
      }
    }
    next_segment += ph.segment_count;
  }
  if (next_segment != static_cast<int64_t>(segments.size())) {
    return bad("phrases", "not every segment lies in a phrase");
  }
  Segmentation result(std::move(pitch));
  result.segments_ = std::move(segments);
  result.phrases_ = std::move(phrases);
  return result;
}

Result<PitchRange> EstimateRange(const pitch::PitchTrack& track, const SegmentationParams& params) {
  HM_RETURN_IF_ERROR(params.Validate());
  HM_RETURN_IF_ERROR(CheckTrack(track));
  PitchRange range{params.absolute_floor_hz, params.absolute_ceiling_hz};
  std::vector<double> log_f0;
  for (const pitch::PitchFrame& f : track.frames) {
    if (f.f0_hz >= params.absolute_floor_hz && f.f0_hz <= params.absolute_ceiling_hz) {
      log_f0.push_back(std::log2(f.f0_hz));
    }
  }
  if (static_cast<int64_t>(log_f0.size()) >= params.min_range_frames) {
    std::sort(log_f0.begin(), log_f0.end());
    double lo = Quantile(log_f0, params.range_low_quantile) - params.range_margin_octaves;
    double hi = Quantile(log_f0, params.range_high_quantile) + params.range_margin_octaves;
    double median = Quantile(log_f0, 0.5);
    lo = std::max(lo, median - params.range_median_octaves);
    hi = std::min(hi, median + params.range_median_octaves);
    range.floor_hz = std::max(range.floor_hz, std::exp2(lo));
    range.ceiling_hz = std::min(range.ceiling_hz, std::exp2(hi));
  }
  if (params.floor_hz > 0.0) range.floor_hz = params.floor_hz;
  if (params.ceiling_hz > 0.0) range.ceiling_hz = params.ceiling_hz;
  if (range.floor_hz >= range.ceiling_hz) {
    return MakeError(ErrorCode::kInvalidArgument, "",
                     "field " + std::string(params.floor_hz > 0.0 ? "floor_hz" : "ceiling_hz"),
                     "the pitch range " + FormatDouble(range.floor_hz, 4) + " - " +
                         FormatDouble(range.ceiling_hz, 4) + " Hz is empty");
  }
  return range;
}

Result<CleanPitch> CleanTrack(const pitch::PitchTrack& track, const SegmentationParams& params) {
  auto range = EstimateRange(track, params);
  if (!range) return range.error();
  const double step = track.grid.step_s;
  const size_t n = track.frames.size();
  std::vector<double> f0(n, 0.0);
  std::vector<uint8_t> flags(n, 0);

  // 1. Range.
  for (size_t i = 0; i < n; ++i) {
    double f = track.frames[i].f0_hz;
    if (f <= 0.0) continue;
    flags[i] |= kRawVoiced;
    if (f < range->floor_hz || f > range->ceiling_hz) {
      flags[i] |= kOutOfRange;
    } else {
      f0[i] = f;
    }
  }

  // 2. Octave outliers, judged against the in-range frames around each frame (decided on the
  // unmodified contour, then removed together, so the order of frames does not matter).
  const int64_t half = FramesOf(params.outlier_window_s, step);
  if (half > 0) {
    std::vector<size_t> outliers;
    std::vector<double> window;
    // log2 F0 of each in-range frame, taken once instead of once per window it falls in.
    std::vector<double> log_f0(n, 0.0);
    for (size_t i = 0; i < n; ++i) {
      if (f0[i] > 0.0) log_f0[i] = std::log2(f0[i]);
    }
    for (size_t i = 0; i < n; ++i) {
      if (f0[i] <= 0.0) continue;
      window.clear();
      size_t from = i >= static_cast<size_t>(half) ? i - static_cast<size_t>(half) : 0;
      size_t to = std::min(n, i + static_cast<size_t>(half) + 1);
      for (size_t j = from; j < to; ++j) {
        if (f0[j] > 0.0) window.push_back(log_f0[j]);
      }
      if (window.size() < 3) continue;  // Too little context to call anything an error.
      if (std::abs(log_f0[i] - Median(window)) > params.octave_outlier_octaves) {
        outliers.push_back(i);
      }
    }
    for (size_t i : outliers) {
      f0[i] = 0.0;
      flags[i] |= kOctaveOutlier;
    }
  }

  // 3. Short gaps between two valid frames, linear in log F0.
  const int64_t max_gap = FramesOf(params.max_gap_s, step);
  auto runs = VoicedRuns(f0);
  for (size_t r = 1; r < runs.size(); ++r) {
    int64_t a = runs[r - 1].second - 1, b = runs[r].first;  // Last before, first after.
    int64_t gap = b - a - 1;
    if (gap > max_gap) continue;
    double la = std::log2(f0[static_cast<size_t>(a)]), lb = std::log2(f0[static_cast<size_t>(b)]);
    for (int64_t i = a + 1; i < b; ++i) {
      double w = static_cast<double>(i - a) / static_cast<double>(b - a);
      double f = std::exp2(la + (lb - la) * w);
      f0[static_cast<size_t>(i)] = std::clamp(f, range->floor_hz, range->ceiling_hz);
      flags[static_cast<size_t>(i)] |= kInterpolated;
    }
  }

  // 4. Blips.
  const int64_t min_voiced = FramesOf(params.min_voiced_s, step);
  for (const auto& [begin, end] : VoicedRuns(f0)) {
    if (end - begin >= min_voiced) continue;
    for (int64_t i = begin; i < end; ++i) {
      f0[static_cast<size_t>(i)] = 0.0;
      flags[static_cast<size_t>(i)] =
          static_cast<uint8_t>((flags[static_cast<size_t>(i)] & ~kInterpolated) | kDropped);
    }
  }
  return CleanPitch::FromFrames(track.grid, std::move(f0), std::move(flags), *range);
}

Result<Segmentation> SegmentCleanPitch(CleanPitch pitch, const SegmentationParams& params) {
  HM_RETURN_IF_ERROR(params.Validate());
  const double step = pitch.grid().step_s;
  const int64_t min_pause = std::max<int64_t>(1, FramesOf(params.min_pause_s, step));
  const int64_t max_tail = std::max(min_pause, FramesOf(params.max_tail_s, step));
  auto runs = VoicedRuns(pitch.f0());
  std::vector<Segment> segments;
  std::vector<Phrase> phrases;
  for (size_t r = 0; r < runs.size(); ++r) {
    Segment g;
    g.begin = runs[r].first;
    g.voiced_end = runs[r].second;
    int64_t next = r + 1 < runs.size() ? runs[r + 1].first : pitch.size();
    g.end = std::min(next, g.voiced_end + max_tail);
    bool starts_phrase = r == 0 || runs[r].first - runs[r - 1].second >= min_pause;
    if (starts_phrase) {
      phrases.push_back({static_cast<int64_t>(segments.size()), 0, g.begin, g.end});
    }
    ++phrases.back().segment_count;
    phrases.back().end = g.end;
    segments.push_back(g);
  }
  return Segmentation::FromParts(std::move(pitch), std::move(segments), std::move(phrases));
}

Result<Segmentation> SegmentPitch(const pitch::PitchTrack& track,
                                  const SegmentationParams& params) {
  auto clean = CleanTrack(track, params);
  if (!clean) return clean.error();
  return SegmentCleanPitch(std::move(*clean), params);
}

}  // namespace headmotion::prosody

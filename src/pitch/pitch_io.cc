#include "headmotion/pitch/pitch_io.h"

#include <algorithm>
#include <condition_variable>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <tuple>
#include <vector>

#include "headmotion/core/atomic_file.h"
#include "headmotion/core/parallel.h"
#include "headmotion/core/text.h"

namespace headmotion::pitch {

Result<PitchFormat> ParsePitchFormat(const std::string& name) {
  if (name == "csv") return PitchFormat::kCsv;
  if (name == "json") return PitchFormat::kJson;
  if (name == "pitchtier") return PitchFormat::kPitchTier;
  return MakeError(ErrorCode::kInvalidArgument,
                   "unknown pitch format '" + name + "' (expected csv, json or pitchtier)");
}

namespace {

// The CSV lines of frames [from, to) appended to `text`, each line written in place (the
// numbers' text of FormatDouble, without a string for each).
void AppendCsvLines(const std::vector<PitchFrame>& frames, size_t from, size_t to,
                    std::string& text) {
  char line[4 * (kMaxGeneralChars + 1)];
  for (size_t k = from; k < to; ++k) {
    const PitchFrame& f = frames[k];
    char* out = line;
    for (const auto& [value, digits, end] :
         {std::tuple{f.time_s, 10, ','}, std::tuple{f.f0_hz, 8, ','},
          std::tuple{f.strength, 6, ','}, std::tuple{f.intensity_db, 6, '\n'}}) {
      out = FormatGeneral(value, digits, out);
      *out++ = end;
    }
    text.append(line, out);
  }
}

}  // namespace

void WriteCsv(const PitchTrack& track, std::ostream& out) {
  out << "time_s,f0_hz,strength,intensity_db\n";
  // Blocks of lines are formatted on the threads (ParallelFor with jobs 0) into a ring of
  // buffers and written in order on this thread as they complete, while later ones are
  // formatted. A block waits for its buffer to be written before it reuses it, so memory
  // holds a few blocks whatever the length, and the pages are touched once, not per block.
  constexpr size_t kBlock = 1024;
  constexpr size_t kTypicalLine = 40;  // Characters (33 on average for speech).
  const size_t count = track.frames.size();
  const size_t blocks = (count + kBlock - 1) / kBlock;
  const size_t ring = 4 * static_cast<size_t>(ResolveJobs(0));
  std::vector<std::string> text(std::min(ring, blocks));
  std::vector<char> formatted(blocks, 0);
  std::mutex mutex;
  std::condition_variable written_cv;
  size_t written = 0;  // Blocks [0, written) are written; their buffers are free.
  ParallelFor(
      blocks, 0,
      [&](size_t b) {
        {
          std::unique_lock<std::mutex> lock(mutex);
          written_cv.wait(lock, [&] { return written + text.size() > b; });
        }
        std::string& buffer = text[b % text.size()];
        buffer.clear();
        buffer.reserve(kBlock * kTypicalLine);  // Grown once, not by doubling and copying.
        const size_t from = b * kBlock;
        AppendCsvLines(track.frames, from, std::min(count, from + kBlock), buffer);
      },
      [&](size_t b) {
        formatted[b] = 1;
        size_t next = written;
        while (next < blocks && formatted[next]) out << text[next++ % text.size()];
        if (next == written) return;
        {
          std::lock_guard<std::mutex> lock(mutex);
          written = next;
        }
        written_cv.notify_all();
      });
}

void WriteJson(const PitchTrack& track, const std::string& source, std::ostream& out) {
  nlohmann::json j;
  j["format"] = "headmotion-pitch";
  j["version"] = 1;
  j["source"] = source;
  j["sample_rate_hz"] = track.sample_rate;
  j["duration_s"] = track.duration_s;
  j["time_step_s"] = track.grid.step_s;
  j["first_time_s"] = track.grid.first_time_s;
  const PitchParams& p = track.params;
  j["params"] = {{"floor_hz", p.floor_hz},
                 {"ceiling_hz", p.ceiling_hz},
                 {"max_candidates", p.max_candidates},
                 {"silence_threshold", p.silence_threshold},
                 {"voicing_threshold", p.voicing_threshold},
                 {"octave_cost", p.octave_cost},
                 {"octave_jump_cost", p.octave_jump_cost},
                 {"voiced_unvoiced_cost", p.voiced_unvoiced_cost},
                 {"periods_per_window", p.periods_per_window},
                 {"speaker_range", p.speaker_range}};
  j["search_floor_hz"] = track.search_floor_hz;
  j["search_ceiling_hz"] = track.search_ceiling_hz;
  std::vector<double> t, f0, s, db;
  for (const PitchFrame& f : track.frames) {
    t.push_back(f.time_s);
    f0.push_back(f.f0_hz);
    s.push_back(f.strength);
    db.push_back(f.intensity_db);
  }
  j["frames"] = {{"time_s", t}, {"f0_hz", f0}, {"strength", s}, {"intensity_db", db}};
  out << j.dump() << "\n";
}

void WritePitchTier(const PitchTrack& track, std::ostream& out) {
  int64_t voiced = track.voiced_count();
  out << "File type = \"ooTextFile\"\nObject class = \"PitchTier\"\n\n";
  out << "xmin = 0 \nxmax = " << FormatDouble(track.duration_s, 12) << " \n";
  out << "points: size = " << voiced << " \n";
  int64_t index = 0;
  for (const PitchFrame& f : track.frames) {
    if (f.f0_hz <= 0.0) continue;
    ++index;
    out << "points [" << index << "]:\n";
    out << "    number = " << FormatDouble(f.time_s, 12) << " \n";
    out << "    value = " << FormatDouble(f.f0_hz, 10) << " \n";
  }
}

Status WritePitchFile(const PitchTrack& track, const std::string& path, PitchFormat format,
                      const std::string& source) {
  AtomicFile file;
  HM_RETURN_IF_ERROR(file.Open(path));
  switch (format) {
    case PitchFormat::kCsv:
      WriteCsv(track, file.stream());
      break;
    case PitchFormat::kJson:
      WriteJson(track, source, file.stream());
      break;
    case PitchFormat::kPitchTier:
      WritePitchTier(track, file.stream());
      break;
  }
  return file.Commit();
}

}  // namespace headmotion::pitch

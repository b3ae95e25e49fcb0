// Database load time: opening (mapping or reading, validating every checksum and structural
// rule) the built-in default database, touching every segment after opening, and fitting
// the synthesis' coupling model on it (once per run of `synth`).
//   build/release/bench/database_bench [--benchmark_filter=...]
// The database is the one the build made (HEADMOTION_DEFAULT_DB_FILE) or $HEADMOTION_DB.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <optional>
#include <string>

#include "headmotion/database/database.h"
#include "headmotion/synthesis/coupling.h"

namespace {

using namespace headmotion;

std::string DatabasePath() {
  if (const char* env = std::getenv("HEADMOTION_DB"); env != nullptr && *env != '\0') return env;
  return HEADMOTION_DEFAULT_DB_FILE;
}

void Open(benchmark::State& state, bool map) {
  const std::string path = DatabasePath();
  size_t bytes = 0;
  for (auto _ : state) {
    Result<database::Database> db = database::Database::Open(path, {.memory_map = map});
    if (!db) {
      state.SkipWithError(db.error().ToString().c_str());
      return;
    }
    bytes = db->archive().file_size();
    benchmark::DoNotOptimize(db->segment_count());
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * bytes));
  state.counters["MiB"] = static_cast<double>(bytes) / (1024.0 * 1024.0);
}

void BM_OpenMapped(benchmark::State& state) { Open(state, true); }
void BM_OpenRead(benchmark::State& state) { Open(state, false); }
BENCHMARK(BM_OpenMapped)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_OpenRead)->Unit(benchmark::kMillisecond);

// The database opened once, or the benchmark skipped with the reason.
std::optional<database::Database> OpenOrSkip(benchmark::State& state) {
  Result<database::Database> db = database::Database::Open(DatabasePath());
  if (!db) {
    state.SkipWithError(db.error().ToString().c_str());
    return std::nullopt;
  }
  return std::move(*db);
}

void BM_ScanSegments(benchmark::State& state) {
  std::optional<database::Database> db = OpenOrSkip(state);
  if (!db) return;
  for (auto _ : state) {
    double sum = 0.0;
    for (size_t s = 0; s < db->segment_count(); ++s) {
      for (float v : db->contour(s)) sum += v;
      sum += db->start_boundary(s).angular_velocity.x();
    }
    benchmark::DoNotOptimize(sum);
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * db->segment_count()));
}
BENCHMARK(BM_ScanSegments)->Unit(benchmark::kMicrosecond);

void BM_FitCouplingModel(benchmark::State& state) {
  std::optional<database::Database> db = OpenOrSkip(state);
  if (!db) return;
  for (auto _ : state) {
    const synthesis::CouplingModel model = synthesis::CouplingModel::Fit(*db);
    benchmark::DoNotOptimize(model.fitted());
  }
  state.counters["frames"] = static_cast<double>(db->frame_count());
}
BENCHMARK(BM_FitCouplingModel)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();

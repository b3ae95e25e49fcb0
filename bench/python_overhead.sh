#!/usr/bin/env bash
# What the Python module costs over the CLI for the same job: `headmotion synth` on an
# 8-minute recording against `python3 -c "headmotion.synthesize(...).write(...)"` (a new
# process each, both opening the default database), pinned to one core, and the same
# synthesis in a running interpreter with the database already open. Prints the ratios.
#
#   bench/python_overhead.sh [RUNS]
#
# Needs the release build with the module (make build); PYTHONPATH points at its package.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
runs="${1:-5}"
bin="$root/build/release/apps/headmotion/headmotion"
python="${PYTHON:-/usr/bin/python3}"
shared="${HEADMOTION_SHARED_DIR:-$root/../shared}"
export PYTHONPATH="$root/build/release/bindings/python"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
for tool in sox hyperfine taskset; do
  command -v "$tool" >/dev/null || { echo "python_overhead: $tool is missing (make deps)"; exit 1; }
done
"$root/bench/speech_recording.sh" 480 "$work/long.wav" "$shared"
echo "recording: $(soxi -D "$work/long.wav") s"
hyperfine --warmup 1 --runs "$runs" --export-csv "$work/times.csv" \
  -n "cli synth" "taskset -c 0 $bin synth $work/long.wav -o $work/cli.bvh" \
  -n "python synth" "taskset -c 0 $python -c \"import headmotion; headmotion.synthesize('$work/long.wav').write('$work/py.bvh')\"" \
  -n "python import + default db" "taskset -c 0 $python -c 'import headmotion; headmotion.Database.default()'"
cmp "$work/cli.bvh" "$work/py.bvh" && echo "the two BVH files are identical"
awk -F, 'NR > 1 { gsub(/"/, "", $1); t[NR - 1] = $2; n[NR - 1] = $1 }
  END { printf "python / cli: %.3f (%+.0f ms per run; import and database: %.0f ms)\n",
        t[2] / t[1], 1000 * (t[2] - t[1]), 1000 * t[3] }' "$work/times.csv"
taskset -c 0 "$python" - "$work/long.wav" "$runs" <<'PY'
import sys, time
import headmotion
path, runs = sys.argv[1], int(sys.argv[2])
db = headmotion.Database.default()
headmotion.synthesize(path, db=db)
start = time.perf_counter()
for _ in range(runs):
    headmotion.synthesize(path, db=db)
per_call = (time.perf_counter() - start) / runs
print(f"in a running interpreter, database open: {per_call * 1000:.0f} ms per synthesis")
PY

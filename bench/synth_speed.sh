#!/usr/bin/env bash
# End-to-end speed of `headmotion synth` (decode, pitch, segment, match, Viterbi, join, write)
# on an 8-minute recording with the default database, pinned to one core, for every output
# format; prints the real-time factor (required >= 200x, aim 1000x).
#
#   bench/synth_speed.sh [HEADMOTION_BINARY] [RUNS]
#
# The recording: bench/speech_recording.sh, 480 s.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
bin="${1:-$root/build/release/apps/headmotion/headmotion}"
runs="${2:-5}"
shared="${HEADMOTION_SHARED_DIR:-$root/../shared}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
for tool in sox hyperfine taskset; do
  command -v "$tool" >/dev/null || { echo "synth_speed: $tool is missing (make deps)"; exit 1; }
done
"$root/bench/speech_recording.sh" 480 "$work/long.wav" "$shared"
duration="$(soxi -D "$work/long.wav")"
echo "recording: $duration s, $(soxi -r "$work/long.wav") Hz"
commands=()
for ext in bvh csv json glb; do
  commands+=(-n "synth .$ext" "taskset -c 0 $bin synth $work/long.wav -o $work/out.$ext")
done
commands+=(-n "pitch only" "taskset -c 0 $bin pitch $work/long.wav -o $work/pitch.csv")
hyperfine --warmup 1 --runs "$runs" --export-csv "$work/times.csv" "${commands[@]}"
awk -F, -v d="$duration" 'NR > 1 {
  gsub(/"/, "", $1);
  printf "%-12s %.3f s  %5.0fx real time\n", $1, $2, d / $2;
}' "$work/times.csv"

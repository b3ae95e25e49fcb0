#!/usr/bin/env bash
# headmotion against Praat with every core each wants: `headmotion pitch` and Praat's "To Pitch
# (ac)" (75-600 Hz, 15 candidates, 1/120 s) on the 494.6 s recording of bench/pitch_speed.sh,
# and `headmotion synth` on the 480 s recording of bench/synth_speed.sh, each also with
# --jobs 1. Prints, per command, the median over RUNS rounds of the wall time, the CPU time
# (user + system) and the peak resident memory, the machine's load average beside them, and
# the ratios the targets name.
#
#   bench/cores_speed.sh [HEADMOTION_BINARY] [RUNS]
#
# The commands of one round run one after the other, in turn with Praat, so that a change of
# load during the benchmark reaches all of them alike. Nothing is pinned. Wall times on a
# machine shared with other jobs vary by tens of percent: compare the ratios of one run.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
bin="${1:-$root/build/release/apps/headmotion/headmotion}"
runs="${2:-7}"
shared="${HEADMOTION_SHARED_DIR:-$root/../shared}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
librivox=/usr/share/pocketsphinx/test/data/librivox
for tool in sox soxi praat; do
  command -v "$tool" >/dev/null || { echo "cores_speed: $tool is missing (make deps)"; exit 1; }
done
[ -x /usr/bin/time ] || { echo "cores_speed: /usr/bin/time is missing (Debian package time)"; exit 1; }
files=()
for _ in $(seq 20); do files+=("$librivox"/*.wav); done
sox "${files[@]}" "$work/pitch.wav"
"$root/bench/speech_recording.sh" 480 "$work/synth.wav" "$shared" 2>/dev/null
pitch_s="$(soxi -D "$work/pitch.wav")"
synth_s="$(soxi -D "$work/synth.wav")"
echo "cores: $(nproc); pitch recording: $pitch_s s; synth recording: $synth_s s; runs: $runs"

names=(pitch pitch-j1 single-pass single-pass-j1 praat synth synth-j1)
commands=(
  "$bin pitch $work/pitch.wav -o $work/ours.csv"
  "$bin pitch $work/pitch.wav -o $work/ours.csv --jobs 1"
  "$bin pitch $work/pitch.wav -o $work/ours.csv --single-pass"
  "$bin pitch $work/pitch.wav -o $work/ours.csv --single-pass --jobs 1"
  "praat --run $root/bench/praat/pitch_only.praat $work/pitch.wav $work/praat.Pitch"
  "$bin synth $work/synth.wav -o $work/out.bvh"
  "$bin synth $work/synth.wav -o $work/out.bvh --jobs 1"
)
# One warm-up round (file cache, the database mapped once), then the measured rounds: one
# line "name wall user system peak_kb load" per command and round.
for i in "${!commands[@]}"; do ${commands[$i]} >/dev/null 2>&1; done
: >"$work/times"
for round in $(seq "$runs"); do
  for i in "${!commands[@]}"; do
    load="$(cut -d' ' -f1 /proc/loadavg)"
    # The wall time to the microsecond from bash's clock around /usr/bin/time (whose own %e
    # has 10 ms steps; its start-up, under 1 ms, is in every command's time alike); CPU time
    # and peak memory from /usr/bin/time.
    start="$EPOCHREALTIME"
    /usr/bin/time -o "$work/one" -f "%U %S %M" ${commands[$i]} >/dev/null 2>&1
    end="$EPOCHREALTIME"
    wall="$(awk -v a="$start" -v b="$end" 'BEGIN { printf "%.4f", b - a }')"
    echo "${names[$i]} $wall $(cat "$work/one") $load" >>"$work/times"
  done
done
awk -v pitch_s="$pitch_s" -v synth_s="$synth_s" '
  function median(list, n,   a, i, j, t) {
    n = split(list, a, " ");
    for (i = 2; i <= n; ++i) for (j = i; j > 1 && a[j - 1] + 0 > a[j] + 0; --j) {
      t = a[j]; a[j] = a[j - 1]; a[j - 1] = t;
    }
    return n % 2 ? a[(n + 1) / 2] : (a[n / 2] + a[n / 2 + 1]) / 2;
  }
  { wall[$1] = wall[$1] " " $2; cpu[$1] = cpu[$1] " " ($3 + $4); mem[$1] = mem[$1] " " $5;
    load[$1] = load[$1] " " $6; if (!($1 in seen)) { seen[$1] = 1; order[++n] = $1 } }
  END {
    printf "%-16s %9s %9s %10s %6s\n", "command", "wall s", "cpu s", "peak MB", "load";
    for (k = 1; k <= n; ++k) {
      c = order[k];
      w[c] = median(wall[c]); u[c] = median(cpu[c]); m[c] = median(mem[c]);
      printf "%-16s %9.4f %9.3f %10.1f %6.2f\n", c, w[c], u[c], m[c] / 1024, median(load[c]);
    }
    printf "pitch: %.2fx faster than Praat by wall time, %.2fx by CPU time (targets 8x, 5x); %.0fx real time\n",
           w["praat"] / w["pitch"], u["praat"] / u["pitch"], pitch_s / w["pitch"];
    printf "pitch --single-pass (Praat'"'"'s method): %.2fx by wall time, %.2fx by CPU time\n",
           w["praat"] / w["single-pass"], u["praat"] / u["single-pass"];
    printf "pitch on all cores against --jobs 1: %.2fx by wall time (single pass %.2fx)\n",
           w["pitch-j1"] / w["pitch"], w["single-pass-j1"] / w["single-pass"];
    printf "synth: %.0fx real time by wall time (target 2000x); --jobs 1 %.0fx\n",
           synth_s / w["synth"], synth_s / w["synth-j1"];
  }' "$work/times"

#!/usr/bin/env bash
# Memory and time of `headmotion synth` on hours-long audio: the samples are streamed and the
# pitch is tracked in pieces (pitch::TrackPitchFile), so memory grows only with the per-frame
# results. Prints the peak resident memory and the real-time factor per length.
#
#   bench/long_audio.sh [HEADMOTION_BINARY] [HOURS...]     (default hours: 1 3)
#
# The recording: the LibriVox clips of Debian's pocketsphinx-testdata and the corpus
# recordings (16 kHz mono, 16-bit) repeated to the length.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
bin="${1:-$root/build/release/apps/headmotion/headmotion}"
shift || true
hours=("$@")
[ ${#hours[@]} -gt 0 ] || hours=(1 3)
shared="${HEADMOTION_SHARED_DIR:-$root/../shared}"
for tool in sox soxi /usr/bin/time; do
  command -v "$tool" >/dev/null || { echo "long_audio: $tool is missing (make deps)"; exit 1; }
done
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
parts=()
for f in /usr/share/pocketsphinx/test/data/librivox/*.wav "$shared"/corpus/*/*.wav; do
  [ -f "$f" ] || continue
  sox "$f" -r 16000 -c 1 -b 16 "$work/part${#parts[@]}.wav"
  parts+=("$work/part${#parts[@]}.wav")
done
sox "${parts[@]}" "$work/round.wav"
round="$(soxi -D "$work/round.wav")"
printf '%-8s %10s %10s %12s\n' hours "peak MB" "time s" "x real time"
for h in "${hours[@]}"; do
  seconds=$(awk -v h="$h" 'BEGIN { print h * 3600 }')
  copies=$(awk -v s="$seconds" -v r="$round" 'BEGIN { print int(s / r) + 1 }')
  list=()
  for _ in $(seq "$copies"); do list+=("$work/round.wav"); done
  sox "${list[@]}" "$work/long.wav" trim 0 "$seconds"
  /usr/bin/time -f '%M %e' -o "$work/usage" "$bin" synth "$work/long.wav" -o "$work/out.csv" -q
  read -r kb wall < "$work/usage"
  awk -v h="$h" -v kb="$kb" -v w="$wall" -v s="$seconds" \
    'BEGIN { printf "%-8s %10.0f %10.2f %12.0f\n", h, kb / 1024, w, s / w }'
  rm -f "$work/long.wav" "$work/out.csv"
done

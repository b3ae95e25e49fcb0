#!/usr/bin/env bash
# Memory and time of `headmotion synth` on hours-long audio: the samples are streamed and the
# pitch is tracked in pieces (pitch::TrackPitchFile), so memory grows only with the per-frame
# results. Prints the peak resident memory and the real-time factor per length.
#
#   bench/long_audio.sh [HEADMOTION_BINARY] [HOURS...]     (default hours: 1 3)
#
# The recording: bench/speech_recording.sh at each length.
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
printf '%-8s %10s %10s %12s\n' hours "peak MB" "time s" "x real time"
for h in "${hours[@]}"; do
  seconds=$(awk -v h="$h" 'BEGIN { print h * 3600 }')
  "$root/bench/speech_recording.sh" "$seconds" "$work/long.wav" "$shared"
  /usr/bin/time -f '%M %e' -o "$work/usage" "$bin" synth "$work/long.wav" -o "$work/out.csv" -q
  read -r kb wall < "$work/usage"
  awk -v h="$h" -v kb="$kb" -v w="$wall" -v s="$seconds" \
    'BEGIN { printf "%-8s %10.0f %10.2f %12.0f\n", h, kb / 1024, w, s / w }'
  rm -f "$work/long.wav" "$work/out.csv"
done

#!/usr/bin/env bash
# Memory and time of `headmotion synth` on hours-long audio: the samples are streamed, the
# pitch is tracked in pieces (pitch::PitchFileStream) and the motion synthesised and written in
# parts (synthesis::SynthesizeFileInParts, motion::HeadTrackWriter), so peak memory should not
# grow with the duration. Prints the peak resident memory and the real-time factor per length
# and output format.
#
#   bench/long_audio.sh [HEADMOTION_BINARY] [HOURS...]     (default hours: 1 3)
#   FORMATS="csv bvh glb" bench/long_audio.sh ...          (default: csv)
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
read -r -a formats <<< "${FORMATS:-csv}"
printf '%-8s %-6s %10s %10s %12s\n' hours format "peak MB" "time s" "x real time"
for h in "${hours[@]}"; do
  seconds=$(awk -v h="$h" 'BEGIN { print h * 3600 }')
  "$root/bench/speech_recording.sh" "$seconds" "$work/long.wav" "$shared"
  for f in "${formats[@]}"; do
    /usr/bin/time -f '%M %e' -o "$work/usage" "$bin" synth "$work/long.wav" -o "$work/out.$f" -q
    read -r kb wall < "$work/usage"
    awk -v h="$h" -v f="$f" -v kb="$kb" -v w="$wall" -v s="$seconds" \
      'BEGIN { printf "%-8s %-6s %10.0f %10.2f %12.0f\n", h, f, kb / 1024, w, s / w }'
    rm -f "$work/out.$f"
  done
  rm -f "$work/long.wav"
done

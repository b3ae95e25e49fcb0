#!/usr/bin/env bash
# Writes a speech recording of a given length for the benchmarks: the LibriVox clips of
# Debian's pocketsphinx-testdata and the shared corpus recordings, converted with sox to 16 kHz
# mono 16-bit and repeated in turn until the length is reached.
#
#   bench/speech_recording.sh SECONDS OUT.wav [SHARED_DIR]
set -euo pipefail
seconds="$1"
out="$2"
shared="${3:-${HEADMOTION_SHARED_DIR:-$(cd "$(dirname "$0")/../.." && pwd)/shared}}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
parts=()
for f in /usr/share/pocketsphinx/test/data/librivox/*.wav "$shared"/corpus/*/*.wav; do
  [ -f "$f" ] || continue
  sox "$f" -r 16000 -c 1 -b 16 "$work/part${#parts[@]}.wav"
  parts+=("$work/part${#parts[@]}.wav")
done
[ ${#parts[@]} -gt 0 ] || { echo "speech_recording: no recordings found" >&2; exit 1; }
sox "${parts[@]}" "$work/round.wav"
round="$(soxi -D "$work/round.wav")"
copies=$(awk -v s="$seconds" -v r="$round" 'BEGIN { print int(s / r) + 1 }')
list=()
for _ in $(seq "$copies"); do list+=("$work/round.wav"); done
sox "${list[@]}" "$out" trim 0 "$seconds"

#!/usr/bin/env bash
# Renders the evaluation's systems side by side for one held-out take, with its speech: the
# recorded motion, a still head, noise, motion of another take, the procedural rule and
# headmotion (the comparison of the paper's accompanying video).
#
#   scripts/render-comparison.sh TAKE_ID OUT.mp4 [BUILD_DIR] [SHARED_DIR]
set -euo pipefail
[ $# -ge 2 ] || { echo "usage: $0 TAKE_ID OUT.mp4 [BUILD_DIR] [SHARED_DIR]" >&2; exit 2; }
root="$(cd "$(dirname "$0")/.." && pwd)"
take="$1"; out="$2"
build="${3:-$root/build/release}"
shared="${4:-${HEADMOTION_SHARED_DIR:-$root/../shared}}"
bin="$build/apps/headmotion/headmotion"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
"$bin" eval "$shared/corpus/manifest.json" --holdout "$take" --seeds 1 -q \
  --write-motion "$work/motion" -o "$work/report"
audio="$(grep -m1 '"audio"' "$work/report/report.json" | sed 's/.*"audio": *"\(.*\)",*/\1/')"
systems=(real still noise mismatched procedural headmotion)
files=()
for s in "${systems[@]}"; do files+=("$work/motion/$take/$s.csv"); done
"$bin" render "${files[@]}" --audio "$audio" --labels "$(IFS=,; echo "${systems[*]}")" -o "$out"

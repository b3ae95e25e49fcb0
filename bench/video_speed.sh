#!/usr/bin/env bash
# Speed of `headmotion import VIDEO` (ffmpeg decode -> Face Mesh in headless Chromium -> fit)
# at 256 x 256 and 640 x 480, 30 fps, against real time. The test clips are made from a
# StyleTalk clip (a real face), scaled and padded. Each size is run on a 1-frame clip too, so
# that Chromium's start-up is separated from the per-frame cost:
#
#   steady x real time = (frames / 30) / (wall - start-up wall)
#   steady CPU per frame = (CPU - start-up CPU) / (frames - 1); frames / CPU s is its inverse:
#   above 30 (60), the work of a frame fits in real time (twice) on one free core.
#
# CPU time is that of the import and all its descendants (ffmpeg, node, every Chromium
# process), summed from /proc every 0.2 s while it runs (bench/proc_cpu.py): on a shared machine
# it says more than the wall time does.
#
#   bench/video_speed.sh [BUILD_DIR] [SHARED_DIR] [SECONDS]   (default 10 s of video)
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${1:-$root/build/release}"
shared="${2:-${HEADMOTION_SHARED_DIR:-$root/../shared}}"
seconds="${3:-10}"
bin="$build/apps/headmotion/headmotion"
source_clip="$shared/corpus/styletalk/video/Obama_clip2.mp4"
[ -x "$bin" ] || { echo "video_speed.sh: no binary at $bin (build first)" >&2; exit 1; }
[ -f "$source_clip" ] || { echo "video_speed.sh: no $source_clip" >&2; exit 1; }
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

frames=$((seconds * 30))
run() {  # run NAME VIDEO -> "wall cpu"
  /usr/bin/python3 "$root/bench/proc_cpu.py" "$bin" import "$2" -o "$work/$1.csv" \
    2>"$work/$1.log" || { cat "$work/$1.log" >&2; exit 1; }
}
printf '| size | frames | wall s | start-up wall s | x real time | steady x real time | CPU s | start-up CPU s | steady CPU ms / frame | frames / CPU s |\n'
printf '|---|---|---|---|---|---|---|---|---|---|\n'
for size in 256x256 640x480; do
  w="${size%x*}"; h="${size#*x}"
  filter="scale=-2:$h,pad=$w:$h:(ow-iw)/2:(oh-ih)/2"
  [ "$w" -lt "$h" ] && filter="scale=$w:-2,pad=$w:$h:(ow-iw)/2:(oh-ih)/2"
  [ "$w" -eq "$h" ] && filter="scale=$w:$h"
  ffmpeg -nostdin -v error -y -stream_loop -1 -i "$source_clip" -t "$seconds" -r 30 \
    -vf "$filter" -c:v libx264 -preset veryfast -crf 18 -pix_fmt yuv420p "$work/$size.mp4"
  ffmpeg -nostdin -v error -y -i "$work/$size.mp4" -frames:v 1 -c:v libx264 "$work/$size-1.mp4"
  read -r start_wall start_cpu < <(run "$size-1" "$work/$size-1.mp4")
  read -r wall cpu < <(run "$size" "$work/$size.mp4")
  awk -v s="$size" -v n="$frames" -v w="$wall" -v s0="$start_wall" -v c="$cpu" -v c0="$start_cpu" \
    -v t="$seconds" 'BEGIN { per = (c - c0) / (n - 1);
      printf "| %s | %d | %.1f | %.1f | %.2f | %.2f | %.1f | %.1f | %.1f | %.1f |\n", s, n, w, s0,
             t / w, t / (w - s0), c, c0, 1000 * per, 1 / per }'
done
echo
echo "load average at the end: $(cut -d' ' -f1-3 /proc/loadavg) on $(nproc) cores"

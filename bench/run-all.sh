#!/usr/bin/env bash
# Runs every benchmark and peer comparison (needs a release build: make build).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
b="$root/build/release/bench"
echo "== pitch accuracy on FDA-UE (with Praat as peer)"; "$b/pitch_accuracy" --praat
echo "== agreement with Praat on LibriVox"; "$b/pitch_agreement"
echo "== agreement with Praat on LibriVox, single pass"; "$b/pitch_agreement" --single-pass
echo "== streamed tracker against the whole file, by lag"; "$b/pitch_stream_agreement"
echo "== streamed tracker, CPU per second of audio, one core"; taskset -c 0 "$b/pitch_stream_bench"
echo "== streaming synthesiser: latency and CPU at real-time pace, memory over three hours"
"$b/live_latency"
"$b/live_latency" --fast --lookahead 0.1 --hours 3
echo "== frame autocorrelation by route and kernel"; "$b/autocorrelation_bench"
echo "== speed against Praat"; "$root/bench/pitch_speed.sh"
echo "== speed against Praat and synth speed, every core"; "$root/bench/cores_speed.sh"
echo "== ball-head renderer, one core"; taskset -c 0 "$b/render_bench"
echo "== synth end to end, 8-minute recording, one core"; "$root/bench/synth_speed.sh"
echo "== synth memory on hours-long audio"; "$root/bench/long_audio.sh"
echo "== synthesis against 1x - 1000x the corpus"; "$b/synthesis_scale"
echo "== default database load time"; "$b/database_bench"
echo "== the Python module against the CLI, one core"; "$root/bench/python_overhead.sh"
echo "== video import (Face Mesh in headless Chromium) against real time"; "$root/bench/video_speed.sh"

#!/usr/bin/env bash
# Runs every libFuzzer target in DIR for SECONDS each (at least 15 in `make test`), JOBS of
# them at a time (default: the number of cores), seeded from tests/fuzz/corpus/<name> when
# present. Every target runs its full time on its own core; the run fails when any of them
# reports a crash, a leak or a sanitizer error, and prints the end of that target's log.
set -euo pipefail
dir="$1"; seconds="${2:-15}"; jobs="${3:-$(nproc)}"
root="$(cd "$(dirname "$0")/.." && pwd)"
logs="$(mktemp -d)"
trap 'rm -rf "$logs"' EXIT

# One target: its own copy of the seeds, its log in $logs/<name>.log, "ok" or "failed" in
# $logs/<name>.status.
run_one() {
  local fuzzer="$1" name work
  name="$(basename "$fuzzer")"
  work="$(mktemp -d)"
  if [ -d "$root/tests/fuzz/corpus/$name" ]; then cp -r "$root/tests/fuzz/corpus/$name/." "$work/"; fi
  if "$fuzzer" -max_total_time="$seconds" -rss_limit_mb=2048 -timeout=10 "$work" \
       >"$logs/$name.log" 2>&1; then
    echo ok >"$logs/$name.status"
  else
    echo failed >"$logs/$name.status"
  fi
  rm -rf "$work"
}

fuzzers=()
for fuzzer in "$dir"/fuzz_*; do
  [ -x "$fuzzer" ] && fuzzers+=("$fuzzer")
done
running=0
for fuzzer in "${fuzzers[@]}"; do
  echo "fuzz: $(basename "$fuzzer") for ${seconds}s"
  run_one "$fuzzer" &
  running=$((running + 1))
  if [ "$running" -ge "$jobs" ]; then
    wait -n || true
    running=$((running - 1))
  fi
done
wait || true

status=0
for fuzzer in "${fuzzers[@]}"; do
  name="$(basename "$fuzzer")"
  if [ "$(cat "$logs/$name.status" 2>/dev/null)" = ok ]; then
    echo "fuzz: $name $(grep -E "^#[0-9]+.*DONE" "$logs/$name.log" | tail -n 1 || true)"
  else
    tail -n 40 "$logs/$name.log" || true
    echo "fuzz: $name FAILED"
    status=1
  fi
done
exit $status

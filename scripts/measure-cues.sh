#!/usr/bin/env bash
# Writes the "Cues" section of docs/direction-results.md: what synth --cues measurably does
# (docs/synthesis.md, "Cues"; docs/formats/cues.md).
#   The corpus takes' speech, each on a database built without that take (leave one out), and
#   speech in no take (Debian's LibriVox clips and the 50 FDA utterances of ../shared/pitch) on
#   the default database, synthesised with and without cues: a cue every 3 s from 1 s on, nod,
#   shake and tilt in turn. Per cue, the output (60 fps) is searched for
#   the gesture (the detector below, independent of the library's): a nod is a local maximum
#   of pitch (face down) within +-0.15 s of the cue whose rise and fall within 0.35 s are each
#   at least 1 degree; a shake two opposite yaw turning points within 0.5 s whose midpoint lies
#   within +-0.15 s, the swings into, between and out of them each at least 1 degree; a tilt a
#   roll extremum (either side) within +-0.15 s whose rise and fall within 0.5 s are each at
#   least 1 degree. Away from the cues (frames more than 1 s from every cue) the Hellinger
#   distances of the per-axis angular velocity and acceleration to the recorded corpus motion
#   (41 shared bins over the 99th percentile of the recorded |x|, as evaluation/metrics.h) are
#   compared with those of the same frames synthesised without cues.
#
#   scripts/measure-cues.sh [BUILD_DIR] [SHARED_DIR]
#     BUILD_DIR   default build/release (holds apps/headmotion/headmotion and default.hmdb)
#     SHARED_DIR  default $HEADMOTION_SHARED_DIR, else ../shared beside the repository
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${1:-$root/build/release}"
shared="${2:-${HEADMOTION_SHARED_DIR:-$root/../shared}}"
bin="$build/apps/headmotion/headmotion"
db="$build/apps/headmotion/default.hmdb"
manifest="$shared/corpus/manifest.json"
librivox=/usr/share/pocketsphinx/test/data/librivox
[ -x "$bin" ] || { echo "measure-cues.sh: no binary at $bin (build first)" >&2; exit 1; }
[ -f "$db" ] || { echo "measure-cues.sh: no default database at $db" >&2; exit 1; }
[ -f "$manifest" ] || { echo "measure-cues.sh: no corpus manifest at $manifest" >&2; exit 1; }
[ -d "$librivox" ] || { echo "measure-cues.sh: $librivox missing (apt-get install pocketsphinx-testdata)" >&2; exit 1; }
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/cues" "$work/plain" "$work/cued" "$work/recorded" "$work/explain"

# The recorded motion of every corpus take, as the reference of kinematic realism.
/usr/bin/python3 -c 'import json,sys; [print(t["id"]) for t in json.load(open(sys.argv[1]))["takes"] if not t.get("duplicate_of")]' \
  "$manifest" > "$work/takes.txt"
while read -r take; do
  "$bin" import "$manifest" --take "$take" -o "$work/recorded/$take.csv" --no-translation > /dev/null
done < "$work/takes.txt"

# One cue file per input (a cue every 3 s from 1 s on, the kinds in turn over all inputs), the
# input synthesised without and with it.
n=0
synth_pair() {  # WAV STEM DB
  local wav="$1" stem="$2" db_file="$3" duration
  duration="$(/usr/bin/python3 - "$wav" <<'PY'
import struct, sys
# The WAV's duration from its chunks (integer or float PCM).
with open(sys.argv[1], "rb") as f:
    data = f.read()
at, rate, block, size = 12, 0, 0, 0
while at + 8 <= len(data):
    tag, n = data[at:at + 4], struct.unpack("<I", data[at + 4:at + 8])[0]
    if tag == b"fmt ":
        rate = struct.unpack("<I", data[at + 12:at + 16])[0]
        block = struct.unpack("<H", data[at + 20:at + 22])[0]
    if tag == b"data":
        size = min(n, len(data) - at - 8)
    at += 8 + n + (n & 1)
print(size / block / rate)
PY
)"
  /usr/bin/python3 - "$duration" "$n" > "$work/cues/$stem.csv" <<'PY'
import sys
duration, n = float(sys.argv[1]), int(sys.argv[2])
kinds = ["nod", "shake", "tilt"]
print("time_s,kind")
t = 1.0
while t <= duration - 0.8:
    print("%.3f,%s" % (t, kinds[n % 3]))
    n += 1
    t += 3.0
PY
  local count=$(($(wc -l < "$work/cues/$stem.csv") - 1))
  if [ "$count" -lt 1 ]; then rm "$work/cues/$stem.csv"; return; fi
  n=$((n + count))
  "$bin" synth "$wav" --db "$db_file" --fps 60 --format csv --no-translation -q -o "$work/plain/$stem.csv"
  "$bin" synth "$wav" --db "$db_file" --fps 60 --format csv --no-translation -q -o "$work/cued/$stem.csv" \
    --cues "$work/cues/$stem.csv" --explain "$work/explain/$stem.json"
}
# The corpus takes, each on a database built without it (and its duplicates).
mkdir -p "$work/db"
/usr/bin/python3 -c 'import json, os, sys
m = json.load(open(sys.argv[1]))
for t in m["takes"]:
    if not t.get("duplicate_of"):
        print(t["id"], os.path.join(os.path.dirname(sys.argv[1]), t["audio"]))' "$manifest" > "$work/corpus.txt"
while read -r take audio; do
  "$bin" db build "$manifest" --exclude "$take" -o "$work/db/$take.hmdb" --quiet
  synth_pair "$audio" "corpus-$take" "$work/db/$take.hmdb"
  rm "$work/db/$take.hmdb"
done < "$work/corpus.txt"
# Speech in no take on the default database.
for wav in "$librivox"/*.wav "$shared"/pitch/fda_ue/*.wav; do
  synth_pair "$wav" "$(basename "${wav%.*}")" "$db"
done

"$bin" db info "$db" --json > "$work/db-info.json"
/usr/bin/python3 - "$work" > "$work/cues.md" <<'PY'
import csv, glob, json, math, os, sys

work = sys.argv[1]

def load(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    t = [float(r["time_s"]) for r in rows]
    ypr = [[float(r[k]) for k in ("yaw_deg", "pitch_deg", "roll_deg")] for r in rows]
    return t, ypr

def frames(t, a, b):
    return [i for i in range(len(t)) if a - 1e-9 <= t[i] <= b + 1e-9]

def swing_peak(x, t, centre, half, tol, sign):
    # The largest min(rise, fall) of sign * x at a local maximum within centre +- tol.
    best = 0.0
    v = [sign * a for a in x]
    fps = 1.0 / (t[1] - t[0])
    h = int(round(half * fps))
    for i in frames(t, centre - tol, centre + tol):
        if i < 1 or i + 1 >= len(v) or not (v[i] >= v[i - 1] and v[i] > v[i + 1]):
            continue
        rise = v[i] - min(v[max(0, i - h):i + 1])
        fall = v[i] - min(v[i:i + h + 1])
        best = max(best, min(rise, fall))
    return best

def shake(x, t, centre, tol):
    best = 0.0
    fps = 1.0 / (t[1] - t[0])
    h = int(round(0.5 * fps))
    for sign in (1.0, -1.0):
        v = [sign * a for a in x]
        for a in range(1, len(v) - 1):
            if not (v[a] >= v[a - 1] and v[a] > v[a + 1]):
                continue
            seg = range(a + 1, min(len(v) - 1, a + h) + 1)
            b = min(seg, key=lambda j: v[j], default=None)
            if b is None or b + 1 >= len(v) or not (v[b] <= v[b - 1] and v[b] < v[b + 1]):
                continue
            mid = t[(a + b) // 2]
            if abs(mid - centre) > tol:
                continue
            pre = min(v[max(0, a - h):a + 1])
            post = max(v[b:min(len(v), b + h + 1)])
            best = max(best, min(v[a] - pre, v[a] - v[b], post - v[b]))
    return best

def detect(kind, t, ypr, c):
    yaw = [r[0] for r in ypr]; pitch = [r[1] for r in ypr]; roll = [r[2] for r in ypr]
    if kind == "nod":
        return swing_peak(pitch, t, c, 0.35, 0.15, 1.0)
    if kind == "shake":
        return shake(yaw, t, c, 0.15)
    return max(swing_peak(roll, t, c, 0.5, 0.15, 1.0), swing_peak(roll, t, c, 0.5, 0.15, -1.0))

def derivative(x, fps):
    n = len(x)
    return [((x[min(n - 1, i + 1)] - x[max(0, i - 1)]) * fps / (min(n - 1, i + 1) - max(0, i - 1)))
            for i in range(n)]

def hellinger(ref, other, bins=41):
    a = sorted(abs(x) for x in ref)
    at = 0.99 * (len(a) - 1); lo = int(at)
    limit = a[lo] + (at - lo) * (a[min(lo + 1, len(a) - 1)] - a[lo])
    def hist(v):
        h = [0.0] * bins
        for x in v:
            k = int((x + limit) / (2 * limit) * bins)
            h[min(bins - 1, max(0, k))] += 1
        s = sum(h)
        return [c / s for c in h]
    p, q = hist(ref), hist(other)
    return math.sqrt(max(0.0, 1.0 - sum(math.sqrt(x * y) for x, y in zip(p, q))))

def kinematics(t, ypr, keep):
    fps = 1.0 / (t[1] - t[0])
    out = []
    for axis in range(3):
        a = [r[axis] for r in ypr]
        v = derivative(a, fps)
        acc = derivative(v, fps)
        out.append(([v[i] for i in keep], [acc[i] for i in keep]))
    return out

kinds = ["nod", "shake", "tilt"]
hits = {k: [0, 0, 0] for k in kinds}  # cued hits, plain hits, cues
amp = {k: [] for k in kinds}
recorded = {k: 0 for k in kinds}
ref_v = [[], [], []]; ref_a = [[], [], []]
for path in sorted(glob.glob(os.path.join(work, "recorded", "*.csv"))):
    t, ypr = load(path)
    for axis, (v, a) in enumerate(kinematics(t, ypr, range(2, len(t) - 2))):
        ref_v[axis] += v; ref_a[axis] += a
plain_v = [[], [], []]; plain_a = [[], [], []]; cued_v = [[], [], []]; cued_a = [[], [], []]
away_s = 0.0; total_s = 0.0; files = 0
for cue_path in sorted(glob.glob(os.path.join(work, "cues", "*.csv"))):
    stem = os.path.splitext(os.path.basename(cue_path))[0]
    with open(cue_path) as f:
        cues = [(float(r["time_s"]), r["kind"]) for r in csv.DictReader(f)]
    tp, plain = load(os.path.join(work, "plain", stem + ".csv"))
    tc, cued = load(os.path.join(work, "cued", stem + ".csv"))
    with open(os.path.join(work, "explain", stem + ".json")) as f:
        for c in json.load(f).get("cues", []):
            if c.get("recorded"):
                recorded[c["kind"]] += 1
    files += 1
    for time, kind in cues:
        hits[kind][2] += 1
        a = detect(kind, tc, cued, time)
        amp[kind].append(a)
        hits[kind][0] += a >= 1.0
        hits[kind][1] += detect(kind, tp, plain, time) >= 1.0
    keep = [i for i in range(2, len(tc) - 2) if all(abs(tc[i] - c[0]) > 1.0 for c in cues)]
    away_s += len(keep) / 60.0; total_s += len(tc) / 60.0
    for axis, (v, a) in enumerate(kinematics(tp, plain, keep)):
        plain_v[axis] += v; plain_a[axis] += a
    for axis, (v, a) in enumerate(kinematics(tc, cued, keep)):
        cued_v[axis] += v; cued_a[axis] += a

info = json.load(open(os.path.join(work, "db-info.json")))
g = info["gesture_segments"]
print("The default database labels %d nods, %d shakes and %d tilts among its %d usable segments" % (g["nod"], g["shake"], g["tilt"], info["usable_segments"]))
print("(mirrored copies included).")
print()
print("| cue | cues | gesture found within +-0.15 s, with cues | without cues | median amplitude (deg) | left as recorded (no blend) |")
print("|---|---|---|---|---|---|")
for k in kinds:
    c, p, n = hits[k]
    a = sorted(amp[k]); med = a[len(a) // 2] if a else float("nan")
    print("| %s | %d | %.1f %% (%d) | %.1f %% (%d) | %.2f | %d |" % (k, n, 100.0 * c / n, c, 100.0 * p / n, p, med, recorded[k]))
print()
print("Away from the cues (%.0f of %.0f s of output in %d inputs), Hellinger distance to the recorded" % (away_s, total_s, files))
print("corpus motion (smaller is closer):")
print()
print("| axis | velocity, without cues | with cues | change | acceleration, without cues | with cues | change |")
print("|---|---|---|---|---|---|---|")
for axis, name in enumerate(("yaw", "pitch", "roll")):
    hv0 = hellinger(ref_v[axis], plain_v[axis]); hv1 = hellinger(ref_v[axis], cued_v[axis])
    ha0 = hellinger(ref_a[axis], plain_a[axis]); ha1 = hellinger(ref_a[axis], cued_a[axis])
    print("| %s | %.3f | %.3f | %+.1f %% | %.3f | %.3f | %+.1f %% |" % (name, hv0, hv1, 100 * (hv1 / hv0 - 1), ha0, ha1, 100 * (ha1 / ha0 - 1)))
PY

results="$root/docs/direction-results.md"
[ -f "$results" ] || echo "# Direction results" > "$results"
# Everything before this section stays; the section is replaced.
/usr/bin/python3 - "$results" "$work/cues.md" <<'PY'
import sys
path, body = sys.argv[1], open(sys.argv[2]).read()
text = open(path).read()
at = text.find("\n## Cues\n")
head = text if at < 0 else text[:at]
section = """
## Cues

Generated by `scripts/measure-cues.sh` (the cues: [synthesis.md](synthesis.md), "Cues"). The
speech of every corpus take on a database built without it (leave one out), and speech in no
database take (the LibriVox clips of `pocketsphinx-testdata` and the 50 utterances of
`../shared/pitch/fda_ue`) on the default database; a cue every 3 s from 1 s on (nod, shake,
tilt in turn, strength 1), output at 60 fps. The detector (the script's own): a nod is a pitch
maximum (face down) within +-0.15 s of the cue whose rise and fall within 0.35 s are each at
least 1 degree; a shake two opposite yaw turning points within 0.5 s, midway within +-0.15 s,
every swing at least 1 degree; a tilt a roll extremum within +-0.15 s, rise and fall within
0.5 s at least 1 degree each. "Left as recorded": cues where the motion the path chose already
held the gesture (the explanation's `cues`), so nothing was blended in.

"""
open(path, "w").write(head.rstrip("\n") + "\n" + section + body)
PY
echo "wrote the Cues section of $results"

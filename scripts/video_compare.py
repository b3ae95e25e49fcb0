#!/usr/bin/python3
"""Compares head angles imported from a video with those of the 3DMM coefficients of the same
clip (headmotion head-track CSVs): per axis the correlation of the angles, of their 5-frame and
1-frame changes, and the RMS difference after removing each track's mean.

  video_compare.py VIDEO.csv MAT.csv [--offset 2] [--json]

Row i of the 3DMM track is frame i + offset of the video's (StyleTalk: 2). Frames invalid in
either track are left out (and the changes spanning them)."""
import argparse
import csv
import json
import math
import sys

import numpy as np

AXES = ("yaw", "pitch", "roll")


def read(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    angles = np.array([[float(r[f"{a}_deg"]) for a in AXES] for r in rows])
    valid = np.array([r.get("valid", "1") == "1" for r in rows])
    return angles, valid


def corr(a, b):
    if len(a) < 3 or np.std(a) == 0 or np.std(b) == 0:
        return float("nan")
    return float(np.corrcoef(a, b)[0, 1])


def compare(video_csv, mat_csv, offset):
    v, v_ok = read(video_csv)
    m, m_ok = read(mat_csv)
    n = min(len(m), len(v) - offset)
    v, v_ok = v[offset:offset + n], v_ok[offset:offset + n]
    m, m_ok = m[:n], m_ok[:n]
    ok = v_ok & m_ok
    result = {"frames": int(n), "valid": int(ok.sum()), "axes": {}}
    for k, axis in enumerate(AXES):
        a, b = v[:, k], m[:, k]
        entry = {"std_3dmm": float(np.std(b[ok])), "std_video": float(np.std(a[ok]))}
        entry["r"] = corr(a[ok], b[ok])
        for lag, name in ((5, "r5"), (1, "r1")):
            both = ok[lag:] & ok[:-lag]
            entry[name] = corr((a[lag:] - a[:-lag])[both], (b[lag:] - b[:-lag])[both])
        d = (a[ok] - a[ok].mean()) - (b[ok] - b[ok].mean())
        entry["rms"] = float(math.sqrt(np.mean(d * d)))
        entry["judged"] = entry["std_3dmm"] >= 2.0
        entry["pass"] = (not entry["judged"]) or (
            entry["r"] >= 0.9 and entry["r5"] >= 0.8 and entry["rms"] <= 2.0)
        result["axes"][axis] = entry
    return result


def main():
    p = argparse.ArgumentParser()
    p.add_argument("video_csv")
    p.add_argument("mat_csv")
    p.add_argument("--offset", type=int, default=2)
    p.add_argument("--json", action="store_true")
    args = p.parse_args()
    r = compare(args.video_csv, args.mat_csv, args.offset)
    if args.json:
        json.dump(r, sys.stdout)
        print()
        return
    for axis, e in r["axes"].items():
        print(f"{axis:5s} std3dmm {e['std_3dmm']:5.2f} stdvid {e['std_video']:5.2f} "
              f"r {e['r']:.3f} r5 {e['r5']:.3f} r1 {e['r1']:.3f} rms {e['rms']:.2f} "
              f"{'pass' if e['pass'] else 'FAIL'}{'' if e['judged'] else ' (not judged)'}")


if __name__ == "__main__":
    main()

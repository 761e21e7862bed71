#!/usr/bin/env python3
"""Fingerprint a prrtc binary's behaviour, or compare two fingerprints.

    python3 scripts/same_behaviour.py record BIN DIR   # ~2 min on 2 cores
    python3 scripts/same_behaviour.py diff DIR_A DIR_B # exit 1 when they differ

`record` writes, for every shipped world (worlds/*.ron, worlds/roads/*.ron), the output of
`compare W --runs 100 --json` without its wall-time fields, and the 1,008-episode light
study's episodes.csv without the timing_* and rerun columns (the study command of
docs/performance.md). Two binaries behave the same when `diff` finds nothing: the same
success rates, iterations and path lengths for every planner on every world, and every
study row identical. Used for the speed work (issue 17), whose changes must not change
behaviour.
"""
import csv
import glob
import json
import os
import subprocess
import sys

# the paper worlds of the light study, as the results docs name them
from regen_results import PAPER_WORLDS as STUDY_WORLDS  # noqa: E402
TIMING_KEYS = {"median_planning_time_ms"}


def strip(v):
    if isinstance(v, dict):
        return {k: strip(x) for k, x in v.items() if k not in TIMING_KEYS}
    if isinstance(v, list):
        return [strip(x) for x in v]
    return v


def record(binary, out):
    os.makedirs(out, exist_ok=True)
    worlds = sorted(glob.glob("worlds/*.ron")) + sorted(glob.glob("worlds/roads/*.ron"))
    for w in worlds:
        r = subprocess.run([binary, "compare", w, "--runs", "100", "--json"],
                           capture_output=True, text=True)
        doc = strip(json.loads(r.stdout)) if r.returncode == 0 else {"exit": r.returncode}
        name = w.replace("/", "_")
        with open(os.path.join(out, name + ".json"), "w") as f:
            json.dump(doc, f, indent=1, sort_keys=True)
    study = os.path.join(out, "study")
    subprocess.run(["rm", "-rf", study], check=True)
    subprocess.run([binary, "study", "safety-radius", *STUDY_WORLDS, "--radius",
                    "0.9:2.4:0.3", "--seeds", "28", "--disturbance", "light", "--out",
                    study, "-q"], check=True, stdout=subprocess.DEVNULL)
    with open(os.path.join(study, "episodes.csv")) as f:
        rows = list(csv.reader(f))
    keep = [i for i, h in enumerate(rows[0]) if not h.startswith("timing_") and h != "rerun"]
    with open(os.path.join(out, "episodes.csv"), "w", newline="") as f:
        w = csv.writer(f)
        for r in rows:
            w.writerow([r[i] for i in keep])
    subprocess.run(["rm", "-rf", study], check=True)


def diff(a, b):
    names = sorted(set(os.listdir(a)) | set(os.listdir(b)))
    bad = 0
    for n in names:
        pa, pb = os.path.join(a, n), os.path.join(b, n)
        if not (os.path.exists(pa) and os.path.exists(pb)):
            print(f"{n}: only in one")
            bad += 1
            continue
        if n.endswith(".csv"):
            ra, rb = list(csv.reader(open(pa))), list(csv.reader(open(pb)))
            rows = [i for i in range(max(len(ra), len(rb)))
                    if i >= len(ra) or i >= len(rb) or ra[i] != rb[i]]
            if rows:
                print(f"{n}: {len(rows)} of {len(ra) - 1} rows differ (first: line {rows[0] + 1})")
                bad += 1
        elif open(pa).read() != open(pb).read():
            print(f"{n}: differs")
            bad += 1
    print(f"{len(names)} files, {bad} differ")
    return 1 if bad else 0


if __name__ == "__main__":
    if len(sys.argv) == 4 and sys.argv[1] == "record":
        record(sys.argv[2], sys.argv[3])
    elif len(sys.argv) == 4 and sys.argv[1] == "diff":
        sys.exit(diff(sys.argv[2], sys.argv[3]))
    else:
        sys.exit(__doc__)

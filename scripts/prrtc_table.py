#!/usr/bin/env python3
"""pRRT-Connect against pRRT on every shipped world, the 24-placement scan of the stopped
car in comparison.ron and the real-road suite (the paper-method issue's benchmark).

For each world, runs `prrtc compare W --runs N --planners prrt,prrtc --json` and prints one
markdown row: hindered (pRRT's mean iterations ≥ 1.5 × prrtc's obstacle-free first tree),
both means with their seeded bootstrap 95 % intervals, the ratio, whether the intervals are
disjoint, success rates, median plan times, and which of the issue's targets hold:
  H: on a hindered world, prrtc ≤ 0.5 × pRRT with disjoint intervals;
  A: on every world, prrtc ≤ 1.3 × pRRT and prrtc's success ≥ pRRT's;
  T: on a hindered world, prrtc's median plan time ≤ pRRT's.

Usage (from the repository root, after `cargo build --release`):
    python3 scripts/prrtc_table.py --runs 100 > table.md
The scan worlds are written to a temporary directory (comparison.ron with the car moved).
"""

import argparse
import glob
import json
import os
import re
import subprocess
import sys
import tempfile

SCAN_X = [-8, -11, -14, -17, -20, -23]
SCAN_Y = [0.0, 1.0, 2.2, 3.0]


def scan_worlds(tmp):
    src = open("worlds/comparison.ron").read()
    src = re.sub(r"\n\s*expect: \([^)]*\),", "", src)
    out = []
    for x in SCAN_X:
        for y in SCAN_Y:
            body = src.replace(
                "pose: (x: -17.0, y: 2.2, heading: 3.1415927)",
                f"pose: (x: {x:.1f}, y: {y:.1f}, heading: 3.1415927)",
            )
            body = body.replace('name: "comparison"', f'name: "scan_{x}_{y}"')
            p = os.path.join(tmp, f"scan_{x}_{y}.ron")
            open(p, "w").write(body)
            out.append(p)
    return out


def compare(binary, world, runs):
    r = subprocess.run(
        [binary, "compare", world, "--runs", str(runs), "--planners", "prrt,prrtc", "--json"],
        capture_output=True,
        text=True,
        check=True,
    )
    return json.loads(r.stdout)


def fmt_ci(row):
    ci = row.get("mean_iterations_ci95")
    return "—" if ci is None else f"[{ci[0]:.1f}, {ci[1]:.1f}]"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=100)
    ap.add_argument("--bin", default="target/release/prrtc")
    ap.add_argument("--no-scan", action="store_true")
    a = ap.parse_args()
    worlds = sorted(glob.glob("worlds/*.ron")) + sorted(glob.glob("worlds/roads/*.ron"))
    with tempfile.TemporaryDirectory() as tmp:
        if not a.no_scan:
            worlds += scan_worlds(tmp)
        print(
            "| world | hindered | prrt mean [95 % CI] | prrtc mean [95 % CI] | prrtc first tree "
            "| prrtc / prrt | CIs disjoint | success prrt / prrtc | median ms prrt / prrtc "
            "| H | A | T |"
        )
        print("|---|---|---|---|---|---|---|---|---|---|---|---|")
        counts = {"H": [0, 0], "A": [0, 0], "T": [0, 0]}
        for w in worlds:
            c = compare(a.bin, w, a.runs)
            p, q = c["planners"]
            h = c.get("hindered")
            name = os.path.basename(w)[:-4]
            if p["success_rate"] == 0 and q["success_rate"] == 0:
                print(f"| `{name}` | — | no solution | no solution | | | | 0 / 0 | | | | |")
                continue
            # a mean over solved runs is null without any (then nan: no target holds)
            for r in (p, q):
                if r["mean_iterations"] is None:
                    r["mean_iterations"] = float("nan")
            ratio = q["mean_iterations"] / p["mean_iterations"] if p["mean_iterations"] else float("nan")
            pc, qc = p.get("mean_iterations_ci95"), q.get("mean_iterations_ci95")
            disjoint = pc is not None and qc is not None and (qc[1] < pc[0] or pc[1] < qc[0])
            first = q.get("mean_initial_iterations")
            tgt_a = ratio <= 1.3 and q["success_rate"] >= p["success_rate"]
            counts["A"][0] += tgt_a
            counts["A"][1] += 1
            tgt_h = tgt_t = ""
            if h:
                ok_h = ratio <= 0.5 and disjoint and qc[1] < pc[0]
                ok_t = q["median_planning_time_ms"] <= p["median_planning_time_ms"]
                counts["H"][0] += ok_h
                counts["H"][1] += 1
                counts["T"][0] += ok_t
                counts["T"][1] += 1
                tgt_h = "yes" if ok_h else "**no**"
                tgt_t = "yes" if ok_t else "**no**"
            print(
                f"| `{name}` | {'yes' if h else 'no' if h is not None else '—'} "
                f"| {p['mean_iterations']:.1f} {fmt_ci(p)} | {q['mean_iterations']:.1f} {fmt_ci(q)} "
                f"| {'' if first is None else f'{first:.1f}'} | {ratio:.2f} | {'yes' if disjoint else 'no'} "
                f"| {p['success_rate']:.2f} / {q['success_rate']:.2f} "
                f"| {p['median_planning_time_ms']:.2f} / {q['median_planning_time_ms']:.2f} "
                f"| {tgt_h} | {'yes' if tgt_a else '**no**'} | {tgt_t} |"
            )
            sys.stdout.flush()
        print()
        print(
            f"Targets held: H {counts['H'][0]} of {counts['H'][1]} hindered worlds, "
            f"A {counts['A'][0]} of {counts['A'][1]} worlds, "
            f"T {counts['T'][0]} of {counts['T'][1]} hindered worlds."
        )


if __name__ == "__main__":
    main()

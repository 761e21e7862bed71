#!/usr/bin/env python3
"""Median plan times of several prrtc builds, side by side (the speed issue's benchmark).

    python3 scripts/speed_table.py --runs 100 REF_BIN BASE_BIN NEW_BIN > table.md

For every shipped world (worlds/*.ron, worlds/roads/*.ron) runs `BIN compare W --runs N
--json` with each binary in turn (alternated per world, so load drifts hit all three alike)
and prints one markdown row per planner: the three `median_planning_time_ms`, the ratios
REF/NEW and BASE/NEW, and Hybrid A*'s median with the new binary (the issue's yardstick for
worlds the reference build cannot load). A build that cannot load a world shows "—".
Wall times: run on a quiet machine and give the load with the table.
"""
import argparse
import glob
import json
import subprocess

PLANNERS = ["rrt", "prrt", "rrt-connect", "prrtc"]


def medians(binary, world, runs, planners):
    r = subprocess.run([binary, "compare", world, "--runs", str(runs), "--json",
                        "--planners", ",".join(planners)], capture_output=True, text=True)
    if r.returncode != 0:
        return None
    doc = json.loads(r.stdout)
    return {p["planner"]: p["median_planning_time_ms"] for p in doc["planners"]}


def fmt(v):
    return "—" if v is None else f"{v:.2f}"


def ratio(a, b):
    return "—" if a is None or b is None or b <= 0 else f"{a / b:.2f}×"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=100)
    ap.add_argument("ref")
    ap.add_argument("base")
    ap.add_argument("new")
    a = ap.parse_args()
    worlds = sorted(glob.glob("worlds/*.ron")) + sorted(glob.glob("worlds/roads/*.ron"))
    print("| world | planner | ref ms | base ms | new ms | ref/new | base/new | Hybrid A* ms (new) |")
    print("|---|---|---|---|---|---|---|---|")
    rb, bn = [], []
    for w in worlds:
        ref = medians(a.ref, w, a.runs, PLANNERS)
        base = medians(a.base, w, a.runs, PLANNERS)
        new = medians(a.new, w, a.runs, PLANNERS + ["hybrid-astar"])
        if new is None:
            print(f"| {w} | (the new build cannot run it) | | | | | | |")
            continue
        for p in PLANNERS:
            r = None if ref is None else ref.get(p)
            b = None if base is None else base.get(p)
            n = new.get(p)
            if r and n:
                rb.append(r / n)
            if b and n:
                bn.append(b / n)
            print(f"| {w.removeprefix('worlds/')} | {p} | {fmt(r)} | {fmt(b)} | {fmt(n)} | "
                  f"{ratio(r, n)} | {ratio(b, n)} | {fmt(new.get('hybrid-astar'))} |")

    def geo(v):
        if not v:
            return "—"
        prod = 1.0
        for x in v:
            prod *= x
        return f"{prod ** (1 / len(v)):.2f}× (min {min(v):.2f}×, max {max(v):.2f}×, {len(v)} pairs)"

    print()
    print(f"Geometric mean ref/new: {geo(rb)}; base/new: {geo(bn)}.")


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""Regenerates the suite tables of docs/results.md: for every world given, runs
`prrtc compare W --runs N --planners rrt,prrt,rrt-connect,prrtc,hybrid-astar --json` with the
release binary and prints one markdown row per world and planner (success rate, mean
iterations over all runs, median planning time).

Usage (from the repository root, after `cargo build --release`):
    python3 scripts/suite_table.py [--runs 100] worlds/roads/*.ron
"""
import argparse
import json
import os
import subprocess
import sys

PLANNERS = "rrt,prrt,rrt-connect,prrtc,hybrid-astar"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=100)
    ap.add_argument("--bin", default="target/release/prrtc")
    ap.add_argument("worlds", nargs="+")
    a = ap.parse_args()
    print("| world | planner | success | mean iterations (all runs) | median plan [ms] |")
    print("|---|---|---|---|---|")
    for w in a.worlds:
        out = subprocess.run(
            [a.bin, "compare", w, "--runs", str(a.runs), "--planners", PLANNERS, "--json"],
            check=True, capture_output=True, text=True,
        ).stdout
        name = os.path.splitext(os.path.basename(w))[0]
        for p in json.loads(out)["planners"]:
            print(
                f"| `{name}` | {p['planner']} | {p['success_rate']:.2f} "
                f"| {p['mean_iterations_all']:.1f} | {p['median_planning_time_ms']:.2f} |"
            )
    sys.stdout.flush()


if __name__ == "__main__":
    main()

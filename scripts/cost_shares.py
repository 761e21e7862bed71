#!/usr/bin/env python3
"""Where a plan's instructions go: callgrind shares per part of the planner (the speed issue).

    CARGO_PROFILE_RELEASE_DEBUG=line-tables-only cargo build --release --target-dir /tmp/tdbg
    python3 scripts/cost_shares.py --bin /tmp/tdbg/release/prrtc --runs 5 > shares.md

Runs `BIN compare W --runs N --planners P` under `valgrind --tool=callgrind` for every world
and planner below and sorts each function's *own* instructions (inlined code counts for the
function it was inlined into) into parts by the function's module path. libm (sin, cos,
atan2, hypot, …) is a part of its own, since its callers are not told apart here; so is the
allocator. Prints one markdown row per (world, planner) with the shares, and the speed-up
a free part would give (Amdahl: 1 / (1 − share)), for validity and for validity, lanes and
libm together.
"""
import argparse
import os
import re
import subprocess
import tempfile

# the six worlds the reference build (`4a7921e`) loads, then two with lanes
WORLDS = [
    "worlds/narrow_passage.ron",
    "worlds/narrow_passage_no_path.ron",
    "worlds/open_field.ron",
    "worlds/pothole_field.ron",
    "worlds/roads/parking_lot_8.ron",
    "worlds/roads/tight_gap.ron",
    "worlds/comparison.ron",
    "worlds/roads/s_curve_two_lane.ron",
]
PLANNERS = ["rrt", "prrt", "rrt-connect", "prrtc"]

# (part, regex on "file:function"), first match wins
PARTS = [
    ("libm", r"libm\.so|/math/|libm-"),
    ("alloc", r"malloc|_int_free|free@|cfree|realloc|memmove|memcpy|memset|__rust_(de)?alloc"),
    ("validity", r":(<[^>]*)?prrtc::planning::validity|:(<[^>]*)?parry2d|parry2d-"),
    ("lanes", r":(<[^>]*)?prrtc::planning::lanes"),
    ("tree", r":(<[^>]*)?prrtc::planning::tree|kiddo"),
    ("sampling", r":(<[^>]*)?prrtc::planning::(ppm|sampling)|rand"),
    ("smoothing", r":(<[^>]*)?prrtc::planning::(smooth_cc|simplify|join|bezier|tangent)|dubins_paths|prrtc::path"),
    ("planner", r":(<[^>]*)?prrtc::planning::(prrtc|rrt|rrt_connect|run|pipeline|problem|solution)"),
]
NAMES = [p for p, _ in PARTS] + ["other"]


def shares(binary, world, planner, runs):
    with tempfile.TemporaryDirectory() as d:
        out = os.path.join(d, "cg.out")
        subprocess.run(["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}", binary,
                        "compare", world, "--runs", str(runs), "--planners", planner],
                       capture_output=True, check=True)
        text = subprocess.run(["callgrind_annotate", "--auto=no", "--threshold=100", out],
                              capture_output=True, text=True, check=True).stdout
    cost = {n: 0 for n in NAMES}
    total = 0
    for line in text.splitlines():
        m = re.match(r"\s*([\d,]+)\s+\([^)]*\)\s+(.*)$", line)
        if not m or "PROGRAM TOTALS" in line:
            if m and "PROGRAM TOTALS" in line:
                total = int(m.group(1).replace(",", ""))
            continue
        ir, name = int(m.group(1).replace(",", "")), m.group(2)
        part = next((p for p, rx in PARTS if re.search(rx, name)), "other")
        cost[part] += ir
    return total, cost


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", required=True)
    ap.add_argument("--runs", type=int, default=5)
    a = ap.parse_args()
    head = ["world", "planner", "M instr"] + NAMES + ["free validity", "free validity+lanes+libm"]
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    for w in WORLDS:
        for p in PLANNERS:
            total, cost = shares(a.bin, w, p, a.runs)
            pct = {n: 100.0 * cost[n] / total for n in NAMES}
            v = pct["validity"]
            vll = v + pct["lanes"] + pct["libm"]
            row = [w.removeprefix("worlds/"), p, f"{total / 1e6:.1f}"]
            row += [f"{pct[n]:.1f} %" for n in NAMES]
            row += [f"{100 / (100 - v):.2f}×", f"{100 / (100 - vll):.2f}×"]
            print("| " + " | ".join(row) + " |", flush=True)


if __name__ == "__main__":
    main()

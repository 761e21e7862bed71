#!/usr/bin/env python3
"""Writes the hostile worlds of docs/performance.md ("Hostile maps") into a directory:

- cars40.ron:   40 cars on a 2 km x 2 km open map (the probability map's memory),
- cars90k.ron:  90,000 small cars on the same map (under the 8 MiB file limit),
- disc1000.ron: one 1000-vertex disc on it, with a 100 ms planning budget,
- moving1000.ron: six moving 1000-vertex discs (radius 25 m) crossing a 400 m road.

Usage: scripts/hostile_worlds.py OUT_DIR   (deterministic: fixed seeds)
"""
import math
import os
import random

SIZE = 2000.0


def world(obstacles, extra=""):
    return f"""(bounds: (min: (0.0, 0.0), max: ({SIZE}, {SIZE})),
 roads: [Rect(min: (0.0, 0.0), max: ({SIZE}, {SIZE}))],
 start: (x: 10.0, y: 10.0, heading: 0.78), destination: (x: {SIZE - 10}, y: {SIZE - 10}, tolerance: 2.0),
 obstacles: [{",".join(obstacles)}],{extra}
 sensing: (range: 3000.0, outline_spacing: 0.5))
"""


def main(out):
    os.makedirs(out, exist_ok=True)
    rnd = random.Random(1)
    cars = [
        f'(name: "car{i}", kind: Vehicle(length: 4.5, width: 1.8), '
        f"pose: (x: {rnd.uniform(50, SIZE - 50):.2f}, y: {rnd.uniform(50, SIZE - 50):.2f}, heading: 0.3))"
        for i in range(40)
    ]
    open(os.path.join(out, "cars40.ron"), "w").write(world(cars))
    rnd = random.Random(2)
    small = [
        f'(name:"{i}",kind:Vehicle(length:1.0,width:0.5),'
        f"pose:(x:{rnd.randint(50, 1950)}.0,y:{rnd.randint(50, 1950)}.0,heading:0.3))"
        for i in range(90000)
    ]
    open(os.path.join(out, "cars90k.ron"), "w").write(world(small))
    pts = ", ".join(
        f"({1000 + 30 * math.cos(2 * math.pi * k / 1000):.4f}, {1000 + 30 * math.sin(2 * math.pi * k / 1000):.4f})"
        for k in range(1000)
    )
    disc = [f'(name: "disc", kind: Block([{pts}]), pose: (x: 0.0, y: 0.0, heading: 0.0))']
    open(os.path.join(out, "disc1000.ron"), "w").write(
        world(disc, "\n planner: (max_time_ms: Some(100.0)),")
    )
    moving = []
    for i in range(6):
        x, y = 60 + 50 * i, (-40 if i % 2 else 40)
        ring = ", ".join(
            f"({25 * math.cos(2 * math.pi * k / 1000):.8f}, {25 * math.sin(2 * math.pi * k / 1000):.8f})"
            for k in range(1000)
        )
        moving.append(
            f'(name: "m{i}", kind: Block([{ring}]), pose: (x: {x}.0, y: {y}.0, heading: 0.0), '
            f"motion: Route(waypoints: [({x}.0, {y}.0), ({x}.0, {-y}.0)], speed: 3))"
        )
    open(os.path.join(out, "moving1000.ron"), "w").write(
        f"""(bounds: (min: (0.0, -70.0), max: (400.0, 70.0)),
 roads: [Rect(min: (0.0, -70.0), max: (400.0, 70.0))],
 start: (x: 5.0, y: 0.0, heading: 0.0), destination: (x: 390.0, y: 0.0, tolerance: 2.0),
 obstacles: [{", ".join(moving)}],
 sim: (time_limit: 30.0),
 sensing: (range: 100.0, outline_spacing: 0.5))
"""
    )


if __name__ == "__main__":
    import argparse

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out_dir", nargs="?", default="hostile", help="where to write the worlds")
    main(ap.parse_args().out_dir)

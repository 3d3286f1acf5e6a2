#!/usr/bin/env python3
"""Runs `bezclip query` on the shared surface workloads (W3, W4, W5, W7),
checks every answer against its `*.expected.json` reference, and prints a
markdown table: wrong answers, per-query time (median and p90 of
`stats.micros`), subdivisions.

A distance is wrong when it is off by more than 1e-6 x the workload's size
(the shared README's rule); a W7 answer when its number of intersection
curves or its `intersects` differs from the reference's.

    cargo build --release -p bezclip-cli
    python3 bench/workloads/surfaces.py [--dir ../shared/workloads] [--repeat 9]
"""
import argparse
import json
import statistics
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
WORKLOADS = {
    "w3": "w3_point_bicubic",
    "w4": "w4_point_octant",
    "w5": "w5_sphere_bicubic",
    "w7": "w7_sphere_bicubic_x",
}


def p90(xs):
    xs = sorted(xs)
    return xs[min(len(xs) - 1, int(0.9 * len(xs)))]


def score(key, got, want):
    """Number of wrong answers of one workload."""
    wrong = 0
    for g, w in zip(got, want):
        assert g["id"] == w["id"], (g["id"], w["id"])
        if key == "w7":
            if g.get("intersects") != w["intersects"] or len(g.get("curves", [])) != w["n_curves"]:
                wrong += 1
            continue
        size = w["bench"]["size"]
        if "error" in g or abs(g["distance"] - w["distance"]) > 1e-6 * size:
            wrong += 1
    return wrong


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--dir", default=str(ROOT.parent / "shared" / "workloads"))
    ap.add_argument("--repeat", type=int, default=9, help="runs of each query inside the command (W7: 1)")
    ap.add_argument("--workloads", default="w3,w4,w5,w7")
    ap.add_argument("--bezclip", default=str(ROOT / "target" / "release" / "bezclip"))
    args = ap.parse_args()
    print("| workload | queries | wrong | median µs | p90 µs | subdivisions median | subdivisions max |")
    print("|---|---:|---:|---:|---:|---:|---:|")
    for key in args.workloads.split(","):
        name = WORKLOADS[key]
        doc = Path(args.dir) / f"{name}.json"
        want = json.loads((Path(args.dir) / f"{name}.expected.json").read_text())["results"]
        repeat = 1 if key == "w7" else args.repeat
        out = subprocess.run([args.bezclip, "query", "--repeat", str(repeat), str(doc)], check=True, capture_output=True, text=True).stdout
        got = json.loads(out)["results"]
        micros = [r["stats"]["micros"] for r in got]
        subdiv = [r["stats"]["subdivisions"] for r in got]
        print(
            f"| {key.upper()} {name} | {len(got)} | {score(key, got, want)} | {statistics.median(micros):.1f} | {p90(micros):.1f} "
            f"| {statistics.median(subdiv):g} | {max(subdiv)} |"
        )
        sys.stdout.flush()


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""Run bezclip and the peer libraries (OpenCASCADE, SISL) on the benchmark
workloads, check every answer against the *.expected.json reference, and print
a markdown table.

    python3 bench/peers/compare.py [--workloads w1,w2,w6] [--out FILE.md]
    python3 bench/peers/compare.py --workloads w3,w4,w5 [--slow-runs 3 --slow-repeat 3]

Standard library only. The peer programs are built by bench/peers/setup.sh;
bezclip is `target/release/bezclip query FILE` run from the repository root.
A tool that is not built is reported as such and the others still run.

Checks (see bench/README.md):
- distance (curves W1 W2, surfaces W3 W4 W5; for W5's ball the peers answer
  the center's distance minus the radius): wrong when |distance - expected| > 1e-6 * bench.size (no answer
  counts as wrong too).
- intersect: reported crossing points are matched to the expected ones by
  position, within 1e-6 * bench.size. Near-tangent spots (bench.near_tangent
  entries with |gap| <= 1e-7 * size) accept 0, 1 or 2 points lying within
  1e-6 * size of the circle, within 1e-3 in parameter of the tangency.
  missed = expected crossings not reported, extra = reported points that are
  no crossing, off = a crossing reported but outside the tolerance, dup = a
  crossing reported more than once. A query is wrong when it has a missed,
  extra or off point; duplicates (a crossing reported twice, or more than 2
  points at one near-tangent spot) do not make it wrong, they are counted
  apart.
"""

import argparse
import json
import math
import os
import statistics
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
BUILD = os.path.join(HERE, "build")

WORKLOAD_FILES = {
    "w1": "w1_point_cubic3d",
    "w2": "w2_point_quintic3d",
    "w3": "w3_point_bicubic",
    "w4": "w4_point_octant",
    "w5": "w5_sphere_bicubic",
    "w6": "w6_circle_cubic2d",
}

REL_TOL = 1e-6          # answer tolerance, times bench.size
NEAR_TANGENT = 1e-7     # a near-tangent spot: |gap| <= this times size
ZONE_PARAM = 1e-3       # parameter half-width of a near-tangent spot


def default_workload_dir():
    env = os.environ.get("BEZCLIP_WORKLOADS")
    if env:
        return env
    for cand in (os.path.join(REPO, "..", "shared", "workloads"),
                 os.path.join(REPO, "shared", "workloads"),
                 "/work/shared/workloads"):
        if os.path.isdir(cand):
            return os.path.abspath(cand)
    return os.path.abspath(os.path.join(REPO, "..", "shared", "workloads"))


# ---------------------------------------------------------------- geometry

def curve_of(shape):
    """(degree, knots, points, weights) of a bezier_curve or nurbs_curve."""
    pts = shape["points"]
    w = shape.get("weights") or [1.0] * len(pts)
    if shape["type"] == "bezier_curve":
        n = len(pts)
        return n - 1, [0.0] * n + [1.0] * n, pts, w
    return shape["degree"], shape["knots"], pts, w


def curve_eval(curve, t):
    p, U, P, W = curve
    n = len(P)
    dim = len(P[0])
    k = p
    while k < n - 1 and t >= U[k + 1]:
        k += 1
    d = []
    for j in range(p + 1):
        i = k - p + j
        d.append([P[i][a] * W[i] for a in range(dim)] + [W[i]])
    for r in range(1, p + 1):
        for j in range(p, r - 1, -1):
            i = k - p + j
            den = U[i + p - r + 1] - U[i]
            al = 0.0 if den == 0 else (t - U[i]) / den
            d[j] = [(1 - al) * x + al * y for x, y in zip(d[j - 1], d[j])]
    h = d[p]
    return [x / h[dim] for x in h[:dim]]


def dist(a, b):
    return math.sqrt(sum((x - y) ** 2 for x, y in zip(a, b)))


# ---------------------------------------------------------------- running

def run_tool(cmd, cwd, timeout=1800):
    t0 = time.time()
    try:
        pr = subprocess.run(cmd, cwd=cwd, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, timeout=timeout)
    except subprocess.TimeoutExpired:
        return None, "timed out after %d s" % timeout
    except OSError as e:
        return None, str(e)
    if pr.returncode != 0:
        err = pr.stderr.decode(errors="replace").strip().splitlines()
        return None, "exit %d%s" % (pr.returncode, (": " + err[0]) if err else "")
    try:
        doc = json.loads(pr.stdout.decode())
    except ValueError as e:
        return None, "output is not JSON (%s)" % e
    doc["_seconds"] = time.time() - t0
    return doc, None


def tools_for(op, repeat, bezclip_cmd, peer_tol=None, surface=False):
    """(label, command or None, why-not) for each tool that answers `op`.

    `repeat` is an int (passes for every tool) or a function label -> passes."""
    occt = os.path.join(BUILD, "occt_bench")
    sisl = os.path.join(BUILD, "sisl_bench")
    passes = repeat if callable(repeat) else (lambda label: repeat)
    tol = ["--tol", repr(peer_tol)] if peer_tol else []
    out = []
    bez = bezclip_cmd if os.path.isabs(bezclip_cmd) else os.path.join(REPO, bezclip_cmd)
    out.append(("bezclip", ([bez, "query", "--repeat", str(passes("bezclip"))], None)
                if os.path.exists(bez) else (None, "not built (%s)" % bezclip_cmd)))
    def peer(label, exe, extra):
        if os.path.exists(exe):
            out.append((label, ([exe] + extra + ["--repeat", str(passes(label))] + tol, None)))
        else:
            out.append((label, (None, "not built (run bench/peers/setup.sh)")))
    if op == "distance" and surface:
        # W3 W4 W5: point (or ball center) to a rational patch; see occt_bench.cpp
        # and sisl_bench.cpp for each call.
        peer("OCCT ProjectPointOnSurf", occt, ["--variant", "proj"])
        peer("OCCT ProjectPointOnSurf + boundary + corners", occt, ["--variant", "proj+ends"])
        peer("OCCT BRepExtrema", occt, ["--variant", "brep"])
        peer("SISL s1954 + corners", sisl, ["--variant", "plain"])
        peer("SISL s1954 + boundary s1953 + corners", sisl, ["--variant", "bounds"])
    elif op == "distance":
        peer("OCCT projector", occt, ["--variant", "proj"])
        peer("OCCT projector + end points", occt, ["--variant", "proj+ends"])
        peer("OCCT BRepExtrema", occt, ["--variant", "brep"])
        peer("SISL s1953 + end points", sisl, [])
    else:
        peer("OCCT Geom2dAPI_InterCurveCurve", occt, [])
        peer("SISL s1371", sisl, [])
    return out


# ---------------------------------------------------------------- checking

def check_distance(res, exp):
    size = exp["bench"]["size"]
    d = res.get("distance") if res else None
    if not isinstance(d, (int, float)) or res.get("error"):
        return {"wrong": 1, "failed": 1}
    return {"wrong": int(abs(d - exp["distance"]) > REL_TOL * size)}


def check_intersect(res, exp, curve, disk):
    size = exp["bench"]["size"]
    tol = REL_TOL * size
    out = {"wrong": 0, "missed": 0, "extra": 0, "off": 0, "dup": 0}
    if res is None or res.get("error") or not isinstance(res.get("points"), list):
        out["wrong"] = 1
        out["failed"] = 1
        out["missed"] = len(exp["points"])
        return out
    ctr, rad = disk["center"], disk["radius"]

    def on_circle(p):
        return abs(dist(p, ctr) - rad) <= tol

    got = []
    for p in res["points"]:
        t = p["param"][0]
        got.append((t, curve_eval(curve, t)))
    got.sort()
    want = [(p["param"][0], p["point"]) for p in exp["points"]]
    zones = [nt["t"] for nt in exp["bench"].get("near_tangent", [])
             if abs(nt["gap"]) <= NEAR_TANGENT * size]
    bad = False

    def in_zone(t):
        return any(abs(t - z) <= ZONE_PARAM for z in zones)

    # near-tangent spots: 0, 1 or 2 points, each on the circle
    for z in zones:
        pts = [g for g in got if abs(g[0] - z) <= ZONE_PARAM]
        on = [g for g in pts if on_circle(g[1])]
        if len(on) < len(pts):
            out["extra"] += len(pts) - len(on)
            bad = True
        # more than 2 points on the circle at one tangency: the same root
        # reported more than once
        out["dup"] += max(0, len(on) - 2)
    got = [g for g in got if not in_zone(g[0])]
    want = [w for w in want if not in_zone(w[0])]

    # duplicates elsewhere
    kept = []
    for g in got:
        if kept and dist(g[1], kept[-1][1]) <= tol:
            out["dup"] += 1
        else:
            kept.append(g)

    # match expected crossings to reported points by position
    used = [False] * len(kept)
    unmatched = []
    for wt, wp in want:
        best, bi = None, -1
        for i, (gt, gp) in enumerate(kept):
            if used[i]:
                continue
            dd = dist(gp, wp)
            if best is None or dd < best:
                best, bi = dd, i
        if best is not None and best <= tol:
            used[bi] = True
        else:
            unmatched.append((wt, wp))
    for wt, wp in unmatched:
        # reported, but off: an unused point close in parameter
        cand = [i for i, (gt, gp) in enumerate(kept)
                if not used[i] and abs(gt - wt) <= ZONE_PARAM]
        if cand:
            i = min(cand, key=lambda i: abs(kept[i][0] - wt))
            used[i] = True
            out["off"] += 1
        else:
            out["missed"] += 1
    out["extra"] += used.count(False)
    if bad or out["missed"] or out["extra"] or out["off"]:
        out["wrong"] = 1
    return out


def merge_timings(docs):
    """Set docs[0]'s stats.micros to the per-query median over all docs."""
    per = {}
    for d in docs:
        for r in d.get("results", []):
            m = (r.get("stats") or {}).get("micros")
            if isinstance(m, (int, float)):
                per.setdefault(r.get("id"), []).append(m)
    for r in docs[0].get("results", []):
        if r.get("id") in per and isinstance(r.get("stats"), dict):
            r["stats"]["micros"] = statistics.median(per[r["id"]])


def pctl(xs, q):
    xs = sorted(xs)
    if not xs:
        return float("nan")
    k = max(0, min(len(xs) - 1, int(math.ceil(q * len(xs))) - 1))
    return xs[k]


def evaluate(doc, wl, expected):
    """Per-tool summary of one workload."""
    shapes = wl["shapes"]
    by_id = {r["id"]: r for r in doc.get("results", [])}
    tot = {"wrong": 0, "missed": 0, "extra": 0, "off": 0, "dup": 0, "failed": 0}
    micros, subdiv = [], []
    wrong_ids = []
    for q, e in zip(wl["queries"], expected["results"]):
        r = by_id.get(q["id"])
        if q["op"] == "distance":
            c = check_distance(r, e)
        else:
            c = check_intersect(r, e, curve_of(shapes[q["a"]]), shapes[q["b"]])
        for k, v in c.items():
            tot[k] = tot.get(k, 0) + v
        if c.get("wrong") or c.get("dup"):
            wrong_ids.append((q["id"], c))
        st = (r or {}).get("stats") or {}
        if isinstance(st.get("micros"), (int, float)):
            micros.append(st["micros"])
        if isinstance(st.get("subdivisions"), (int, float)):
            subdiv.append(st["subdivisions"])
    return {
        "tot": tot,
        "median": statistics.median(micros) if micros else float("nan"),
        "p90": pctl(micros, 0.9),
        "n_timed": len(micros),
        "sub_med": statistics.median(subdiv) if subdiv else None,
        "sub_max": max(subdiv) if subdiv else None,
        "wrong_ids": wrong_ids,
        "peer": doc.get("peer"),
    }


# ---------------------------------------------------------------- report

def fmt_us(x):
    if x != x:
        return "—"
    return "%.1f" % x if x < 100 else "%.0f" % x


def kind_of(qid):
    return qid.split("-", 3)[-1] if qid.count("-") >= 3 else qid


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--workloads", default="w1,w2,w6",
                    help="comma list of workload keys (%s)" % ",".join(WORKLOAD_FILES))
    ap.add_argument("--out", help="also write the markdown report to this file")
    ap.add_argument("--dir", default=default_workload_dir(),
                    help="folder of the workload documents (default: %(default)s)")
    ap.add_argument("--repeat", type=int, default=9,
                    help="passes over each query set for the peers' median timing")
    ap.add_argument("--runs", type=int, default=5,
                    help="processes per tool and workload; per-query time = median over them")
    ap.add_argument("--slow-tools", default="BRepExtrema",
                    help="comma list of label substrings naming the slow peers that "
                         "--slow-repeat / --slow-runs apply to (default: %(default)s)")
    ap.add_argument("--slow-repeat", type=int,
                    help="passes inside a run for the slow peers (default: --repeat)")
    ap.add_argument("--slow-runs", type=int,
                    help="processes per workload for the slow peers (default: --runs); "
                         "they take part in the first N rounds of the round-robin")
    ap.add_argument("--bezclip", default="target/release/bezclip",
                    help="bezclip binary, relative to the repository root")
    ap.add_argument("--peer-tol", type=float,
                    help="tolerance handed to the peers (OCCT InterCurveCurve tol, SISL "
                         "aepsge); default: each document's tolerance")
    ap.add_argument("--details", action="store_true",
                    help="list the wrong answers of each tool by query kind")
    ap.add_argument("--keep", help="folder to save every tool's raw output JSON in")
    a = ap.parse_args()

    slow_keys = [x.strip() for x in a.slow_tools.split(",") if x.strip()]

    def is_slow(label):
        return any(x in label for x in slow_keys)

    slow_repeat = a.slow_repeat if a.slow_repeat else a.repeat
    slow_runs = a.slow_runs if a.slow_runs else a.runs

    def passes(label):
        return slow_repeat if is_slow(label) else a.repeat

    keys = [k.strip() for k in a.workloads.split(",") if k.strip()]
    for k in keys:
        if k not in WORKLOAD_FILES:
            sys.exit("unknown workload %r (known: %s)" % (k, ", ".join(WORKLOAD_FILES)))
    if a.keep:
        os.makedirs(a.keep, exist_ok=True)

    lines = []
    notes = []
    details = []
    lines.append("| workload | tool | median µs | p90 µs | wrong | missed | extra | off | dup "
                 "| subdiv median | subdiv max | median / bezclip |")
    lines.append("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for k in keys:
        base = WORKLOAD_FILES[k]
        path = os.path.join(a.dir, base + ".json")
        epath = os.path.join(a.dir, base + ".expected.json")
        with open(path) as f:
            wl = json.load(f)
        with open(epath) as f:
            expected = json.load(f)
        n = len(wl["queries"])
        op = wl["queries"][0]["op"]
        surface = any(sh.get("type") in ("bezier_surface", "nurbs_surface")
                      for sh in wl["shapes"].values())
        rows = []
        bez_median = None
        tools = []
        for label, (cmd, why) in tools_for(op, passes, a.bezclip, a.peer_tol, surface):
            if cmd is None:
                msg = "%s: %s" % (label, why)
                if msg not in notes:
                    notes.append(msg)
                print("[%s] %s" % (k, msg), file=sys.stderr)
            else:
                tools.append((label, cmd))
        # Round-robin over the tools, a.runs times: a small shared machine has
        # slow spells of a second or so, and spacing out each tool's runs lets
        # the per-query median over runs drop them. Answers come from run 1.
        runs = {label: [] for label, _ in tools}
        failed = {}
        for r in range(max(1, a.runs)):
            for label, cmd in tools:
                if label in failed:
                    continue
                if is_slow(label) and r >= max(1, slow_runs):
                    continue
                print("[%s] run %d: %s ..." % (k, r + 1, label), file=sys.stderr)
                doc, err = run_tool(cmd + [path], cwd=REPO)
                if doc is None:
                    failed[label] = err
                else:
                    runs[label].append(doc)
        for label, _ in tools:
            if label in failed:
                notes.append("%s on %s: failed (%s)" % (label, k, failed[label]))
                print("[%s] %s failed: %s" % (k, label, failed[label]), file=sys.stderr)
                continue
            merge_timings(runs[label])
            doc = runs[label][0]
            if a.keep:
                safe = "".join(ch if ch.isalnum() else "_" for ch in label)
                with open(os.path.join(a.keep, "%s_%s.json" % (k, safe)), "w") as f:
                    json.dump(doc, f)
            ev = evaluate(doc, wl, expected)
            if label == "bezclip":
                bez_median = ev["median"]
            rows.append((label, ev))
            if ev["n_timed"] < n:
                notes.append("%s on %s: %d of %d results carry stats.micros"
                             % (label, k, ev["n_timed"], n))
            if ev["tot"].get("failed"):
                notes.append("%s on %s: %d queries gave no answer (counted wrong)"
                             % (label, k, ev["tot"]["failed"]))
            if a.details and ev["wrong_ids"]:
                by_kind = {}
                for qid, c in ev["wrong_ids"]:
                    by_kind.setdefault(kind_of(qid), []).append(qid)
                details.append("- %s, %s: " % (k, label) + "; ".join(
                    "%s: %d (e.g. %s)" % (kd, len(v), v[0]) for kd, v in sorted(by_kind.items())))
        for label, ev in rows:
            t = ev["tot"]
            inter = op == "intersect"
            if is_slow(label) and (slow_runs != a.runs or slow_repeat != a.repeat):
                label += " (%d runs × %d passes)" % (len(runs[label]), slow_repeat)
            ratio = "—"
            if bez_median and bez_median == bez_median and bez_median > 0:
                ratio = "%.2f" % (ev["median"] / bez_median)
            lines.append("| %s | %s | %s | %s | %d | %s | %s | %s | %s | %s | %s | %s |" % (
                k.upper(), label, fmt_us(ev["median"]), fmt_us(ev["p90"]), t["wrong"],
                t["missed"] if inter else "—", t["extra"] if inter else "—",
                t["off"] if inter else "—", t["dup"] if inter else "—",
                "—" if ev["sub_med"] is None else "%g" % ev["sub_med"],
                "—" if ev["sub_max"] is None else "%g" % ev["sub_max"],
                ratio))

    head = ["# bezclip vs peers", "",
            "Wrong answers out of each workload's queries (1,000 each); medians and p90 of the "
            "per-query wall time in µs (each query: median over %d runs of each tool; the "
            "peers take a median of %d passes inside a run, and bezclip the same with "
            "`query --repeat`). Peer tolerance: %s."
            % (a.runs, a.repeat, "%g" % a.peer_tol if a.peer_tol else "the document's")
            + ("" if (slow_runs, slow_repeat) == (a.runs, a.repeat) else
               " Slow peers (%s): %d runs × %d passes, marked in their rows."
               % (", ".join(slow_keys), slow_runs, slow_repeat))
            + (" W5 (ball to patch): every peer answers the distance from the ball's "
               "center to the patch minus the radius (0 when negative), as FORMAT.md's "
               "`distance` op defines it." if "w5" in keys else ""), ""]
    report = head + lines
    if notes:
        report += [""] + ["- " + x for x in notes]
    if details:
        report += ["", "Answers that are wrong or carry duplicates, by query kind:", ""] + details
    text = "\n".join(report) + "\n"
    sys.stdout.write(text)
    if a.out:
        with open(a.out, "w") as f:
            f.write(text)


if __name__ == "__main__":
    main()

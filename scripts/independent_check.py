#!/usr/bin/env python3
"""Independent check of a pool run directory, outside the project's code.

From trajectory.csv (x, y, heading of each vessel) and the hull box, it computes
exact box-box distances in plain Python (vertex-edge distances; a separating-axis
test for overlap) and checks the run's summary.json and contacts.csv:

1. no pair minimum in the summary lies above the exact distance of a recorded sample;
   no unlisted pair comes within the report distance;
2. every contact contains a recorded moment with distance 0 (when the trajectory is
   sampled at the physics rate), and every recorded touching moment lies in a contact;
3. omega_dot agrees with the forward difference of omega over the final window.

Usage: independent_check.py RUN_DIR LENGTH WIDTH
"""
import csv, json, math, sys
from collections import defaultdict


def corners(x, y, psi, L, W):
    c, s = math.cos(psi), math.sin(psi)
    out = []
    for a, b in ((L / 2, W / 2), (-L / 2, W / 2), (-L / 2, -W / 2), (L / 2, -W / 2)):
        out.append((x + c * a - s * b, y + s * a + c * b))
    return out


def seg_point(p, a, b):
    ax, ay = b[0] - a[0], b[1] - a[1]
    t = ((p[0] - a[0]) * ax + (p[1] - a[1]) * ay) / (ax * ax + ay * ay)
    t = max(0.0, min(1.0, t))
    return math.hypot(p[0] - a[0] - t * ax, p[1] - a[1] - t * ay)


def overlap(P, Q):
    for A, B in ((P, Q), (Q, P)):
        for i in range(4):
            a, b = A[i], A[(i + 1) % 4]
            n = (b[1] - a[1], a[0] - b[0])
            pa = [n[0] * p[0] + n[1] * p[1] for p in A]
            pb = [n[0] * p[0] + n[1] * p[1] for p in B]
            if max(pa) < min(pb) or max(pb) < min(pa):
                return False
    return True


def box_distance(P, Q):
    if overlap(P, Q):
        return 0.0
    d = math.inf
    for A, B in ((P, Q), (Q, P)):
        for p in A:
            for i in range(4):
                d = min(d, seg_point(p, B[i], B[(i + 1) % 4]))
    return d


def main():
    run, L, W = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
    summary = json.load(open(f"{run}/summary.json"))
    sf = summary["safety"]
    rows = list(csv.DictReader(open(f"{run}/trajectory.csv")))
    by_t = defaultdict(dict)
    for r in rows:
        by_t[float(r["t"])][int(r["robot"])] = r
    times = sorted(by_t)
    n = len(by_t[times[0]])
    listed = {tuple(p["pair"]): p["min_clearance_m"] for p in sf["pairs"]}
    report = 0.5
    contacts = list(csv.DictReader(open(f"{run}/contacts.csv")))
    bad_min = bad_unlisted = touching_outside = 0
    touched_in = [False] * len(contacts)
    worst = 0.0
    for t in times:
        boxes = {i: corners(float(r["x"]), float(r["y"]), float(r["heading"]), L, W) for i, r in by_t[t].items()}
        for a in range(1, n + 1):
            for b in range(a + 1, n + 1):
                d = box_distance(boxes[a], boxes[b])
                if (a, b) in listed:
                    if listed[(a, b)] > d + 1e-9:
                        bad_min += 1
                        worst = max(worst, listed[(a, b)] - d)
                elif d < report - 1e-9:
                    bad_unlisted += 1
                if d == 0.0:
                    inside = False
                    for k, c in enumerate(contacts):
                        if c["kind"] == "hull" and {int(c["a"]), int(c["b"])} == {a, b}:
                            end = float(c["end"]) if c["end"] else math.inf
                            if float(c["start"]) - 1e-9 <= t < end - 1e-9:
                                inside = True
                                touched_in[k] = True
                    touching_outside += not inside
    hull_contacts = [k for k, c in enumerate(contacts) if c["kind"] == "hull"]
    untouched = [k for k in hull_contacts if not touched_in[k]]
    # omega_dot against the forward difference of omega over the final window
    t_end = times[-1]
    win = [t for t in times if t >= t_end - 5.0]
    err = 0.0
    for t0, t1 in zip(win, win[1:]):
        for i in by_t[t0]:
            fd = (float(by_t[t1][i]["omega"]) - float(by_t[t0][i]["omega"])) / (t1 - t0)
            err = max(err, abs(fd - float(by_t[t0][i]["omega_dot"])))
    print(f"{run}: {len(times)} samples, {n} vessels")
    print(f"  pair minima above an exact sample distance: {bad_min} (worst excess {worst:.3e} m)")
    print(f"  unlisted pairs within {report} m: {bad_unlisted}")
    print(f"  touching samples outside a contact: {touching_outside}")
    print(f"  hull contacts: {len(hull_contacts)}, without a touching sample: {len(untouched)}")
    print(f"  max |omega_dot - forward difference of omega| over the final 5 s: {err:.3e}")
    ok = bad_min == 0 and bad_unlisted == 0 and touching_outside == 0 and err < 1e-3
    sys.exit(0 if ok else 1)


main()

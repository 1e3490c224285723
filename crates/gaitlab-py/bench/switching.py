"""Measures a gait-switching episode against issue 26's targets (docs/future-work.md).

Reads the folder `gaitlab simulate --config configs/gait-switching.toml --out DIR` writes
(trajectory.csv, events.csv) and, for each gait of the episode, a folder of that gait run
alone (`--alone GAIT=DIR`, the same timing, started on the reference), and prints for every
switch: its transition (from the earliest touchdown of the cycle before the switch to the
latest touchdown of the switch's cycle), the mean velocity there against the slower gait's
steady velocity (target: 80% or more), the longest time the power stays above twice the
faster gait's steady power (target: at most 0.1 s), and each gait's steady velocity after the
switch (whole cycles before the next transition) against the same gait alone (within 5%).

    python crates/gaitlab-py/bench/switching.py DIR --alone tripod=A --alone tetrapod=B ...

Standard library only.
"""

import argparse
import bisect
import csv
import pathlib

GAITS = {"tripod": 2, "tetrapod": 3, "wave": 6, "ripple": 6, "pronk": 1}


def trajectory(folder):
    rows = list(csv.DictReader(open(pathlib.Path(folder) / "trajectory.csv")))
    cols = {k: [float(r[k]) for r in rows] for k in ("t", "x", "power", "body_clearance")}
    return cols


def mean_velocity(tr, t0, t1):
    t = tr["t"]
    a, b = bisect.bisect_left(t, t0), min(bisect.bisect_left(t, t1), len(t) - 1)
    return (tr["x"][b] - tr["x"][a]) / (t[b] - t[a])


def mean_power(tr, t0, t1):
    t, p = tr["t"], tr["power"]
    a, b = bisect.bisect_left(t, t0), min(bisect.bisect_left(t, t1), len(t) - 1)
    energy = sum(p[i] * (t[i + 1] - t[i]) for i in range(a, b))
    return energy / (t[b] - t[a])


def longest_above(tr, t0, t1, limit):
    """The longest span of [t0, t1] in which the power stays above `limit` (s)."""
    t, p = tr["t"], tr["power"]
    longest, since, at = 0.0, None, t0
    for i in range(bisect.bisect_left(t, t0), bisect.bisect_left(t, t1)):
        if p[i] > limit:
            since = t[i] if since is None else since
            if t[i] - since > longest:
                longest, at = t[i] - since, since
        else:
            since = None
    return longest, at


def cycles(folder):
    """{cycle: (gait index, [liftoff_s], [touchdown_s])} of the schedule that ran."""
    out = {}
    for r in csv.DictReader(open(pathlib.Path(folder) / "events.csv")):
        k = int(r["cycle"])
        g, lo, td = out.setdefault(k, (int(r["gait"]), [], []))
        lo.append(float(r["liftoff_s"]))
        td.append(float(r["touchdown_s"]))
    return out


def steady(tr, cycle_s, t0, t1):
    """Velocity and power over the whole cycles that end at t1 and start after t0."""
    n = int((t1 - t0) // cycle_s)
    if n < 1:
        return None
    start = t1 - n * cycle_s
    return mean_velocity(tr, start, t1), mean_power(tr, start, t1), n


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run")
    ap.add_argument("--alone", action="append", default=[], metavar="GAIT=DIR")
    ap.add_argument("--gaits", required=True, help="the episode's gaits in order, comma-separated")
    ap.add_argument("--cycle-unit", type=float, default=0.8, help="tau_f + tau_Delta (s)")
    args = ap.parse_args()
    tr = trajectory(args.run)
    end_s = tr["t"][-1]
    names = args.gaits.split(",")
    alone = {}
    for item in args.alone:
        gait, folder = item.split("=")
        a = trajectory(folder)
        cyc = GAITS[gait] * args.cycle_unit
        v, p, _ = steady(a, cyc, 4.0, a["t"][-1] - 1.0)
        alone[gait] = (v, p)
        print(f"{gait} alone: {v:.4f} m/s, {p:.1f} W")
    cs = cycles(args.run)
    switches = [k for k in sorted(cs) if k - 1 in cs and cs[k][0] != cs[k - 1][0]]
    spans = [(min(cs[k - 1][2]), max(cs[k][2])) for k in switches]
    print(f"body clearance, least: {min(tr['body_clearance']) * 1000:.1f} mm")
    for j, (k, (a, b)) in enumerate(zip(switches, spans)):
        old, new = names[cs[k - 1][0]], names[cs[k][0]]
        slow = min(alone[old][0], alone[new][0])
        fast_p = max(alone[old][1], alone[new][1])
        v = mean_velocity(tr, a, b)
        above, at = longest_above(tr, a, b, 2 * fast_p)
        print(
            f"{old} -> {new} (cycle {k}) [{a:.2f}, {b:.2f}] s: velocity {v:.4f} m/s = "
            f"{100 * v / slow:.0f}% of the slower's (>= 80%); mean power {mean_power(tr, a, b):.1f} W; "
            f"above 2x {fast_p:.1f} W for {above:.3f} s at most (<= 0.1 s; from {at:.2f} s)"
        )
        until = spans[j + 1][0] if j + 1 < len(spans) else end_s
        s = steady(tr, GAITS[new] * args.cycle_unit, b, until)
        if s is None:
            print(f"  {new} after the switch: no whole cycle before {until:.2f} s")
            continue
        sv, sp, n = s
        print(
            f"  {new} after the switch ({n} cycles to {until:.2f} s): {sv:.4f} m/s, {sp:.1f} W; "
            f"{100 * (sv / alone[new][0] - 1):+.1f}% against alone (within 5%)"
        )


if __name__ == "__main__":
    main()

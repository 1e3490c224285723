"""The coarse grid of the 4-D timing task's reference search (a benchmark, not a test).

Every constant policy (phi_l, phi_t, tau_f, tau_Delta) of a grid over configs/exp1-timing.toml's
box, phi_t <= phi_l - 0.02, simulated by `gaitlab simulate` from the nominal start (the
experiment's integrator and model), scored as the experiment scores it: the mean velocity
over the reward's x_dot_max (0.5 m/s) where the body stays 15 mm clear of the ground, the
penalty (-1) where it does not. `--refine K` then searches around the K best points a grid
of a quarter of the coarse spacing (5 x 5 x 3 x 3 points each, within the box), and
`--around` around given points (the learners' best). Prints the best points: the grid finds
where the timing's optimum is (the box's fast corner), and the landscape of the two angles
there (configs/exp1-timing-corner.toml, on a fine grid) gives the reference best;
docs/learning.md ("The gait's timing learned too") has both.

    python3 crates/gaitlab-py/bench/timing_grid.py target/release/gaitlab --refine 5 \
        [--around 0.961,0.383,0.4,0.1 ...] [--out grid.csv]
"""

import argparse
import concurrent.futures as futures
import itertools
import json
import os
import subprocess

PHI_L = [0.25 * i for i in range(9)]  # 0 .. 2 rad
PHI_T = [-1.5 + 0.2875 * i for i in range(9)]  # -1.5 .. 0.8 rad
TAU_F = [0.4, 0.5, 0.6, 0.7, 0.8]  # s
TAU_D = [0.1, 0.15, 0.2, 0.25, 0.3]  # s
MARGIN_M, X_DOT_MAX, PENALTY = 0.015, 0.5, -1.0
BOX = [(0.0, 2.0), (-1.5, 0.8), (0.4, 0.8), (0.1, 0.3)]  # configs/exp1-timing.toml's bounds
STEP = [0.25, 0.2875, 0.1, 0.05]  # the coarse grid's spacing


def around(point):
    """The finer grid around `point`: a quarter of the spacing, within the box."""
    axes = []
    for i, (x, (lo, hi)) in enumerate(zip(point, BOX)):
        n = 2 if i < 2 else 1
        axes.append(sorted({min(hi, max(lo, round(x + k * STEP[i] / 4, 6))) for k in range(-n, n + 1)}))
    return [q for q in itertools.product(*axes) if q[1] <= q[0] - 0.02]


def timed_return(summary) -> float:
    """The timing task's score of one episode's summary (`gaitlab simulate --json`, or
    `gaitlab.simulate`): the mean velocity over X_DOT_MAX where the body stays MARGIN_M clear
    of the ground, else the penalty."""
    clear = not summary["body_touched"] and summary["min_body_clearance"] >= MARGIN_M
    return summary["mean_velocity"] / X_DOT_MAX if clear else PENALTY


def score(binary, point):
    phi_l, phi_t, tau_f, tau_d = point
    out = subprocess.run(
        [binary, "simulate", "--json", f"--phi-l={phi_l}", f"--phi-t={phi_t}",
         f"--flight-time={tau_f}", f"--double-stance={tau_d}"],
        capture_output=True, text=True)
    if out.returncode != 0:
        return point, None, None
    d = json.loads(out.stdout)
    return point, timed_return(d), d["min_body_clearance"]


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("binary")
    p.add_argument("--out", default=None, help="a CSV of every point")
    p.add_argument("--jobs", type=int, default=os.cpu_count())
    p.add_argument("--refine", type=int, default=0, help="refine around the K best points")
    p.add_argument("--around", nargs="*", default=[], metavar="PHI_L,PHI_T,TAU_F,TAU_D",
                   help="refine around these points too (e.g. the learners' best)")
    args = p.parse_args()
    grid = itertools.product(PHI_L, PHI_T, TAU_F, TAU_D)
    points = [tuple(round(x, 6) for x in q) for q in grid if q[1] <= q[0] - 0.02]
    with futures.ThreadPoolExecutor(args.jobs) as pool:
        rows = list(pool.map(lambda q: score(args.binary, q), points))
        best = sorted((r for r in rows if r[1] is not None), key=lambda r: -r[1])[: args.refine]
        best += [(tuple(float(x) for x in a.split(",")), None, None) for a in args.around]
        seen = set(points)
        finer = [q for b in best for q in around(b[0]) if not (q in seen or seen.add(q))]
        rows += list(pool.map(lambda q: score(args.binary, q), finer))
        points += finer
    if args.out:
        with open(args.out, "w") as f:
            f.write("phi_l,phi_t,tau_f,tau_delta,return,min_body_clearance_m\n")
            for (a, b, c, d), v, m in rows:
                f.write(f"{a},{b},{c},{d},{'' if v is None else v},{'' if m is None else m}\n")
    ranked = sorted((r for r in rows if r[1] is not None), key=lambda r: -r[1])
    print(f"{len(points)} points, {sum(r[1] is None for r in rows)} failed; the best ten:")
    for (a, b, c, d), v, m in ranked[:10]:
        print(f"  phi_l {a:.3f} phi_t {b:.4f} tau_f {c:.2f} tau_Delta {d:.2f}: return {v:.4f}, clearance {1e3 * m:.1f} mm")


if __name__ == "__main__":
    main()

"""Convergence of the shedding foil in the shedding interval, for each placement rule.

Fig. 2 scenario (Kelly family, r_c = 1, k = 0.7391..., from rest, theta_d = 0.3,
kp = 12, camber_max = 0.3, sign +1), RK4 with dt = shedding interval.  For every
placement rule and interval the script records the final centroid speed, the
mean centroid speed over the last third of the run, the heading history, the
number of removed vortices and the wall time; it prints a Markdown table with
Richardson estimates from the three finest intervals and, with ``--json``,
writes the raw numbers.

    python benchmarks/foil_convergence.py --t-final 6 --json foil_convergence.json
    python benchmarks/foil_convergence.py --intervals 0.00125 --placements mason mg --json fine.json
    python benchmarks/foil_convergence.py --merge foil_convergence.json fine.json

Run it with ``NUMBA_NUM_THREADS=1`` when several copies share the cores.
"""
from __future__ import annotations

import argparse
import json
import math
import time

import numpy as np

from headway.simulation.foil import simulate_foil

PLACEMENTS = ("mason", "radial", "convective", "mg")
INTERVALS = (0.02, 0.01, 0.005, 0.0025)


def run(placement: str, interval: float, t_final: float, output_dt: float = 0.1) -> dict:
    t0 = time.perf_counter()
    r = simulate_foil(family="kelly", r_c=1.0, kp=12.0, heading=0.3, camber_max=0.3, sign=1,
                      placement=placement, shedding_interval=interval, dt=interval, t_final=t_final,
                      output_dt=output_dt)
    wall = time.perf_counter() - t0
    t = r.t
    window = t >= t_final * 2 / 3
    return dict(placement=placement, interval=interval, status=r.status, reason=r.reason,
                wall_s=wall, t=t.tolist(), theta=r["theta"].tolist(), speed=r["speed"].tolist(),
                final_speed=r.final("speed"), mean_speed=float(np.mean(r["speed"][window])) if r.completed
                else math.nan, final_theta=r.final("theta"), n_removed=int(r["n_removed"][-1]),
                n_vortices=int(r["n_vortices"][-1]))


def richardson(f_values):
    """Observed order and limit from the three finest of values at h, h/2, h/4.

    Returns NaN for both when the differences do not shrink monotonically
    (``0 < d2/d1 < 1`` fails): the sequence is then not in its asymptotic range.
    """
    f1, f2, f3 = f_values[-3:]
    d1, d2 = f1 - f2, f2 - f3
    if d1 == 0 or not 0 < d2 / d1 < 1:
        return math.nan, math.nan
    p = math.log(d1 / d2) / math.log(2.0)
    return p, f3 + (f3 - f2) / (2.0**p - 1.0)


def heading_gap(a: dict, b: dict) -> float:
    n = min(len(a["theta"]), len(b["theta"]))
    return float(np.max(np.abs(np.asarray(a["theta"][:n]) - np.asarray(b["theta"][:n]))))


def table(results: list[dict]) -> str:
    lines = ["| placement | interval | status | final speed | mean speed (last third) | final theta | "
             "max heading gap to next | removed | wall (s) |", "|---|---|---|---|---|---|---|---|---|"]
    summary = []
    for pl in dict.fromkeys(r["placement"] for r in results):
        rows = sorted([r for r in results if r["placement"] == pl], key=lambda r: -r["interval"])
        for i, r in enumerate(rows):
            gap = heading_gap(r, rows[i + 1]) if i + 1 < len(rows) else math.nan
            lines.append(f"| {pl} | {r['interval']:g} | {r['status']} | {r['final_speed']:.4f} | "
                         f"{r['mean_speed']:.4f} | {r['final_theta']:.4f} | {gap:.4f} | {r['n_removed']} | "
                         f"{r['wall_s']:.1f} |")
        ok = [r for r in rows if r["status"] == "completed"]
        if len(ok) >= 3:
            fin = [r["final_speed"] for r in ok]
            mean = [r["mean_speed"] for r in ok]
            p, lim = richardson(fin)
            pm, limm = richardson(mean)
            spread = (max(fin[-3:]) - min(fin[-3:])) / fin[-1] * 100
            summary.append(f"| {pl} | {ok[-1]['interval']:g} | {p:.2f} | {lim:.4f} | {spread:.2f} % | "
                           f"{pm:.2f} | {limm:.4f} |")
    out = "\n".join(lines)
    if summary:
        out += ("\n\n| placement | finest interval | order (final speed) | Richardson limit | "
                "spread of the 3 finest final speeds | order (mean speed) | limit (mean speed) |\n"
                "|---|---|---|---|---|---|---|\n" + "\n".join(summary))
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--t-final", type=float, default=6.0)
    ap.add_argument("--placements", nargs="+", default=list(PLACEMENTS))
    ap.add_argument("--intervals", nargs="+", type=float, default=list(INTERVALS))
    ap.add_argument("--json", default=None, help="write the raw results here")
    ap.add_argument("--merge", nargs="+", default=None,
                    help="do not run: print the table of these JSON result files together")
    args = ap.parse_args(argv)
    if args.merge:
        results = []
        for name in args.merge:
            with open(name) as fh:
                results.extend(json.load(fh))
        print(table(results))
        return
    results = []
    for pl in args.placements:
        for h in args.intervals:
            r = run(pl, h, args.t_final)
            results.append(r)
            print(f"{pl:>10} {h:<7g} {r['status']:>9} final speed {r['final_speed']:.4f} "
                  f"theta {r['final_theta']:.4f} removed {r['n_removed']} wall {r['wall_s']:.1f} s", flush=True)
            if args.json:
                with open(args.json, "w") as fh:
                    json.dump(results, fh)
    print()
    print(table(results))


if __name__ == "__main__":
    main()

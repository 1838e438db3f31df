"""Convergence of the shedding foil in the shedding interval, for each placement rule.

Fig. 2 scenario (Kelly family, r_c = 1, k = 0.7391..., from rest, theta_d = 0.3,
kp = 12, camber_max = 0.3, sign +1), RK4 with dt = shedding interval.  For every
placement rule (and removal rule) and interval the script records the heading
and centroid-speed histories (every 0.1), the number of removed vortices and the
wall time.  The table reports the final (instantaneous) speed, the mean speed
over the last ``--window`` time units, the largest heading gap to the next
finer interval, and Richardson estimates (observed order, limit) from the three
finest intervals, with the distance of the Delta t = 0.005 value from the limit
(the acceptance criterion asks for < 3 %).  ``--json`` writes the raw results.

    python benchmarks/foil_convergence.py --t-final 20 --placements mason mg --json t20.json
    python benchmarks/foil_convergence.py --t-final 20 --placements mason --removal merge --json merge.json
    python benchmarks/foil_convergence.py --t-final 20 --placements mason --intervals 0.005 \
        --theta0 1e-12 2e-12 3e-12 --json noise.json       # round-off-sensitivity ensemble
    python benchmarks/foil_convergence.py --merge t20.json merge.json --window 2

Run one process per core with ``NUMBA_NUM_THREADS=1`` when several copies share the cores.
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


def run(placement: str, interval: float, t_final: float, output_dt: float = 0.1, removal: str = "delete",
        theta0: float = 0.0) -> dict:
    t0 = time.perf_counter()
    r = simulate_foil(family="kelly", r_c=1.0, kp=12.0, heading=0.3, camber_max=0.3, sign=1, theta=theta0,
                      placement=placement, shedding_interval=interval, dt=interval, t_final=t_final,
                      output_dt=output_dt, removal=removal)
    wall = time.perf_counter() - t0
    t = r.t
    window = t >= t_final * 2 / 3
    return dict(placement=placement, removal=removal, theta0=theta0, interval=interval, status=r.status,
                reason=r.reason,
                wall_s=wall, t=t.tolist(), theta=r["theta"].tolist(), speed=r["speed"].tolist(),
                final_speed=r.final("speed"), mean_speed=float(np.mean(r["speed"][window])) if r.completed
                else math.nan, final_theta=r.final("theta"), n_removed=int(r["n_removed"][-1]),
                removed_t=r["removed_t"].tolist(), removed_gamma=r["removed_gamma"].tolist(),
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


def metrics(r: dict, window: float) -> tuple[float, float]:
    """Final (instantaneous) centroid speed and its mean over the last ``window`` time units."""
    t, v = np.asarray(r["t"]), np.asarray(r["speed"])
    if r["status"] != "completed" or t.size == 0:
        return math.nan, math.nan
    w = t >= t[-1] - window - 1e-9
    return float(v[-1]), float(np.trapezoid(v[w], t[w]) / (t[w][-1] - t[w][0]))


def _key(r: dict) -> str:
    key = r["placement"] + ("" if r.get("removal", "delete") == "delete" else f" ({r['removal']})")
    return key + (f" θ0 = {r['theta0']:g}" if r.get("theta0", 0.0) else "")


def table(results: list[dict], window: float = 2.0, default: float = 0.005) -> str:
    # the latest result of each (rule, removal, interval) wins
    latest = {}
    for r in results:
        latest[(_key(r), r["interval"])] = r
    results = list(latest.values())
    t_end = max(r["t"][-1] for r in results)
    lines = [f"| placement | interval | final speed | mean speed [{max(t_end - window, 0):g}, {t_end:g}] | final θ | "
             "heading gap to next | removed | wall (s) |", "|---|---|---|---|---|---|---|---|"]
    summary = []
    for key in dict.fromkeys(_key(r) for r in results):
        rows = sorted([r for r in results if _key(r) == key], key=lambda r: -r["interval"])
        for i, r in enumerate(rows):
            fin, mean = metrics(r, window)
            gap = heading_gap(r, rows[i + 1]) if i + 1 < len(rows) else math.nan
            lines.append(f"| {key} | {r['interval']:g} | {fin:.4f} | {mean:.4f} | {r['final_theta']:.4f} | "
                         + ("—" if math.isnan(gap) else f"{gap:.4f}") + f" | {r['n_removed']} | {r['wall_s']:.0f} |")
        ok = [r for r in rows if r["status"] == "completed"]
        if len(ok) >= 3:
            used = ", ".join(f"{r['interval']:g}" for r in ok[-3:])
            cells = []
            for k in (0, 1):
                vals = [metrics(r, window)[k] for r in ok]
                p, lim = richardson(vals)
                dflt = [metrics(r, window)[k] for r in ok if abs(r["interval"] - default) < 1e-12]
                if math.isnan(lim):
                    diffs = ", ".join(f"{b - a:+.4f}" for a, b in zip(vals[-3:], vals[-2:]))
                    cells += [f"— (differences {diffs})", "—", "—"]
                else:
                    off = f"{abs(dflt[0] - lim) / lim * 100:.1f} %" if dflt else "—"
                    cells += [f"{p:.2f}", f"{lim:.4f}", off]
            summary.append(f"| {key} | {used} | " + " | ".join(cells) + " |")
    out = "\n".join(lines)
    if summary:
        out += ("\n\n| placement | intervals | p (final) | limit (final) | Δt = 0.005 vs limit | "
                "p (mean) | limit (mean) | Δt = 0.005 vs limit |\n|---|---|---|---|---|---|---|---|\n"
                + "\n".join(summary))
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--t-final", type=float, default=6.0)
    ap.add_argument("--placements", nargs="+", default=list(PLACEMENTS))
    ap.add_argument("--intervals", nargs="+", type=float, default=list(INTERVALS))
    ap.add_argument("--removal", default="delete", choices=("delete", "merge"))
    ap.add_argument("--theta0", nargs="+", type=float, default=[0.0],
                    help="initial headings (rad): tiny values give a round-off-sensitivity ensemble")
    ap.add_argument("--window", type=float, default=2.0, help="mean speed over the last WINDOW time units")
    ap.add_argument("--json", default=None, help="write the raw results here")
    ap.add_argument("--merge", nargs="+", default=None,
                    help="do not run: print the table of these JSON result files together")
    args = ap.parse_args(argv)
    if args.merge:
        results = []
        for name in args.merge:
            with open(name) as fh:
                results.extend(json.load(fh))
        print(table(results, args.window))
        return
    results = []
    for pl in args.placements:
        for h in args.intervals:
            for th0 in args.theta0:
                r = run(pl, h, args.t_final, removal=args.removal, theta0=th0)
                results.append(r)
                print(f"{pl:>10} {h:<7g} θ0 {th0:<6g} {r['status']:>9} final speed {r['final_speed']:.4f} "
                      f"theta {r['final_theta']:.4f} removed {r['n_removed']} wall {r['wall_s']:.1f} s", flush=True)
                if args.json:
                    with open(args.json, "w") as fh:
                        json.dump(results, fh)
    print()
    print(table(results, args.window))


if __name__ == "__main__":
    main()

"""Far-wake amalgamation: cost and effect on one foil mission, without and with it, same settings.

The mission is the closed-loop foil from rest (default Kelly foil, heading
``--heading``, gain ``--kp``, Mason placement, dt = shedding interval), run
``--t-final`` time units:

1. without amalgamation;
2. with :class:`~headway.models.foil.amalgamation.Amalgamation` (``--distance``,
   ``--ratio``, ``--interval``), logging every application (vortices fewer, the
   change of the vortex impulse and the body-velocity jump it implies);
3. (``--noise``, default on) without amalgamation again, from a heading of
   ``1e-12`` instead of 0: single runs are chaotic (round-off grows
   exponentially, ``docs/foil-convergence.md``), so the gap between 1 and 3 is
   the floor below which a trajectory difference between 1 and 2 says nothing
   about the amalgamation.

The wall time of every output sample is logged (``progress`` callback), which
gives the cost per step against the number of vortices.  The cost of a
``--mission`` time-unit mission is estimated as ``a + b N + 4 k(N)`` per step:
``k(N)`` the measured time of one self-induced O(N^2) sum (one per RK4 stage,
timed here on random vortices up to N = 15000), ``a + b N`` everything else
(Python, O(N) work, the output diagnostics) fitted on run 1, ``N`` growing as in
run 1 without amalgamation and capped at the plateau of run 2 with it.  With
``--run-mission`` the mission is also run with amalgamation.  Prints markdown
tables.

    python benchmarks/foil_amalgamation.py                                  # T = 40, ~3-4 min on 2 cores
    NUMBA_NUM_THREADS=1 python benchmarks/foil_amalgamation.py --run-mission 150   # plus a 150-unit mission

Times: wall clock of each run, and its CPU time (``time.process_time``, all threads), which is the
figure to trust on a machine shared with other work; the cost model uses CPU time.  Run it with
``NUMBA_NUM_THREADS=1`` for one core per run (then CPU time is the uncontended wall time).

Compare ratios measured in one run, not absolute times across machines.
"""
from __future__ import annotations

import argparse
import math
import os
import platform
import time

import numba
import numpy as np
from scipy.optimize import nnls

from headway.models.foil import kernels
from headway.models.foil.amalgamation import Amalgamation, amalgamation_jump
from headway.simulation.foil import simulate_foil


class Logged:
    """An amalgamation hook that records what each application did (time, counts, jumps, cost)."""

    def __init__(self, amal: Amalgamation):
        self.amal = amal
        self.interval = amal.interval
        self.log: list[dict] = []

    def __repr__(self):
        return repr(self.amal)

    def __call__(self, model, state):
        t0 = time.perf_counter()
        new, rep = self.amal.apply(model, state)
        wall = time.perf_counter() - t0
        jump = amalgamation_jump(model, state, new) if rep.n_gone else None
        self.log.append(dict(t=state.t, n_before=rep.n_before, n_gone=rep.n_gone, clusters=rep.n_clusters,
                             wall=wall, dU=abs(jump.dU) if jump else 0.0, dOmega=abs(jump.dOmega) if jump else 0.0,
                             dP=abs(jump.dP) if jump else 0.0, dL=abs(jump.dL) if jump else 0.0))
        return new, rep.n_gone


def run(args, *, amal=None, theta0=0.0, t_final=None):
    t_final = args.t_final if t_final is None else t_final
    stamps: list[tuple[float, float]] = []

    def progress(t_done, _t_final):
        stamps.append((t_done, time.process_time()))

    t0, c0 = time.perf_counter(), time.process_time()
    r = simulate_foil(t_final=t_final, dt=args.dt, shedding_interval=args.dt, output_dt=args.output_dt, kp=args.kp,
                      heading=args.heading, theta=theta0, amalgamation=amal, progress=progress,
                      max_vortices=10**6)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    st = np.array(stamps)
    # CPU time per step between consecutive samples, against the vortex count at the earlier one
    steps_per = args.output_dt / args.dt
    per_step = np.diff(st[:, 1]) / steps_per
    n_at = r["n_vortices"][: per_step.size].astype(float)
    return dict(r=r, wall=wall, cpu=cpu, per_step=per_step, n_at=n_at, theta0=theta0, amal=amal)


def fit_rest(n, cost):
    """Non-negative least squares ``cost = a + b N`` (s per step)."""
    A = np.stack([np.ones_like(n), n / 1e3], axis=1)
    (a, b), _ = nnls(A, cost)
    return float(a), float(b) / 1e3


def kernel_times(grid=(100, 250, 500, 1000, 2000, 3000, 4000, 6000, 8000, 11000, 15000), repeat=5):
    """Shortest CPU time of one ``kernels.self_induced_dw`` call (the library's dispatch) at each N."""
    rng = np.random.default_rng(0)
    out = []
    for n in grid:
        sigma = (1.05 + 30.0 * rng.random(n)) * np.exp(2j * np.pi * rng.random(n))
        gamma = rng.normal(scale=0.05, size=n)
        kernels.self_induced_dw(sigma, gamma)
        times = []
        for _ in range(repeat):
            t0 = time.process_time()
            kernels.self_induced_dw(sigma, gamma)
            times.append(time.process_time() - t0)
        out.append(float(np.min(times)))
    return np.asarray(grid, dtype=float), np.asarray(out)


def diff(a, b):
    """Trajectory differences of two runs sampled on the same times."""
    ra, rb = a["r"], b["r"]
    m = min(ra.t.size, rb.t.size)
    dxy = np.hypot(ra["x"][:m] - rb["x"][:m], ra["y"][:m] - rb["y"][:m])
    dth = np.abs(ra["theta"][:m] - rb["theta"][:m])
    big = np.flatnonzero(dxy > 1e-3)
    return dict(dxy=float(dxy.max()), dth=float(dth.max()),
                dspeed=abs(ra.final("speed") - rb.final("speed")) / abs(ra.final("speed")),
                t_apart=float(ra.t[big[0]]) if big.size else math.nan)


def mean_last(r, window):
    w = r.t >= r.t[-1] - window - 1e-9
    return float(np.mean(r["speed"][w]))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--t-final", type=float, default=40.0)
    ap.add_argument("--dt", type=float, default=0.01, help="time step = shedding interval")
    ap.add_argument("--output-dt", type=float, default=0.1)
    ap.add_argument("--kp", type=float, default=12.0)
    ap.add_argument("--heading", type=float, default=0.3)
    ap.add_argument("--distance", type=float, default=Amalgamation.distance)
    ap.add_argument("--ratio", type=float, default=Amalgamation.ratio)
    ap.add_argument("--interval", type=float, default=Amalgamation.interval)
    ap.add_argument("--noise", action=argparse.BooleanOptionalAction, default=True,
                    help="also run the plain mission from theta = 1e-12 (chaos floor)")
    ap.add_argument("--mission", type=float, default=150.0, help="length of the mission whose cost is estimated")
    ap.add_argument("--run-mission", type=float, default=0.0,
                    help="run a mission of this length with amalgamation (0: estimate only)")
    ap.add_argument("--window", type=float, default=10.0, help="window of the mean speed at the end")
    args = ap.parse_args(argv)

    load = os.getloadavg()
    print(f"- cores (os.cpu_count): {os.cpu_count()}; numba threads: {numba.get_num_threads()}")
    print(f"- load average before the run (1, 5, 15 min): {load[0]:.2f}, {load[1]:.2f}, {load[2]:.2f}")
    print(f"- CPU: {platform.processor() or platform.machine()}; numpy {np.__version__}; numba {numba.__version__}; "
          f"Python {platform.python_version()}")
    amal = Amalgamation(distance=args.distance, ratio=args.ratio, interval=args.interval)
    print(f"- mission: default foil from rest, kp = {args.kp:g}, heading {args.heading:g}, T = {args.t_final:g}, "
          f"dt = shedding interval = {args.dt:g}, Mason placement; {amal!r}")
    simulate_foil(t_final=0.1, dt=args.dt)  # warm-up: load the compiled kernels

    runs = {}
    runs["plain"] = run(args)
    print(f"  plain: {runs['plain']['wall']:.1f} s", flush=True)
    hook = Logged(amal)
    runs["amal"] = run(args, amal=hook)
    print(f"  amalgamation: {runs['amal']['wall']:.1f} s", flush=True)
    if args.noise:
        runs["noise"] = run(args, theta0=1e-12)
        print(f"  plain, theta0 = 1e-12: {runs['noise']['wall']:.1f} s", flush=True)

    print()
    print("| run | wall (s) | wall / plain | CPU (s) | CPU / plain | CPU per step at the end (ms) | "
          "vortices at the end | max vortices | merged away | final speed | mean speed, last {:g} | status |"
          .format(args.window))
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    names = {"plain": "without", "amal": "with amalgamation", "noise": "without, theta0 = 1e-12"}
    for key, v in runs.items():
        r = v["r"]
        tail = np.median(v["per_step"][-20:]) * 1e3
        print(f"| {names[key]} | {v['wall']:.1f} | {v['wall'] / runs['plain']['wall']:.2f} | {v['cpu']:.1f} | "
              f"{v['cpu'] / runs['plain']['cpu']:.2f} | {tail:.2f} | "
              f"{int(r['n_vortices'][-1])} | {int(r['n_vortices'].max())} | {int(r['n_amalgamated'][-1])} | "
              f"{r.final('speed'):.4f} | {mean_last(r, args.window):.4f} | {r.status} |")

    print()
    print("| pair | max \\|dx, dy\\| | max \\|d theta\\| (rad) | final speed, rel. diff. | "
          "first t with \\|dx, dy\\| > 1e-3 |")
    print("|---|---|---|---|---|")
    pairs = [("amal", "with against without amalgamation")]
    if args.noise:
        pairs.append(("noise", "without, theta0 = 1e-12 against 0 (chaos floor)"))
    for key, label in pairs:
        d = diff(runs["plain"], runs[key])
        print(f"| {label} | {d['dxy']:.3g} | {d['dth']:.3g} | {d['dspeed']:.3g} | {d['t_apart']:.3g} |")

    log = [e for e in hook.log if e["n_gone"]]
    r_a = runs["amal"]["r"]
    speed = np.interp([e["t"] for e in log], r_a.t, r_a["speed"]) if log else np.zeros(0)
    dU = np.array([e["dU"] for e in log])
    dOm = np.array([e["dOmega"] for e in log])
    print()
    print("| applications | merging | vortices merged away | max \\|dU\\| | median \\|dU\\| | "
          "max \\|dU\\| / speed | max \\|d Omega\\| | sum \\|dU\\| | max \\|dP\\| | max \\|dL\\| | "
          "time in amalgamation (s) |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    if log:
        print(f"| {len(hook.log)} | {len(log)} | {sum(e['n_gone'] for e in log)} | {dU.max():.3g} | "
              f"{np.median(dU):.3g} | {np.max(dU / speed):.3g} | {dOm.max():.3g} | {dU.sum():.3g} | "
              f"{max(e['dP'] for e in log):.3g} | {max(e['dL'] for e in log):.3g} | "
              f"{sum(e['wall'] for e in hook.log):.3f} |")
    else:
        print(f"| {len(hook.log)} | 0 | 0 | | | | | | | | {sum(e['wall'] for e in hook.log):.3f} |")

    # cost per step against N, and the mission estimate: the self-induced O(N^2) sum (4 RK stages) timed
    # directly, the rest (Python, O(N) numpy work, output diagnostics) fitted as a + b N on the plain run
    p = runs["plain"]
    grid, k_grid = kernel_times()
    kern = lambda n: np.exp(np.interp(np.log(np.maximum(n, grid[0])), np.log(grid), np.log(k_grid)))  # noqa: E731
    a0, b0 = fit_rest(p["n_at"], p["per_step"] - 4.0 * kern(p["n_at"]))
    cost = lambda n: a0 + b0 * n + 4.0 * kern(n)  # noqa: E731
    rate = np.polyfit(p["r"].t, p["r"]["n_vortices"].astype(float), 1)[0]  # vortices per time unit
    T = args.mission
    n_steps = int(round(T / args.dt))
    est_plain = float(np.sum(cost(rate * args.dt * np.arange(n_steps))))
    a = runs["amal"]
    n_plateau = float(np.median(a["n_at"][-max(10, a["n_at"].size // 5):]))
    est_amal = float(np.sum(cost(np.minimum(rate * args.dt * np.arange(n_steps), n_plateau))))
    print()
    print("| N | self-induced sum, one call (ms) | model cost per step (ms) |")
    print("|---|---|---|")
    for n, k in zip(grid, k_grid):
        print(f"| {int(n)} | {k * 1e3:.3f} | {cost(float(n)) * 1e3:.2f} |")
    print()
    print(f"- cost per step = a + b N + 4 k(N), k the measured self-induced sum, a and b fitted on the plain run: "
          f"a = {a0 * 1e3:.2f} ms, b = {b0 * 1e6:.2f} us per vortex (Python, O(N) work and the output "
          f"diagnostics; b N is {b0 * 4000.0 / (4.0 * kern(4000.0)):.2f}x the four O(N^2) sums at N = 4000); "
          f"wake growth {rate:.1f} vortices per time unit")
    tail = a["per_step"][-max(10, a["per_step"].size // 5):]
    n_run = int(round(args.t_final / args.dt))
    check = float(np.sum(cost(rate * args.dt * np.arange(n_run))))
    print(f"- the model against the plain run it was fitted on: {check:.1f} s predicted, {p['cpu']:.1f} s CPU "
          f"measured")
    print(f"- amalgamated run: N at the end {int(a['r']['n_vortices'][-1])}, median of the last fifth "
          f"{n_plateau:.0f}, per step there {np.median(tail) * 1e3:.2f} ms (model {cost(n_plateau) * 1e3:.2f} ms)")
    print(f"- estimate for T = {T:g} ({n_steps} steps), CPU time: without {est_plain:.0f} s ({est_plain / 3600:.2f} h, "
          f"{int(rate * T)} vortices at the end), with about {est_amal:.0f} s (N capped near {n_plateau:.0f}), "
          f"ratio {est_plain / est_amal:.1f}x")
    if args.run_mission > 0:
        hook_m = Logged(amal)
        m = run(args, amal=hook_m, t_final=args.run_mission)
        r = m["r"]
        print(f"- ran T = {args.run_mission:g} with amalgamation: {m['wall']:.1f} s wall, {m['cpu']:.1f} s CPU "
              f"({m['cpu'] / (args.run_mission / args.dt) * 1e3:.2f} ms/step), status {r.status}, "
              f"N at the end {int(r['n_vortices'][-1])}, max {int(r['n_vortices'].max())}, "
              f"merged away {int(r['n_amalgamated'][-1])}, final speed {r.final('speed'):.4f}, "
              f"max |impulse| {max(np.max(np.abs(r[k])) for k in ('impulse_x', 'impulse_y', 'angular_impulse')):.2g}, "
              f"max |circulation_total| {np.max(np.abs(r['circulation_total'])):.2g}")
        logm = [e for e in hook_m.log if e["n_gone"]]
        if logm:
            print(f"  jumps: max |dU| {max(e['dU'] for e in logm):.3g}, max |dOmega| "
                  f"{max(e['dOmega'] for e in logm):.3g}; time in amalgamation "
                  f"{sum(e['wall'] for e in hook_m.log):.2f} s")
    load = os.getloadavg()
    print(f"- load average after the run (1, 5, 15 min): {load[0]:.2f}, {load[1]:.2f}, {load[2]:.2f}")


if __name__ == "__main__":
    main()

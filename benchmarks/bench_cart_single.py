"""Benchmark the single-run cart integrator: dense output against stepping to every sample.

Usage::

    python benchmarks/bench_cart_single.py [--scenario headway:cart-fig4] [--repeat 7] [--rhs-calls 200000]

The workload is the Fig. 4 run (the bundled scenario ``headway:cart-fig4``: the paper's cart from
rest, theta0 = pi/2, theta_d = 1.4, kp = 0.25, c(0) = "auto", t_final = 3000, output every 1).
``simulate_cart`` runs it with each of its integrators, in the same process:

* ``"dense"`` (the default): DOP853 steps of their own length, samples from the dense output;
* ``"stepping"`` (the reference, and the code before this integrator): scipy's Fortran DOP853
  integrated to every output time.

Measured:

* **the run**: the integration alone, with c(0) fixed at the judicious offset (found once,
  beforehand), at the scenario's ``output_dt`` and at ``output_dt = 50`` (the chunk length: the
  fewest restarts, the stepping path's fastest setting);
* **the scenario**: what ``headway run headway:cart-fig4`` computes, the judicious-offset search
  (a dozen or so runs to long horizons, output at their end only) included;
* **one right-hand side**: one call of the run's right-hand side (law and reduced equations), so
  that the CPU time per call splits into right-hand side and integrator.

Each time is the minimum over ``--repeat`` calls after an untimed warm-up call (numba's cache
loaded, nothing compiled in the timed calls), as wall time (``time.perf_counter``) and CPU time
of the process (``time.process_time``; on a shared machine the CPU time is the steadier figure).
Ratios are stepping / dense, measured in the same run. The right-hand-side counts are exact
(``Result.attrs["n_rhs"]``; the search's runs are not counted there).
"""
from __future__ import annotations

import argparse
import math
import os
import platform
import time
from dataclasses import replace

import numba
import numpy as np
import scipy

import headway
from headway.simulation import cart as cart_driver
from headway.simulation.cart import judicious_offset, simulate_cart
from headway.simulation.integrate import METHODS

from machine import cpu_name

COMPARED = ("x", "y", "theta", "c", "c_dot", "speed")


def best_of(fn, repeat):
    """(min wall s, min CPU s, last result) over ``repeat`` timed calls after one untimed call."""
    out = fn()
    walls, cpus = [], []
    for _ in range(repeat):
        w0, c0 = time.perf_counter(), time.process_time()
        out = fn()
        cpus.append(time.process_time() - c0)
        walls.append(time.perf_counter() - w0)
    return min(walls), min(cpus), out


def rhs_call_time(sc, c0, calls):
    """(wall, CPU) seconds per call of the run's right-hand side, at the run's initial state (minima of 5)."""
    p, law = sc.vehicle, sc.control
    ctl = law.controller() if law.feedback else None
    y0 = cart_driver._initial_state(p, replace(sc.initial, c=c0), law, c0)
    f = cart_driver._segment_rhs(p, law, 0.0, y0, ctl)
    wall = cpu = math.inf
    for _ in range(5):
        w0, c0 = time.perf_counter(), time.process_time()
        for _ in range(calls):
            f(0.0, y0)
        cpu = min(cpu, (time.process_time() - c0) / calls)
        wall = min(wall, (time.perf_counter() - w0) / calls)
    return wall, cpu


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default="headway:cart-fig4")
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--scenario-repeat", type=int, default=3, help="repeats of the whole scenario (search included)")
    ap.add_argument("--sparse-dt", type=float, default=50.0)
    ap.add_argument("--rhs-calls", type=int, default=200_000)
    args = ap.parse_args(argv)

    sc = headway.load_scenario(args.scenario)
    p, law, num = sc.vehicle, sc.control, sc.simulation
    if sc.initial.c == "auto":
        c0 = judicious_offset(p, sc.initial, law, num).value
    else:
        c0 = float(sc.initial.c)
    fixed = replace(sc.initial, c=c0)

    print("- cores (os.cpu_count): %s; nproc (affinity): %d" % (os.cpu_count(), len(os.sched_getaffinity(0))))
    print("- load average before the run (1, 5, 15 min): %.2f, %.2f, %.2f" % os.getloadavg())
    print(f"- CPU: {cpu_name()}; numpy {np.__version__}; scipy {scipy.__version__}; "
          f"numba {numba.__version__}; Python {platform.python_version()}")
    print(f"- workload: {args.scenario} (t_final = {num.t_final:g}, output_dt = {num.output_dt:g}, "
          f"rtol = {num.rtol:g}, atol = {num.atol:g}), c(0) = {c0:.9f} for the run alone")
    print(f"- minimum of {args.repeat} (the run) / {args.scenario_repeat} (the scenario) timed calls, "
          "warm-up excluded; ratio = stepping / dense")
    print()

    rhs_wall, rhs_cpu = rhs_call_time(sc, c0, args.rhs_calls)
    rows = []
    scenario_label = "the scenario (search + run)"

    def initial_is_auto(label):  # the search's runs are not in n_rhs: no per-call figures
        return label == scenario_label

    cases = [(f"the run, output_dt = {num.output_dt:g}", num, fixed, args.repeat),
             (f"the run, output_dt = {args.sparse_dt:g}", replace(num, output_dt=args.sparse_dt), fixed, args.repeat),
             (scenario_label, num, sc.initial, args.scenario_repeat)]
    for label, numerics, initial, repeat in cases:
        got = {}
        for m in METHODS:
            # called at once, in this iteration
            wall, cpu, res = best_of(lambda: simulate_cart(p, initial, law, numerics, integrator=m), repeat)  # noqa: B023
            assert res.completed, res.reason
            got[m] = (wall, cpu, res)
        d, s = got["dense"][2], got["stepping"][2]
        diff = max(float(np.max(np.abs(d[k] - s[k]))) for k in COMPARED)
        rows.append((label, got, diff))

    print("| case | integrator | wall [ms] | CPU [ms] | rhs calls | CPU per rhs [us] | integrator per rhs [us] "
          "| ratio wall | ratio CPU | ratio rhs | max abs. diff |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for label, got, diff in rows:
        sw, sc_, sres = got["stepping"]
        for m in ("stepping", "dense"):
            wall, cpu, res = got[m]
            n = res.attrs["n_rhs"]
            per = cpu / n * 1e6
            per_cols = "| | |" if initial_is_auto(label) else f"| {per:.2f} | {per - rhs_cpu * 1e6:.2f} |"
            if m == "dense":
                ratios = (f"{sw / wall:.2f}x", f"{sc_ / cpu:.2f}x", f"{sres.attrs['n_rhs'] / n:.2f}x", f"{diff:.1e}")
            else:
                ratios = ("", "", "", "")
            print(f"| {label} | {m} | {wall * 1e3:.1f} | {cpu * 1e3:.1f} | {n} {per_cols} " + " | ".join(ratios) + " |")
    print()
    print(f"One call of the run's right-hand side: {rhs_cpu * 1e6:.2f} us CPU, {rhs_wall * 1e6:.2f} us wall (minima "
          f"of 5 x {args.rhs_calls} calls); 'integrator per rhs' is the CPU per rhs less that. The scenario's rhs "
          "column counts the run only, not the search.")



if __name__ == "__main__":
    main()

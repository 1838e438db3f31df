"""Benchmark the compiled cart batch integrator against the per-run adaptive integrator.

Usage::

    python benchmarks/bench_cart_batch.py [--runs 256] [--baseline-runs 4] [--threads 1 2] [--repeat 5]

The workload is the paper's cart (a=3, b=2, M=1, J=4, m=0.5) turning from theta0 = pi/2 to
theta_d = 1.4 over 3000 time units, with the gain cycling through kp = 0.25, 0.5, 1, 2 and c(0)
spread over +-1e-3 about the judicious offset -1.76781 (all runs stay bounded).

Measured in one process:

* ``simulate_cart_batch`` on ``--runs`` runs, for each thread count, (a) keeping only the final
  state and (b) also sampling every 1 time unit (3001 samples per run, what sweep metrics use);
* ``simulate_cart`` (its default dense-output DOP853, rtol 1e-10) on ``--baseline-runs`` of the same runs,
  (a) with output every 50 time units (its chunk length, so the fewest restarts: its fastest
  setting) and (b) with the default output every 1 time unit.

Rates are runs per second; each figure is the median of ``--repeat`` timed calls (the baseline:
median over its runs and repeats of the per-run time) after an untimed warm-up call, so numba
compilation and cache loading are excluded. Ratios compare like with like: (a) with (a), (b) with (b).
"""
from __future__ import annotations

import argparse
import math
import os
import platform
import statistics
import time

import numba
import numpy as np
import scipy

from headway.control.laws import Proportional
from headway.control.schedules import Schedule
from headway.models.cart import CartParameters
from headway.simulation.batch import simulate_cart_batch
from headway.simulation.cart import CartInitial, CartNumerics, simulate_cart
from headway.simulation.integrate import output_times

from machine import cpu_name

PAPER = CartParameters(a=3.0, b=2.0, M=1.0, J=4.0, m=0.5)
GAINS = (0.25, 0.5, 1.0, 2.0)
C_JUDICIOUS = -1.76781


def workload(n):
    kp = np.array([GAINS[i % len(GAINS)] for i in range(n)])
    c0 = C_JUDICIOUS + 1e-3 * np.linspace(-1.0, 1.0, n)
    laws = [Proportional(Schedule.constant(k), Schedule.constant(1.4)) for k in kp]
    return laws, c0


def time_batch(laws, c0, num, t_out, threads, repeat):
    initial = {"theta": math.pi / 2, "c": c0}
    simulate_cart_batch(PAPER, {"theta": math.pi / 2, "c": c0[:4]}, laws[:4], num, t_out=t_out, threads=threads)
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        res = simulate_cart_batch(PAPER, initial, laws, num, t_out=t_out, threads=threads)
        times.append(time.perf_counter() - t0)
    assert res.completed.all()
    return statistics.median(times), res


def time_adaptive(laws, c0, num, repeat):
    per_run, speeds = [], []
    for _ in range(repeat):
        speeds = []
        for law, c in zip(laws, c0):
            t0 = time.perf_counter()
            res = simulate_cart(PAPER, CartInitial(theta=math.pi / 2, c=float(c)), law, num)
            per_run.append(time.perf_counter() - t0)
            assert res.completed
            speeds.append(res["speed"][-1])
    return statistics.median(per_run), np.array(speeds)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=256)
    ap.add_argument("--baseline-runs", type=int, default=4)
    ap.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--baseline-repeat", type=int, default=3)
    ap.add_argument("--t-final", type=float, default=3000.0)
    args = ap.parse_args(argv)

    laws, c0 = workload(args.runs)
    nb = min(args.baseline_runs, args.runs)
    print("- cores (os.cpu_count): %s; nproc (affinity): %d; numba threads available: %d; threading layer: %s"
          % (os.cpu_count(), len(os.sched_getaffinity(0)), numba.config.NUMBA_NUM_THREADS,
             numba.threading_layer() if _warm() else "?"))
    print("- load average before the run (1, 5, 15 min): %.2f, %.2f, %.2f" % os.getloadavg())
    print(f"- CPU: {cpu_name()}; numpy {np.__version__}; scipy {scipy.__version__}; "
          f"numba {numba.__version__}; Python {platform.python_version()}")
    print(f"- workload: the paper's cart, t_final = {args.t_final:g}, kp cycling {GAINS}, "
          f"c(0) = {C_JUDICIOUS} +- 1e-3; batch of {args.runs} runs, adaptive baseline on the first {nb}")
    print(f"- medians of {args.repeat} (batch) / {args.baseline_repeat} x {nb} (adaptive, per run) timings, "
          "warm-up excluded; rtol 1e-10, atol 1e-12 for both")
    print()

    modes = (("final state only", None, 50.0), ("samples every 1.0", output_times(args.t_final, 1.0), 1.0))
    rows = []
    for label, t_out, base_dt in modes:
        num_b = CartNumerics(t_final=args.t_final, output_dt=base_dt)
        t_base, speeds_base = time_adaptive(laws[:nb], c0[:nb], num_b, args.baseline_repeat)
        rate_base = 1.0 / t_base
        for th in args.threads:
            t_batch, res = time_batch(laws, c0, CartNumerics(t_final=args.t_final), t_out, th, args.repeat)
            rate = args.runs / t_batch
            err = np.max(np.abs(res.final_speed[:nb] / speeds_base - 1.0))
            rows.append((label, base_dt, rate_base, th, rate, rate / rate_base, err,
                         float(np.mean(res.n_steps)), float(np.mean(res.n_rhs))))

    print("| output | adaptive output_dt | adaptive [runs/s] | threads | batch [runs/s] | per thread | ratio | "
          "max rel. diff final speed | steps/run | rhs/run |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for label, dt, rb, th, r, ratio, err, steps, rhs in rows:
        print(f"| {label} | {dt:g} | {rb:.3g} | {th} | {r:.3g} | {r / th:.3g} | {ratio:.0f}x | {err:.1e} | "
              f"{steps:.0f} | {rhs:.0f} |")



def _warm():
    # the threading layer is known only after a parallel kernel has run
    laws, c0 = workload(2)
    simulate_cart_batch(PAPER, {"theta": math.pi / 2, "c": c0}, laws, CartNumerics(t_final=1.0))
    return True


if __name__ == "__main__":
    main()

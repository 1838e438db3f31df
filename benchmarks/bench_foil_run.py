"""Wall time of whole foil runs: the Fig. 2 scenario on the compiled kernels and on their numpy twins.

The Fig. 2 scenario is the bundled ``foil-fig2.toml`` (Kelly family, from rest,
theta_d = 0.3, kp = 12, camber_max = 0.3, Mason placement, dt = shedding interval
= 0.005, output every 0.05), i.e. the defaults of ``simulate_foil`` with
``t_final = 20``.  Each run is timed once after an untimed warm-up run (which
loads the compiled kernels from numba's cache); the numpy runs use
``kernels.default_backend("numpy")``, so every vortex sum of the same code runs
on its numpy twin.  The numpy twin of the Fig. 2 run takes about half an hour,
so by default only the shorter run is timed on both.

    python benchmarks/bench_foil_run.py                          # T = 20 numba; T = 3 numba and numpy
    python benchmarks/bench_foil_run.py --numpy-t-final 3 20     # also T = 20 on the numpy twins
    NUMBA_NUM_THREADS=1 python benchmarks/bench_foil_run.py      # one core

Compare ratios measured in one run, not absolute times across machines.
"""
from __future__ import annotations

import argparse
import os
import platform
import time

import numba
import numpy as np

from headway.models.foil import kernels
from headway.simulation.foil import simulate_foil


def timed(t_final: float, backend: str) -> dict:
    t0 = time.perf_counter()
    with kernels.default_backend(backend):
        r = simulate_foil(t_final=t_final)
    wall = time.perf_counter() - t0
    steps = int(round(t_final / r.attrs["dt"]))
    return dict(t_final=t_final, backend=backend, wall=wall, per_step_ms=wall / steps * 1e3,
                n_vortices=int(r["n_vortices"][-1]), speed=r.final("speed"), theta=r.final("theta"),
                status=r.status)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--t-final", nargs="+", type=float, default=[3.0, 20.0], help="run lengths on numba")
    ap.add_argument("--numpy-t-final", nargs="+", type=float, default=[3.0], help="run lengths on numpy")
    args = ap.parse_args(argv)
    load = os.getloadavg()
    print(f"- cores (os.cpu_count): {os.cpu_count()}; numba threads: {numba.get_num_threads()}; "
          f"threading layer: {numba.config.THREADING_LAYER}")
    print(f"- load average before the run (1, 5, 15 min): {load[0]:.2f}, {load[1]:.2f}, {load[2]:.2f}")
    print(f"- CPU: {platform.processor() or platform.machine()}; numpy {np.__version__}; numba {numba.__version__}; "
          f"Python {platform.python_version()}")
    simulate_foil(t_final=0.1)  # warm-up: load the compiled kernels
    rows = []
    for T in sorted(set(args.t_final) | set(args.numpy_t_final)):
        for backend in ("auto", "numpy"):
            if (backend == "auto" and T in args.t_final) or (backend == "numpy" and T in args.numpy_t_final):
                r = timed(T, backend)
                rows.append(r)
                print(f"  T = {T:g} {backend:>5}: {r['wall']:.1f} s ({r['per_step_ms']:.2f} ms/step), "
                      f"N = {r['n_vortices']}, final speed {r['speed']:.6f}", flush=True)
    print()
    print("| run | kernels | wall (s) | per step (ms) | vortices at the end | final speed | numpy / numba |")
    print("|---|---|---|---|---|---|---|")
    for r in rows:
        ref = [q for q in rows if q["t_final"] == r["t_final"] and q["backend"] == "auto"]
        ratio = f"{r['wall'] / ref[0]['wall']:.1f}x" if r["backend"] == "numpy" and ref else ""
        name = "numba" if r["backend"] == "auto" else "numpy twins"
        print(f"| T = {r['t_final']:g} | {name} | {r['wall']:.1f} | {r['per_step_ms']:.2f} | {r['n_vortices']} | "
              f"{r['speed']:.4f} | {ratio} |")


if __name__ == "__main__":
    main()

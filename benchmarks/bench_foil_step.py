"""Cost of one foil step at small N: the fused compiled stage and release against their Python twins.

The state is the Fig. 2 run's at t = 0.5 (100 vortices, camber held at its limit) or at a chosen
time. For each configuration the script times, best of ``--repeat`` blocks:

* ``stage``: one evaluation of the rates (body velocity and vortex rates, ``dynamics._rates``),
  with the camber held and with it moving;
* ``rk4``: one RK4 step of the stepper (four stages and the bookkeeping around them);
* ``step``: one step of the run's loop (release with its placement and Kutta solve, the RK4
  step, removals), the per-step cost of a run;
* ``run``: a whole Fig. 2 run to ``--t-final``.

"fused" is the default (``models/foil/rates_kernel.py``, ``models/foil/release_kernel.py``);
"twins" is the same code with ``kernels.fused_steps(False)``, the Python paths around the same
compiled vortex sums (the code before the fused kernels). Both are measured in the same process,
alternating, so their ratio is what to read on a shared machine.

    python benchmarks/bench_foil_step.py
    python benchmarks/bench_foil_step.py --t-state 2.0 --t-final 4 --repeat 7
"""
from __future__ import annotations

import argparse
import os
import time

import numpy as np

from headway.models.foil import kernels
from headway.models.foil.dynamics import _rates
from headway.simulation.foil import _FoilRun, foil_setup, simulate_foil

from machine import cpu_name


def best(f, n: int, repeat: int) -> float:
    """Best mean time of ``n`` calls over ``repeat`` blocks (ms)."""
    out = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(n):
            f()
        out.append((time.perf_counter() - t0) / n)
    return min(out) * 1e3


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--t-state", type=float, default=0.5, help="time of the Fig. 2 state (T)")
    ap.add_argument("--t-final", type=float, default=2.0, help="length of the whole run (T)")
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args(argv)
    simulate_foil(t_final=0.05)  # load the compiled kernels
    st = simulate_foil(t_final=args.t_state).final_state
    foil, _, law, sh, num = foil_setup(t_final=args.t_state + 1.0)
    run = _FoilRun(foil, st, law, sh, num, None)
    m, g, n0 = run.model, run.gains(st.t), run.n_start
    a = (m, st.x0, st.theta, st.camber, st.sigma, st.gamma, st.impulse, st.angular_impulse)

    def loop_step():
        run.state = st
        run.step(n0)

    load = os.getloadavg()
    print(f"- CPU: {cpu_name()}; cores {os.cpu_count()}; load average before: {load[0]:.2f}, {load[1]:.2f}, "
          f"{load[2]:.2f}")
    print(f"- state: Fig. 2 at t = {st.t:g}, N = {st.n_vortices} vortices, camber {st.camber:.3f}")
    rows = {}
    for fused in (True, False, True, False):  # alternating, best of both passes
        with kernels.fused_steps(fused):
            r = {"stage, camber held": best(lambda: _rates(*a, 0.0), 200, args.repeat),
                 "stage, camber moving": best(lambda: _rates(*a, 1.0), 200, args.repeat),
                 "rk4 step": best(lambda: run.stepper.advance(st, run.xi, g, st.t, st.t + num.dt), 50, args.repeat),
                 "loop step (release, rk4, removal)": best(loop_step, 50, args.repeat)}
            t0 = time.perf_counter()
            simulate_foil(t_final=args.t_final)
            r[f"Fig. 2 run to T = {args.t_final:g} (s)"] = time.perf_counter() - t0
        key = "fused" if fused else "twins"
        rows[key] = {k: min(v, rows.get(key, {}).get(k, np.inf)) for k, v in r.items()}
    print("\n| what | fused (ms) | twins (ms) | twins / fused |\n|---|---|---|---|")
    for k in rows["fused"]:
        f, t = rows["fused"][k], rows["twins"][k]
        print(f"| {k} | {f:.3f} | {t:.3f} | {t / f:.1f}x |")
    print(f"\n- load average after: {', '.join(f'{x:.2f}' for x in os.getloadavg())}")


if __name__ == "__main__":
    main()

"""Benchmark the Gymnasium environments: steps per second of the cart, the vector cart and the foil.

Usage::

    python benchmarks/bench_envs.py [--repeat 5] [--vector-sizes 1 16 256 4096] [--threads 1 2]

Needs the extra ``headway[rl]``. Measured in one process:

* ``headway/CartHeading-v0`` through ``gymnasium.make`` (with Gymnasium's default wrappers), one
  episode of Fig. 4 (the paper's cart from rest, heading pi/2 to 1.4, ``c(0)`` the judicious
  offset -1.76781, 3000 control intervals of 1) under the P law ``c'' = kp (e + omega dt / 2)``,
  ``kp = 0.25``: steps per second, the policy's own few operations included;
* :class:`~headway.envs.cart_vector.CartHeadingVectorEnv` with ``num_envs`` carts (the same start,
  gains cycling through 0.25, 0.5, 1, 2), for each thread count: environment steps per second
  (carts times steps), over ``--vector-steps`` steps; and Gymnasium's ``SyncVectorEnv`` of single
  environments at the smaller sizes, the ratio beside it;
* ``headway/FoilSwim-v0`` through ``gymnasium.make``: the Fig. 2 law ``s' = 12 e`` from rest
  (heading 0 to 0.3), a release every step (interval 0.01, one RK4 step), in two halves of
  ``--foil-steps`` steps each: the wake grows by one vortex a step, and a step costs O(N^2).

Each figure is the median of ``--repeat`` timed runs after an untimed warm-up run (numba's cache
loaded, nothing compiled in the timed runs), wall time (``time.perf_counter``).
"""
from __future__ import annotations

import argparse
import math
import os
import platform
import statistics
import time

import gymnasium as gym
import numba
import numpy as np

import headway.envs  # noqa: F401  (registers the environments)
from headway.envs.cart import CartHeadingEnv
from headway.envs.cart_vector import CartHeadingVectorEnv

from machine import cpu_name

C_JUDICIOUS = -1.76781
START = {"heading": 1.4, "theta": math.pi / 2, "c": C_JUDICIOUS}
GAINS = (0.25, 0.5, 1.0, 2.0)


def _median_time(run, repeat):
    run()  # warm-up
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        run()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def cart_episode(repeat):
    env = gym.make("headway/CartHeading-v0")
    dt = env.unwrapped.task.control_interval
    n = env.unwrapped.task.n_steps

    def run():
        obs, _ = env.reset(seed=0, options=START)
        for _ in range(n):
            obs, _, terminated, truncated, _ = env.step(np.array([0.25 * (obs[0] + obs[2] * dt / 2)], np.float32))
        assert truncated and not terminated

    return n / _median_time(run, repeat)


def vector_rate(make, n_envs, steps, repeat):
    env = make(n_envs)
    kp = np.resize(np.array(GAINS), n_envs)

    def run():
        obs, _ = env.reset(seed=0, options=START)
        for _ in range(steps):
            obs, *_ = env.step((kp * (obs[:, 0] + obs[:, 2] * 0.5))[:, None].astype(np.float32))

    return n_envs * steps / _median_time(run, repeat)


def foil_halves(steps, repeat):
    env = gym.make("headway/FoilSwim-v0", t_final=2 * steps * 0.01)
    halves = []

    def run():
        obs, _ = env.reset(seed=0, options={"heading": 0.3, "theta": 0.0})
        marks = [time.perf_counter()]
        for k in range(2 * steps):
            obs, _, terminated, truncated, info = env.step(np.array([12.0 * obs[0]], np.float32))
            if k + 1 == steps:
                marks.append(time.perf_counter())
        marks.append(time.perf_counter())
        assert truncated and not terminated
        halves.append((marks[1] - marks[0], marks[2] - marks[1], info["n_vortices"]))

    _median_time(run, repeat)
    timed = halves[1:]
    return (steps / statistics.median(h[0] for h in timed), steps / statistics.median(h[1] for h in timed),
            timed[-1][2])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--vector-sizes", type=int, nargs="+", default=[1, 16, 256, 4096])
    ap.add_argument("--vector-steps", type=int, default=200)
    ap.add_argument("--sync-max", type=int, default=256, help="largest size also run as a SyncVectorEnv")
    ap.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--foil-steps", type=int, default=200)
    args = ap.parse_args(argv)

    warm = CartHeadingVectorEnv(2, parallel=True)  # load the parallel kernel: the threading layer is known then
    warm.reset(seed=0)
    warm.step(np.zeros((2, 1), np.float32))
    print("- cores (os.cpu_count): %s; nproc (affinity): %d; numba threads available: %d; threading layer: %s"
          % (os.cpu_count(), len(os.sched_getaffinity(0)), numba.config.NUMBA_NUM_THREADS, numba.threading_layer()))
    print("- load average before the run (1, 5, 15 min): %.2f, %.2f, %.2f" % os.getloadavg())
    print(f"- CPU: {cpu_name()}; numpy {np.__version__}; numba {numba.__version__}; gymnasium {gym.__version__}; "
          f"Python {platform.python_version()}")
    print(f"- medians of {args.repeat} timed runs, warm-up excluded")
    print()

    print("| environment | workload | steps/s |")
    print("|---|---|---|")
    print(f"| CartHeading-v0 (gymnasium.make) | Fig. 4 episode, 3000 steps, P law | {cart_episode(args.repeat):.3g} |")
    first, second, n_vort = foil_halves(args.foil_steps, args.repeat)
    print(f"| FoilSwim-v0 (gymnasium.make) | Fig. 2 law, steps 1-{args.foil_steps} (0-{args.foil_steps} vortices) "
          f"| {first:.3g} |")
    print(f"| FoilSwim-v0 (gymnasium.make) | Fig. 2 law, steps {args.foil_steps + 1}-{2 * args.foil_steps} "
          f"({args.foil_steps}-{n_vort} vortices) | {second:.3g} |")
    print()

    print("| carts | threads | vector env [env steps/s] | per thread | SyncVectorEnv [env steps/s] | ratio |")
    print("|---|---|---|---|---|---|")
    old = numba.get_num_threads()
    for n in args.vector_sizes:
        sync = None
        if n <= args.sync_max:
            sync = vector_rate(lambda k: gym.vector.SyncVectorEnv([CartHeadingEnv for _ in range(k)]), n,
                               args.vector_steps, max(1, args.repeat // 2))
        for th in args.threads:
            numba.set_num_threads(th)
            try:
                rate = vector_rate(lambda k: CartHeadingVectorEnv(k, parallel=th > 1), n, args.vector_steps,  # noqa: B023
                                   args.repeat)
            finally:
                numba.set_num_threads(old)
            s_txt = f"{sync:.3g}" if sync else "-"
            r_txt = f"{rate / sync:.0f}x" if sync else "-"
            print(f"| {n} | {th} | {rate:.3g} | {rate / th:.3g} | {s_txt} | {r_txt} |")



if __name__ == "__main__":
    main()

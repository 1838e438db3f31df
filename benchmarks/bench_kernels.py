"""Benchmark the O(N^2) point-vortex sums: numba kernels against their numpy twins.

Usage::

    python benchmarks/bench_kernels.py [--n 1000 4000 16000] [--threads 1 2] [--repeat 5]

Prints Markdown tables:

1. pair interactions per second of each sum, numba (per thread count) and numpy,
   with the numba/numpy ratio;
2. the array layout of the compiled direct sum (split real arrays against
   complex128 arrays), ``--layout``;
3. the tile size, ``--tiles``;
4. the time of one public call with each back-end (numpy, serial numba,
   parallel numba) at small N, which sets the dispatch thresholds
   ``NUMBA_MIN_PAIRS`` and ``NUMBA_PARALLEL_MIN_PAIRS``.

A "pair" is one target-source pair; for the circle-plane sums it includes the
source's image.  Counts: ``induced_dw`` N*N (targets = N points beside the N
sources), ``self_induced_dw`` N*N, ``biot_savart`` N*(N-1).  Every figure is the
median of ``--repeat`` timed calls, after one untimed warm-up call (which also
compiles or loads the numba cache).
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
from numba import njit, prange

from headway.models.foil import kernels as K

from machine import cpu_name

_INV_2PI = 1.0 / (2.0 * math.pi)


# --------------------------------------------------------------------------
# layout variants of induced_dw, for the layout table only
# --------------------------------------------------------------------------


@njit(parallel=True, fastmath=False, error_model="numpy", cache=True)
def _induced_dw_complex_arith(t, s, gam, delta, tile):
    """complex128 arrays, complex arithmetic (conj / abs2 / complex division)."""
    nt = t.size
    ns = s.size
    d2 = delta * delta
    img = np.empty(ns, dtype=np.complex128)
    c = np.empty(ns)
    for j in range(ns):
        img[j] = 1.0 / np.conj(s[j])
        c[j] = gam[j] * _INV_2PI
    out = np.zeros(nt, dtype=np.complex128)
    ntiles = (nt + tile - 1) // tile
    for b in prange(ntiles):
        i0 = b * tile
        i1 = min(i0 + tile, nt)
        T = t[i0:i1]
        tile_out = out[i0:i1]
        for j in range(ns):
            sj = s[j]
            mj = img[j]
            cj = c[j]
            for i in range(i1 - i0):
                d = T[i] - sj
                e = T[i] - mj
                r2 = d.real * d.real + d.imag * d.imag + d2
                tile_out[i] += -1j * cj * (np.conj(d) / r2 - 1.0 / e)
    return out


@njit(parallel=True, fastmath=False, error_model="numpy", cache=True)
def _induced_dw_complex_real_arith(t, s, gam, delta, tile):
    """complex128 arrays, real arithmetic inside (same formulas as the library kernel)."""
    nt = t.size
    ns = s.size
    d2 = delta * delta
    ix = np.empty(ns)
    iy = np.empty(ns)
    c = np.empty(ns)
    for j in range(ns):
        r2 = s[j].real * s[j].real + s[j].imag * s[j].imag
        ix[j] = s[j].real / r2
        iy[j] = s[j].imag / r2
        c[j] = gam[j] * _INV_2PI
    out = np.zeros(nt, dtype=np.complex128)
    ntiles = (nt + tile - 1) // tile
    for b in prange(ntiles):
        i0 = b * tile
        i1 = min(i0 + tile, nt)
        T = t[i0:i1]
        tile_out = out[i0:i1]
        for j in range(ns):
            xj = s[j].real
            yj = s[j].imag
            xm = ix[j]
            ym = iy[j]
            cj = c[j]
            for i in range(i1 - i0):
                x = T[i].real
                y = T[i].imag
                dx = x - xj
                dy = y - yj
                ex = x - xm
                ey = y - ym
                p = dx * dx + dy * dy + d2
                q = ex * ex + ey * ey
                sc = cj / (p * q)
                a = sc * q
                w = sc * p
                tile_out[i] += complex(w * ey - a * dy, w * ex - a * dx)
    return out


# --------------------------------------------------------------------------
# helpers
# --------------------------------------------------------------------------


def _configuration(n, seed=0):
    """N vortices in the annulus 1.05 < |sigma| < 4, N targets beside them."""
    rng = np.random.default_rng(seed)
    r = 1.05 + 2.95 * rng.random(n)
    sources = r * np.exp(2j * np.pi * rng.random(n))
    targets = (1.05 + 2.95 * rng.random(n)) * np.exp(2j * np.pi * rng.random(n))
    gammas = rng.normal(size=n)
    return targets, sources, gammas


def _median_time(fn, repeat, warmup=True):
    if warmup:
        fn()
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def _per_call(fn, min_time=0.2, repeat=5):
    """Median time of one call of a fast function, from loops of many calls."""
    fn()
    loops = 1
    while True:
        t0 = time.perf_counter()
        for _ in range(loops):
            fn()
        if time.perf_counter() - t0 > min_time / repeat:
            break
        loops *= 2
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(loops):
            fn()
        times.append((time.perf_counter() - t0) / loops)
    return statistics.median(times)


def _sums(targets, sources, gammas):
    """(name, pairs, numba call, numpy call) for each sum."""
    n = sources.size
    return [
        (
            "induced_dw",
            targets.size * n,
            lambda: K.induced_dw_numba(targets, sources, gammas, parallel=True),
            lambda: K.induced_dw_numpy(targets, sources, gammas),
        ),
        (
            "self_induced_dw",
            n * n,
            lambda: K.self_induced_dw_numba(sources, gammas, parallel=True),
            lambda: K.self_induced_dw_numpy(sources, gammas),
        ),
        (
            "biot_savart",
            n * (n - 1),
            lambda: K.biot_savart_numba(sources, gammas, parallel=True),
            lambda: K.biot_savart_numpy(sources, gammas),
        ),
    ]


def _fmt_rate(x):
    return f"{x:.3g}"


# --------------------------------------------------------------------------
# tables
# --------------------------------------------------------------------------


def table_rates(ns, threads, repeat, numpy_repeat):
    print("### Pair interactions per second (numba vs numpy twin)\n")
    head = ["sum", "N", "numpy [pairs/s]"]
    for t in threads:
        head += [f"numba {t} thr [pairs/s]", "per thread", f"ratio {t} thr"]
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    for n in ns:
        targets, sources, gammas = _configuration(n)
        for name, pairs, fast, slow in _sums(targets, sources, gammas):
            t_np = _median_time(slow, numpy_repeat, warmup=False)
            rate_np = pairs / t_np
            row = [f"`{name}`", str(n), _fmt_rate(rate_np)]
            for t in threads:
                numba.set_num_threads(t)
                t_nb = _median_time(fast, repeat)
                rate_nb = pairs / t_nb
                row += [_fmt_rate(rate_nb), _fmt_rate(rate_nb / t), f"{rate_nb / rate_np:.0f}x"]
            print("| " + " | ".join(row) + " |", flush=True)
    numba.set_num_threads(max(threads))
    print()


def table_layout(n, threads, repeat):
    print(f"### Array layout of the compiled `induced_dw` (N = {n})\n")
    targets, sources, gammas = _configuration(n)
    tx, ty = np.ascontiguousarray(targets.real), np.ascontiguousarray(targets.imag)
    sx, sy = np.ascontiguousarray(sources.real), np.ascontiguousarray(sources.imag)
    ref = K.induced_dw_numpy(targets[:200], sources, gammas)
    variants = [
        ("split float64 arrays, real arithmetic (library)",
         lambda: K._induced_dw_parallel(tx, ty, sx, sy, gammas, 0.0, K.TILE)),
        ("complex128 arrays, real arithmetic",
         lambda: _induced_dw_complex_real_arith(targets, sources, gammas, 0.0, K.TILE)),
        ("complex128 arrays, complex arithmetic",
         lambda: _induced_dw_complex_arith(targets, sources, gammas, 0.0, K.TILE)),
    ]
    head = ["variant"] + [f"{t} thr [pairs/s]" for t in threads] + ["vs library", "max rel. diff"]
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    base = None
    for label, fn in variants:
        out = fn()
        if isinstance(out, tuple):
            out = out[0] + 1j * out[1]
        err = np.max(np.abs(out[:200] - ref)) / np.max(np.abs(ref))
        rates = []
        for t in threads:
            numba.set_num_threads(t)
            rates.append(n * n / _median_time(fn, repeat))
        if base is None:
            base = rates[-1]
        print("| " + " | ".join([label] + [_fmt_rate(r) for r in rates]
                                + [f"{rates[-1] / base:.2f}", f"{err:.1e}"]) + " |", flush=True)
    numba.set_num_threads(max(threads))
    print()


def table_tiles(n, tiles, threads, repeat):
    print(f"### Tile size of the compiled `induced_dw` (N = {n})\n")
    targets, sources, gammas = _configuration(n)
    head = ["tile"] + [f"{t} thr [pairs/s]" for t in threads]
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    for tile in tiles:
        fn = lambda: K.induced_dw_numba(targets, sources, gammas, tile=tile, parallel=True)  # noqa: E731, B023
        rates = []
        for t in threads:
            numba.set_num_threads(t)
            rates.append(n * n / _median_time(fn, repeat))
        print("| " + " | ".join([str(tile)] + [_fmt_rate(r) for r in rates]) + " |", flush=True)
    numba.set_num_threads(max(threads))
    print()


def table_threshold(sizes):
    nthr = numba.get_num_threads()
    print(f"### Small N: time of one public `self_induced_dw` call ({nthr} threads)\n")
    print("| N | pairs | numpy [us] | numba serial [us] | numba parallel [us] | fastest |")
    print("|---|---|---|---|---|---|")
    for n in sizes:
        _, sources, gammas = _configuration(n)
        t = {
            name: _per_call(lambda b=backend: K.self_induced_dw(sources, gammas, backend=b))  # noqa: B023
            for name, backend in (("numpy", "numpy"), ("serial", "numba-serial"),
                                  ("parallel", "numba-parallel"))
        }
        best = min(t, key=t.get)
        print(f"| {n} | {n * n} | {t['numpy'] * 1e6:.1f} | {t['serial'] * 1e6:.1f} | "
              f"{t['parallel'] * 1e6:.1f} | {best} |", flush=True)
    print(f"\nLibrary thresholds: NUMBA_MIN_PAIRS = {K.NUMBA_MIN_PAIRS}, "
          f"NUMBA_PARALLEL_MIN_PAIRS = {K.NUMBA_PARALLEL_MIN_PAIRS}.\n")



def _threading_layer():
    _, s, g = _configuration(300)
    K.self_induced_dw_numba(s, g, parallel=True)  # start the pool so that the layer is known
    try:
        return numba.threading_layer()
    except ValueError:
        return "unknown"


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--n", type=int, nargs="+", default=[1000, 4000, 16000],
                        help="numbers of vortices (default: 1000 4000 16000)")
    parser.add_argument("--threads", type=int, nargs="+", default=None,
                        help="numba thread counts (default: 1 and all)")
    parser.add_argument("--repeat", type=int, default=5, help="timed calls per numba figure")
    parser.add_argument("--numpy-repeat", type=int, default=3, help="timed calls per numpy figure")
    parser.add_argument("--layout-n", type=int, default=4000, help="N of the layout and tile tables")
    parser.add_argument("--tiles", type=int, nargs="+", default=[64, 128, 256, 512, 1024, 4096])
    parser.add_argument("--threshold-n", type=int, nargs="+", default=[1, 2, 4, 8, 16, 32, 64, 128, 256, 512])
    parser.add_argument("--skip", nargs="*", default=[], choices=["rates", "layout", "tiles", "threshold"],
                        help="tables to leave out")
    args = parser.parse_args(argv)

    max_threads = numba.config.NUMBA_NUM_THREADS
    threads = args.threads or sorted({1, max_threads})
    if max(threads) > max_threads:
        parser.error(f"at most {max_threads} numba threads on this machine")

    print("## Vortex sums benchmark\n")
    print(f"- cores (os.cpu_count): {os.cpu_count()}; numba threads available: {max_threads}; "
          f"threading layer: {_threading_layer()}")
    load = ", ".join(f"{x:.2f}" for x in os.getloadavg()) if hasattr(os, "getloadavg") else "n/a"
    print(f"- load average before the run (1, 5, 15 min): {load}")
    print(f"- CPU: {cpu_name()}; numpy {np.__version__}; "
          f"numba {numba.__version__}; Python {platform.python_version()}")
    print(f"- median of {args.repeat} (numba) / {args.numpy_repeat} (numpy) timed calls, "
          f"warm-up excluded; tile = {K.TILE}; numba columns: parallel kernel\n")

    if "rates" not in args.skip:
        table_rates(args.n, threads, args.repeat, args.numpy_repeat)
    if "layout" not in args.skip:
        table_layout(args.layout_n, threads, args.repeat)
    if "tiles" not in args.skip:
        table_tiles(args.layout_n, args.tiles, threads, args.repeat)
    if "threshold" not in args.skip:
        table_threshold(args.threshold_n)


if __name__ == "__main__":
    main()

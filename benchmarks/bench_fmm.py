"""The circle-plane self-induced sum: headway's direct compiled sum against the FMM of pyfmmlib.

The sum is the one of every RK stage of a foil run (``kernels.self_induced_dw``): at each of the
N vortices, the flow of the other vortices and of all N images ``1/conj(sigma_j)`` (strength
``-Gamma_j``). As a Cauchy sum over 2N sources it is what a 2-D Laplace FMM evaluates:
``sum_j q_j / (z - z_j) = d phi/dx - i d phi/dy`` of ``phi = sum_j q_j log|z - z_j|`` with complex
charges ``q_j``, the source itself excluded (``pyfmmlib.lfmm2dparttarg``, fields at the sources).
The wake is a random one shaped like a foil's (radii ``1 + Exp(3)``, angles about the trailing
edge), and the FMM's error is measured against the direct sum on every vortex.

Needs ``pip install pyfmmlib`` (wheels on PyPI for Linux x86-64; not a headway dependency).

    python benchmarks/bench_fmm.py
    python benchmarks/bench_fmm.py --n 1000 4000 16000 --iprec 1 2 3
"""
from __future__ import annotations

import argparse
import os
import time

import numpy as np

from headway.models.foil import kernels

from machine import cpu_name


def best(f, repeat: int) -> float:
    """Best wall time of ``repeat`` calls (ms)."""
    out = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        f()
        out.append(time.perf_counter() - t0)
    return min(out) * 1e3


def fmm_self_induced(pyfmmlib, sigma, gamma, iprec):
    """``kernels.self_induced_dw`` by the FMM (point vortices)."""
    n = sigma.size
    src = np.concatenate([sigma, 1.0 / np.conj(sigma)])
    q = np.concatenate([gamma, -gamma]).astype(complex) * (-0.5j / np.pi)
    xy = np.ascontiguousarray(np.array([src.real, src.imag]))
    out = pyfmmlib.lfmm2dparttarg(iprec, xy, 1, q, 0, np.zeros(2 * n, complex), np.zeros((2, 2 * n)), 0, 1, 0, 0,
                                  np.zeros((2, 1)), 0, np.zeros(1, complex), 0, np.zeros((2, 1), complex), 0,
                                  np.zeros((3, 1), complex))
    fld = out[2]
    return fld[0, :n] - 1j * fld[1, :n]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", nargs="+", type=int, default=[1000, 2000, 4000, 8000, 16000])
    ap.add_argument("--iprec", nargs="+", type=int, default=[1, 2, 3, 4])
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args(argv)
    try:
        import pyfmmlib
    except ImportError:
        raise SystemExit("needs pyfmmlib: pip install pyfmmlib") from None
    load = os.getloadavg()
    print(f"- CPU: {cpu_name()}; cores {os.cpu_count()}; load average before: {load[0]:.2f}, {load[1]:.2f}, "
          f"{load[2]:.2f}; pyfmmlib {getattr(pyfmmlib, '__version__', '?')}")
    rng = np.random.default_rng(0)
    print("\n| N | direct (ms) | FMM iprec | FMM (ms) | FMM / direct | max error / max value |\n|---|---|---|---|---|---|")
    for n in args.n:
        sigma = (1.0 + rng.exponential(3.0, n)) * np.exp(1j * rng.normal(np.pi, 0.3, n))
        gamma = rng.normal(0.0, 0.05, n)
        kernels.self_induced_dw(sigma, gamma)
        ref = kernels.self_induced_dw(sigma, gamma)
        t_direct = best(lambda: kernels.self_induced_dw(sigma, gamma), args.repeat)  # noqa: B023 - called here
        for ip in args.iprec:
            w = fmm_self_induced(pyfmmlib, sigma, gamma, ip)
            # the own image is a source like the others; the direct sum keeps it too
            err = np.abs(w - ref).max() / np.abs(ref).max()
            t_fmm = best(lambda: fmm_self_induced(pyfmmlib, sigma, gamma, ip), args.repeat)  # noqa: B023
            print(f"| {n} | {t_direct:.2f} | {ip} | {t_fmm:.2f} | {t_fmm / t_direct:.1f} | {err:.1e} |")
    print(f"\n- load average after: {', '.join(f'{x:.2f}' for x in os.getloadavg())}")


if __name__ == "__main__":
    main()

"""O(N^2) point-vortex sums: numba kernels beside their numpy twins.

Conventions (all sums)
----------------------
* Points are complex numbers ``x + i y`` in units of length (the circle plane is
  scaled so that the body is the unit circle ``|sigma| = 1``).
* A circulation ``Gamma`` (length^2 / time) is positive counter-clockwise.  The
  complex potential of a vortex at ``sigma_k`` is
  ``w = -(i Gamma_k / 2 pi) log(sigma - sigma_k)``, so a counter-clockwise vortex
  at the origin induces the velocity ``(-y, x) Gamma / (2 pi r^2)``.
* Every sum returns the complex derivative of the potential, ``dW/dsigma``, which
  is the *conjugate* velocity ``u - i v`` (length / time) in that plane.
* Circle plane: vortex ``k`` comes with its image of circulation ``-Gamma_k`` at
  the inverse point ``1 / conj(sigma_k)`` inside the body, so that the unit circle
  is a streamline:

      dW/dsigma = sum_k -(i Gamma_k / 2 pi) [1/(sigma - sigma_k) - 1/(sigma - 1/conj(sigma_k))].

  Sources must lie outside the body (``|sigma_k| > 1``); this is not checked.
* Optional blob core ``delta >= 0`` (length), applied to the direct
  vortex-vortex term only: ``1/d -> conj(d) / (|d|^2 + delta^2)``.  ``delta = 0``
  is the point vortex.  Image terms are never smoothed (the image lies inside
  the body, away from any point of the fluid).

Layers
------
For each sum there is

* a public function (``induced_dw``, ``self_induced_dw``, ``biot_savart``) taking
  complex array_like input and choosing a back-end;
* ``*_numba``: the compiled direct sum, working on separate real and imaginary
  float64 arrays, tiled over targets, with a parallel driver
  (``numba.njit(parallel=True, fastmath=False, cache=True)``, ``prange`` over
  the tiles) and a serial one over the same tile code;
* ``*_numpy``: the slow, obvious, vectorised twin that the tests compare against.

Back-end choice (``backend="auto"``): the numpy twin for fewer than
:data:`NUMBA_MIN_PAIRS` target-source pairs, the serial numba kernel up to
:data:`NUMBA_PARALLEL_MIN_PAIRS` pairs, the parallel one beyond.  Both thresholds
were measured with ``benchmarks/bench_kernels.py`` (see ``docs/performance.md``).
The parallel kernels use numba's thread pool (``NUMBA_NUM_THREADS``, or
``numba.set_num_threads``); when several processes share the cores (parameter
sweeps), give each one thread or pass ``backend="numba-serial"``, since a
thread that waits for a busy core stalls the whole parallel call.

Kernel design
-------------
The targets are cut into tiles of :data:`TILE` points, one ``prange`` iteration
per tile.  Inside a tile the loop over sources is outermost and the loop over the
tile's targets innermost, so each target accumulates into its own slot: the inner
loop vectorises without reassociating any floating-point sum (``fastmath`` stays
off and the result does not depend on the thread count).  The tile's targets and
accumulators stay in L1 cache while the sources stream past.  Complex division is
avoided: ``1/(x + i y) = (x - i y)/(x^2 + y^2)``, and the direct and image
denominators share a single division.  The kernels are compiled with
``error_model="numpy"``: a zero divisor gives inf/nan as in the numpy twins
instead of a Python ZeroDivisionError check, which would stop the inner loop
from vectorising.  Measured: split real arrays beat complex128 arrays (see the
layout table in ``docs/performance.md``).
"""

from __future__ import annotations

import math
from contextlib import contextmanager

import numpy as np
from numba import njit, prange

__all__ = [
    "NUMBA_MIN_PAIRS",
    "NUMBA_PARALLEL_MIN_PAIRS",
    "SYMMETRIC_MIN_VORTICES",
    "TILE",
    "current_backend",
    "fused_enabled",
    "fused_steps",
    "induced_dw",
    "induced_dw_numba",
    "induced_dw_numpy",
    "self_induced_dw",
    "self_induced_dw_numba",
    "self_induced_dw_numpy",
    "biot_savart",
    "biot_savart_numba",
    "biot_savart_numpy",
    "induced_w",
    "induced_w_numba",
    "induced_w_numpy",
    "default_backend",
]

#: Vortices from which :func:`self_induced_dw_numba` visits each pair once by default (the
#: symmetric kernel); below, the plain kernel is faster (benchmarks/bench_kernels.py, docs/performance.md).
SYMMETRIC_MIN_VORTICES = 1000

#: Targets per tile of the numba kernels (tile sizes from 128 to 1024 run within
#: a few per cent of each other; see docs/performance.md).
TILE = 256

#: ``backend="auto"`` uses the numpy twin below this many target-source pairs.
#: Measured: once loaded, the serial numba kernel is faster than the numpy twin
#: at every size (about 5 us against 17 us per call for a single pair), so only
#: empty input goes to numpy.  The first numba call of a process pays a one-off
#: load of the compiled code from the cache (a fraction of a second; a few
#: seconds of compilation when there is no cache yet).
NUMBA_MIN_PAIRS = 1

#: ``backend="auto"`` / ``"numba"`` switch from the serial to the parallel
#: (``prange``) kernel at this many pairs.  Measured on 2 cores with idle cores,
#: the two break even near 256 x 256 pairs; but with a core busy elsewhere a
#: parallel call can stall for a scheduler slice (~14 ms, seen in a foil run
#: where it made the parallel sum 40x slower than the serial one at N = 600).
#: The switch is therefore set where the serial sum itself takes a few ms
#: (2000 x 2000 pairs), so a stall costs at most about its own length.
NUMBA_PARALLEL_MIN_PAIRS = 4_000_000

_INV_2PI = 1.0 / (2.0 * math.pi)
_NUMPY_BLOCK = 1 << 18  # pair-matrix entries per block of the numpy twins

_BACKENDS = ("auto", "numpy", "numba", "numba-serial", "numba-parallel")

# What ``backend="auto"`` means; changed only inside :func:`default_backend`.
_AUTO = ["auto"]


# --------------------------------------------------------------------------
# numba kernels (real arithmetic on split real / imaginary arrays)
# --------------------------------------------------------------------------


@njit(fastmath=False, error_model="numpy", cache=True)
def _images(sx, sy, gam):  # pragma: no cover - compiled
    """Image points 1/conj(sigma) = sigma/|sigma|^2 and strengths Gamma/(2 pi)."""
    n = sx.size
    ix = np.empty(n)
    iy = np.empty(n)
    c = np.empty(n)
    for j in range(n):
        r2 = sx[j] * sx[j] + sy[j] * sy[j]
        ix[j] = sx[j] / r2
        iy[j] = sy[j] / r2
        c[j] = gam[j] * _INV_2PI
    return ix, iy, c


@njit(fastmath=False, error_model="numpy", cache=True)
def _strengths(gam):  # pragma: no cover - compiled
    c = np.empty(gam.size)
    for j in range(gam.size):
        c[j] = gam[j] * _INV_2PI
    return c


# One tile of targets (X, Y), accumulating into (R, Im).  The tile arrays are
# views indexed from 0, which lets LLVM prove the indices non-negative and
# vectorise the inner loop.  For a pair (target t, vortex j) with direct offset
# d = t - sigma_j, image offset e = t - 1/conj(sigma_j), p = |d|^2 + delta^2,
# q = |e|^2 and c = Gamma_j/(2 pi):
#   -(i c) conj(d)/p + (i c) conj(e)/q  ->  Re += c (e_y/q - d_y/p),  Im += c (e_x/q - d_x/p)
# and the two reciprocals share one division: c/p = s q, c/q = s p, s = c/(p q).


@njit(fastmath=False, error_model="numpy", cache=True)
def _tile_vortices_images(X, Y, R, Im, sx, sy, ix, iy, c, d2):  # pragma: no cover - compiled
    m = X.size
    for j in range(sx.size):
        xj = sx[j]
        yj = sy[j]
        xm = ix[j]
        ym = iy[j]
        cj = c[j]
        for i in range(m):
            dx = X[i] - xj
            dy = Y[i] - yj
            ex = X[i] - xm
            ey = Y[i] - ym
            p = dx * dx + dy * dy + d2
            q = ex * ex + ey * ey
            s = cj / (p * q)
            a = s * q  # c / p   (direct)
            w = s * p  # c / q   (image)
            R[i] += w * ey - a * dy
            Im[i] += w * ex - a * dx


@njit(fastmath=False, error_model="numpy", cache=True)
def _tile_self_vortices_images(X, Y, R, Im, i0, sx, sy, ix, iy, c, d2):  # pragma: no cover - compiled
    # The tile holds vortices i0 .. i0 + m - 1 themselves.
    m = X.size
    for j in range(sx.size):
        xj = sx[j]
        yj = sy[j]
        xm = ix[j]
        ym = iy[j]
        cj = c[j]
        # local targets other than vortex j get both terms: split the range around it
        if i0 <= j < i0 + m:
            lo = j - i0
            hi = lo + 1
        else:
            lo = m
            hi = m
        for i in range(lo):
            dx = X[i] - xj
            dy = Y[i] - yj
            ex = X[i] - xm
            ey = Y[i] - ym
            p = dx * dx + dy * dy + d2
            q = ex * ex + ey * ey
            s = cj / (p * q)
            a = s * q
            w = s * p
            R[i] += w * ey - a * dy
            Im[i] += w * ex - a * dx
        for i in range(hi, m):
            dx = X[i] - xj
            dy = Y[i] - yj
            ex = X[i] - xm
            ey = Y[i] - ym
            p = dx * dx + dy * dy + d2
            q = ex * ex + ey * ey
            s = cj / (p * q)
            a = s * q
            w = s * p
            R[i] += w * ey - a * dy
            Im[i] += w * ex - a * dx
        # vortex j itself: its own image only (its own log term is omitted)
        if lo < hi:
            ex = xj - xm
            ey = yj - ym
            w = cj / (ex * ex + ey * ey)
            R[lo] += w * ey
            Im[lo] += w * ex


@njit(fastmath=False, error_model="numpy", cache=True)
def _tile_self_vortices(X, Y, R, Im, i0, zx, zy, c, d2):  # pragma: no cover - compiled
    # Unbounded plane, no images; the tile holds vortices i0 .. i0 + m - 1.
    m = X.size
    for j in range(zx.size):
        xj = zx[j]
        yj = zy[j]
        cj = c[j]
        if i0 <= j < i0 + m:
            lo = j - i0
            hi = lo + 1
        else:
            lo = m
            hi = m
        for i in range(lo):
            dx = X[i] - xj
            dy = Y[i] - yj
            a = cj / (dx * dx + dy * dy + d2)
            R[i] -= a * dy
            Im[i] -= a * dx
        for i in range(hi, m):
            dx = X[i] - xj
            dy = Y[i] - yj
            a = cj / (dx * dx + dy * dy + d2)
            R[i] -= a * dy
            Im[i] -= a * dx


# Drivers: the same tiles, in parallel (prange over target tiles) or in series.
# Separate functions (not one function jitted twice) so that their caches differ.


@njit(parallel=True, fastmath=False, error_model="numpy", cache=True)
def _induced_dw_parallel(tx, ty, sx, sy, gam, delta, tile):  # pragma: no cover - compiled
    """Circle plane, vortices plus images, at targets; returns (Re, Im) of dW/dsigma."""
    ix, iy, c = _images(sx, sy, gam)
    nt = tx.size
    ur = np.zeros(nt)
    ui = np.zeros(nt)
    for b in prange((nt + tile - 1) // tile):
        i0 = b * tile
        i1 = min(i0 + tile, nt)
        _tile_vortices_images(tx[i0:i1], ty[i0:i1], ur[i0:i1], ui[i0:i1], sx, sy, ix, iy, c, delta * delta)
    return ur, ui


@njit(fastmath=False, error_model="numpy", cache=True)
def _induced_dw_serial(tx, ty, sx, sy, gam, delta, tile):  # pragma: no cover - compiled
    ix, iy, c = _images(sx, sy, gam)
    nt = tx.size
    ur = np.zeros(nt)
    ui = np.zeros(nt)
    for b in range((nt + tile - 1) // tile):
        i0 = b * tile
        i1 = min(i0 + tile, nt)
        _tile_vortices_images(tx[i0:i1], ty[i0:i1], ur[i0:i1], ui[i0:i1], sx, sy, ix, iy, c, delta * delta)
    return ur, ui


@njit(parallel=True, fastmath=False, error_model="numpy", cache=True)
def _self_induced_dw_parallel(sx, sy, gam, delta, tile):  # pragma: no cover - compiled
    """Circle plane, at each vortex: all other vortices plus all images (own image kept)."""
    ix, iy, c = _images(sx, sy, gam)
    n = sx.size
    ur = np.zeros(n)
    ui = np.zeros(n)
    for b in prange((n + tile - 1) // tile):
        i0 = b * tile
        i1 = min(i0 + tile, n)
        _tile_self_vortices_images(sx[i0:i1], sy[i0:i1], ur[i0:i1], ui[i0:i1], i0, sx, sy, ix, iy, c, delta * delta)
    return ur, ui


@njit(fastmath=False, error_model="numpy", cache=True)
def _self_induced_dw_serial(sx, sy, gam, delta, tile):  # pragma: no cover - compiled
    ix, iy, c = _images(sx, sy, gam)
    n = sx.size
    ur = np.zeros(n)
    ui = np.zeros(n)
    for b in range((n + tile - 1) // tile):
        i0 = b * tile
        i1 = min(i0 + tile, n)
        _tile_self_vortices_images(sx[i0:i1], sy[i0:i1], ur[i0:i1], ui[i0:i1], i0, sx, sy, ix, iy, c, delta * delta)
    return ur, ui


# Pair-symmetric self-induced sum.  For vortices i, j with d = s_i - s_j and
# D = s_i conj(s_j) - 1 (so that s_i - 1/conj(s_j) = D/conj(s_j) and D_ji = conj(D_ij)), one
# reciprocal s = 1/(p q), p = |d|^2 + delta^2, q = |D|^2 serves both directions and both terms:
#   to i:  -(i c_j) conj(d)/p + (i c_j) conj(E)/q,   E = s_j D = |s_j|^2 s_i - s_j
#   to j:  +(i c_i) conj(d)/p + (i c_i) F/q,         F = conj(s_i) D = |s_i|^2 conj(s_j) - conj(s_i)
# Each unordered pair is visited once.  The row of target tile I (its own triangle and every
# later tile) accumulates into its own partial arrays, which are summed in tile order at the
# end: the result does not depend on the thread count, and the serial and parallel drivers
# agree bitwise.  ``reassoc`` lets the per-source sum over the tile's targets vectorise; it
# changes the rounding (not the meaning) of the sum against the plain kernel.


@njit(fastmath={"reassoc", "nsz", "contract"}, error_model="numpy", cache=True)
def _tile_sym(X, Y, RR, CC, R, Im, sx, sy, r2, c, d2, R2, I2):  # pragma: no cover - compiled
    m = X.size
    for j in range(sx.size):
        xj = sx[j]
        yj = sy[j]
        rj = r2[j]
        cj = c[j]
        accr = 0.0
        acci = 0.0
        for i in range(m):
            xi = X[i]
            yi = Y[i]
            dx = xi - xj
            dy = yi - yj
            Dx = xi * xj + yi * yj - 1.0
            Dy = yi * xj - xi * yj
            p = dx * dx + dy * dy + d2
            q = Dx * Dx + Dy * Dy
            s = 1.0 / (p * q)
            a = s * q  # 1/p (direct)
            b = s * p  # 1/q (image)
            Ex = rj * xi - xj
            Ey = rj * yi - yj
            Fx = RR[i] * xj - xi
            Fy = yi - RR[i] * yj
            R[i] += cj * (b * Ey - a * dy)
            Im[i] += cj * (b * Ex - a * dx)
            accr += CC[i] * (a * dy - b * Fy)
            acci += CC[i] * (a * dx + b * Fx)
        R2[j] += accr
        I2[j] += acci


@njit(fastmath=False, error_model="numpy", cache=True)
def _sym_row(I, tile, sx, sy, r2, c, d2, PR, PI):  # pragma: no cover - compiled
    n = sx.size
    i0 = I * tile
    i1 = min(i0 + tile, n)
    R = PR[I]
    Im = PI[I]
    for i in range(i0, i1 - 1):  # the tile's own triangle, row by row
        _tile_sym(sx[i:i + 1], sy[i:i + 1], r2[i:i + 1], c[i:i + 1], R[i:i + 1], Im[i:i + 1],
                  sx[i + 1:i1], sy[i + 1:i1], r2[i + 1:i1], c[i + 1:i1], d2, R[i + 1:i1], Im[i + 1:i1])
    if i1 < n:  # against every later vortex
        _tile_sym(sx[i0:i1], sy[i0:i1], r2[i0:i1], c[i0:i1], R[i0:i1], Im[i0:i1],
                  sx[i1:], sy[i1:], r2[i1:], c[i1:], d2, R[i1:], Im[i1:])


@njit(fastmath=False, error_model="numpy", cache=True)
def _sym_setup(sx, sy, gam, tile):  # pragma: no cover - compiled
    n = sx.size
    r2 = np.empty(n)
    c = np.empty(n)
    for k in range(n):
        r2[k] = sx[k] * sx[k] + sy[k] * sy[k]
        c[k] = gam[k] * _INV_2PI
    nt = (n + tile - 1) // tile
    return r2, c, nt, np.zeros((nt, n)), np.zeros((nt, n))


@njit(fastmath=False, error_model="numpy", cache=True)
def _sym_finish(sx, sy, r2, c, PR, PI):  # pragma: no cover - compiled
    n = sx.size
    ur = np.zeros(n)
    ui = np.zeros(n)
    for I in range(PR.shape[0]):
        for k in range(n):
            ur[k] += PR[I, k]
            ui[k] += PI[I, k]
    for k in range(n):  # each vortex's own image: (i c_k) conj(s_k)/(|s_k|^2 - 1)
        w = c[k] / (r2[k] - 1.0)
        ur[k] += w * sy[k]
        ui[k] += w * sx[k]
    return ur, ui


@njit(parallel=True, fastmath=False, error_model="numpy", cache=True)
def _self_induced_dw_sym_parallel(sx, sy, gam, delta, tile):  # pragma: no cover - compiled
    r2, c, nt, PR, PI = _sym_setup(sx, sy, gam, tile)
    # rows b and nt-1-b together: equal work per iteration (row I has nt - I tiles)
    for b in prange((nt + 1) // 2):
        _sym_row(b, tile, sx, sy, r2, c, delta * delta, PR, PI)
        if nt - 1 - b != b:
            _sym_row(nt - 1 - b, tile, sx, sy, r2, c, delta * delta, PR, PI)
    return _sym_finish(sx, sy, r2, c, PR, PI)


@njit(fastmath=False, error_model="numpy", cache=True)
def _self_induced_dw_sym_serial(sx, sy, gam, delta, tile):  # pragma: no cover - compiled
    r2, c, nt, PR, PI = _sym_setup(sx, sy, gam, tile)
    for b in range((nt + 1) // 2):
        _sym_row(b, tile, sx, sy, r2, c, delta * delta, PR, PI)
        if nt - 1 - b != b:
            _sym_row(nt - 1 - b, tile, sx, sy, r2, c, delta * delta, PR, PI)
    return _sym_finish(sx, sy, r2, c, PR, PI)


@njit(parallel=True, fastmath=False, error_model="numpy", cache=True)
def _biot_savart_parallel(zx, zy, gam, delta, tile):  # pragma: no cover - compiled
    """Free vortices, no body, at each vortex (self excluded); returns (Re, Im) of u - i v."""
    c = _strengths(gam)
    n = zx.size
    ur = np.zeros(n)
    ui = np.zeros(n)
    for b in prange((n + tile - 1) // tile):
        i0 = b * tile
        i1 = min(i0 + tile, n)
        _tile_self_vortices(zx[i0:i1], zy[i0:i1], ur[i0:i1], ui[i0:i1], i0, zx, zy, c, delta * delta)
    return ur, ui


@njit(fastmath=False, error_model="numpy", cache=True)
def _biot_savart_serial(zx, zy, gam, delta, tile):  # pragma: no cover - compiled
    c = _strengths(gam)
    n = zx.size
    ur = np.zeros(n)
    ui = np.zeros(n)
    for b in range((n + tile - 1) // tile):
        i0 = b * tile
        i1 = min(i0 + tile, n)
        _tile_self_vortices(zx[i0:i1], zy[i0:i1], ur[i0:i1], ui[i0:i1], i0, zx, zy, c, delta * delta)
    return ur, ui


# --------------------------------------------------------------------------
# helpers
# --------------------------------------------------------------------------


def _as_points(z, name):
    z = np.asarray(z, dtype=np.complex128)
    if z.ndim > 1:
        raise ValueError(f"{name} must be a scalar or a 1-D array of complex points")
    return np.atleast_1d(z)


def _as_gammas(gammas, n):
    g = np.asarray(gammas, dtype=np.float64)
    if g.ndim == 0:
        g = np.full(n, float(g))
    if g.shape != (n,):
        raise ValueError(f"gammas must have shape ({n},), got {g.shape}")
    return np.ascontiguousarray(g)


def _check_delta(delta):
    delta = float(delta)
    if not delta >= 0.0:
        raise ValueError(f"delta must be >= 0, got {delta}")
    return delta


def _check_tile(tile):
    tile = int(tile)
    if tile < 1:
        raise ValueError(f"tile must be >= 1, got {tile}")
    return tile


def _split(z):
    return np.ascontiguousarray(z.real), np.ascontiguousarray(z.imag)


@contextmanager
def default_backend(backend: str):
    """Make ``backend="auto"`` mean ``backend`` for every public sum inside the block.

    For benchmarks and comparisons of whole simulations on the numpy twins
    (``"numpy"``) against the compiled kernels; the previous meaning is
    restored on exit.  Not thread-safe (a module-level setting).

    Parameters
    ----------
    backend : {"auto", "numpy", "numba", "numba-serial", "numba-parallel"}
        What ``"auto"`` means inside the block.

    Yields
    ------
    None

    Examples
    --------
    >>> with default_backend("numpy"):
    ...     pass  # every ``backend="auto"`` call here runs the numpy twin
    """
    if backend not in _BACKENDS:
        raise ValueError(f"backend must be one of {_BACKENDS}, got {backend!r}")
    old = _AUTO[0]
    _AUTO[0] = backend
    try:
        yield
    finally:
        _AUTO[0] = old


_FUSED = [True]


@contextmanager
def fused_steps(enabled: bool):
    """Switch the compiled stage and release kernels (:mod:`~headway.models.foil.rates_kernel`,
    :mod:`~headway.models.foil.release_kernel`) on or off inside the block.

    Off, a foil step runs their Python twins around the compiled vortex sums: the comparison of
    the benchmarks (``benchmarks/bench_foil_step.py``). Not thread-safe (a module-level setting).

    Parameters
    ----------
    enabled : bool
        Use the fused kernels (the default outside any block).

    Yields
    ------
    None
    """
    old = _FUSED[0]
    _FUSED[0] = bool(enabled)
    try:
        yield
    finally:
        _FUSED[0] = old


def fused_enabled() -> bool:
    """Whether a foil step uses the fused compiled kernels now (:func:`fused_steps`, and not the
    numpy twins of :func:`default_backend`).

    Returns
    -------
    bool
    """
    return _FUSED[0] and _AUTO[0] != "numpy"


def current_backend() -> str:
    """What ``backend="auto"`` means now (:func:`default_backend`): ``"auto"`` unless a block
    changed it.

    Returns
    -------
    str
        One of ``"auto"``, ``"numpy"``, ``"numba"``, ``"numba-serial"``, ``"numba-parallel"``.
    """
    return _AUTO[0]


def _backend(backend, npairs):
    """'numpy', 'serial' or 'parallel' for a public call with ``npairs`` pairs."""
    if backend not in _BACKENDS:
        raise ValueError(f"backend must be one of {_BACKENDS}, got {backend!r}")
    if backend == "auto":
        backend = _AUTO[0]
    if backend == "numpy" or (backend == "auto" and npairs < NUMBA_MIN_PAIRS):
        return "numpy"
    if backend == "numba-serial":
        return "serial"
    if backend == "numba-parallel":
        return "parallel"
    return "parallel" if npairs >= NUMBA_PARALLEL_MIN_PAIRS else "serial"


def _parallel(parallel, npairs):
    if parallel is None:
        return npairs >= NUMBA_PARALLEL_MIN_PAIRS
    return bool(parallel)


def _blocks(n_rows, n_cols):
    """Row ranges keeping each numpy pair block near _NUMPY_BLOCK entries."""
    step = max(1, _NUMPY_BLOCK // max(n_cols, 1))
    for r0 in range(0, n_rows, step):
        yield r0, min(r0 + step, n_rows)


# --------------------------------------------------------------------------
# circle plane: vortices and their images, at arbitrary targets
# --------------------------------------------------------------------------


def induced_dw_numba(targets, sources, gammas, delta=0.0, *, tile=TILE, parallel=None):
    """Compiled :func:`induced_dw`.

    Parameters
    ----------
    targets, sources, gammas, delta
        As in :func:`induced_dw`.
    tile : int
        Targets per tile.
    parallel : bool or None
        The ``prange`` kernel (True), the serial one (False), or decide by size (None:
        ``NUMBA_PARALLEL_MIN_PAIRS``).

    Returns
    -------
    ndarray of complex128, shape of ``targets``
        As in :func:`induced_dw`.
    """
    t = np.asarray(targets, dtype=np.complex128)
    shape = t.shape
    s = _as_points(sources, "sources")
    g = _as_gammas(gammas, s.size)
    tx, ty = _split(t.ravel())
    sx, sy = _split(s)
    kernel = _induced_dw_parallel if _parallel(parallel, t.size * s.size) else _induced_dw_serial
    ur, ui = kernel(tx, ty, sx, sy, g, _check_delta(delta), _check_tile(tile))
    return (ur + 1j * ui).reshape(shape)


def induced_dw_numpy(targets, sources, gammas, delta=0.0):
    """Numpy twin of :func:`induced_dw`: the literal complex formula, in row blocks.

    Parameters
    ----------
    targets, sources, gammas, delta
        As in :func:`induced_dw`.

    Returns
    -------
    ndarray of complex128, shape of ``targets``
        As in :func:`induced_dw`.
    """
    t = np.asarray(targets, dtype=np.complex128)
    shape = t.shape
    t = t.ravel()
    s = _as_points(sources, "sources")
    g = _as_gammas(gammas, s.size)
    delta = _check_delta(delta)
    image = 1.0 / np.conj(s)
    coef = -1j * g / (2.0 * np.pi)
    out = np.zeros(t.size, dtype=np.complex128)
    for r0, r1 in _blocks(t.size, s.size):
        d = t[r0:r1, None] - s[None, :]
        direct = np.conj(d) / (np.abs(d) ** 2 + delta**2)
        img = 1.0 / (t[r0:r1, None] - image[None, :])
        out[r0:r1] = ((direct - img) * coef[None, :]).sum(axis=1)
    return out.reshape(shape)


def induced_dw(targets, sources, gammas, delta=0.0, *, backend="auto"):
    """dW/dsigma at target points from circle-plane vortices and their images.

    Evaluates, at every target ``sigma``,

        dW/dsigma = sum_k -(i Gamma_k / 2 pi) [K(sigma - sigma_k) - 1/(sigma - 1/conj(sigma_k))],

    with ``K(d) = conj(d) / (|d|^2 + delta^2)`` (``= 1/d`` for ``delta = 0``).
    No term is excluded: targets are assumed not to coincide with sources (use
    :func:`self_induced_dw` at the vortices themselves).  Only the vortices'
    part of the flow is returned; body-motion terms are added elsewhere.

    Parameters
    ----------
    targets : complex or array_like of complex, any shape (M points)
        Circle-plane points where dW/dsigma is wanted (length units, body = unit
        circle), e.g. a 2-D grid.
    sources : (N,) array_like of complex
        Vortex positions, ``|sigma_k| > 1`` (not checked).
    gammas : float or (N,) array_like of float
        Circulations Gamma_k (length^2/time), positive counter-clockwise.
    delta : float, optional
        Blob core radius (length) of the direct term, ``>= 0``; 0 (default) is
        the point vortex.
    backend : {"auto", "numpy", "numba", "numba-serial", "numba-parallel"}, optional
        ``"auto"`` (default): numpy twin below ``NUMBA_MIN_PAIRS`` pairs, else
        ``"numba"``, which runs the serial kernel below ``NUMBA_PARALLEL_MIN_PAIRS``
        pairs and the parallel one from there on; the last two force a kernel.

    Returns
    -------
    ndarray of complex128, shape of ``targets``
        dW/dsigma = u - i v (length/time) in the circle plane.
    """
    t = np.asarray(targets, dtype=np.complex128)
    s = _as_points(sources, "sources")
    kind = _backend(backend, t.size * s.size)
    if kind == "numpy":
        return induced_dw_numpy(t, s, gammas, delta)
    return induced_dw_numba(t, s, gammas, delta, parallel=kind == "parallel")


# --------------------------------------------------------------------------
# circle plane: at the vortices themselves (own log term omitted)
# --------------------------------------------------------------------------


def self_induced_dw_numba(sources, gammas, delta=0.0, *, tile=TILE, parallel=None, symmetric=None):
    """Compiled :func:`self_induced_dw`; ``tile`` and ``parallel`` as in :func:`induced_dw_numba`.

    ``symmetric=True`` visits each unordered pair once (one division for both
    directions and both terms, about 1.3-1.5x faster from a few thousand vortices
    on); ``False`` runs the plain tiled kernel over ordered pairs, faster below about
    a thousand vortices (1.4-1.8x at 50-400, whose per-tile partial sums the
    symmetric kernel pays for); ``None`` (default) picks by
    :data:`SYMMETRIC_MIN_VORTICES`.  The two agree to round-off; each gives the same
    bits serial or parallel, whatever the thread count.

    Parameters
    ----------
    sources, gammas, delta
        As in :func:`self_induced_dw`.
    tile, parallel
        As in :func:`induced_dw_numba`.
    symmetric : bool or None
        Visit each unordered pair once (None: from :data:`SYMMETRIC_MIN_VORTICES` on).

    Returns
    -------
    (N,) ndarray of complex128
        As in :func:`self_induced_dw`.
    """
    s = _as_points(sources, "sources")
    g = _as_gammas(gammas, s.size)
    sx, sy = _split(s)
    par = _parallel(parallel, s.size * s.size)
    if symmetric is None:
        symmetric = s.size >= SYMMETRIC_MIN_VORTICES
    if symmetric:
        kernel = _self_induced_dw_sym_parallel if par else _self_induced_dw_sym_serial
    else:
        kernel = _self_induced_dw_parallel if par else _self_induced_dw_serial
    ur, ui = kernel(sx, sy, g, _check_delta(delta), _check_tile(tile))
    return ur + 1j * ui


def self_induced_dw_numpy(sources, gammas, delta=0.0):
    """Numpy twin of :func:`self_induced_dw`: full pair matrix, diagonal of the direct term zeroed.

    Parameters
    ----------
    sources, gammas, delta
        As in :func:`self_induced_dw`.

    Returns
    -------
    (N,) ndarray of complex128
        As in :func:`self_induced_dw`.
    """
    s = _as_points(sources, "sources")
    g = _as_gammas(gammas, s.size)
    delta = _check_delta(delta)
    image = 1.0 / np.conj(s)
    coef = -1j * g / (2.0 * np.pi)
    out = np.zeros(s.size, dtype=np.complex128)
    for r0, r1 in _blocks(s.size, s.size):
        d = s[r0:r1, None] - s[None, :]
        with np.errstate(divide="ignore", invalid="ignore"):
            direct = np.conj(d) / (np.abs(d) ** 2 + delta**2)
        rows = np.arange(r0, r1)
        direct[rows - r0, rows] = 0.0  # omit vortex k's own log term
        img = 1.0 / (s[r0:r1, None] - image[None, :])  # every image, its own included
        out[r0:r1] = ((direct - img) * coef[None, :]).sum(axis=1)
    return out


def self_induced_dw(sources, gammas, delta=0.0, *, backend="auto"):
    """dW~_k/dsigma at each circle-plane vortex: every other vortex and every image.

    For each vortex k,

        dW~_k/dsigma = sum_{j != k} -(i Gamma_j / 2 pi) K(sigma_k - sigma_j)
                       + sum_j (i Gamma_j / 2 pi) / (sigma_k - 1/conj(sigma_j)),

    i.e. the vortex's own log term is omitted while its own image is kept (the
    W~_k of the Routh-corrected vortex velocity).  ``K`` is the blob kernel of
    :func:`induced_dw`.  The Routh term and the map derivative are applied by
    the caller.

    Parameters
    ----------
    sources : (N,) array_like of complex
        Vortex positions in the circle plane, ``|sigma_k| > 1`` (not checked).
    gammas : float or (N,) array_like of float
        Circulations (length^2/time), positive counter-clockwise.
    delta : float, optional
        Blob core radius (length) of the vortex-vortex term, ``>= 0``.
    backend : {"auto", "numpy", "numba", "numba-serial", "numba-parallel"}, optional
        ``"auto"`` (default): numpy twin below ``NUMBA_MIN_PAIRS`` pairs, else
        ``"numba"``, which runs the serial kernel below ``NUMBA_PARALLEL_MIN_PAIRS``
        pairs and the parallel one from there on; the last two force a kernel.

    Returns
    -------
    (N,) ndarray of complex128
        dW~_k/dsigma = u - i v (length/time) at each vortex, circle plane.
    """
    s = _as_points(sources, "sources")
    kind = _backend(backend, s.size * s.size)
    if kind == "numpy":
        return self_induced_dw_numpy(s, gammas, delta)
    return self_induced_dw_numba(s, gammas, delta, parallel=kind == "parallel")


# --------------------------------------------------------------------------
# lab plane: free vortices without a body
# --------------------------------------------------------------------------


def biot_savart_numba(z, gammas, delta=0.0, *, tile=TILE, parallel=None):
    """Compiled :func:`biot_savart`; ``tile`` and ``parallel`` as in :func:`induced_dw_numba`.

    Parameters
    ----------
    z, gammas, delta
        As in :func:`biot_savart`.
    tile, parallel
        As in :func:`induced_dw_numba`.

    Returns
    -------
    (N,) ndarray of complex128
        As in :func:`biot_savart`.
    """
    z = _as_points(z, "z")
    g = _as_gammas(gammas, z.size)
    zx, zy = _split(z)
    kernel = _biot_savart_parallel if _parallel(parallel, z.size * z.size) else _biot_savart_serial
    ur, ui = kernel(zx, zy, g, _check_delta(delta), _check_tile(tile))
    return ur + 1j * ui


def biot_savart_numpy(z, gammas, delta=0.0):
    """Numpy twin of :func:`biot_savart`: full pair matrix with a zeroed diagonal.

    Parameters
    ----------
    z, gammas, delta
        As in :func:`biot_savart`.

    Returns
    -------
    (N,) ndarray of complex128
        As in :func:`biot_savart`.
    """
    z = _as_points(z, "z")
    g = _as_gammas(gammas, z.size)
    delta = _check_delta(delta)
    coef = -1j * g / (2.0 * np.pi)
    out = np.zeros(z.size, dtype=np.complex128)
    for r0, r1 in _blocks(z.size, z.size):
        d = z[r0:r1, None] - z[None, :]
        with np.errstate(divide="ignore", invalid="ignore"):
            k = np.conj(d) / (np.abs(d) ** 2 + delta**2)
        rows = np.arange(r0, r1)
        k[rows - r0, rows] = 0.0
        out[r0:r1] = (k * coef[None, :]).sum(axis=1)
    return out


def biot_savart(z, gammas, delta=0.0, *, backend="auto"):
    """Conjugate velocity at each of N free point vortices in the unbounded plane.

    For each vortex k (no body, no images, self excluded)

        u_k - i v_k = sum_{j != k} -(i Gamma_j / 2 pi) conj(z_k - z_j) / (|z_k - z_j|^2 + delta^2).

    A counter-clockwise (``Gamma > 0``) vortex at the origin moves a point at
    ``(x, y)`` with ``(u, v) = Gamma (-y, x) / (2 pi r^2)`` (``delta = 0``).
    Useful for wake diagnostics and as a closed-form test of the kernels.

    Parameters
    ----------
    z : (N,) array_like of complex
        Vortex positions (length).
    gammas : float or (N,) array_like of float
        Circulations (length^2/time), positive counter-clockwise.
    delta : float, optional
        Blob core radius (length), ``>= 0``; 0 (default) is the point vortex.
    backend : {"auto", "numpy", "numba", "numba-serial", "numba-parallel"}, optional
        ``"auto"`` (default): numpy twin below ``NUMBA_MIN_PAIRS`` pairs, else
        ``"numba"``, which runs the serial kernel below ``NUMBA_PARALLEL_MIN_PAIRS``
        pairs and the parallel one from there on; the last two force a kernel.

    Returns
    -------
    (N,) ndarray of complex128
        ``u - i v`` (length/time) at each vortex; the velocity is ``conj`` of it.
    """
    z = _as_points(z, "z")
    kind = _backend(backend, z.size * z.size)
    if kind == "numpy":
        return biot_savart_numpy(z, gammas, delta)
    return biot_savart_numba(z, gammas, delta, parallel=kind == "parallel")


# --------------------------------------------------------------------------
# circle plane: complex potential of vortices and their images (diagnostics)
# --------------------------------------------------------------------------


@njit(fastmath=False, error_model="numpy", cache=True)
def _induced_w_serial(tx, ty, sx, sy, gam):  # pragma: no cover - compiled
    # W = sum_j -(i c_j) log(d/e), d = t - sigma_j, e = t - 1/conj(sigma_j), c_j = Gamma_j/(2 pi):
    # log(d/e) = log(|d|^2/|e|^2)/2 + i arg(d conj(e)), so Re W += c arg, Im W -= c log|d/e|.
    nt = tx.size
    wr = np.zeros(nt)
    wi = np.zeros(nt)
    for j in range(sx.size):
        r2 = sx[j] * sx[j] + sy[j] * sy[j]
        xm = sx[j] / r2
        ym = sy[j] / r2
        cj = gam[j] * _INV_2PI
        for i in range(nt):
            dx = tx[i] - sx[j]
            dy = ty[i] - sy[j]
            ex = tx[i] - xm
            ey = ty[i] - ym
            wr[i] += cj * math.atan2(dy * ex - dx * ey, dx * ex + dy * ey)
            wi[i] -= 0.5 * cj * math.log((dx * dx + dy * dy) / (ex * ex + ey * ey))
    return wr, wi


def induced_w_numba(targets, sources, gammas):
    """Compiled :func:`induced_w` (serial; the sum is a diagnostic on a few hundred targets).

    Parameters
    ----------
    targets, sources, gammas
        As in :func:`induced_w`.

    Returns
    -------
    ndarray of complex128, shape of ``targets``
        As in :func:`induced_w`.
    """
    t = np.asarray(targets, dtype=np.complex128)
    shape = t.shape
    s = _as_points(sources, "sources")
    g = _as_gammas(gammas, s.size)
    tx, ty = _split(t.ravel())
    sx, sy = _split(s)
    wr, wi = _induced_w_serial(tx, ty, sx, sy, g)
    return (wr + 1j * wi).reshape(shape)


def induced_w_numpy(targets, sources, gammas):
    """Numpy twin of :func:`induced_w`: the literal complex logarithm, in row blocks.

    Parameters
    ----------
    targets, sources, gammas
        As in :func:`induced_w`.

    Returns
    -------
    ndarray of complex128, shape of ``targets``
        As in :func:`induced_w`.
    """
    t = np.asarray(targets, dtype=np.complex128)
    shape = t.shape
    t = t.ravel()
    s = _as_points(sources, "sources")
    g = _as_gammas(gammas, s.size)
    image = 1.0 / np.conj(s)
    out = np.zeros(t.size, dtype=np.complex128)
    for r0, r1 in _blocks(t.size, s.size):
        x = t[r0:r1, None]
        out[r0:r1] = (-0.5j / np.pi) * (np.log((x - s[None, :]) / (x - image[None, :])) @ g)
    return out.reshape(shape)


def induced_w(targets, sources, gammas, *, backend="auto"):
    """Complex potential of circle-plane vortices and their images at target points.

    ``W(sigma) = sum_k -(i Gamma_k / 2 pi) log((sigma - sigma_k)/(sigma - 1/conj(sigma_k)))``,
    principal logarithm of the ratio: the branch cut of each term is the segment
    from the vortex to its image, so the sum is continuous (single-valued) on any
    circle enclosing every vortex, e.g. the contour of a far-field dipole.
    Points vortices only (no blob core).

    Parameters
    ----------
    targets : complex or array_like of complex, any shape
        Circle-plane points (not on a vortex-image segment).
    sources : (N,) array_like of complex
        Vortex positions, ``|sigma_k| > 1`` (not checked).
    gammas : float or (N,) array_like of float
        Circulations (length^2/time), positive counter-clockwise.
    backend : {"auto", "numpy", "numba", "numba-serial", "numba-parallel"}, optional
        ``"numpy"`` the twin; anything else (except an empty input) the serial
        compiled sum.

    Returns
    -------
    ndarray of complex128, shape of ``targets``
        ``W`` (length^2/time).
    """
    t = np.asarray(targets, dtype=np.complex128)
    s = _as_points(sources, "sources")
    if _backend(backend, t.size * s.size) == "numpy":
        return induced_w_numpy(t, s, gammas)
    return induced_w_numba(t, s, gammas)

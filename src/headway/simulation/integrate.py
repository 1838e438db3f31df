"""Adaptive integration segmented at scheduled events, with divergence detection.

The integrator knows nothing about wheels or vortices: it advances ``y' = f(t, y)`` with the
Dormand-Prince 8(5,3) method (DOP853), restarts at every event time (a setpoint or gain step is a
discontinuity of the right-hand side, so it must be a boundary, never something the step-size
control stumbles over), samples the solution at the requested output times, and stops cleanly when
a user check reports divergence (or when a stop test reports that the run is over, e.g. a mission
is complete). The right-hand side of a segment is built from the state at its start, so
sampled-data controllers (a guidance law evaluated at controller ticks) are segments too.

Two methods, one problem:

* ``"dense"``: a DOP853 stepper of this module (the coefficients are scipy's, its public
  :class:`scipy.integrate.DOP853` attributes; the step-size control is scipy's too). Steps are
  not shortened to hit output times: samples inside a step come from the method's 7th-order dense
  output (3 extra right-hand sides per step that holds one). ``check`` runs after every step, and
  a step at whose end it fails is searched, by bisection on the dense output, for the first time
  it fails: the run ends there, with a last sample at that time. The step arithmetic is compiled
  (numba); the right-hand side stays a Python callable.
* ``"stepping"``: Hairer's DOP853 through :class:`scipy.integrate.ode`, integrated to every
  output time (each sample is the end of a step, so a shorter run reproduces the samples of a
  longer one bit for bit, but dense sampling costs several steps per sample); ``check`` runs at
  output times and boundaries, so a divergence is seen at the first output time beyond it. It is
  the reference the dense method is tested against, and the default of :func:`integrate_segments`
  (its callers keep the bit-for-bit prefix property); the cart's driver asks for ``"dense"``.

A stop requested by a signal (:mod:`headway.simulation.interrupt`) is noticed after every accepted
step of the solver, so a run ends within one step of it with the samples computed so far and
``Stop("interrupted", t)``, ``t`` the last sample's time.
"""
from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np
from numba import njit
from scipy.integrate import DOP853, ode

from .interrupt import requested
from .result import Stop

__all__ = ["Integration", "integrate_segments", "output_times", "dop853_tableau", "METHODS"]

#: The methods of :func:`integrate_segments`.
METHODS = ("dense", "stepping")


def dop853_tableau() -> tuple[np.ndarray, np.ndarray]:
    """(A, C): DOP853's extended 16-stage tableau, from scipy's public class attributes.

    Rows 0-11 of ``A`` (16 x 16) and entries 0-11 of the nodes ``C`` (16,) are the step's stages;
    row 12 is ``f(t + h, y_new)`` (the weights ``B``, node 1: first-same-as-last, and the last
    term of the error estimate); rows 13-15 are the dense output's extra stages
    (``A_EXTRA``, ``C_EXTRA``).
    """
    ns = DOP853.n_stages
    n_ext = ns + 1 + len(DOP853.C_EXTRA)
    A = np.zeros((n_ext, n_ext))
    A[:ns, :ns] = DOP853.A
    A[ns, :ns] = DOP853.B
    A[ns + 1:] = DOP853.A_EXTRA
    C = np.concatenate([DOP853.C, [1.0], DOP853.C_EXTRA])
    return A, C


_NS = DOP853.n_stages  # 12 stages; row 12 of K holds f(t + h, y_new)
_A, _C = dop853_tableau()
_B = np.ascontiguousarray(DOP853.B, dtype=np.float64)
_E3 = np.ascontiguousarray(DOP853.E3, dtype=np.float64)  # (13,)
_E5 = np.ascontiguousarray(DOP853.E5, dtype=np.float64)
_D = np.ascontiguousarray(DOP853.D, dtype=np.float64)  # (4, 16)
# scipy's step-size control (scipy.integrate.DOP853): safety factor, bounds of the change of step
# per step, and the exponent of the error (order 7: err ~ h^8)
_SAFETY, _MIN_FACTOR, _MAX_FACTOR = 0.9, 0.2, 10.0
_EXPONENT = -1.0 / (DOP853.error_estimator_order + 1)
_NODES = tuple(float(c) for c in _C)  # the nodes as Python floats (the stage loop runs in Python)


# --------------------------------------------------------------------------
# the compiled arithmetic of one DOP853 step (the right-hand side is called from Python)
# --------------------------------------------------------------------------
# One work array W (18 x n) holds a step: rows 0-15 the stages K (row 12: f(t + h, y_new), rows
# 13-15: the dense output's), row 16 the state y at the step's start, row 17 the state at which
# the next stage is evaluated. One array argument keeps numba's call overhead small: the kernels
# are called from Python about 14 times per step.
_ROW_Y, _ROW_STAGE = 16, 17


@njit(fastmath=False, error_model="numpy", cache=True)
def _stage_state(W, s, h):  # pragma: no cover - compiled
    """W[17] = y + h sum_j A[s, j] K[j]: the state at which stage ``s`` is evaluated."""
    n = W.shape[1]
    for k in range(n):
        W[17, k] = 0.0
    for j in range(s):
        a = _A[s, j]
        if a != 0.0:  # about a third of the tableau is zero
            for k in range(n):
                W[17, k] += a * W[j, k]
    for k in range(n):
        W[17, k] = W[16, k] + h * W[17, k]


@njit(fastmath=False, error_model="numpy", cache=True)
def _step_end(W, h, y_new):  # pragma: no cover - compiled
    """y_new = y + h sum_j B[j] K[j], the 8th-order solution at the end of the step."""
    n = W.shape[1]
    for k in range(n):
        acc = 0.0
        for j in range(_NS):
            acc += _B[j] * W[j, k]
        y_new[k] = W[16, k] + h * acc


@njit(fastmath=False, error_model="numpy", cache=True)
def _error_norm(W, h, y_new, rtol, atol):  # pragma: no cover - compiled
    """DOP853's combined 5th/3rd-order error estimate of the step, in units of the tolerance.

    Needs rows 0-12 of the stages (row 12: f(t + h, y_new)); NaN where ``y_new`` is not finite.
    A step is accepted when it is below 1 (scipy's ``DOP853._estimate_error_norm``).
    """
    n = W.shape[1]
    for k in range(n):
        if not math.isfinite(y_new[k]):
            return math.nan
    e5 = 0.0
    e3 = 0.0
    for k in range(n):
        sc = atol + max(abs(W[16, k]), abs(y_new[k])) * rtol
        a5 = 0.0
        a3 = 0.0
        for j in range(_NS + 1):
            a5 += _E5[j] * W[j, k]
            a3 += _E3[j] * W[j, k]
        e5 += (a5 / sc) ** 2
        e3 += (a3 / sc) ** 2
    if e5 == 0.0 and e3 == 0.0:
        return 0.0
    return abs(h) * e5 / math.sqrt((e5 + 0.01 * e3) * n)


@njit(fastmath=False, error_model="numpy", cache=True)
def _accept(W, y_new):  # pragma: no cover - compiled
    """Start the next step from the accepted one: y = y_new, K[0] = f(t + h, y_new) (first same as last)."""
    for k in range(W.shape[1]):
        W[16, k] = y_new[k]
        W[0, k] = W[12, k]


@njit(fastmath=False, error_model="numpy", cache=True)
def _dense_coefficients(W, h, y_new, F):  # pragma: no cover - compiled
    """Fill ``F`` (7 x n) with the step's dense-output coefficients (all 16 stages set), as scipy's
    ``DOP853._dense_output_impl``."""
    n = W.shape[1]
    for k in range(n):
        dy = y_new[k] - W[16, k]
        F[0, k] = dy
        F[1, k] = h * W[0, k] - dy
        F[2, k] = 2.0 * dy - h * (W[_NS, k] + W[0, k])
    for r in range(4):
        for k in range(n):
            F[3 + r, k] = 0.0
        for j in range(16):
            d = _D[r, j]
            if d != 0.0:
                for k in range(n):
                    F[3 + r, k] += d * W[j, k]
        for k in range(n):
            F[3 + r, k] *= h


@njit(fastmath=False, error_model="numpy", cache=True)
def _dense_values(F, y, x, out):  # pragma: no cover - compiled
    """out[i] = the dense output at the fraction ``x[i]`` in [0, 1] of the step that starts at ``y``
    (the Horner form of scipy's ``Dop853DenseOutput``)."""
    n = y.shape[0]
    for i in range(x.shape[0]):
        xi = x[i]
        for k in range(n):
            v = F[6, k] * xi
            v = (v + F[5, k]) * (1.0 - xi)
            v = (v + F[4, k]) * xi
            v = (v + F[3, k]) * (1.0 - xi)
            v = (v + F[2, k]) * xi
            v = (v + F[1, k]) * (1.0 - xi)
            v = (v + F[0, k]) * xi
            out[i, k] = y[k] + v


def _stop_if_requested(t, y) -> int:
    return -1 if requested() else 0


def output_times(t_final: float, output_dt: float, t0: float = 0.0) -> np.ndarray:
    """Every multiple of ``output_dt`` from ``t0`` up to ``t_final``, and ``t_final`` itself.

    Parameters
    ----------
    t_final : float
        End time (T).
    output_dt : float
        Sampling interval (T), > 0.
    t0 : float
        First time (T).

    Returns
    -------
    numpy.ndarray
        ``t0 + k output_dt`` for ``k = 0, 1, ...`` up to ``t_final`` (to round-off), then ``t_final``
        unless it is the last of them.
    """
    n = int(math.floor((t_final - t0) / output_dt * (1 + 1e-12)))
    t = t0 + output_dt * np.arange(n + 1)
    if t[-1] < t_final - 1e-9 * max(1.0, abs(t_final)):
        t = np.append(t, t_final)
    else:
        t[-1] = t_final if abs(t[-1] - t_final) <= 1e-9 * max(1.0, abs(t_final)) else t[-1]
    return t


@dataclass
class Integration:
    """Samples of one integration: ``y[i]`` is the state at ``t[i]``; ``stop`` says why it ended.

    Parameters
    ----------
    t : numpy.ndarray
        Sample times (T), shape ``(k,)``.
    y : numpy.ndarray
        States at those times, shape ``(k, n)``.
    stop : Stop
        Why the integration ended.
    n_rhs : int
        Right-hand-side calls.
    segments : list of float
        The internal boundaries (T).
    n_steps : int
        Steps tried, accepted and rejected (0 for the ``"stepping"`` method, whose steps scipy
        does not report).

    Attributes
    ----------
    status : str
        ``stop.status``: ``"completed"``, ``"diverged"`` or ``"interrupted"``.
    """

    t: np.ndarray
    y: np.ndarray
    stop: Stop = field(default_factory=lambda: Stop("end"))
    n_rhs: int = 0
    segments: list[float] = field(default_factory=list)
    n_steps: int = 0

    @property
    def status(self) -> str:
        """``"completed"``, ``"diverged"`` or ``"interrupted"``."""
        return self.stop.status


def integrate_segments(
    rhs_for_segment: Callable[[float, np.ndarray], Callable[[float, np.ndarray], Sequence[float]]],
    y0: np.ndarray,
    t_out: np.ndarray,
    events: Sequence[float] = (),
    *,
    rtol: float = 1e-10,
    atol: float = 1e-12,
    check: Callable[[float, np.ndarray], Stop | None] | None = None,
    progress: Callable[[float, float], None] | None = None,
    max_steps: int = 10_000_000,
    max_step: float = 0.0,
    chunk: float | None = None,
    stop: Callable[[float, np.ndarray], Stop | None] | None = None,
    method: str = "stepping",
) -> Integration:
    """Integrate from ``t_out[0]`` through all output times, restarting at each event.

    Parameters
    ----------
    rhs_for_segment : callable
        ``rhs_for_segment(t_start, y_start)`` returns the right-hand side ``f(t, y)`` valid on the
        segment that starts at ``t_start`` in state ``y_start`` (so piecewise-constant inputs,
        including those a controller computes from the state at a tick, are frozen per segment).
        ``f`` returns a sequence of ``len(y0)`` floats and must not keep ``y`` (the dense method
        reuses its buffer).
    y0 : array
        State at ``t_out[0]``.
    t_out : array
        Increasing output times; the first is the start time.
    events : sequence of float
        Times at which the right-hand side changes (integration restarts there).
    rtol, atol : float
        DOP853 tolerances (relative, and absolute in the units of each component).
    check : callable, optional
        ``check(t, y)`` returns a :class:`~headway.simulation.result.Stop` when the run has
        diverged (else ``None``). ``"stepping"``: it is called at every output time and at every
        internal boundary, and the run ends at the first of those where it fails. ``"dense"``: it
        is called at the end of every step; where it fails, the first time in the step at which it
        fails is found by bisection on the dense output (to round-off; the first of several
        crossings only if the step holds one), its ``Stop`` is returned, the output keeps the
        samples before that time, and a last sample at it.
    progress : callable, optional
        ``progress(t, t_final)``, called with the time reached after each output sample (the
        dense method: after each step that produced samples, with the last one's time).
    max_steps : int
        ``"dense"``: the most steps (accepted and rejected) of the whole run; ``"stepping"``: of
        one call of the Fortran solver. Beyond it the run stops with ``Stop("integrator", t)``.
    max_step : float
        Largest step (0: unbounded). Bounding it keeps DOP853's stiffness test from aborting a
        run that has settled (the step then grows until it meets the stability boundary).
    chunk : float, optional
        Extra restart boundaries every ``chunk`` time units (bounds the work between progress
        updates and divergence checks on long runs with sparse output).
    stop : callable, optional
        ``stop(t, y)`` is called at every internal boundary and returns a
        :class:`~headway.simulation.result.Stop` when the run is over (else ``None``); it then ends
        with that stop and a last sample at the boundary (appended to the output times if it is
        not one of them).
    method : {"stepping", "dense"}
        ``"dense"``: this module's DOP853 with dense output (far fewer right-hand sides when
        samples are denser than the steps); ``"stepping"``: scipy's Fortran DOP853 integrated to
        every output time (see the module's docstring).

    Returns
    -------
    Integration
        The samples kept (the output times reached, plus a last sample off them where a stop
        ended the run between two), the stop, and the counts.

    A stop requested by a signal (:func:`headway.simulation.interrupt.requested`) ends the run
    after the solver's current step with ``Stop("interrupted", t)``, ``t`` the time of the last
    output sample kept.
    """
    if method not in METHODS:
        raise ValueError(f"method must be one of {METHODS}, not {method!r}")
    t_out = np.asarray(t_out, dtype=float)
    t0, t1 = float(t_out[0]), float(t_out[-1])
    inside = {t for t in events if t0 < t < t1}
    if chunk:
        inside |= {float(t) for t in np.arange(t0 + chunk, t1, chunk)}
    bounds = sorted(inside)
    edges = [t0, *bounds, t1]

    ys = np.full((len(t_out), len(y0)), np.nan)
    ys[0] = y0
    if requested():
        return Integration(t_out[:1], ys[:1], Stop("interrupted", t0), 0, bounds)
    if check is not None:
        end = check(t0, np.array(y0, dtype=float))
        if end is not None:
            return Integration(t_out[:1], ys[:1], end, 0, bounds)
    run = _dense if method == "dense" else _stepping
    return run(rhs_for_segment, np.array(y0, dtype=float), t_out, ys, edges, bounds, rtol=rtol, atol=atol,
               check=check, progress=progress, max_steps=max_steps, max_step=max_step, stop=stop)


def _finish(t_out, ys, i_out, end, last, n_rhs, bounds, n_steps, progress):
    """The :class:`Integration` of the samples ``ys[:i_out]`` and an optional last sample off the grid."""
    t1 = float(t_out[-1])
    end = end or Stop("end", t1)
    if last is not None:
        if progress is not None:
            progress(last[0], t1)
        return Integration(np.append(t_out[:i_out], last[0]), np.vstack([ys[:i_out], last[1]]), end, n_rhs, bounds,
                           n_steps)
    return Integration(t_out[:i_out], ys[:i_out], end, n_rhs, bounds, n_steps)


def _boundary_stop(stop, a, y, t_last):
    """The ``stop`` test at the boundary ``a``: (Stop or None, last sample or None)."""
    end = stop(a, y.copy())
    if end is not None and abs(t_last - a) > 1e-12 * max(1.0, abs(a)):
        return end, (a, y.copy())
    return end, None


# --------------------------------------------------------------------------
# "stepping": scipy's Fortran DOP853, integrated to every output time
# --------------------------------------------------------------------------


def _stepping(rhs_for_segment, y, t_out, ys, edges, bounds, *, rtol, atol, check, progress, max_steps, max_step,
              stop) -> Integration:
    t0, t1 = edges[0], edges[-1]
    n_rhs = 0
    i_out = 1
    end: Stop | None = None
    last: tuple[float, np.ndarray] | None = None  # a final sample off the output grid (stop)

    for a, b in zip(edges[:-1], edges[1:]):
        if requested():
            end = Stop("interrupted", float(t_out[i_out - 1]))
            break
        if stop is not None and a > t0:
            end, last = _boundary_stop(stop, a, y, t_out[i_out - 1])
            if end is not None:
                break
        f = rhs_for_segment(a, y)
        counter = [0]

        def g(t, yy, f=f, counter=counter):
            counter[0] += 1
            return f(t, yy)

        solver = ode(g).set_integrator("dop853", rtol=rtol, atol=atol, nsteps=max_steps, max_step=max_step)
        # called after every accepted step: -1 makes the solver return there (a signal's handler
        # only sets the flag; an exception raised inside the Fortran loop would be lost)
        solver.set_solout(_stop_if_requested)
        solver.set_initial_value(y, a)
        targets = [t for t in t_out[i_out:] if t <= b + 1e-12 * max(1.0, abs(b))]
        if not targets or targets[-1] < b:
            targets.append(b)
        for t in targets:
            if t > solver.t:
                # failures are reported through solver.successful(); silence scipy's warning
                with np.errstate(all="ignore"), warnings.catch_warnings():
                    warnings.simplefilter("ignore", UserWarning)
                    y_new = solver.integrate(t)
                if requested() and solver.t < t:  # stopped by the flag between two samples
                    end = Stop("interrupted", float(t_out[i_out - 1]))
                    break
                if not solver.successful():
                    end = Stop("integrator", float(solver.t))
                    break
                y = np.array(y_new, dtype=float)
            if not np.all(np.isfinite(y)):
                end = Stop("non_finite", float(t))
                break
            if check is not None:
                end = check(t, y)
            if i_out < len(t_out) and abs(t - t_out[i_out]) <= 1e-12 * max(1.0, abs(t)):
                ys[i_out] = y
                i_out += 1
                if progress is not None:
                    progress(t, t1)
            if end is None and requested() and i_out < len(t_out):
                end = Stop("interrupted", float(t_out[i_out - 1]))
            if end is not None:
                break
        n_rhs += counter[0]
        if end is not None:
            break
    return _finish(t_out, ys, i_out, end, last, n_rhs, bounds, 0, progress)


# --------------------------------------------------------------------------
# "dense": this module's DOP853, samples from the dense output
# --------------------------------------------------------------------------


def _rms(v) -> float:
    return float(np.sqrt(np.mean(np.square(v))))


def _initial_step(f, t, y, f0, span, rtol, atol) -> float:
    """First step (Hairer, Norsett & Wanner, Sec. II.4, as scipy's ``select_initial_step``); one call of ``f``."""
    scale = atol + np.abs(y) * rtol
    d0, d1 = _rms(y / scale), _rms(f0 / scale)
    h0 = 1e-6 if d0 < 1e-5 or d1 < 1e-5 else 0.01 * d0 / d1
    h0 = min(h0, span)
    f1 = np.asarray(f(t + h0, y + h0 * f0), dtype=float)
    d2 = _rms((f1 - f0) / scale) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** (1.0 / (DOP853.error_estimator_order + 1))
    return min(100.0 * h0, h1, span)


def _dense_output(f, W, F, t, h, y_new) -> None:
    """The step's 3 extra stages and its dense-output coefficients ``F``."""
    for s in range(_NS + 1, 16):
        _stage_state(W, s, h)
        W[s] = f(t + _NODES[s] * h, W[_ROW_STAGE])
    _dense_coefficients(W, h, y_new, F)


def _dense(rhs_for_segment, y, t_out, ys, edges, bounds, *, rtol, atol, check, progress, max_steps, max_step,
           stop) -> Integration:
    t0, t1 = edges[0], edges[-1]
    n, m = len(y), len(t_out)
    W = np.empty((18, n))  # the step's work array (see _stage_state)
    stage_y = W[_ROW_STAGE]  # a view: the stage states are written there
    F = np.empty((7, n))  # dense-output coefficients of the current step
    stages = [(s, _NODES[s]) for s in range(1, _NS)]
    n_rhs = n_steps = 0
    i_out = 1
    end: Stop | None = None
    last: tuple[float, np.ndarray] | None = None
    h_abs = 0.0  # the step proposed for the next try (0: none yet); kept across boundaries

    for a, b in zip(edges[:-1], edges[1:]):
        if requested():
            end = Stop("interrupted", float(t_out[i_out - 1]))
            break
        if stop is not None and a > t0:
            end, last = _boundary_stop(stop, a, y, t_out[i_out - 1])
            if end is not None:
                break
        if not b > a:
            continue
        f = rhs_for_segment(a, y.copy())
        W[_ROW_Y] = y
        W[0] = f(a, y)  # a fresh derivative: the right-hand side may jump at a boundary
        n_rhs += 1
        if h_abs == 0.0:
            h_abs = _initial_step(f, a, y, W[0].copy(), b - a, rtol, atol)
            n_rhs += 1
        t = a
        while t < b:
            # one step, shrunk until accepted (scipy's control)
            rejected = bad = False
            while True:
                h_try = min(h_abs, max_step) if max_step > 0 else h_abs
                if n_steps >= max_steps or not h_try >= 10.0 * math.ulp(t):
                    end = Stop("non_finite" if bad else "integrator", t)
                    break
                t_new = t + h_try
                if t_new >= b:
                    t_new = b
                h = t_new - t
                for s, c in stages:
                    _stage_state(W, s, h)
                    W[s] = f(t + c * h, stage_y)
                y_new = np.empty(n)
                _step_end(W, h, y_new)
                W[_NS] = f(t_new, y_new)
                n_rhs += _NS
                n_steps += 1
                err = _error_norm(W, h, y_new, rtol, atol)
                if err < 1.0:  # False for NaN: a non-finite trial step is rejected
                    factor = _MAX_FACTOR if err == 0.0 else min(_MAX_FACTOR, _SAFETY * err**_EXPONENT)
                    if rejected:
                        factor = min(1.0, factor)
                    # a step cut short to land on a boundary says little about the next one's size
                    h_abs = max(h * factor, h_try) if (factor == _MAX_FACTOR and h < h_try) else h * factor
                    break
                if math.isfinite(err):
                    h_abs = h * max(_MIN_FACTOR, _SAFETY * err**_EXPONENT)
                else:
                    bad = True
                    h_abs = h * _MIN_FACTOR
                rejected = True
            if end is not None:
                break
            have_dense = False
            # the check at the step's end; where it fails, its first failure inside the step
            t_end, y_end = t_new, y_new
            end = check(t_new, y_new) if check is not None else None
            if end is not None:
                _dense_output(f, W, F, t, h, y_new)
                n_rhs += 3
                have_dense = True
                lo, hi = 0.0, 1.0
                while True:
                    mid = 0.5 * (lo + hi)
                    if not lo < mid < hi or (hi - lo) * h <= 2.0 * math.ulp(t_new):
                        break
                    y_mid = np.empty((1, n))
                    _dense_values(F, y, np.array([mid]), y_mid)
                    found = check(t + mid * h, y_mid[0])
                    if found is None:
                        lo = mid
                    else:
                        hi, end, y_end = mid, found, y_mid[0]
                if hi < 1.0:
                    t_end = t + hi * h
            # the samples in (t, t_end]
            tol = 1e-12 * max(1.0, abs(t_end))
            if i_out < m and t_out[i_out] <= t_end + tol:
                j = int(np.searchsorted(t_out, t_end + tol, side="right"))
                on_end = abs(t_out[j - 1] - t_end) <= tol
                k = j - 1 if on_end else j
                if k > i_out:
                    if not have_dense:
                        _dense_output(f, W, F, t, h, y_new)
                        n_rhs += 3
                    _dense_values(F, y, (t_out[i_out:k] - t) / h, ys[i_out:k])
                if on_end:
                    ys[j - 1] = y_end
                i_out = j
                if progress is not None:
                    progress(float(t_out[i_out - 1]), t1)
            if end is not None:
                if abs(t_out[i_out - 1] - t_end) > tol:
                    last = (t_end, y_end)
                break
            _accept(W, y_new)
            y = y_new
            t = t_new
            if requested() and i_out < m:
                end = Stop("interrupted", float(t_out[i_out - 1]))
                break
        if end is not None:
            break
    return _finish(t_out, ys, i_out, end, last, n_rhs, bounds, n_steps, progress)

"""Many cart runs at once: a compiled adaptive integrator, parallel over runs.

:func:`simulate_cart_batch` integrates the reduced cart equations of :mod:`headway.models.cart`
(state ``(x, y, theta, p1, p2, c, c')``) for a batch of runs that may differ in every parameter,
initial condition and control. It is the ``"batch"`` method beside the per-run ``"adaptive"``
integrator :func:`headway.simulation.cart.simulate_cart`, and solves the same problem:

* the same right-hand side (one compiled definition, :func:`headway.models.cart.reduced_rates`),
  with the controls of :mod:`headway.control.laws`, each packed by its ``pack``: proportional
  feedback ``c'' = sign kp(t) (theta - theta_desired(t))`` with piecewise-constant ``kp`` and
  ``theta_desired``; the prescribed offset ``c(t) = offset + amplitude sin(frequency t + phase)``
  (evaluated exactly, as in ``simulate_cart``); or no control (``c`` frozen, ``c' = 0``);
* the same method: Dormand-Prince 8(5,3) (Hairer's DOP853: 12 stages, the combined 5th/3rd-order
  error estimate, the 7th-order dense output with 3 extra stages), here written out in numba, one
  run per ``prange`` iteration, each run with its own step-size control;
* gain and setpoint steps as integration boundaries: a step is cut to land on the breakpoint and
  the next one starts from a fresh derivative, so no step straddles a discontinuity;
* divergence per run: a run stops when ``|c|`` exceeds ``c_limit`` (the crossing time is located on
  the step's dense output), when its state becomes non-finite, when the step size underflows, or
  after ``max_steps`` steps. Other runs are not affected.

Output samples come from the dense output (the steps are not shortened to hit output times), so
sampling densely costs 3 extra right-hand sides per step that contains a sample, not shorter steps.

:func:`simulate_cart_batch_reference` is the slow, obvious twin: one ``simulate_cart`` call per run,
packed into the same :class:`CartBatchResult`. The tests hold the two against each other.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from types import SimpleNamespace
from typing import Any, Mapping, Sequence

import numba
import numpy as np
from numba import njit, prange
from scipy.integrate import DOP853

from ..control.laws import LAW_FEEDBACK, LAW_NONE, LAW_PRESCRIBED, Proportional
from ..models import cart as model
from .cart import CartInitial, CartNumerics, simulate_cart
from .integrate import dop853_tableau

__all__ = [
    "BatchControls",
    "CartBatchResult",
    "simulate_cart_batch",
    "simulate_cart_batch_reference",
    "LAW_NONE",
    "LAW_PROPORTIONAL",
    "LAW_PRESCRIBED",
    "REASON_NONE",
    "REASON_NON_FINITE",
    "REASON_C_LIMIT",
    "REASON_STEP_SIZE",
    "REASON_MAX_STEPS",
    "REASON_TEXT",
]

#: Control-law codes of :class:`BatchControls`: those of :class:`~headway.control.laws.PackedLaw`
#: (:data:`LAW_NONE` and :data:`LAW_PRESCRIBED` come from there too).
LAW_PROPORTIONAL = LAW_FEEDBACK
# the kernel spells the codes as literals: numba's cache would not notice a change made over there
if (LAW_NONE, LAW_PROPORTIONAL, LAW_PRESCRIBED) != (0, 1, 2):  # pragma: no cover - a guard
    raise ImportError("headway.control.laws changed the law codes the batch kernel is compiled with")

#: Reason codes of :attr:`CartBatchResult.reason` (0: the run completed).
REASON_NONE, REASON_NON_FINITE, REASON_C_LIMIT, REASON_STEP_SIZE, REASON_MAX_STEPS = 0, 1, 2, 3, 4
REASON_TEXT = {
    REASON_NONE: "",
    REASON_NON_FINITE: "non-finite state",
    REASON_C_LIMIT: "|c| exceeded c_limit",
    REASON_STEP_SIZE: "step size underflow",
    REASON_MAX_STEPS: "max_steps exceeded",
}

_PARAM_NAMES = ("a", "b", "M", "J", "m")
_INITIAL_NAMES = ("x", "y", "theta", "u", "omega", "c", "c_dot")

# --------------------------------------------------------------------------
# DOP853 coefficients (Hairer's, as tabulated by scipy); frozen into the kernel as constants
# --------------------------------------------------------------------------


_NS = DOP853.n_stages  # 12 stages; row 12 of the tableau is f(t + h, y_new)
_A, _C = dop853_tableau()  # (16, 16) and (16,); rows 13-15: dense-output stages
_B = np.ascontiguousarray(DOP853.B, dtype=np.float64)
_E3 = np.ascontiguousarray(DOP853.E3, dtype=np.float64)  # (13,)
_E5 = np.ascontiguousarray(DOP853.E5, dtype=np.float64)
_D = np.ascontiguousarray(DOP853.D, dtype=np.float64)  # (4, 16)
_SAFETY, _MIN_FACTOR, _MAX_FACTOR = 0.9, 0.2, 10.0
_EXPONENT = -1.0 / 8.0  # the error estimate is of order 7: err ~ h^8
_NY = 7


# --------------------------------------------------------------------------
# compiled kernel
# --------------------------------------------------------------------------
# numba's cache is invalidated by edits to this file only, not to headway/models/cart.py whose
# reduced_rates is compiled into these kernels: after changing the equations there, touch this file
# (or clear __pycache__). tests/cart/test_batch.py checks that the two agree bit for bit.


@njit(fastmath=False, error_model="numpy", cache=True)
def _rhs(t, y, f, pa, pb, pM, pJ, pm, law, kp, thd, off, amp, frq, ph):  # pragma: no cover - compiled
    """Fill ``f`` with the state's derivative: :func:`headway.models.cart.reduced_rates` under the law.

    ``kp`` already carries the law's sign; ``kp`` and ``thd`` are the current segment's values.
    """
    c = y[5]
    cd = y[6]
    if law == 2:  # prescribed: c, c' exact, the state's copies only follow them
        s = math.sin(frq * t + ph)
        c = off + amp * s
        cd = amp * frq * math.cos(frq * t + ph)
        cdd = -amp * frq * frq * s
    elif law == 1:
        cdd = kp * (y[2] - thd)
    else:
        cd = 0.0
        cdd = 0.0
    f[0], f[1], f[2], f[3], f[4] = model.reduced_rates(pa, pb, pM, pJ, pm, y[2], y[3], y[4], c, cd)
    f[5] = cd
    f[6] = cdd


@njit(fastmath=False, error_model="numpy", cache=True)
def _c_value(t, y5, law, off, amp, frq, ph):  # pragma: no cover - compiled
    """The offset c at time t: the state's, or the prescribed formula's."""
    if law == 2:
        return off + amp * math.sin(frq * t + ph)
    return y5


@njit(fastmath=False, error_model="numpy", cache=True)
def _stage_input(s, h, y, K, out):  # pragma: no cover - compiled
    """out = y + h sum_j A[s, j] K[j], the state at which stage s is evaluated."""
    for k in range(_NY):
        out[k] = 0.0
    for j in range(s):
        a = _A[s, j]
        if a != 0.0:  # about a third of the tableau is zero
            for k in range(_NY):
                out[k] += a * K[j, k]
    for k in range(_NY):
        out[k] = y[k] + h * out[k]


@njit(fastmath=False, error_model="numpy", cache=True)
def _dense_coefficients(t_old, h, y_old, y_new, K, Fd, ytmp, pa, pb, pM, pJ, pm, law, kp, thd, off, amp, frq,
                        ph):  # pragma: no cover - compiled
    """Fill ``Fd`` (7 x 7) with DOP853's dense-output coefficients for the step t_old -> t_old + h.

    Evaluates the 3 extra stages (rows 13-15 of ``K``); rows 0-12 must hold the step's stages with
    row 12 = f(t_old + h, y_new).
    """
    for s in range(_NS + 1, 16):
        _stage_input(s, h, y_old, K, ytmp)
        _rhs(t_old + _C[s] * h, ytmp, K[s], pa, pb, pM, pJ, pm, law, kp, thd, off, amp, frq, ph)
    for k in range(_NY):
        dy = y_new[k] - y_old[k]
        Fd[0, k] = dy
        Fd[1, k] = h * K[0, k] - dy
        Fd[2, k] = 2.0 * dy - h * (K[_NS, k] + K[0, k])
    for r in range(4):
        for k in range(_NY):
            Fd[3 + r, k] = 0.0
        for j in range(16):
            d = _D[r, j]
            if d != 0.0:  # D, like A, is sparse
                for k in range(_NY):
                    Fd[3 + r, k] += d * K[j, k]
        for k in range(_NY):
            Fd[3 + r, k] *= h


@njit(fastmath=False, error_model="numpy", cache=True)
def _dense_value(x, y_old, Fd, k):  # pragma: no cover - compiled
    """Component k of the dense output at the fraction x in [0, 1] of the step."""
    v = Fd[5, k] + x * Fd[6, k]
    v = Fd[4, k] + (1.0 - x) * v
    v = Fd[3, k] + x * v
    v = Fd[2, k] + (1.0 - x) * v
    v = Fd[1, k] + x * v
    v = Fd[0, k] + (1.0 - x) * v
    return y_old[k] + x * v


@njit(fastmath=False, error_model="numpy", cache=True)
def _integrate_run(i, par, y0, law_a, seg_t, seg_kp, seg_thd, n_seg, presc, t_final, rtol, atol, c_limit,
                   max_steps, t_out, samples, y_end, t_end, t_div, reason, max_c,
                   counts):  # pragma: no cover - compiled
    """Integrate run ``i`` from t = 0 to ``t_final``; write its row of every output array."""
    pa, pb, pM, pJ, pm = par[i, 0], par[i, 1], par[i, 2], par[i, 3], par[i, 4]
    law = law_a[i]
    off, amp, frq, ph = presc[i, 0], presc[i, 1], presc[i, 2], presc[i, 3]
    nseg = n_seg[i]
    n_out = t_out.shape[0]

    K = np.empty((16, _NY))
    Fd = np.empty((7, _NY))
    y = np.empty(_NY)
    y_new = np.empty(_NY)
    ytmp = np.empty(_NY)
    for k in range(_NY):
        y[k] = y0[i, k]

    t = 0.0
    n_rhs = 0
    n_acc = 0
    n_rej = 0
    code = 0
    t_bad = math.nan
    i_out = 0
    c_now = _c_value(t, y[5], law, off, amp, frq, ph)
    cmax = abs(c_now)
    finite = True
    for k in range(_NY):
        if not math.isfinite(y[k]):
            finite = False
    if not finite:
        code = 1
        t_bad = 0.0
    elif abs(c_now) > c_limit:
        code = 2
        t_bad = 0.0
    # samples at or before the start
    while i_out < n_out and t_out[i_out] <= 0.0:
        if t_out[i_out] == 0.0:
            for k in range(_NY):
                samples[i, i_out, k] = y[k]
        i_out += 1

    seg = 0
    kp = seg_kp[i, 0]
    thd = seg_thd[i, 0]
    # boundary of the current segment: the next breakpoint before t_final, or t_final
    while seg + 1 < nseg and seg_t[i, seg + 1] <= 0.0:
        seg += 1
        kp = seg_kp[i, seg]
        thd = seg_thd[i, seg]
    t_bound = t_final
    if seg + 1 < nseg and seg_t[i, seg + 1] < t_final:
        t_bound = seg_t[i, seg + 1]

    h_abs = 0.0
    if code == 0 and t_final > 0.0:
        _rhs(t, y, K[0], pa, pb, pM, pJ, pm, law, kp, thd, off, amp, frq, ph)
        n_rhs += 1
        # initial step (Hairer, Norsett & Wanner, Sec. II.4), as scipy's select_initial_step
        d0 = 0.0
        d1 = 0.0
        for k in range(_NY):
            sc = atol + abs(y[k]) * rtol
            d0 += (y[k] / sc) ** 2
            d1 += (K[0, k] / sc) ** 2
        d0 = math.sqrt(d0 / _NY)
        d1 = math.sqrt(d1 / _NY)
        h0 = 1e-6 if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / d1
        h0 = min(h0, t_bound - t)
        for k in range(_NY):
            ytmp[k] = y[k] + h0 * K[0, k]
        _rhs(t + h0, ytmp, K[1], pa, pb, pM, pJ, pm, law, kp, thd, off, amp, frq, ph)
        n_rhs += 1
        d2 = 0.0
        for k in range(_NY):
            sc = atol + abs(y[k]) * rtol
            d2 += ((K[1, k] - K[0, k]) / sc) ** 2
        d2 = math.sqrt(d2 / _NY) / h0
        if d1 <= 1e-15 and d2 <= 1e-15:
            h1 = max(1e-6, h0 * 1e-3)
        else:
            h1 = (0.01 / max(d1, d2)) ** (1.0 / 8.0)
        h_abs = min(100.0 * h0, h1)

    while code == 0 and t < t_final:
        if n_acc + n_rej >= max_steps:
            code = 4
            t_bad = t
            break
        min_step = 10.0 * 2.220446049250313e-16 * max(abs(t), 1e-300)
        rejected = False
        bad_values = False
        accepted = False
        while True:
            if h_abs < min_step:
                code = 1 if bad_values else 3
                t_bad = t
                break
            t_new = t + h_abs
            if t_new >= t_bound:
                t_new = t_bound
            h = t_new - t
            # the 12 stages; K[0] = f(t, y) is already there
            for s in range(1, _NS):
                _stage_input(s, h, y, K, ytmp)
                _rhs(t + _C[s] * h, ytmp, K[s], pa, pb, pM, pJ, pm, law, kp, thd, off, amp, frq, ph)
            for k in range(_NY):
                acc = 0.0
                for j in range(_NS):
                    acc += _B[j] * K[j, k]
                y_new[k] = y[k] + h * acc
            _rhs(t_new, y_new, K[_NS], pa, pb, pM, pJ, pm, law, kp, thd, off, amp, frq, ph)
            n_rhs += _NS
            # the combined error estimate of DOP853
            e5 = 0.0
            e3 = 0.0
            for k in range(_NY):
                sc = atol + max(abs(y[k]), abs(y_new[k])) * rtol
                a5 = 0.0
                a3 = 0.0
                for j in range(_NS + 1):
                    a5 += _E5[j] * K[j, k]
                    a3 += _E3[j] * K[j, k]
                e5 += (a5 / sc) ** 2
                e3 += (a3 / sc) ** 2
            if e5 == 0.0 and e3 == 0.0:
                err = 0.0
            else:
                err = h * e5 / math.sqrt((e5 + 0.01 * e3) * _NY)
            if err < 1.0:  # False for NaN: a non-finite trial step is rejected
                if err == 0.0:
                    factor = _MAX_FACTOR
                else:
                    factor = min(_MAX_FACTOR, _SAFETY * err**_EXPONENT)
                if rejected:
                    factor = min(1.0, factor)
                h_abs *= factor
                accepted = True
                break
            if not math.isfinite(err):
                bad_values = True
                h_abs *= _MIN_FACTOR
            else:
                h_abs *= max(_MIN_FACTOR, _SAFETY * err**_EXPONENT)
            rejected = True
            n_rej += 1
        if not accepted:
            break
        n_acc += 1
        finite = True
        for k in range(_NY):
            if not math.isfinite(y_new[k]):
                finite = False
        if not finite:
            code = 1
            t_bad = t_new
            break
        c_new = _c_value(t_new, y_new[5], law, off, amp, frq, ph)
        crossed = abs(c_new) > c_limit
        have_dense = False
        # samples inside (t, t_new], from the dense output
        if i_out < n_out and t_out[i_out] <= t_new:
            if t_out[i_out] < t_new:
                _dense_coefficients(t, h, y, y_new, K, Fd, ytmp, pa, pb, pM, pJ, pm, law, kp, thd, off, amp, frq, ph)
                n_rhs += 3
                have_dense = True
            while i_out < n_out and t_out[i_out] <= t_new:
                if t_out[i_out] == t_new:
                    for k in range(_NY):
                        samples[i, i_out, k] = y_new[k]
                else:
                    x = (t_out[i_out] - t) / h
                    for k in range(_NY):
                        samples[i, i_out, k] = _dense_value(x, y, Fd, k)
                i_out += 1
        if crossed:
            # locate the first passage of |c| through c_limit within the step, by bisection
            if law == 2:
                lo = t
                hi = t_new
                for _ in range(200):
                    mid = 0.5 * (lo + hi)
                    if mid <= lo or mid >= hi:
                        break
                    if abs(off + amp * math.sin(frq * mid + ph)) > c_limit:
                        hi = mid
                    else:
                        lo = mid
            else:
                if not have_dense:
                    _dense_coefficients(t, h, y, y_new, K, Fd, ytmp, pa, pb, pM, pJ, pm, law, kp, thd, off, amp, frq,
                                        ph)
                    n_rhs += 3
                lo = 0.0
                hi = 1.0
                for _ in range(200):
                    mid = 0.5 * (lo + hi)
                    if mid <= lo or mid >= hi:
                        break
                    if abs(_dense_value(mid, y, Fd, 5)) > c_limit:
                        hi = mid
                    else:
                        lo = mid
                hi = t + hi * h
            t_bad = hi
            code = 2
        for k in range(_NY):
            y[k] = y_new[k]
            K[0, k] = K[_NS, k]
        t = t_new
        if abs(c_new) > cmax:
            cmax = abs(c_new)
        if code != 0:
            break
        if t >= t_bound and t < t_final:
            # a gain or setpoint step: new segment, and a fresh derivative (the old one is stale)
            while seg + 1 < nseg and seg_t[i, seg + 1] <= t:
                seg += 1
            kp = seg_kp[i, seg]
            thd = seg_thd[i, seg]
            t_bound = t_final
            if seg + 1 < nseg and seg_t[i, seg + 1] < t_final:
                t_bound = seg_t[i, seg + 1]
            _rhs(t, y, K[0], pa, pb, pM, pJ, pm, law, kp, thd, off, amp, frq, ph)
            n_rhs += 1

    for k in range(_NY):
        y_end[i, k] = y[k]
    t_end[i] = t
    t_div[i] = t_bad
    reason[i] = code
    max_c[i] = cmax
    counts[i, 0] = n_acc
    counts[i, 1] = n_rej
    counts[i, 2] = n_rhs


@njit(parallel=True, fastmath=False, error_model="numpy", cache=True)
def _batch_parallel(par, y0, law, seg_t, seg_kp, seg_thd, n_seg, presc, t_final, rtol, atol, c_limit, max_steps,
                    t_out, samples, y_end, t_end, t_div, reason, max_c, counts):  # pragma: no cover - compiled
    for i in prange(par.shape[0]):
        _integrate_run(i, par, y0, law, seg_t, seg_kp, seg_thd, n_seg, presc, t_final, rtol, atol, c_limit,
                       max_steps, t_out, samples, y_end, t_end, t_div, reason, max_c, counts)


@njit(fastmath=False, error_model="numpy", cache=True)
def _batch_serial(par, y0, law, seg_t, seg_kp, seg_thd, n_seg, presc, t_final, rtol, atol, c_limit, max_steps,
                  t_out, samples, y_end, t_end, t_div, reason, max_c, counts):  # pragma: no cover - compiled
    for i in range(par.shape[0]):
        _integrate_run(i, par, y0, law, seg_t, seg_kp, seg_thd, n_seg, presc, t_final, rtol, atol, c_limit,
                       max_steps, t_out, samples, y_end, t_end, t_div, reason, max_c, counts)


# --------------------------------------------------------------------------
# inputs
# --------------------------------------------------------------------------


@dataclass(frozen=True)
class BatchControls:
    """The control laws of a batch, packed into arrays over runs.

    Build it with :meth:`from_laws` (control-law objects) or :meth:`proportional` (padded
    schedule arrays); :func:`simulate_cart_batch` also accepts law objects directly.

    Parameters
    ----------
    law : ndarray of int, shape (n,)
        :data:`LAW_NONE`, :data:`LAW_PROPORTIONAL` or :data:`LAW_PRESCRIBED` per run.
    seg_t : ndarray, shape (n, S)
        Start times of the piecewise-constant segments (T); ``seg_t[:, 0] = 0``, then every time
        in (0, inf) at which the gain or the setpoint changes, increasing; padding is +inf.
    seg_kp : ndarray, shape (n, S)
        Signed gain ``sign * kp`` on each segment (L/T^2 per rad): c'' = seg_kp (theta - seg_heading).
    seg_heading : ndarray, shape (n, S)
        Desired heading on each segment (rad, counter-clockwise from the lab x axis).
    n_seg : ndarray of int, shape (n,)
        Number of segments used in each row (1 for the laws without schedules).
    prescribed : ndarray, shape (n, 4)
        ``(offset [L], amplitude [L], frequency [rad/T], phase [rad])`` of the prescribed law
        ``c(t) = offset + amplitude sin(frequency t + phase)``; zeros for the other laws.
    """

    law: np.ndarray
    seg_t: np.ndarray
    seg_kp: np.ndarray
    seg_heading: np.ndarray
    n_seg: np.ndarray
    prescribed: np.ndarray

    def __len__(self) -> int:
        return int(self.law.shape[0])

    @classmethod
    def from_laws(cls, laws: Sequence, t_final: float = math.inf) -> "BatchControls":
        """Pack a sequence of control laws, each by its own ``pack(t_final)``.

        The laws the kernel cannot run (PID, waypoints, a clipped error) and objects that are not
        laws raise ``TypeError``.

        Parameters
        ----------
        laws : sequence of laws
            :class:`~headway.control.laws.Proportional`, :class:`~headway.control.laws.Prescribed`
            or :class:`~headway.control.laws.NoControl`, one per run.
        t_final : float
            Bounds the schedule steps kept (T).

        Returns
        -------
        BatchControls
        """
        rows = []
        for law in laws:
            pack = getattr(law, "pack", None)
            if pack is None:
                raise TypeError(f"unsupported control law {law!r}")
            try:
                rows.append(pack(t_final))
            except ValueError as exc:
                raise TypeError(f"{exc}; use method = 'adaptive'") from None
        return cls._pack(rows)

    @classmethod
    def proportional(cls, kp_times, kp_values, heading_times, heading_values, sign=1.0) -> "BatchControls":
        """Proportional laws from padded schedule arrays.

        Parameters
        ----------
        kp_times, kp_values : array_like, shape (n, K) or (K,)
            Breakpoints of the gain schedules (T; gain in L/T^2 per rad), one row per run, with the
            :class:`~headway.control.schedules.Schedule` semantics (the value of the last
            breakpoint at or before t; the first value before the first breakpoint). Entries whose
            time is NaN or +inf are padding. A 1-D pair is shared by all runs.
        heading_times, heading_values : array_like, shape (n, H) or (H,)
            The same for the desired heading (rad).
        sign : float or array_like, shape (n,)
            +1 (the paper's law) or -1, per run or shared.

        Returns
        -------
        BatchControls
        """
        kt, kv = np.atleast_2d(np.asarray(kp_times, float)), np.atleast_2d(np.asarray(kp_values, float))
        ht, hv = np.atleast_2d(np.asarray(heading_times, float)), np.atleast_2d(np.asarray(heading_values, float))
        if kt.shape != kv.shape or ht.shape != hv.shape:
            raise ValueError("schedule times and values must have the same shape")
        n = max(kt.shape[0], ht.shape[0], np.size(sign))
        sg = np.broadcast_to(np.asarray(sign, float), (n,))
        kt, kv = np.broadcast_to(kt, (n, kt.shape[1])), np.broadcast_to(kv, (n, kv.shape[1]))
        ht, hv = np.broadcast_to(ht, (n, ht.shape[1])), np.broadcast_to(hv, (n, hv.shape[1]))
        from ..control.schedules import Schedule

        laws = []
        for i in range(n):
            keep_k, keep_h = np.isfinite(kt[i]), np.isfinite(ht[i])
            kp = Schedule(tuple(kt[i][keep_k]), tuple(kv[i][keep_k]))
            hd = Schedule(tuple(ht[i][keep_h]), tuple(hv[i][keep_h]))
            laws.append(Proportional(kp, hd, float(sg[i])))
        return cls.from_laws(laws)

    @classmethod
    def _pack(cls, rows) -> "BatchControls":
        n = len(rows)
        S = max([len(r[1]) for r in rows], default=1)
        seg_t = np.full((n, S), np.inf)
        seg_kp = np.zeros((n, S))
        seg_hd = np.zeros((n, S))
        n_seg = np.zeros(n, dtype=np.int64)
        law = np.zeros(n, dtype=np.int64)
        presc = np.zeros((n, 4))
        for i, (code, times, kps, hds, pr) in enumerate(rows):  # PackedLaw fields
            k = len(times)
            law[i], n_seg[i] = code, k
            seg_t[i, :k], seg_kp[i, :k], seg_hd[i, :k] = times, kps, hds
            presc[i] = pr
        if not np.all(np.isfinite(presc)):
            raise ValueError("prescribed-law parameters must be finite")
        return cls(law, seg_t, seg_kp, seg_hd, n_seg, presc)

    def take(self, n: int) -> "BatchControls":
        """The same controls for ``n`` runs (a batch of 1 is repeated).

        Parameters
        ----------
        n : int
            Number of runs; ``ValueError`` unless it is ``len(self)`` or ``len(self) == 1``.

        Returns
        -------
        BatchControls
        """
        if len(self) == n:
            return self
        if len(self) != 1:
            raise ValueError(f"controls for {len(self)} runs given, the batch has {n}")
        rep = lambda a: np.repeat(a, n, axis=0)  # noqa: E731
        return BatchControls(rep(self.law), rep(self.seg_t), rep(self.seg_kp), rep(self.seg_heading),
                             rep(self.n_seg), rep(self.prescribed))

    def heading_at(self, t) -> np.ndarray:
        """Desired heading of each run at the times ``t`` (shape (n,); rad); NaN where not proportional.

        Parameters
        ----------
        t : float or array_like, shape (n,)
            One time per run, or one shared (T).

        Returns
        -------
        numpy.ndarray, shape (n,)
            Desired heading (rad).
        """
        t = np.broadcast_to(np.asarray(t, float), (len(self),))
        out = np.full(len(self), np.nan)
        for i in range(len(self)):
            if self.law[i] == LAW_PROPORTIONAL:
                j = np.searchsorted(self.seg_t[i, : self.n_seg[i]], t[i], side="right") - 1
                out[i] = self.seg_heading[i, max(j, 0)]
        return out


def _is_law(obj) -> bool:
    """A single control law (it packs itself), not a sequence of them."""
    return hasattr(obj, "pack")


def _n_of(obj) -> int | None:
    """Number of runs an input describes, or None for one shared value."""
    if isinstance(obj, (model.CartParameters, CartInitial)) or _is_law(obj):
        return None
    if isinstance(obj, BatchControls):
        return len(obj)
    if isinstance(obj, Mapping):
        sizes = {np.size(v) for v in obj.values() if np.ndim(v) > 0}
        if len(sizes) > 1:
            raise ValueError(f"arrays of different lengths in {sorted(obj)}: {sorted(sizes)}")
        return sizes.pop() if sizes else None
    return len(obj)


def _columns(obj, names, kind, default, n) -> np.ndarray:
    """(n, len(names)) float array from a dataclass, a sequence of them or a mapping of arrays."""
    if isinstance(obj, kind):
        rows = [[getattr(obj, k) for k in names]] * n
    elif isinstance(obj, Mapping):
        unknown = set(obj) - set(names)
        if unknown:
            raise ValueError(f"unknown keys {sorted(unknown)}; expected some of {names}")
        cols = np.empty((n, len(names)))
        for j, k in enumerate(names):
            v = obj.get(k, getattr(default, k))
            if isinstance(v, str):
                raise ValueError(f"{k} must be numeric here, got {v!r}")
            cols[:, j] = np.broadcast_to(np.asarray(v, dtype=float), (n,))
        return cols
    else:
        rows = []
        for item in obj:
            if not isinstance(item, kind):
                raise TypeError(f"expected {kind.__name__}, got {item!r}")
            rows.append([getattr(item, k) for k in names])
    for r in rows:
        for k, v in zip(names, r):
            if isinstance(v, str):
                raise ValueError(f'{k} = {v!r}: the batch integrator needs a number (resolve "auto" first)')
    return np.asarray(rows, dtype=float).reshape(n, len(names))


def _parameters(params, n) -> np.ndarray:
    par = _columns(params, _PARAM_NAMES, model.CartParameters, model.CartParameters(), n)
    if not np.all(np.isfinite(par)):
        raise ValueError("cart parameters must be finite")
    a, b, M, J, m = par.T
    if np.any(M <= 0) or np.any(J <= 0) or np.any(m < 0):
        raise ValueError("cart parameters need M > 0, J > 0 and m >= 0")
    return par


def _as_params(par) -> Any:  # duck-types CartParameters (array fields) for the model's formulas
    """An object with the attributes of CartParameters, holding arrays, for the model's formulas."""
    a, b, M, J, m = (par[:, j] for j in range(5))
    A, B = model.wheel_moments(a, b, M, J, m)
    return SimpleNamespace(a=a, b=b, M=M, J=J, m=m, A=A, B=B)


def _controls(controls, n, t_final) -> BatchControls:
    if isinstance(controls, BatchControls):
        return controls.take(n)
    return BatchControls.from_laws([controls] if _is_law(controls) else controls, t_final).take(n)


def _prescribed_c(ctl: BatchControls, t):
    """Exact (c, c') of the prescribed law at times ``t`` (broadcast against (n, ...))."""
    off, amp, frq, ph = (ctl.prescribed[:, j].reshape((-1,) + (1,) * (np.ndim(t) - 1)) for j in range(4))
    arg = frq * t + ph
    return off + amp * np.sin(arg), amp * frq * np.cos(arg)


# --------------------------------------------------------------------------
# result
# --------------------------------------------------------------------------


@dataclass
class CartBatchResult:
    """Outcome of a batch of cart runs; row ``i`` of every array is run ``i``.

    Parameters
    ----------
    params : ndarray, shape (n, 5)
        ``(a, b, M, J, m)`` per run (L, L, M, M L^2, M).
    reason : ndarray of int, shape (n,)
        0 for a completed run, else why it stopped (:data:`REASON_TEXT`): 1 non-finite state,
        2 ``|c| > c_limit``, 3 step-size underflow, 4 ``max_steps`` exceeded.
    t_diverged : ndarray, shape (n,)
        When the run diverged (T): for ``|c| > c_limit`` the first time |c| reaches ``c_limit``
        (located on the dense output of the step that crossed it); otherwise the time of the last
        good state. NaN for completed runs.
    t_end : ndarray, shape (n,)
        Time of the final state (T): ``t_final`` for completed runs, else the end of the last
        accepted step (for ``|c| > c_limit`` the first step end beyond the limit).
    state : ndarray, shape (n, 7)
        Final state ``(x, y, theta, p1, p2, c, c')`` at ``t_end`` (lab frame; L, L, rad,
        M L^2/T, M L/T, L, L/T). For prescribed control, ``c`` and ``c'`` are the law's exact values.
    final_speed : ndarray, shape (n,)
        Speed of the cart's centre of mass at ``t_end``, sqrt(u^2 + a^2 omega^2) (L/T).
    final_u, final_omega : ndarray, shape (n,)
        Forward speed u (L/T) and heading rate omega = theta' (1/T, counter-clockwise) at ``t_end``.
    final_heading_error : ndarray, shape (n,)
        theta - theta_desired at ``t_end`` (rad); NaN for runs without proportional control.
    max_abs_c : ndarray, shape (n,)
        Largest |c| seen (L): over accepted step ends for :func:`simulate_cart_batch`, over output
        samples for :func:`simulate_cart_batch_reference`.
    t_out : ndarray or None, shape (k,)
        Output times (T), shared by all runs.
    samples : ndarray or None, shape (n, k, 7)
        State at ``t_out`` (same layout as ``state``); NaN after ``t_end``.
    n_steps, n_rejected, n_rhs : ndarray of int, shape (n,)
        Accepted steps, rejected steps and right-hand-side evaluations per run (0 when unknown).
    numerics : CartNumerics
        The settings used (``chunk`` is not used by the batch integrator).
    controls : BatchControls
        The packed control laws.

    Attributes
    ----------
    completed, diverged : ndarray of bool, shape (n,)
        The run reached ``t_final``; it stopped early.
    status : list of str
        ``"completed"`` or ``"diverged"`` per run.
    """

    params: np.ndarray
    reason: np.ndarray
    t_diverged: np.ndarray
    t_end: np.ndarray
    state: np.ndarray
    final_speed: np.ndarray
    final_u: np.ndarray
    final_omega: np.ndarray
    final_heading_error: np.ndarray
    max_abs_c: np.ndarray
    t_out: np.ndarray | None
    samples: np.ndarray | None
    n_steps: np.ndarray
    n_rejected: np.ndarray
    n_rhs: np.ndarray
    numerics: CartNumerics
    controls: BatchControls

    def __len__(self) -> int:
        return int(self.reason.shape[0])

    @property
    def completed(self) -> np.ndarray:
        """Boolean array: the run reached ``t_final``."""
        return self.reason == REASON_NONE

    @property
    def diverged(self) -> np.ndarray:
        """Boolean array: the run stopped early."""
        return self.reason != REASON_NONE

    @property
    def status(self) -> list[str]:
        """``"completed"`` or ``"diverged"`` per run (the strings of :class:`Result`)."""
        return ["completed" if r == REASON_NONE else "diverged" for r in self.reason]

    def reason_text(self, i: int) -> str:
        """Why run ``i`` stopped (empty when it completed).

        Parameters
        ----------
        i : int
            The run.

        Returns
        -------
        str
        """
        r = int(self.reason[i])
        if r == REASON_NONE:
            return ""
        return f"{REASON_TEXT[r]} at t = {self.t_diverged[i]:.6g}"

    def sampled(self, name: str) -> np.ndarray:
        """A variable at the output times, shape (n, k).

        Parameters
        ----------
        name : str
            A state component (``x``, ``y``, ``theta``, ``p1``, ``p2``, ``c``, ``c_dot``) or one of
            ``u``, ``omega``, ``speed`` (L/T), ``energy`` (M L^2/T^2), ``theta_desired`` and
            ``heading_error`` (rad; NaN without proportional control).

        Returns
        -------
        numpy.ndarray, shape (n, k)
            NaN after each run's ``t_end``.
        """
        if self.samples is None:
            raise ValueError("no samples: pass t_out")
        s = self.samples
        if name in model.STATE_NAMES:
            return s[:, :, model.STATE_NAMES.index(name)]
        if name in ("theta_desired", "heading_error"):
            ctl = self.controls
            assert self.t_out is not None  # the times of the samples
            thd = np.full(s.shape[:2], np.nan)
            for i in range(len(self)):
                if ctl.law[i] == LAW_PROPORTIONAL:
                    j = np.searchsorted(ctl.seg_t[i, : ctl.n_seg[i]], self.t_out, side="right") - 1
                    thd[i] = ctl.seg_heading[i, np.maximum(j, 0)]
            return thd if name == "theta_desired" else s[:, :, 2] - thd
        # CartParameters duck-typed with (n, 1) fields, broadcast against the (n, k) samples
        p: Any = SimpleNamespace(**{k: v[:, None] for k, v in vars(_as_params(self.params)).items()})
        c, cd = s[:, :, 5], s[:, :, 6]
        w, u = model.velocities(p, s[:, :, 3], s[:, :, 4], c, cd)
        if name == "u":
            return u
        if name == "omega":
            return w
        if name == "speed":
            return np.hypot(u, p.a * w)
        if name == "energy":
            return model.energy(p, u, w, c, cd)
        raise KeyError(name)


def _finish(par, ctl, num, reason, t_div, t_end, state, max_c, t_out, samples, counts) -> CartBatchResult:
    """Fill the exact prescribed offsets and the derived final quantities."""
    pres = ctl.law == LAW_PRESCRIBED
    none = ctl.law == LAW_NONE
    if np.any(pres):
        c, cd = _prescribed_c(ctl, t_end)
        state[pres, 5], state[pres, 6] = c[pres], cd[pres]
        if samples is not None and samples.shape[1]:
            c, cd = _prescribed_c(ctl, t_out[None, :])
            live = np.isfinite(samples[:, :, 0])
            for j, v in ((5, c), (6, cd)):
                col = samples[:, :, j]
                sel = pres[:, None] & live
                col[sel] = np.broadcast_to(v, col.shape)[sel]
    state[none, 6] = 0.0
    p = _as_params(par)
    w, u = model.velocities(p, state[:, 3], state[:, 4], state[:, 5], state[:, 6])
    return CartBatchResult(
        params=par,
        reason=reason,
        t_diverged=t_div,
        t_end=t_end,
        state=state,
        final_speed=np.hypot(u, p.a * w),
        final_u=u,
        final_omega=w,
        final_heading_error=state[:, 2] - ctl.heading_at(t_end),
        max_abs_c=max_c,
        t_out=t_out,
        samples=samples,
        n_steps=counts[:, 0],
        n_rejected=counts[:, 1],
        n_rhs=counts[:, 2],
        numerics=num,
        controls=ctl,
    )


def _prepare(params, initial, controls, numerics, t_out):
    sizes = {k for k in (_n_of(params), _n_of(initial), _n_of(controls)) if k is not None}
    if len(sizes) > 1:
        raise ValueError(f"params, initial and controls describe different numbers of runs: {sorted(sizes)}")
    n = sizes.pop() if sizes else 1
    par = _parameters(params, n)
    ini = _columns(initial, _INITIAL_NAMES, CartInitial, CartInitial(), n)
    num = numerics or CartNumerics()
    if not (num.t_final >= 0 and math.isfinite(num.t_final)):
        raise ValueError(f"t_final must be finite and >= 0, got {num.t_final}")
    ctl = _controls(controls, n, num.t_final)
    if t_out is not None:
        t_out = np.ascontiguousarray(np.asarray(t_out, dtype=float).ravel())
        if t_out.size and (np.any(np.diff(t_out) < 0) or not np.all(np.isfinite(t_out))):
            raise ValueError("t_out must be finite and non-decreasing")
    return n, par, ini, ctl, num, t_out


def _initial_states(par, ini, ctl) -> np.ndarray:
    """(n, 7) initial states; the prescribed law fixes c(0), c'(0), and no control c'(0) = 0."""
    x, y, th, u, w, c, cd = (ini[:, j].copy() for j in range(7))
    pres = ctl.law == LAW_PRESCRIBED
    if np.any(pres):
        c0, cd0 = _prescribed_c(ctl, np.zeros(len(ctl)))
        c[pres], cd[pres] = c0[pres], cd0[pres]
    cd[ctl.law == LAW_NONE] = 0.0
    p1, p2 = model.nonholonomic_momentum(_as_params(par), u, w, c, cd)
    return np.ascontiguousarray(np.column_stack([x, y, th, p1, p2, c, cd]))


# --------------------------------------------------------------------------
# public functions
# --------------------------------------------------------------------------


def simulate_cart_batch(
    params,
    initial,
    controls,
    numerics: CartNumerics | None = None,
    *,
    t_out=None,
    parallel: bool = True,
    threads: int | None = None,
    max_steps: int = 10_000_000,
) -> CartBatchResult:
    """Integrate a batch of cart runs with the compiled DOP853 kernel (one run per thread task).

    Parameters
    ----------
    params : CartParameters, sequence of CartParameters, or mapping
        Physical parameters per run; a mapping holds arrays (or scalars) under ``a``, ``b`` (L),
        ``M`` (M), ``J`` (M L^2), ``m`` (M); missing keys take the :class:`CartParameters` defaults.
        One value is shared by all runs.
    initial : CartInitial, sequence of CartInitial, or mapping
        Initial conditions per run (lab frame): ``x``, ``y`` (L), ``theta`` (rad,
        counter-clockwise from the lab x axis), ``u`` (forward speed of the cart's centre of mass,
        L/T), ``omega`` (heading rate, 1/T), ``c`` (lateral offset of the mass, to the left, L; a
        number: resolve ``"auto"`` with :func:`~headway.simulation.cart.judicious_offset` first),
        ``c_dot`` (L/T). Missing mapping keys are 0. The prescribed law overrides ``c`` and
        ``c_dot``; no control sets ``c_dot = 0``.
    controls : law, sequence of laws, or BatchControls
        :class:`~headway.control.laws.Proportional`, :class:`~headway.control.laws.Prescribed`
        or :class:`~headway.control.laws.NoControl` per run (one law is shared), or the packed
        :class:`BatchControls`.
    numerics : CartNumerics, optional
        ``t_final`` (T), ``rtol``, ``atol`` (per state component, on the local error estimate)
        and ``c_limit`` (L), shared by all runs; ``output_dt`` and ``chunk`` are not used (pass
        ``t_out``).
    t_out : array_like, optional
        Increasing output times in [0, t_final] (T) shared by all runs, e.g.
        ``output_times(numerics.t_final, numerics.output_dt)``; the state is sampled there from
        the dense output. None (default) keeps only the final state.
    parallel : bool
        Run the ``prange`` kernel (True) or the serial one (False; for one process per core).
    threads : int, optional
        Number of numba threads for this call (the process setting is restored afterwards).
    max_steps : int
        Accepted plus rejected steps allowed per run before it stops with reason 4.

    Returns
    -------
    CartBatchResult
    """
    n, par, ini, ctl, num, t_out = _prepare(params, initial, controls, numerics, t_out)
    y0 = _initial_states(par, ini, ctl)
    k = 0 if t_out is None else t_out.size
    samples = np.full((n, k, _NY), np.nan)
    y_end = np.empty((n, _NY))
    t_end = np.empty(n)
    t_div = np.empty(n)
    reason = np.empty(n, dtype=np.int64)
    max_c = np.empty(n)
    counts = np.zeros((n, 3), dtype=np.int64)
    args = (
        np.ascontiguousarray(par), y0, np.ascontiguousarray(ctl.law, dtype=np.int64),
        np.ascontiguousarray(ctl.seg_t), np.ascontiguousarray(ctl.seg_kp), np.ascontiguousarray(ctl.seg_heading),
        np.ascontiguousarray(ctl.n_seg, dtype=np.int64), np.ascontiguousarray(ctl.prescribed),
        float(num.t_final), float(num.rtol), float(num.atol), float(num.c_limit), int(max_steps),
        np.zeros(0) if t_out is None else t_out, samples, y_end, t_end, t_div, reason, max_c, counts,
    )
    if parallel:
        old = numba.get_num_threads()
        # runs differ in cost (gains, divergence): hand them out one at a time, not in equal blocks
        old_chunk = numba.set_parallel_chunksize(1)
        try:
            if threads is not None:
                numba.set_num_threads(int(threads))
            _batch_parallel(*args)
        finally:
            numba.set_num_threads(old)
            numba.set_parallel_chunksize(old_chunk)
    else:
        _batch_serial(*args)
    return _finish(par, ctl, num, reason, t_div, t_end, y_end, max_c, t_out, samples if t_out is not None else None,
                   counts)


#: The batch's reason code for each :attr:`Stop.code <headway.simulation.result.Stop.code>` of a cart run.
_STOP_REASONS = {
    "end": REASON_NONE,
    "c_limit": REASON_C_LIMIT,
    "rail": REASON_C_LIMIT,  # the same limit on |c|, read as the end of the mass's travel
    "non_finite": REASON_NON_FINITE,
    "integrator": REASON_STEP_SIZE,  # scipy's DOP853 gave up: step size too small (or too many steps)
}


def _reference_reason(res) -> int:
    """The REASON_* code of one ``simulate_cart`` result, from its structured stop."""
    code = None if res.stop is None else res.stop.code
    if code not in _STOP_REASONS:
        raise ValueError(f"a cart run stopped with {code!r}, which the batch result has no code for")
    return _STOP_REASONS[code]


def simulate_cart_batch_reference(params, initial, controls, numerics: CartNumerics | None = None, *,
                                  t_out=None) -> CartBatchResult:
    """The slow, obvious twin of :func:`simulate_cart_batch`: one ``simulate_cart`` call per run.

    Same arguments and result, with the resolution of ``simulate_cart`` with its reference
    integrator (``integrator="stepping"``, scipy's Fortran DOP853, independent of the kernel's
    code): its output grid ``output_times(t_final, output_dt)`` is the only ``t_out`` accepted
    (or None), divergence is seen at output times (``t_diverged`` and ``t_end`` are the first
    output time beyond the limit), and ``max_abs_c`` is over output samples. Step counts are 0
    (``n_rhs`` is filled).

    Parameters
    ----------
    params, initial : as for :func:`simulate_cart_batch`
    controls : law or sequence of laws
        Control-law objects (not :class:`BatchControls`).
    numerics : CartNumerics, optional
        As for :func:`simulate_cart_batch`; ``output_dt`` sets the output grid.
    t_out : array_like, optional
        ``output_times(t_final, output_dt)`` or None.

    Returns
    -------
    CartBatchResult
    """
    from .integrate import output_times

    n, par, ini, ctl, num, t_out = _prepare(params, initial, controls, numerics, t_out)
    grid = output_times(num.t_final, num.output_dt)
    if t_out is not None and (t_out.shape != grid.shape or np.any(t_out != grid)):
        raise ValueError("the reference accepts only t_out = output_times(t_final, output_dt)")
    if isinstance(controls, BatchControls):
        raise TypeError("the reference needs control-law objects, not BatchControls")
    laws = [controls] * n if _is_law(controls) else list(controls)
    samples = np.full((n, grid.size, _NY), np.nan)
    y_end = np.empty((n, _NY))
    t_end, t_div, max_c = np.empty(n), np.full(n, np.nan), np.empty(n)
    reason = np.zeros(n, dtype=np.int64)
    counts = np.zeros((n, 3), dtype=np.int64)
    for i in range(n):
        p = model.CartParameters(*(float(v) for v in par[i]))
        init = CartInitial(*(float(v) for v in ini[i]))
        res = simulate_cart(p, init, laws[i], num, integrator="stepping")
        y = np.column_stack([res[k] for k in model.STATE_NAMES])
        samples[i, : len(res.t)] = y
        y_end[i], t_end[i] = y[-1], res.t[-1]
        max_c[i] = np.max(np.abs(res["c"]))
        counts[i, 2] = res.attrs["n_rhs"]
        reason[i] = _reference_reason(res)
        if reason[i] != REASON_NONE:
            t_div[i] = res.t[-1]
    return _finish(par, ctl, num, reason, t_div, t_end, y_end, max_c, grid if t_out is not None else None,
                   samples if t_out is not None else None, counts)

"""Scalar metrics of one run, for sweeps and maps.

Every metric is a function of a :class:`~headway.simulation.result.Result` (or of plain arrays)
returning a float; ``NaN`` where it is undefined. Definitions:

``status``
    0 for a completed run, 1 for a diverged one (stored with CF ``flag_values`` /
    ``flag_meanings`` attributes).
``final_speed``
    The mean of ``speed`` over the last ``tail`` fraction of the run (default 5 %): the
    asymptotic speed, insensitive to the phase of a residual oscillation. NaN if diverged.
``final_heading_error``
    The mean of ``theta - theta_desired`` over the same tail (rad). NaN if diverged.
``max_abs_c``
    max |internal variable| over the run: the vehicle's ``internal_variable``
    (:mod:`headway.registry`), the cart's mass offset c, the foil's camber (``max_abs_camber``).
``settling_time``
    The first time after which |theta - theta_desired| stays below ``settle_tol`` (rad, default
    0.01) until the end, counted from the last setpoint change; NaN if it never settles or the
    run diverged.
``final_c_dot``
    c' at the end (cart): 0 only for the judicious offset; NaN if diverged.
"""
from __future__ import annotations

import math

import numpy as np

from ..registry import get as get_vehicle

__all__ = ["METRICS", "STATUS_FLAGS", "compute_metrics", "settling_time", "tail_mean", "mission_speed"]

STATUS_FLAGS = {"completed": 0, "diverged": 1}


def tail_mean(t: np.ndarray, values: np.ndarray, tail: float = 0.05) -> float:
    """Mean of ``values`` over the last ``tail`` fraction of the time span (at least one sample).

    Parameters
    ----------
    t : numpy.ndarray
        Sample times (T), increasing.
    values : numpy.ndarray
        The series at those times.
    tail : float
        Fraction of the time span ``t[-1] - t[0]``.

    Returns
    -------
    float
        In the series' units; NaN without samples.
    """
    t = np.asarray(t, dtype=float)
    v = np.asarray(values, dtype=float)
    if t.size == 0:
        return math.nan
    t0 = t[-1] - tail * (t[-1] - t[0])
    sel = t >= t0
    return float(np.mean(v[sel])) if sel.any() else float(v[-1])


def mission_speed(t, speed, waypoint_index) -> tuple[float, float]:
    """Settled speed of a waypoint mission: time mean of ``speed`` from the first arrival on.

    The window starts at the first sample at which ``waypoint_index`` is above 0 (the first
    waypoint reached: the start from rest is over) and runs to the end; the mean is the
    trapezoidal time average, i.e. the path length flown in the window over its duration
    (L/T).

    Parameters
    ----------
    t : array_like
        Sample times (T).
    speed : array_like
        Speed at those times (L/T).
    waypoint_index : array_like of int
        Waypoint steered to at those times.

    Returns
    -------
    speed : float
        The mean speed (L/T).
    window_start : float
        Start of the window (T); both NaN when the first waypoint was never reached or the
        window holds fewer than two samples.
    """
    t = np.asarray(t, dtype=float)
    v = np.asarray(speed, dtype=float)
    wi = np.asarray(waypoint_index)
    hit = np.flatnonzero(wi > 0)
    if hit.size == 0 or t.size - hit[0] < 2:
        return math.nan, math.nan
    i = hit[0]
    tt, vv = t[i:], v[i:]
    return float(np.trapezoid(vv, tt) / (tt[-1] - tt[0])), float(tt[0])


def settling_time(t, error, tol: float = 0.01, t_from: float = 0.0) -> float:
    """First time (after ``t_from``) from which |error| stays below ``tol`` to the end.

    Parameters
    ----------
    t : array_like
        Sample times (T).
    error : array_like
        The error at those times (rad for a heading error).
    tol : float
        The band, in the error's units.
    t_from : float
        Earliest time counted (T; e.g. the last setpoint change).

    Returns
    -------
    float
        The time (T); NaN if the error is not within ``tol`` at the end.
    """
    t = np.asarray(t, dtype=float)
    e = np.abs(np.asarray(error, dtype=float))
    if t.size == 0 or not np.isfinite(e[-1]) or e[-1] >= tol:
        return math.nan
    bad = np.flatnonzero((e >= tol) | ~np.isfinite(e))
    bad = bad[t[bad] >= t_from] if bad.size else bad
    if bad.size == 0:
        return float(max(t_from, t[0]))
    i = bad[-1] + 1
    return float(t[i]) if i < t.size else math.nan


def _last_setpoint_change(t, theta_d) -> float:
    d = np.flatnonzero(np.diff(np.asarray(theta_d, dtype=float)) != 0)
    return float(t[d[-1] + 1]) if d.size else float(t[0])


def _status(res, **_):
    return float(STATUS_FLAGS.get(res.status, 1))


def _final_speed(res, tail=0.05, **_):
    return tail_mean(res.t, res["speed"], tail) if res.completed else math.nan


def _final_heading_error(res, tail=0.05, **_):
    if not res.completed:
        return math.nan
    return tail_mean(res.t, res["theta"] - res["theta_desired"], tail)


def _max_abs(name):
    def f(res, **_):
        v = np.asarray(res[name], dtype=float)
        v = v[np.isfinite(v)]
        return float(np.max(np.abs(v))) if v.size else math.nan

    return f


def _max_abs_internal(res, **options):
    return _max_abs(get_vehicle(res.kind).internal_variable)(res, **options)


def _settling(res, settle_tol=0.01, **_):
    if not res.completed:
        return math.nan
    th_d = res["theta_desired"]
    return settling_time(res.t, res["theta"] - th_d, settle_tol, _last_setpoint_change(res.t, th_d))


def _final_c_dot(res, **_):
    return float(res["c_dot"][-1]) if res.completed else math.nan


METRICS = {
    "status": _status,
    "final_speed": _final_speed,
    "final_heading_error": _final_heading_error,
    "max_abs_c": _max_abs_internal,
    "max_abs_camber": _max_abs("camber"),
    "settling_time": _settling,
    "final_c_dot": _final_c_dot,
}


def compute_metrics(res, names, **options) -> dict[str, float]:
    """The named metrics of one result.

    Parameters
    ----------
    res : Result
        A run.
    names : iterable of str
        Keys of :data:`METRICS` (module docstring).
    **options
        ``tail`` (fraction of the run, default 0.05) and ``settle_tol`` (rad, default 0.01).

    Returns
    -------
    dict of str -> float
        NaN where a metric is undefined.
    """
    return {n: METRICS[n](res, **options) for n in names}

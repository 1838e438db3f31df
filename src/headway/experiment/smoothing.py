"""Heading, speed and yaw rate of a track, by a Savitzky-Golay smoother; the track's noise level.

The smoother fits a polynomial of degree ``order`` by least squares to the ``window`` samples
centred on each sample, and takes the polynomial's value and slope there (scipy's
:func:`~scipy.signal.savgol_filter`; at the ends of a run of samples, the polynomial fitted to the
first or last ``window`` samples). It needs uniform sampling: a track is cut where a gap is longer
than 1.5 sampling intervals (frames the motion capture lost), and each run of samples is smoothed
on its own; a run shorter than the window is smoothed with the longest odd window it holds.

For white noise of standard deviation ``sigma``, the residual ``v - smooth(v)`` at an interior
sample has variance ``sigma^2 (1 - h0)``, ``h0`` being the filter's central coefficient (the
smoother is a projection); :func:`noise_level` inverts that. A smooth signal adds to the residual
only its misfit by the polynomial, of order ``(window dt)^(order + 1)``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .track import Track

__all__ = ["Kinematics", "estimate_kinematics", "noise_level", "WINDOW", "ORDER"]

#: Default window (samples; 31 at 120 Hz is 0.25 s) and polynomial degree of the smoother.
WINDOW, ORDER = 31, 3


@dataclass(frozen=True, eq=False)
class Kinematics:
    """The smoothed pose of a track and its rates (scenario units, plane frame).

    Parameters
    ----------
    t : array
        The track's times (T).
    x, y : array
        Smoothed position (L).
    heading : array
        Smoothed heading (rad, counter-clockwise from the plane's x axis, unwrapped).
    x_rate, y_rate : array
        Velocity of the tracked point in the plane (L/T).
    speed : array
        Its magnitude ``sqrt(x_rate^2 + y_rate^2)`` (L/T).
    forward_speed, lateral_speed : array
        Its components along the heading and to its left, ``cos(h) x' + sin(h) y'`` and
        ``-sin(h) x' + cos(h) y'`` (L/T); for the cart's centre of mass they are ``u`` and ``a omega``.
    yaw_rate : array
        Rate of the heading (rad/T), counter-clockwise positive.
    window, order : int
        The smoother's window (samples) and polynomial degree.
    sigma_position, sigma_heading : float
        The noise levels of the raw position (L, per coordinate) and heading (rad), from
        :func:`noise_level`.
    """

    t: np.ndarray
    x: np.ndarray
    y: np.ndarray
    heading: np.ndarray
    x_rate: np.ndarray
    y_rate: np.ndarray
    speed: np.ndarray
    forward_speed: np.ndarray
    lateral_speed: np.ndarray
    yaw_rate: np.ndarray
    window: int
    order: int
    sigma_position: float
    sigma_heading: float


def _check(window: int, order: int):
    if not isinstance(window, (int, np.integer)) or window < 3 or window % 2 == 0:
        raise ValueError(f"window must be an odd number of samples >= 3, not {window!r}")
    if not isinstance(order, (int, np.integer)) or not 1 <= order < window:
        raise ValueError(f"order must be an integer from 1 to window - 1 = {window - 1}, not {order!r}")


def _runs(t: np.ndarray) -> list[slice]:
    """The runs of uniformly sampled times: cut where a gap exceeds 1.5 median intervals."""
    dt = np.diff(t)
    cuts = np.flatnonzero(dt > 1.5 * np.median(dt)) + 1
    edges = [0, *cuts.tolist(), t.size]
    return [slice(a, b) for a, b in zip(edges, edges[1:])]


def _smooth(t: np.ndarray, v: np.ndarray, window: int, order: int, deriv: int) -> np.ndarray:
    from scipy.signal import savgol_filter

    out = np.full(v.size, np.nan)
    for run in _runs(t):
        n = run.stop - run.start
        w = min(window, n if n % 2 else n - 1)
        if w <= order:
            continue  # too short to fit the polynomial: no estimate
        delta = (t[run.stop - 1] - t[run.start]) / (n - 1)
        out[run] = savgol_filter(v[run], w, order, deriv=deriv, delta=delta, mode="interp")
    return out


def noise_level(t, v, window: int = WINDOW, order: int = ORDER) -> float:
    """Standard deviation of white noise on the samples ``v(t)``, from the smoother's residuals.

    Uses the interior samples of each run (the ends are fitted by another filter):
    ``sqrt(mean((v - smooth(v))^2) / (1 - h0))``, ``h0`` the central coefficient of the
    Savitzky-Golay filter.

    Parameters
    ----------
    t : array_like
        Sample times (T); gaps split the samples into runs.
    v : array_like
        The samples.
    window : int
        Samples in the smoother's window (odd).
    order : int
        Degree of its polynomial.

    Returns
    -------
    float
        In the units of ``v``; 0 when no run is longer than the window.
    """
    from scipy.signal import savgol_coeffs

    _check(window, order)
    t, v = np.asarray(t, dtype=float), np.asarray(v, dtype=float)
    h0 = savgol_coeffs(window, order)[window // 2]
    half = window // 2
    res = []
    smooth = _smooth(t, v, window, order, 0)
    for run in _runs(t):
        if run.stop - run.start > window:
            inner = slice(run.start + half, run.stop - half)
            res.append(v[inner] - smooth[inner])
    if not res:
        return 0.0
    r = np.concatenate(res)
    return float(np.sqrt(np.mean(r * r) / (1.0 - h0)))


def estimate_kinematics(track: Track, window: int = WINDOW, order: int = ORDER) -> Kinematics:
    """Smooth a track and estimate its heading, velocity, speed and yaw rate.

    Parameters
    ----------
    track : Track
        The tracked pose (scenario units; ``theta`` unwrapped).
    window : int
        Samples in the smoother's window (odd; default 31).
    order : int
        Degree of its polynomial (default 3).

    Returns
    -------
    Kinematics
        Values at the track's times; NaN in a run of samples too short for the polynomial.
    """
    _check(window, order)
    t = track.t
    x, y, h = (_smooth(t, v, window, order, 0) for v in (track.x, track.y, track.theta))
    xd, yd, hd = (_smooth(t, v, window, order, 1) for v in (track.x, track.y, track.theta))
    c, s = np.cos(h), np.sin(h)
    sigma_p = float(np.sqrt(0.5 * (noise_level(t, track.x, window, order) ** 2
                                   + noise_level(t, track.y, window, order) ** 2)))
    return Kinematics(t=t, x=x, y=y, heading=h, x_rate=xd, y_rate=yd, speed=np.hypot(xd, yd),
                      forward_speed=c * xd + s * yd, lateral_speed=-s * xd + c * yd, yaw_rate=hd,
                      window=int(window), order=int(order), sigma_position=sigma_p,
                      sigma_heading=noise_level(t, track.theta, window, order))

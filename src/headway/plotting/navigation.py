"""The navigation figure of waypoint missions, and the numbers a reader takes from it.

A mission result (a :class:`~headway.simulation.result.Result`, or its :mod:`xarray` dataset as
written to netCDF) carries, on ``t``, the series

* ``x``, ``y`` (L): lab position (for the foil, the centroid);
* ``theta``, ``theta_desired`` (rad): heading and the line-of-sight heading of the guidance
  (computed at controller ticks, held between them);
* ``speed`` (L/T);
* ``waypoint_index``: index of the waypoint being steered to (the number of waypoints once all
  are reached);
* ``cross_track_error`` (L): signed distance from the current leg, positive to the left;

and the attributes ``waypoints`` (list of [x, y], or its JSON text after a netCDF round trip),
``acceptance_radius`` (L) and, when a speed was requested, ``requested_speed`` (L/T). Legs run
from the start point (the first sample of x, y) to the first waypoint, then from waypoint to
waypoint, as in :class:`headway.control.guidance.LineOfSight`.

:func:`navigation_figure` draws one or several missions; :func:`mission_summary` returns the
numbers shown in it (arrival times, closest approaches, settled speed, RMS cross-track error).
In the figure the waypoints are numbered from 1 (waypoint ``waypoint_index == k`` is labelled
``k + 1``); the arrays of the summary are indexed from 0.
"""
from __future__ import annotations

import json
import math
from typing import Any, Sequence

import numpy as np

__all__ = ["navigation_figure", "mission_summary", "SPEED_TOLERANCE"]

SPEED_TOLERANCE = 0.10
"""Relative speed tolerance drawn as a band around the requested speed (the tests' criterion)."""

# Mission colours. Red and blue are left to the wake (vortex sign), as in the foil figures.
_PALETTE = ("#222222", "tab:orange", "tab:green", "tab:purple", "tab:brown", "tab:olive",
            "tab:cyan", "tab:pink")
_NEUTRAL = "0.35"


# --------------------------------------------------------------------------------------------
# reading a mission result
# --------------------------------------------------------------------------------------------

def _as_result(obj):
    """A :class:`Result` from a Result or from its xarray dataset (as read from netCDF)."""
    if hasattr(obj, "series") and hasattr(obj, "t"):
        return obj
    if hasattr(obj, "data_vars") and hasattr(obj, "attrs"):
        from ..simulation.result import Result

        attrs = dict(obj.attrs)
        series, extra = {}, {}
        for name in obj.data_vars:
            da = obj[name]
            if da.dims == ("t",):
                series[name] = np.asarray(da.values)
            else:
                extra[name] = (tuple(da.dims), np.asarray(da.values))
        kind = str(attrs.get("kind") or attrs.get("vehicle") or "")
        return Result(kind, np.asarray(obj["t"].values, dtype=float), series, attrs,
                      str(attrs.get("status", "completed") or "completed"), str(attrs.get("reason", "")),
                      extra)
    raise TypeError(f"expected a Result or an xarray Dataset of one, got {type(obj).__name__}")


def _vehicle(r) -> str:
    v = r.attrs.get("vehicle")
    return str(v) if isinstance(v, str) and v else str(r.kind)


def _waypoints(attrs: dict) -> np.ndarray:
    """The waypoints as an (n, 2) float array (L), from a list or its JSON text."""
    if "waypoints" not in attrs:
        raise ValueError("not a waypoint mission: the result has no 'waypoints' attribute")
    w = attrs["waypoints"]
    if isinstance(w, (bytes, bytearray)):
        w = w.decode()
    if isinstance(w, str):
        w = json.loads(w) if w.strip() else []
    w = np.asarray(w, dtype=float)
    return w.reshape(-1, 2)


def _positive(attrs: dict, name: str) -> float:
    """A positive finite float attribute, else NaN (absent, None, '' or not > 0)."""
    v: Any = attrs.get(name)
    try:
        v = float(v)
    except (TypeError, ValueError):
        return math.nan
    return v if math.isfinite(v) and v > 0 else math.nan


def _series(r, name: str) -> np.ndarray | None:
    v = r.series.get(name)
    return None if v is None else np.asarray(v, dtype=float)


def _path(r) -> tuple[np.ndarray, np.ndarray]:
    """The sampled ``x``, ``y`` of a run (every vehicle's runs have them)."""
    x, y = _series(r, "x"), _series(r, "y")
    assert x is not None and y is not None, "a run without x, y"
    return x, y


def _arrival_indices(r, wps: np.ndarray, radius: float) -> np.ndarray:
    """Sample index at which each waypoint was reached, -1 where it was not.

    Waypoint k is reached at the first sample where ``waypoint_index > k``. Without a
    ``waypoint_index`` series the guidance's acceptance rule is replayed on the sampled x, y:
    waypoint k is reached at the first sample, not before waypoint k - 1's, within
    ``radius`` of it.
    """
    n = len(wps)
    out = np.full(n, -1, dtype=int)
    wi = _series(r, "waypoint_index")
    if wi is not None:
        for k in range(n):
            hit = np.flatnonzero(wi > k)  # NaN compares False
            if hit.size:
                out[k] = hit[0]
        return out
    if not math.isfinite(radius):
        return out
    x, y = _path(r)
    start = 0
    for k, (wx, wy) in enumerate(wps):
        hit = np.flatnonzero(np.hypot(x[start:] - wx, y[start:] - wy) <= radius)
        if not hit.size:
            break
        start += int(hit[0])
        out[k] = start
    return out


def _closest_approach(x: np.ndarray, y: np.ndarray, wps: np.ndarray):
    """Closest approach to each waypoint, in order, and the sample indices where it happens.

    The search for waypoint k starts at the sample of the closest approach to waypoint k - 1
    (the first sample for k = 0), so that a waypoint on an earlier part of the path (a loop
    back to the start, say) is measured when the path visits it in turn.
    """
    n = len(wps)
    dist = np.full(n, math.nan)
    idx = np.full(n, -1, dtype=int)
    start = 0
    for k, (wx, wy) in enumerate(wps):
        d = np.hypot(x[start:] - wx, y[start:] - wy)
        if not np.isfinite(d).any():
            break
        j = int(np.nanargmin(d))
        dist[k], idx[k] = d[j], start + j
        start += j
    return dist, idx


def mission_summary(result) -> dict[str, Any]:
    """The numbers of one waypoint mission, as read from :func:`navigation_figure`.

    Parameters
    ----------
    result : Result or xarray.Dataset
        A mission result with the series ``x``, ``y`` (L), ``speed`` (L/T), and, where present,
        ``waypoint_index`` and ``cross_track_error`` (L) on ``t`` (T), and the attributes
        ``waypoints`` (list of [x, y] in L, or its JSON text), ``acceptance_radius`` (L) and
        optionally ``requested_speed`` (L/T).

    Returns
    -------
    dict
        ``vehicle`` : str
            ``attrs["vehicle"]``, else ``Result.kind``.
        ``status`` : str
            The result's status (``"completed"`` or ``"diverged"``).
        ``n_waypoints`` : int
            Number of waypoints.
        ``waypoints`` : ndarray, shape (n, 2)
            Waypoint positions (L).
        ``acceptance_radius`` : float
            (L); NaN when absent.
        ``arrival_times`` : ndarray, shape (n,)
            Time (T) of the first sample at which ``waypoint_index`` passes each waypoint; NaN
            for waypoints not reached. Without a ``waypoint_index`` series, the first sample in
            the acceptance radius (in order) is used.
        ``n_reached`` : int
            Number of waypoints reached.
        ``all_reached_in_order`` : bool
            Every waypoint reached, ``waypoint_index`` never decreasing (hence arrival times in
            order).
        ``completion_time`` : float
            Arrival time at the last waypoint (T); NaN if not reached.
        ``closest_approach`` : ndarray, shape (n,)
            Smallest distance (L) of the sampled path (x, y) to each waypoint, computed from
            x, y alone: the search for waypoint k starts at the closest approach to waypoint
            k - 1, so the waypoints are taken in order (a loop back to the start is measured at
            its end, not at t = 0).
        ``closest_approach_times`` : ndarray, shape (n,)
            Times (T) of those closest approaches.
        ``within_acceptance`` : ndarray of bool, shape (n,)
            ``closest_approach <= acceptance_radius``.
        ``mean_speed`` : float
            Settled mean speed (L/T): time mean of ``speed`` from the arrival at the first
            waypoint on (:func:`headway.analysis.metrics.mission_speed`), or over the last half
            of the run if none was reached.
        ``mean_speed_from`` : float
            Start (T) of that averaging window.
        ``requested_speed`` : float
            (L/T); NaN when none was requested.
        ``speed_relative_error`` : float
            ``(mean_speed - requested_speed) / requested_speed``; NaN without a requested speed.
        ``rms_cross_track_error`` : float
            Root mean square of ``cross_track_error`` (L) over the samples while the mission is
            in progress (``waypoint_index < n``; the guidance reports 0 once it is complete);
            NaN without the series.
    """
    r = _as_result(result)
    t = np.asarray(r.t, dtype=float)
    wps = _waypoints(r.attrs)
    n = len(wps)
    radius = _positive(r.attrs, "acceptance_radius")
    x, y = _series(r, "x"), _series(r, "y")
    if x is None or y is None:
        raise ValueError("a mission result needs the series 'x' and 'y'")

    arr = _arrival_indices(r, wps, radius)
    reached = arr >= 0
    arrival_times = np.where(reached, t[np.clip(arr, 0, None)], math.nan) if n else np.empty(0)
    wi = _series(r, "waypoint_index")
    monotone = True
    if wi is not None:
        w = wi[np.isfinite(wi)]
        monotone = bool(np.all(np.diff(w) >= 0))
    all_in_order = bool(n > 0 and reached.all() and monotone and np.all(np.diff(arrival_times) >= 0))

    dist, cidx = _closest_approach(x, y, wps)
    closest_times = np.where(cidx >= 0, t[np.clip(cidx, 0, None)], math.nan) if n else np.empty(0)

    speed = _series(r, "speed")
    if n and reached[0]:
        t_from = float(t[arr[0]])
        window = np.arange(len(t)) >= arr[0]
    else:
        t_from = float(t[0] + 0.5 * (t[-1] - t[0])) if len(t) else math.nan
        window = t >= t_from
    mean_speed = math.nan
    if speed is not None:
        # time mean (trapezoid): the path length over the duration, as in
        # headway.analysis.metrics.mission_speed, the measure a speed request is held to
        ok = window & np.isfinite(speed)
        tt, vv = t[ok], speed[ok]
        if tt.size >= 2 and tt[-1] > tt[0]:
            mean_speed = float(np.trapezoid(vv, tt) / (tt[-1] - tt[0]))
        elif vv.size:
            mean_speed = float(np.mean(vv))
    requested = _positive(r.attrs, "requested_speed")
    rel = (mean_speed - requested) / requested if math.isfinite(requested) else math.nan

    rms = math.nan
    e = _series(r, "cross_track_error")
    if e is not None:
        active = np.isfinite(e)
        if wi is not None:
            active &= wi < n
        rms = float(np.sqrt(np.mean(e[active] ** 2))) if active.any() else math.nan

    return {
        "vehicle": _vehicle(r),
        "status": r.status,
        "n_waypoints": n,
        "waypoints": wps,
        "acceptance_radius": radius,
        "arrival_times": arrival_times,
        "n_reached": int(reached.sum()),
        "all_reached_in_order": all_in_order,
        "completion_time": float(arrival_times[-1]) if n else math.nan,
        "closest_approach": dist,
        "closest_approach_times": closest_times,
        "within_acceptance": dist <= radius,
        "mean_speed": mean_speed,
        "mean_speed_from": t_from,
        "requested_speed": requested,
        "speed_relative_error": float(rel),
        "rms_cross_track_error": rms,
    }


# --------------------------------------------------------------------------------------------
# the figure
# --------------------------------------------------------------------------------------------

def _unwrap(a: np.ndarray) -> np.ndarray:
    """``np.unwrap`` over the finite samples (NaN left in place)."""
    a = np.array(a, dtype=float)
    ok = np.isfinite(a)
    a[ok] = np.unwrap(a[ok])
    return a


def _align(a: np.ndarray, ref: np.ndarray) -> np.ndarray:
    """``a`` shifted by a multiple of 2 pi onto the branch of ``ref`` at their first common sample."""
    both = np.flatnonzero(np.isfinite(a) & np.isfinite(ref))
    if not both.size:
        return a
    i = both[0]
    return a + 2.0 * math.pi * round((ref[i] - a[i]) / (2.0 * math.pi))


def _default_labels(rs) -> list[str]:
    names = [_vehicle(r) or f"mission {i + 1}" for i, r in enumerate(rs)]
    counts = {n: names.count(n) for n in names}
    seen: dict[str, int] = {}
    out = []
    for n in names:
        if counts[n] > 1:
            seen[n] = seen.get(n, 0) + 1
            out.append(f"{n} {seen[n]}")
        else:
            out.append(n)
    return out


def _same_mission(ws, radii) -> bool:
    w0, r0 = ws[0], radii[0]
    return all(w.shape == w0.shape and np.allclose(w, w0) and
               ((math.isnan(r) and math.isnan(r0)) or r == r0) for w, r in zip(ws, radii))


def _draw_waypoints(ax, wps, radius, color, *, fill):
    from matplotlib.patches import Circle

    for k, (wx, wy) in enumerate(wps):
        if math.isfinite(radius):
            ax.add_patch(Circle((wx, wy), radius, fc=fill, ec=color, lw=0.9, alpha=0.9, zorder=1.5))
        ax.plot(wx, wy, marker="x", color=color, ms=6, mew=1.5, ls="none", zorder=5)
        ax.annotate(str(k + 1), (wx, wy), textcoords="offset points", xytext=(7, 7), fontsize=9,
                    fontweight="bold", color=color, ha="left", va="bottom", zorder=7,
                    bbox=dict(boxstyle="circle,pad=0.18", fc="white", ec=color, lw=0.8, alpha=0.9))


def _wake(r):
    """The final wake ``(x, y, gamma)`` of a result that has one (``vortex_*`` arrays), else None."""
    try:
        return tuple(np.asarray(r[n], dtype=float).ravel() for n in ("vortex_x", "vortex_y", "vortex_gamma"))
    except KeyError:
        return None


def navigation_figure(results, labels: Sequence[str] | None = None, *, wake: bool = True,
                      equal_aspect: bool = True):
    """The navigation figure of one or several waypoint missions.

    Four panels:

    (a) the paths in the plane (equal aspect): start points (squares), the waypoints numbered in
        order from 1 with their acceptance circles, the legs (thin dashed, from the start point,
        then waypoint to waypoint), open circles where each waypoint was reached (the first
        sample at which ``waypoint_index`` passes it) and, with ``wake``, the final wake of each
        result that has one (small dots, red for Gamma > 0, counter-clockwise; blue for
        Gamma < 0);
    (b) speed against time, with the requested speed (dotted) and a +/- 10 % band when the
        result has a ``requested_speed``; the legend gives the settled mean speed;
    (c) heading and guidance heading (dashed) against time, unwrapped, with dotted vertical
        lines, numbered, at the waypoint arrivals;
    (d) cross-track error against time (positive to the left of the leg), with the RMS in the
        legend.

    Parameters
    ----------
    results : Result, xarray.Dataset, or sequence of them
        Mission results (see the module docstring for the series and attributes used). Lengths
        in L, times in T, angles in rad.
    labels : sequence of str, optional
        Legend label of each mission; defaults to the vehicle names (numbered when repeated).
    wake : bool, default True
        Draw the final wake (``vortex_x``, ``vortex_y``, ``vortex_gamma``) of the results that have
        one.
    equal_aspect : bool, default True
        Equal scales in panel (a); ``False`` lets the axes fill the panel (for a long, narrow
        mission such as a lane change; the title then says the axes are stretched).

    Returns
    -------
    matplotlib.figure.Figure
        The figure (made with pyplot; close it with ``plt.close(fig)`` when done).

    Raises
    ------
    ValueError
        If a result has no ``waypoints`` attribute, or ``labels`` does not match ``results``.
    """
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D
    from matplotlib.transforms import blended_transform_factory

    from .foil import draw_wake

    if isinstance(results, (list, tuple)):
        rs = [_as_result(r) for r in results]
    else:
        rs = [_as_result(results)]
    if not rs:
        raise ValueError("navigation_figure needs at least one result")
    labels = list(labels) if labels is not None else _default_labels(rs)
    if len(labels) != len(rs):
        raise ValueError(f"{len(labels)} labels for {len(rs)} results")
    labels = [lab if r.completed else f"{lab} (diverged)" for lab, r in zip(labels, rs)]
    summaries = [mission_summary(r) for r in rs]
    colors = [_PALETTE[i % len(_PALETTE)] for i in range(len(rs))]
    ws = [s["waypoints"] for s in summaries]
    radii = [s["acceptance_radius"] for s in summaries]
    shared = _same_mission(ws, radii)

    fig = plt.figure(figsize=(14, 7.8), constrained_layout=True)
    gs = fig.add_gridspec(3, 2, width_ratios=[1.2, 1])
    ax_p = fig.add_subplot(gs[:, 0])
    ax_v = fig.add_subplot(gs[0, 1])
    ax_h = fig.add_subplot(gs[1, 1], sharex=ax_v)
    ax_e = fig.add_subplot(gs[2, 1], sharex=ax_v)

    # ---- (a) paths --------------------------------------------------------------------------
    starts: list[tuple[float, float] | None] = []
    xs, ys = [], []
    wake_drawn = False
    n_outside = 0
    wakes = []
    for r, s, c, lab in zip(rs, summaries, colors, labels):
        x, y = _path(r)
        ok = np.flatnonzero(np.isfinite(x) & np.isfinite(y))
        if not ok.size:
            starts.append(None)
            ax_p.plot([], [], color=c, lw=1.8, label=lab)
            continue
        x0, y0 = x[ok[0]], y[ok[0]]
        starts.append((x0, y0))
        xs.append(x[ok])
        ys.append(y[ok])
        ax_p.plot(x, y, color=c, lw=1.8, label=lab, zorder=4, solid_capstyle="round")
        ax_p.plot(x0, y0, marker="s", ms=8, mfc=c, mec="white", mew=1.2, ls="none", zorder=6)
        arr = _arrival_indices(r, s["waypoints"], s["acceptance_radius"])
        hit = arr[arr >= 0]
        ax_p.plot(x[hit], y[hit], marker="o", ms=7, mfc="white", mec=c, mew=1.8, ls="none", zorder=6)
        # the data says whether there is a wake (the foil's vortex_* arrays), not the vehicle's name
        wk = _wake(r) if wake else None
        if wk is not None and np.isfinite(wk[0]).any():
            wakes.append(wk)
    # legs, circles and numbers: once when all missions share them, else in each mission's colour
    groups = ([(ws[0], radii[0], _NEUTRAL, "0.88", [st for st in starts if st is not None])] if shared else
              [(w, rad, c, "none", [st] if st is not None else []) for w, rad, c, st in zip(ws, radii, colors, starts)])
    for w, rad, col, fill, sts in groups:
        for st in dict.fromkeys((float(a), float(b)) for a, b in sts):
            leg = np.vstack([[st], w]) if len(w) else np.array([st])
            ax_p.plot(leg[:, 0], leg[:, 1], ls=(0, (5, 4)), color=col, lw=0.9, zorder=2)
        _draw_waypoints(ax_p, w, rad, col, fill=fill)
    # frame: paths, waypoints with their circles, start points (not the far wake)
    pts_x = list(xs) + [w[:, 0] for w in ws]
    pts_y = list(ys) + [w[:, 1] for w in ws]
    pad_r = max([rad for rad in radii if math.isfinite(rad)], default=0.0)
    allx = np.concatenate([np.ravel(p) for p in pts_x]) if pts_x else np.zeros(1)
    ally = np.concatenate([np.ravel(p) for p in pts_y]) if pts_y else np.zeros(1)
    if not allx.size:
        allx = ally = np.zeros(1)
    x0, x1 = allx.min() - pad_r, allx.max() + pad_r
    y0, y1 = ally.min() - pad_r, ally.max() + pad_r
    span = max(x1 - x0, y1 - y0, 1e-9)
    px = py = 0.06 * span
    if not equal_aspect:  # each axis framed on its own extent
        px, py = 0.06 * max(x1 - x0, 1e-9), 0.15 * max(y1 - y0, 1e-9)
    x0, x1, y0, y1 = x0 - px, x1 + px, y0 - py, y1 + py
    gmax = max((np.nanmax(np.abs(g)) for _, _, g in wakes if np.isfinite(g).any()), default=1.0)
    for wx, wy, wg in wakes:
        coll = draw_wake(ax_p, wx, wy, wg, scale=gmax)
        coll.set_sizes(0.3 * coll.get_sizes())
        coll.set_alpha(0.55)
        coll.set_zorder(1)
        wake_drawn = True
        ok = np.isfinite(wx) & np.isfinite(wy)
        n_outside += int(np.sum(ok & ((wx < x0) | (wx > x1) | (wy < y0) | (wy > y1))))
    # the frame as the data limits (not fixed limits), so the equal aspect can widen it to fill
    # the panel; the wake is left out of it
    ax_p.dataLim.set_points(np.array([[x0, y0], [x1, y1]]))
    ax_p.ignore_existing_data_limits = False
    ax_p.margins(0.0)
    ax_p.set_autoscale_on(True)
    ax_p.autoscale_view()
    if equal_aspect:
        ax_p.set_aspect("equal", adjustable="datalim")
    if n_outside:
        ax_p.text(0.01, 0.01, f"{n_outside} vortices outside the frame", transform=ax_p.transAxes,
                  fontsize=8, color="0.3")
    ax_p.set_xlabel("x (length)", fontsize=10)
    ax_p.set_ylabel("y (length)", fontsize=10)
    ax_p.grid(alpha=0.25, lw=0.5)
    rad_txt = f", radius {radii[0]:g}" if shared and math.isfinite(radii[0]) else ""
    key = [Line2D([], [], marker="s", ms=7, mfc=_NEUTRAL, mec="white", ls="none", label="start"),
           Line2D([], [], marker="x", ms=6, mew=1.5, color=_NEUTRAL, ls="none", label="waypoint (in order)"),
           Line2D([], [], marker="o", ms=11, mfc="0.88", mec=_NEUTRAL, ls="none",
                  label=f"acceptance circle{rad_txt}"),
           Line2D([], [], ls=(0, (5, 4)), color=_NEUTRAL, lw=0.9, label="legs"),
           Line2D([], [], marker="o", ms=7, mfc="white", mec="0.2", mew=1.8, ls="none", label="waypoint reached")]
    if wake_drawn:
        key += [Line2D([], [], marker="o", ms=4, color="tab:red", ls="none", label="wake, Γ > 0"),
                Line2D([], [], marker="o", ms=4, color="tab:blue", ls="none", label="wake, Γ < 0")]
    handles, _ = ax_p.get_legend_handles_labels()
    ax_p.legend(handles=handles + key, fontsize=8.5, loc="best", framealpha=0.92)
    ax_p.set_title("(a) paths and waypoints" + ("" if equal_aspect else " (axes not to scale)"), loc="left",
                   fontsize=11)

    # ---- (b) speed, (c) heading, (d) cross-track error --------------------------------------
    blend = blended_transform_factory(ax_h.transData, ax_h.transAxes)
    requested = [s["requested_speed"] for s in summaries]
    req_values = sorted({v for v in requested if math.isfinite(v)})
    vmin = math.inf
    for r, s, c, lab in zip(rs, summaries, colors, labels):
        t = np.asarray(r.t, dtype=float)
        v = _series(r, "speed")
        if v is not None:
            txt = f"{lab}: settled mean {s['mean_speed']:.3g}"
            if math.isfinite(s["speed_relative_error"]):
                txt += f" ({s['speed_relative_error']:+.1%})"
            ax_v.plot(t, v, color=c, lw=1.3, label=txt)
            if np.isfinite(v).any():
                vmin = min(vmin, float(np.nanmin(v)))
        th, thd = _series(r, "theta"), _series(r, "theta_desired")
        if th is not None:
            th = _unwrap(th)
            ax_h.plot(t, th, color=c, lw=1.3)
        if thd is not None:
            thd = _unwrap(thd)
            if th is not None:
                thd = _align(thd, th)
            ax_h.plot(t, thd, color=c, lw=1.1, ls=(0, (4, 2)), alpha=0.85)
        e = _series(r, "cross_track_error")
        if e is not None:
            ax_e.plot(t, e, color=c, lw=1.3, label=f"{lab}: RMS {s['rms_cross_track_error']:.3g}")
        for k, ta in enumerate(s["arrival_times"]):
            if not math.isfinite(ta):
                continue
            ax_h.axvline(ta, color=c, ls=":", lw=1.0, alpha=0.85, zorder=0)
            ax_h.text(ta, 0.97, str(k + 1), transform=blend, ha="center", va="top", fontsize=8, color=c, zorder=6,
                      bbox=dict(boxstyle="round,pad=0.12", fc="white", ec="none", alpha=0.85))
            for a in (ax_v, ax_e):
                a.axvline(ta, color=c, ls=":", lw=0.8, alpha=0.35, zorder=0)
    for vr in req_values:
        col = _NEUTRAL if len(req_values) == 1 else colors[requested.index(vr)]
        ax_v.axhspan((1 - SPEED_TOLERANCE) * vr, (1 + SPEED_TOLERANCE) * vr, color=col, alpha=0.14, lw=0,
                     zorder=0)
        ax_v.axhline(vr, color=col, ls=":", lw=1.3, zorder=1,
                     label=f"requested {vr:g} ± {SPEED_TOLERANCE:.0%}")
    if vmin >= 0:
        ax_v.set_ylim(bottom=0)
    ax_v.set_ylabel("speed (length/time)", fontsize=10)
    ax_v.set_title("(b) speed", loc="left", fontsize=11)
    ax_v.legend(fontsize=8.5, loc="best", framealpha=0.92)

    ax_h.set_ylabel("heading (rad)", fontsize=10)
    ax_h.set_title("(c) heading, unwrapped", loc="left", fontsize=11)
    ax_h.legend(handles=[Line2D([], [], color="0.2", lw=1.3, label="heading θ"),
                         Line2D([], [], color="0.2", lw=1.1, ls=(0, (4, 2)), label="guidance θ$_d$"),
                         Line2D([], [], color="0.2", lw=1.0, ls=":", label="waypoint reached (number)")],
                fontsize=8.5, loc="best", framealpha=0.92)

    ax_e.axhline(0.0, color="0.5", lw=0.8, zorder=0)
    ax_e.set_ylabel("cross-track error\n(length, + left)", fontsize=10)
    ax_e.set_xlabel("time", fontsize=10)
    ax_e.set_title("(d) cross-track error", loc="left", fontsize=11)
    if ax_e.get_legend_handles_labels()[0]:
        ax_e.legend(fontsize=8.5, loc="best", framealpha=0.92)
    for a in (ax_v, ax_h):
        a.tick_params(labelbottom=False)
    for a in (ax_v, ax_h, ax_e):
        a.grid(alpha=0.25, lw=0.5)

    kinds = list(dict.fromkeys(s["vehicle"] for s in summaries))
    n_wp = summaries[0]["n_waypoints"]
    what = f"{n_wp} waypoint{'s' if n_wp != 1 else ''}" if shared else "waypoints"
    fig.suptitle(f"Waypoint mission{'s' if len(rs) > 1 else ''}: {', '.join(kinds)}, {what}, "
                 "line-of-sight guidance", fontsize=12)
    return fig

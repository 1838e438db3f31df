"""Maps drawn from sweep datasets: stability maps and gain-to-speed maps.

:func:`plot_sweep` picks the map from the axes:

* ``control.heading_step`` and ``initial.c`` (cart): the **stability map**, status over heading
  step and initial offset, with the judicious-offset curve (the offset for which c and c' decay)
  overlaid, computed with :func:`headway.simulation.cart.judicious_offset` at a few steps;
* ``control.kp`` alone: the **gain-to-speed map**, final speed against kp on log-log axes with the
  least-squares power law ``speed = C kp^alpha`` (the cart's exact symmetry predicts alpha = 1/2);
* anything else: one panel per metric over the first axis (lines for the other axes).
"""
from __future__ import annotations

import json
import math

import numpy as np

from ..registry import get as get_vehicle

__all__ = ["plot_sweep", "fit_power_law", "stability_map", "gain_speed_map"]


def fit_power_law(kp, speed) -> tuple[float, float]:
    """Least-squares fit of log(speed) = log(C) + alpha log(kp) over finite, positive points.

    Parameters
    ----------
    kp : array_like
        Gains.
    speed : array_like
        Speeds at those gains (L/T).

    Returns
    -------
    alpha, C : float
        Exponent and coefficient of ``speed = C kp ** alpha``; NaN with fewer than two points.
    """
    kp, speed = np.asarray(kp, float), np.asarray(speed, float)
    ok = np.isfinite(speed) & (speed > 0) & (kp > 0)
    if ok.sum() < 2:
        return math.nan, math.nan
    alpha, logc = np.polyfit(np.log(kp[ok]), np.log(speed[ok]), 1)
    return float(alpha), float(math.exp(logc))


def gain_speed_map(ds, ax=None):
    """Final speed against kp on log-log axes with the fitted power law.

    Parameters
    ----------
    ds : xarray.Dataset
        A sweep over ``control.kp`` with ``final_speed``.
    ax : matplotlib.axes.Axes, optional
        Drawn into if given, else a new figure.

    Returns
    -------
    ax : matplotlib.axes.Axes
    exponent : float
        The fitted exponent (:func:`fit_power_law`).
    """
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(5.5, 4.5), constrained_layout=True)
    kp = ds["control.kp"].values
    v = ds["final_speed"].values
    alpha, c = fit_power_law(kp, v)
    ax.loglog(kp, v, "o", label="final speed")
    if math.isfinite(alpha):
        k = np.geomspace(kp.min(), kp.max(), 50)
        ax.loglog(k, c * k**alpha, "--", label=f"fit: speed ∝ $k_p^{{{alpha:.3f}}}$")
    ax.set_xlabel("$k_p$")
    ax.set_ylabel("final speed")
    ax.set_title(f"gain-to-speed map ({ds.attrs.get('vehicle', '')})", fontsize=10)
    ax.legend(fontsize=8)
    return ax, alpha


def stability_map(ds, ax=None, *, judicious_points: int = 7, progress=None):
    """Status over heading step and initial offset, with the judicious-offset curve.

    Parameters
    ----------
    ds : xarray.Dataset
        A sweep over ``control.heading_step`` and ``initial.c`` with ``status`` (other axes: their
        first value).
    ax : matplotlib.axes.Axes, optional
        Drawn into if given, else a new figure.
    judicious_points : int
        Heading steps at which the judicious offset is computed (a cart sweep).
    progress : callable, optional
        Called once per judicious-offset point computed.

    Returns
    -------
    matplotlib.axes.Axes
    """
    import matplotlib.pyplot as plt
    from matplotlib.colors import ListedColormap

    if ax is None:
        _, ax = plt.subplots(figsize=(6.5, 5), constrained_layout=True)
    st = ds["status"]
    other = [d for d in st.dims if d not in ("control.heading_step", "initial.c")]
    if other:
        st = st.isel({d: 0 for d in other})
    st = st.transpose("initial.c", "control.heading_step")
    steps, cs = st["control.heading_step"].values, st["initial.c"].values
    cmap = ListedColormap(["#4c9f70", "#d9534f", "#999999"])
    ax.pcolormesh(steps, cs, st.values, cmap=cmap, vmin=-0.5, vmax=2.5, shading="nearest")
    from matplotlib.patches import Patch

    handles = [Patch(color="#4c9f70", label="bounded (completed)"), Patch(color="#d9534f", label="diverged")]
    curve = _judicious_curve(ds, steps, judicious_points, progress)
    if curve is not None:
        handles += ax.plot(curve[0], curve[1], "k.-", lw=1.2, label="judicious offset c(0)")
    ax.legend(handles=handles, fontsize=8, loc="best")
    pad = 0.5 * (cs[1] - cs[0]) if len(cs) > 1 else 0.5
    ax.set_ylim(cs.min() - pad, cs.max() + pad)
    ax.set_xlabel("heading step θ$_d$ − θ(0) (rad)")
    ax.set_ylabel("initial offset c(0)")
    ax.set_title("where c'' = $k_p$(θ − θ$_d$) keeps the cart bounded", fontsize=10)
    return ax


def _judicious_curve(ds, steps, n, progress=None):
    """The judicious offset at a few heading steps (vehicles whose internal variable is c)."""
    try:
        from ..io.scenario import parse_scenario
        from ..simulation.cart import judicious_offset

        base = json.loads(ds.attrs["base_scenario"])
        vehicle = get_vehicle(base.get("vehicle", {}).get("kind"))
    except (KeyError, ValueError):
        return None
    # the curve is an initial value c(0) of the moving mass, found by judicious_offset
    if vehicle.internal_variable != "c":
        return None
    xs, ys = [], []
    for step in np.linspace(steps.min(), steps.max(), n):
        if progress is not None:
            progress()
        if abs(step) < 1e-12:
            xs.append(0.0)
            ys.append(0.0)
            continue
        raw = json.loads(ds.attrs["base_scenario"])
        theta0 = float(raw.get("initial", {}).get("theta", 0.0))
        raw.setdefault("control", {})["heading"] = [[0.0, theta0 + float(step)]]
        raw.setdefault("initial", {})["c"] = 0.0
        sc = parse_scenario(raw)
        try:
            j = judicious_offset(sc.vehicle, sc.initial, sc.control, sc.simulation)
        except RuntimeError:
            continue
        if j.converged:
            xs.append(float(step))
            ys.append(j.value)
    return (np.array(xs), np.array(ys)) if xs else None


def plot_sweep(ds, path=None, progress=None):
    """Draw the map that fits the sweep's axes: a stability map, a gain-to-speed map, or each metric.

    Parameters
    ----------
    ds : xarray.Dataset
        A sweep's dataset.
    path : str or Path, optional
        Image file to write (atomically, 150 dpi).
    progress : callable, optional
        Called per slow step (the judicious-offset points of a stability map).

    Returns
    -------
    figure : matplotlib.figure.Figure
    summary : str
    """
    import matplotlib.pyplot as plt

    dims = [d for d in ds.dims if d != "t"]
    summary = ""
    if {"control.heading_step", "initial.c"} <= set(dims) and "status" in ds:
        fig, ax = plt.subplots(figsize=(6.5, 5), constrained_layout=True)
        stability_map(ds, ax, progress=progress)
        n = int(ds["status"].size)
        ok = int((ds["status"] == 0).sum())
        summary = f"stability map: {ok} of {n} runs bounded"
    elif dims == ["control.kp"] and "final_speed" in ds:
        fig, ax = plt.subplots(figsize=(5.5, 4.5), constrained_layout=True)
        _, alpha = gain_speed_map(ds, ax)
        summary = f"gain-to-speed map: fitted exponent {alpha:.4f}"
    else:
        metrics = [v for v in ds.data_vars if ds[v].dims == tuple(dims)]
        fig, axes = plt.subplots(len(metrics), 1, figsize=(6, 2.4 * len(metrics)), squeeze=False,
                                 constrained_layout=True)
        for ax, name in zip(axes[:, 0], metrics):
            da = ds[name]
            if da.ndim == 1:
                da.plot(ax=ax, marker="o")
            else:
                da.plot.line(ax=ax, x=dims[0], add_legend=True)
        summary = f"{len(metrics)} metrics over {', '.join(dims)}"
    if path is not None:
        from ..simulation.result import atomic_write

        atomic_write(path, lambda tmp: fig.savefig(tmp, dpi=150))
    return fig, summary

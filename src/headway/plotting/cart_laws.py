"""The figure ``cart-laws``: the paper's law and the steering law side by side, and where each reaches.

Four panels from the maps of :mod:`headway.analysis.cart_laws`: heading step and initial offset
(top), gain and requested speed (bottom), the paper's law ``c'' = kp (theta - theta_d)`` on the
left, the steering law (:mod:`headway.control.steering`) on the right. Each point is coloured by
what the run did: green where it did what was asked (:func:`headway.analysis.cart_laws.covered`),
amber where it stayed bounded without doing it (a heading error left, the mass still drifting, the
speed off), red where it diverged or ran off the rail. The top-left panel also shows the paper's
judicious offset, the one c(0) from which its law ends with the mass at rest.
"""
from __future__ import annotations

from pathlib import Path
from typing import Callable

import numpy as np

from .common import FigureOutput, save_figure

__all__ = ["cart_laws_figure", "cart_laws", "outcome"]

_COLOURS = ("#4c9f70", "#f0ad4e", "#d9534f")
_LABELS = ("did what was asked", "bounded, not there", "diverged or off the rail")


def outcome(ds):
    """0 covered, 1 bounded but not covered, 2 diverged, failed or beyond the rail (an ``xarray.DataArray``).

    Parameters
    ----------
    ds : xarray.Dataset
        A map of :func:`headway.analysis.cart_laws.law_maps`.

    Returns
    -------
    xarray.DataArray of int
        On the map's axes.
    """
    from ..analysis.cart_laws import C_MAX, covered

    bad = (ds["status"] != 0) | ~(ds["max_abs_c"] <= C_MAX + 1e-9)
    return (1 - covered(ds).astype(int)).where(~bad, 2)


def _edges(v, log: bool) -> np.ndarray:
    """Cell edges around the points ``v`` (midpoints, geometric on a log axis; one cell: +-10 %)."""
    v = np.log(np.asarray(v, float)) if log else np.asarray(v, float)
    if v.size == 1:
        half = 0.1 if log else max(0.1 * abs(v[0]), 0.5)
        e = np.array([v[0] - half, v[0] + half])
    else:
        mid = 0.5 * (v[1:] + v[:-1])
        e = np.concatenate([[v[0] - (mid[0] - v[0])], mid, [v[-1] + (v[-1] - mid[-1])]])
    return np.exp(e) if log else e


def _panel(ax, values, x, y, xlabel, ylabel, title, logx=False, logy=False):
    from matplotlib.colors import ListedColormap

    xe, ye = _edges(x, logx), _edges(y, logy)
    ax.pcolormesh(xe, ye, values, cmap=ListedColormap(_COLOURS), vmin=-0.5, vmax=2.5)
    from matplotlib.ticker import FuncFormatter, NullFormatter

    for log, axis, v in ((logx, ax.xaxis, x), (logy, ax.yaxis, y)):
        if log:
            (ax.set_xscale if axis is ax.xaxis else ax.set_yscale)("log")
            axis.set_major_formatter(FuncFormatter(lambda val, _: f"{val:.3g}"))
            axis.set_minor_formatter(NullFormatter())
            (ax.set_xticks if axis is ax.xaxis else ax.set_yticks)(np.asarray(v, float))
    ax.set_xlim(xe[0], xe[-1])
    ax.set_ylim(ye[0], ye[-1])
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=9)


def _judicious_curve(n: int = 5):
    """The paper's judicious offset at a few heading steps within its reach (|step| <= 0.4 rad)."""
    from dataclasses import replace

    from ..control.laws import Proportional
    from ..control.schedules import Schedule, as_schedule
    from ..io.scenario import load_scenario
    from ..simulation.cart import judicious_offset

    sc = load_scenario("headway:cart-fig4")
    xs, ys = [], []
    for step in np.linspace(-0.4, 0.4, n):
        law = Proportional(Schedule.constant(1.0), as_schedule(sc.initial.theta + float(step), "heading"))
        try:
            j = judicious_offset(sc.vehicle, replace(sc.initial, c=0.0), law)
        except RuntimeError:
            continue
        if j.converged:
            xs.append(float(step))
            ys.append(j.value)
    return np.array(xs), np.array(ys)


def cart_laws_figure(maps: dict, *, judicious: tuple | None = None):
    """The 2 x 2 figure from the datasets of :func:`headway.analysis.cart_laws.law_maps`.

    Parameters
    ----------
    maps : dict of str -> xarray.Dataset
        The four maps by name.
    judicious : (array_like, array_like), optional
        Heading steps (rad) and the judicious offsets c(0) (L) drawn on the top-left panel.

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt
    from matplotlib.patches import Patch

    fig, axes = plt.subplots(2, 2, figsize=(11, 8.5), constrained_layout=True)
    for ax, name, title in ((axes[0, 0], "p_step", "paper's law c'' = $k_p$(θ − θ$_d$), $k_p$ = 1, from rest"),
                            (axes[0, 1], "steering_step", "steering law, from rest, speed 0.05")):
        o = outcome(maps[name]).transpose("initial.c", "control.heading_step")
        _panel(ax, o.values, o["control.heading_step"].values, o["initial.c"].values,
               "heading step θ$_d$ − θ(0) (rad)", "initial offset c(0)", title)
    if judicious is not None and len(judicious[0]):
        lim = axes[0, 0].get_ylim()
        axes[0, 0].plot(judicious[0], judicious[1], "k.-", lw=1.2, label="judicious c(0)")
        axes[0, 0].set_ylim(*lim)
        axes[0, 0].legend(fontsize=8, loc="lower left")
    ps = maps["p_speed"]
    o = outcome(ps).transpose("requested_speed", "control.kp")
    _panel(axes[1, 0], o.values, ps["control.kp"].values, ps["requested_speed"].values, "gain $k_p$",
           "requested speed", "paper's law: its speed is set by the gain, from rest (Fig. 4 step)",
           logx=True, logy=True)
    axes[1, 0].plot(ps["control.kp"].values, ps["final_speed"].values, "k.--", lw=0.8, label="final speed")
    axes[1, 0].legend(fontsize=8, loc="upper left")
    ss = maps["steering_speed"]
    o = outcome(ss).transpose("control.speed", "control.frequency")
    _panel(axes[1, 1], o.values, ss["control.frequency"].values, ss["control.speed"].values,
           "gait frequency Ω (rad/T)", "requested speed",
           "steering law: the request comes while cruising at 0.05", logx=True, logy=True)
    axes[1, 1].axhline(0.05, color="k", lw=0.6, ls=":")
    handles = [Patch(color=c, label=lab) for c, lab in zip(_COLOURS, _LABELS)]
    fig.legend(handles=handles, loc="outside lower center", ncol=3, fontsize=9)
    fig.suptitle("The cart of Fig. 4 (a=3, b=2, M=1, J=4, m=1/2, |c| ≤ 4): where each law does what is asked",
                 fontsize=10)
    return fig


def cart_laws(out_dir, progress: Callable | None = None, *, resolution: str = "ci") -> FigureOutput:
    """Compute the four maps (:func:`headway.analysis.cart_laws.law_maps`) and draw ``cart-laws``.

    Parameters
    ----------
    out_dir : str or Path
        Folder of the files (``cart-laws.png``, ``.pdf``).
    progress : callable, optional
        ``progress(i, n)``, called after each run (as the other figures call it with model time).
    resolution : {"ci", "full"}
        Points per axis of the maps.

    Returns
    -------
    FigureOutput
        The files; the summary gives, per map, the share of its points where the law did what
        was asked.
    """
    import matplotlib.pyplot as plt

    from ..analysis.cart_laws import RESOLUTIONS, covered, law_maps

    if resolution not in RESOLUTIONS:
        raise ValueError(f"resolution must be one of {', '.join(RESOLUTIONS)}, not {resolution!r}")
    n = RESOLUTIONS[resolution]
    total = (n["p_steps"] * n["p_offsets"] + n["steps"] * n["offsets"] + n["gains"]
             + n["frequencies"] * n["speeds"])
    done = [0]

    def tick():
        done[0] += 1
        if progress is not None:
            progress(float(done[0]), float(total))

    maps = law_maps(resolution, tick)
    fig = cart_laws_figure(maps, judicious=_judicious_curve())
    files = save_figure(fig, Path(out_dir), "cart-laws")
    plt.close(fig)
    lines = []
    for name in ("p_step", "steering_step", "p_speed", "steering_speed"):
        ok = covered(maps[name])
        lines.append(f"cart-laws: {name}: the law did what was asked at {int(ok.sum())} of {int(ok.size)} points")
    return FigureOutput("cart-laws", files, "\n".join(lines))

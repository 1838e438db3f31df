"""The paper's figures, each from one function that runs its scenario and draws it.

Each ``figN(out_dir, progress=...)`` returns a :class:`FigureOutput` with the files written and a
short text summary (final speeds and their ratio, for instance) for the command line to print.
"""
from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from typing import Callable

import numpy as np

from ..control.laws import Proportional
from ..control.schedules import Schedule
from ..io.scenario import load_scenario, simulate
from ..scenarios import path as scenario_path
from .cart_laws import cart_laws
from .common import FigureOutput, save_figure
from .foil import fig2, fig5
from .navigation import mission_summary, navigation_figure

__all__ = ["FigureOutput", "FIGURES", "MISSIONS", "fig1", "fig4", "navigation", "draw_cart"]


def draw_cart(ax, params, x, y, theta, c, *, color="C0", alpha=1.0, width=None):
    """Draw the cart seen from above at lab position (x, y) of its centre of mass.

    The body is drawn from the wheel contact (a behind the centre of mass) to a little past the
    mass track; the wheel is a thick stroke along the body axis at the contact, the mass a dot at
    body coordinates (b, c).

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    params : CartParameters
        Its ``a`` and ``b`` (L).
    x, y : float
        Lab position of the cart's centre of mass (L).
    theta : float
        Heading (rad, counter-clockwise from the lab x axis).
    c : float
        The mass's offset (L, to the left).
    color : str
        Colour of the body.
    alpha : float
        Opacity.
    width : float, optional
        Half-width of the body (L; default ``0.35 (|a| + |b| + 1)``).
    """
    from matplotlib.patches import Polygon

    a, b = params.a, params.b
    w = width if width is not None else 0.35 * (abs(a) + abs(b) + 1.0)
    rear, front = -a, max(b, 0.0) + 0.25 * (abs(a) + abs(b))
    corners = np.array([[rear, -w], [front, -w], [front, w], [rear, w]])
    rot = np.array([[np.cos(theta), -np.sin(theta)], [np.sin(theta), np.cos(theta)]])
    lab = corners @ rot.T + [x, y]
    ax.add_patch(Polygon(lab, closed=True, fill=False, ec=color, lw=1.2, alpha=alpha))
    wheel = np.array([[rear - 0.3 * w, 0.0], [rear + 0.3 * w, 0.0]]) @ rot.T + [x, y]
    ax.plot(wheel[:, 0], wheel[:, 1], color="k", lw=3, alpha=alpha, solid_capstyle="butt")
    mass = np.array([b, c]) @ rot.T + [x, y]
    ax.plot(*mass, "o", color="C3", ms=5, alpha=alpha)
    ax.plot(x, y, "+", color=color, ms=6, alpha=alpha)


def _cart_fig4_scenario(kp: float, t_final: float):
    sc = load_scenario(scenario_path("cart-fig4"))
    control = Proportional(Schedule.constant(kp), sc.control.heading, sc.control.sign)
    return replace(sc, control=control, simulation=replace(sc.simulation, t_final=t_final))


def fig1(out_dir, progress: Callable | None = None, *, t_final: float = 3000.0) -> FigureOutput:
    """Fig. 1: the path of the cart's centre of mass with the cart drawn at a few instants.

    Parameters
    ----------
    out_dir : str or Path
        Folder of the files (``fig1.png``, ``.pdf``).
    progress : callable, optional
        ``progress(t, t_final)`` of the run.
    t_final : float
        End of the run (T).

    Returns
    -------
    FigureOutput
    """
    import matplotlib.pyplot as plt

    out_dir = Path(out_dir)
    sc = _cart_fig4_scenario(0.25, t_final)
    res = simulate(sc, progress=progress)
    s = res.series
    fig, (ax, zoom) = plt.subplots(1, 2, figsize=(10, 7), constrained_layout=True,
                                   gridspec_kw={"width_ratios": [1, 1.3]})
    ax.plot(s["x"], s["y"], "C0", lw=1, label="path of the centre of mass")
    early = res.t <= 400.0
    zoom.plot(s["x"][early], s["y"][early], "C0", lw=1)
    for i in np.flatnonzero(early)[::40]:
        draw_cart(zoom, sc.vehicle, s["x"][i], s["y"][i], s["theta"][i], s["c"][i], alpha=0.5)
    zoom.set_aspect("equal")
    zoom.set_title("the start, t ≤ 400 (cart every 40 time units)", fontsize=9)
    zoom.set_xlabel("x")
    n = len(res.t)
    for k, i in enumerate(np.unique(np.linspace(0, n - 1, 6).astype(int))):
        draw_cart(ax, sc.vehicle, s["x"][i], s["y"][i], s["theta"][i], s["c"][i], alpha=0.35 + 0.13 * k)
        ax.annotate(f"t = {res.t[i]:g}", (s["x"][i], s["y"][i]), textcoords="offset points", xytext=(12, -4), fontsize=8)
    ax.set_aspect("equal")
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.set_title(f"Cart accelerating from rest, θ: π/2 → {sc.control.heading(0):g}, $k_p$ = 0.25", fontsize=10)
    ax.legend(loc="lower right", fontsize=8)
    files = save_figure(fig, out_dir, "fig1")
    plt.close(fig)
    summary = f"fig1: status {res.status}, c0 = {res.attrs['c0']:.6f}, final speed {res.final('speed'):.6f}"
    return FigureOutput("fig1", files, summary)


def fig4(out_dir, progress: Callable | None = None, *, t_final: float = 4000.0,
         gains: tuple[float, float] = (0.25, 1.0)) -> FigureOutput:
    """Fig. 4: heading, speed and mass offset against time for two gains (rows).

    Parameters
    ----------
    out_dir : str or Path
        Folder of the files (``fig4.png``, ``.pdf``).
    progress : callable, optional
        ``progress(t, t_final)`` of each run.
    t_final : float
        End of the runs (T).
    gains : tuple of float
        The gains ``kp``, one row each (L/(T^2 rad)).

    Returns
    -------
    FigureOutput
        The summary gives the final speeds and their ratio against ``sqrt`` of the gain ratio.
    """
    import matplotlib.pyplot as plt

    out_dir = Path(out_dir)
    fig, axes = plt.subplots(len(gains), 3, figsize=(12, 3.2 * len(gains)), sharex=True, constrained_layout=True)
    finals = []
    for row, kp in zip(np.atleast_2d(axes), gains):
        res = simulate(_cart_fig4_scenario(kp, t_final), progress=progress)
        s = res.series
        row[0].plot(res.t, s["theta"], lw=0.8)
        row[0].plot(res.t, s["theta_desired"], "k--", lw=0.8)
        row[0].set_ylabel(f"$k_p$ = {kp:g}\nheading θ (rad)")
        row[1].plot(res.t, s["speed"], lw=0.8)
        row[1].set_ylabel("speed of centre of mass")
        row[2].plot(res.t, s["c"], lw=0.8)
        row[2].set_ylabel("mass offset c")
        finals.append((kp, res.final("speed"), res.status))
    for a in np.atleast_2d(axes)[-1]:
        a.set_xlabel("time")
    fig.suptitle("Cart with a moving mass under c'' = $k_p$(θ − θ$_d$): a=3, b=2, M=1, J=4, m=1/2", fontsize=10)
    files = save_figure(fig, out_dir, "fig4")
    plt.close(fig)
    lines = [f"fig4: kp = {kp:g}: final speed {v:.6f} ({st})" for kp, v, st in finals]
    if len(finals) == 2 and finals[0][1] > 0:
        lines.append(f"fig4: speed ratio {finals[1][1] / finals[0][1]:.6f} "
                     f"(sqrt of the gain ratio: {np.sqrt(finals[1][0] / finals[0][0]):.6f})")
    return FigureOutput("fig4", files, "\n".join(lines))


#: The bundled waypoint missions drawn by :func:`navigation`, by figure file.
MISSIONS = {"navigation-cart": ("mission-cart-s",),
            "navigation-foil": ("mission-foil-square", "mission-foil-turn-back")}


def navigation(out_dir, progress: Callable | None = None, *, missions: dict | None = None) -> FigureOutput:
    """The navigation figures: the bundled waypoint missions (paths, speed, heading, cross-track).

    ``navigation-cart``: the cart's gentle S at a requested speed (its lateral axis stretched: the
    S is 1.5 wide and 160 long); ``navigation-foil``: the foil's square and its 180-degree turn and
    back at a requested speed.

    Parameters
    ----------
    out_dir : str or Path
        Folder of the files.
    progress : callable, optional
        ``progress(t, t_final)`` of each run.
    missions : dict of str -> tuple of str, optional
        Figure file -> the bundled missions it draws (default :data:`MISSIONS`).

    Returns
    -------
    FigureOutput
        The summary lists, per mission, the waypoints reached, the settled mean speed against the
        request and the RMS cross-track error.
    """
    import matplotlib.pyplot as plt

    out_dir = Path(out_dir)
    files, lines = [], []
    for fig_name, names in (missions or MISSIONS).items():
        results = [simulate(load_scenario(scenario_path(n)), progress=progress) for n in names]
        fig = navigation_figure(results, labels=list(names), equal_aspect=not fig_name.endswith("cart"))
        files += save_figure(fig, out_dir, fig_name)
        plt.close(fig)
        for n, r in zip(names, results):
            sm = mission_summary(r)
            req = sm["requested_speed"]
            speed = f"mean speed {sm['mean_speed']:.4g}" + (f" (requested {req:g}, {sm['speed_relative_error']:+.2%})"
                                                            if np.isfinite(req) else "")
            lines.append(f"navigation: {n}: {sm['n_reached']}/{sm['n_waypoints']} waypoints in order "
                         f"{'yes' if sm['all_reached_in_order'] else 'no'}, {speed}, "
                         f"RMS cross-track {sm['rms_cross_track_error']:.3g} ({r.status})")
    return FigureOutput("navigation", files, "\n".join(lines))


FIGURES: dict[str, Callable[..., FigureOutput]] = {"fig1": fig1, "fig2": fig2, "fig4": fig4, "fig5": fig5,
                                                   "navigation": navigation, "cart-laws": cart_laws}

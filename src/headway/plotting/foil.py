"""Drawing the hydrofoil and its wake: snapshots, the paper's Figs. 2 and 5 (the latter also with
body drag beside the ideal model), and animations.

Vortices are drawn as dots coloured by sign (red: counter-clockwise, Gamma > 0; blue: clockwise)
with area proportional to |Gamma|.
"""
from __future__ import annotations

from collections import OrderedDict
from dataclasses import fields, is_dataclass, replace
from pathlib import Path
from typing import Callable

import numpy as np

from ..io.scenario import load_scenario
from ..registry import get as get_vehicle
from ..scenarios import path as scenario_path
from ..simulation.foil import simulate_foil
from ..simulation.result import Result, atomic_write
from .common import FigureOutput, save_figure

__all__ = ["foil_outline", "draw_foil", "draw_wake", "plot_snapshot", "fig2", "fig5", "fig5_runs", "draw_fig5",
           "FIG5_DRAG_COEFFICIENT", "animate"]


def _shape(attrs: dict, camber: float):
    from ..models.foil.geometry import fixed_a_family, kelly_family

    if attrs.get("family", "kelly") == "fixed-a":
        return fixed_a_family(camber, a=float(attrs.get("a", 1.0)), eps0=float(attrs.get("eps0", 0.1)))
    return kelly_family(camber, r_c=float(attrs.get("r_c", 1.0)), k=float(attrs["k"]))


def foil_outline(attrs: dict, camber: float, origin: complex, theta: float, n: int = 200) -> np.ndarray:
    """Lab-frame outline ``z = origin + exp(i theta) Z`` of the foil for a camber value.

    Parameters
    ----------
    attrs : dict
        A foil run's attributes (its ``family``, ``r_c``, ``k`` or ``a``, ``eps0``).
    camber : float
        ``s`` (L).
    origin : complex
        Lab position of the body origin ``Z = 0`` (L).
    theta : float
        Heading (rad, counter-clockwise).
    n : int
        Points of the outline.

    Returns
    -------
    numpy.ndarray of complex, shape (n + 1,)
        The closed outline, lab frame (L).
    """
    Z = _shape(attrs, camber).boundary(n, closed=True)
    return origin + np.exp(1j * theta) * Z


def draw_foil(ax, attrs: dict, camber: float, origin: complex, theta: float, *, color="k", alpha=1.0):
    """Fill the foil outline into ``ax``.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    attrs, camber, origin, theta
        As for :func:`foil_outline`.
    color : str
        Fill colour.
    alpha : float
        Opacity.

    Returns
    -------
    matplotlib.patches.Polygon
    """
    z = foil_outline(attrs, camber, origin, theta)
    return ax.fill(z.real, z.imag, color=color, alpha=alpha, lw=0.5, zorder=3)[0]


def draw_wake(ax, x, y, gamma, *, scale: float | None = None):
    """Scatter the point vortices: colour by sign, area by strength.

    Red counter-clockwise (``gamma > 0``), blue clockwise; NaN entries are skipped.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    x, y : array_like
        Lab positions (L).
    gamma : array_like
        Circulations (L^2/T).
    scale : float, optional
        The ``|gamma|`` of the largest marker (default: the largest given).

    Returns
    -------
    matplotlib.collections.PathCollection
    """
    ok = np.isfinite(x) & np.isfinite(gamma)
    x, y, g = np.asarray(x)[ok], np.asarray(y)[ok], np.asarray(gamma)[ok]
    if scale is None:
        scale = np.max(np.abs(g)) if g.size else 1.0
    sizes = 2.0 + 40.0 * np.abs(g) / (scale or 1.0)
    colors = np.where(g > 0, "tab:red", "tab:blue")
    return ax.scatter(x, y, s=sizes, c=colors, lw=0, alpha=0.8, zorder=2)


def _series_at(ds, name, t):
    return float(ds[name].sel(t=t, method="nearest"))


def plot_snapshot(ds, ax=None, *, time: float | None = None, window: float | None = None):
    """The foil and its wake at one time of a run (an xarray dataset of a foil result).

    Parameters
    ----------
    ds : xarray.Dataset
        A foil run's dataset.
    ax : matplotlib.axes.Axes, optional
        Drawn into if given, else a new figure.
    time : float, optional
        The time (T); default the final time, where the exact final wake (``vortex_*``) is used;
        other times use the nearest sample of the stored wake history (``wake_*`` on ``t_wake``).
    window : float, optional
        Width of the frame around the foil (L); default: the path swum so far and the near wake.

    Returns
    -------
    matplotlib.axes.Axes
    """
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(7, 4), constrained_layout=True)
    attrs = dict(ds.attrs)
    if time is None:
        t = float(ds["t"][-1])
        wx, wy, wg = ds["vortex_x"].values, ds["vortex_y"].values, ds["vortex_gamma"].values
    else:
        i = int(np.argmin(np.abs(ds["t_wake"].values - time)))
        t = float(ds["t_wake"][i])
        wx, wy, wg = (ds[n].values[i] for n in ("wake_x", "wake_y", "wake_gamma"))
    origin = _series_at(ds, "origin_x", t) + 1j * _series_at(ds, "origin_y", t)
    draw_wake(ax, wx, wy, wg)
    draw_foil(ax, attrs, _series_at(ds, "camber", t), origin, _series_at(ds, "theta", t))
    ax.set_aspect("equal")
    if window:
        x0, x1 = origin.real - window, origin.real + 0.4 * window
        y0, y1 = origin.imag - 0.35 * window, origin.imag + 0.35 * window
    else:
        # frame the path swum so far and the near wake; far vortices (the starting pair) are counted
        upto = ds["t"].values <= t + 1e-9
        px, py = ds["x"].values[upto], ds["y"].values[upto]
        x0, x1 = px.min() - 4.0, px.max() + 3.0
        y0, y1 = py.min() - 3.0, py.max() + 3.0
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ok = np.isfinite(wx)
    outside = int(np.sum(ok & ((wx < x0) | (wx > x1) | (wy < y0) | (wy > y1))))
    if outside:
        ax.text(0.01, 0.01, f"{outside} vortices outside the frame", transform=ax.transAxes, fontsize=7)
    ax.set_title(f"t = {t:g}", fontsize=9)
    return ax


# simulate_foil's keywords that are not a field name of its parameter objects (foil_setup)
_KEYWORD_FIELDS = {"shedding": ("shedding", "enabled"), "shedding_interval": ("shedding", "interval")}


def _fig2_setup(over: dict) -> tuple:
    """The objects ``(foil, initial, control, shedding, numerics)`` of ``simulate_foil`` for the
    bundled Fig. 2 scenario, with ``over`` (keywords of ``simulate_foil``) replacing its values."""
    sc = load_scenario(scenario_path("foil-fig2"))
    over = dict(over)
    if "kp" in over:
        with_gain = get_vehicle(sc.kind).with_gain
        assert with_gain is not None  # the foil registers one
        sc = with_gain(sc, over.pop("kp"))
    parts = {"foil": sc.vehicle, "initial": sc.initial, "control": sc.control, "shedding": sc.shedding,
             "numerics": sc.simulation}
    changes: dict[str, dict] = {name: {} for name in parts}
    for key, value in over.items():
        part, name = _KEYWORD_FIELDS.get(key, (None, key))
        if part is None:
            part = next((p for p, obj in parts.items() if name in {f.name for f in fields(obj)}), None)
        if part is None:
            raise TypeError(f"unknown simulate_foil keyword {key!r} in overrides")
        changes[part][name] = value
    # one replace per object: its fields are checked together (t_final a multiple of dt, ...)
    return tuple(replace(obj, **changes[p]) if changes[p] else obj for p, obj in parts.items())


def _value_key(obj):
    """A hashable key equal for equal values (dataclasses, containers, arrays, numbers)."""
    if is_dataclass(obj) and not isinstance(obj, type):
        return (type(obj).__qualname__,) + tuple((f.name, _value_key(getattr(obj, f.name))) for f in fields(obj))
    if isinstance(obj, dict):
        return ("dict",) + tuple(sorted((repr(k), _value_key(v)) for k, v in obj.items()))
    if isinstance(obj, (list, tuple)):
        return (type(obj).__name__,) + tuple(_value_key(v) for v in obj)
    if isinstance(obj, np.ndarray):
        return ("ndarray", obj.dtype.str, obj.shape, obj.tobytes())
    try:
        hash(obj)
    except TypeError:
        return ("repr", type(obj).__qualname__, repr(obj))
    return obj


#: Most runs kept for figures that share them (Figs. 2 and 5 need nine runs, two of them shared:
#: Fig. 5 computes a start and three continuations for each of its two models).
RUNS_KEPT = 10
_RUNS: OrderedDict = OrderedDict()  # value key of the legs -> Result, least recently used first


def _simulate(progress, *legs):
    """``simulate_foil`` of the last leg, continued from the final state of the legs before it.

    Each leg is a tuple ``(foil, initial, control, shedding, numerics)``; a later leg's
    ``initial`` is ignored (the previous leg's final state is its start). Runs are memoised
    by the value of their legs, at most :data:`RUNS_KEPT` of them, so that figures sharing a
    run (or its start) compute it once.
    """
    key = _value_key(legs)
    if key in _RUNS:
        _RUNS.move_to_end(key)
        return _RUNS[key]
    foil, initial, control, shedding, numerics = legs[-1]
    if len(legs) > 1:
        initial = _simulate(progress, *legs[:-1]).final_state
    cb = (lambda t, T: progress(t)) if progress else None
    result = simulate_foil(foil, initial, control, shedding, numerics, progress=cb)
    _RUNS[key] = result
    while len(_RUNS) > RUNS_KEPT:
        _RUNS.popitem(last=False)
    return result


def _join(head, tail):
    """One result from a run and its continuation (whose first sample repeats the head's last one
    when the step time is on the output grid; the repeat is dropped)."""
    skip = 1 if tail.t.size and head.t.size and tail.t[0] == head.t[-1] else 0
    series = {k: np.concatenate([head.series[k], tail.series[k][skip:]]) for k in tail.series}
    return Result(tail.kind, np.concatenate([head.t, tail.t[skip:]]), series, dict(tail.attrs),
                  tail.status if head.completed else head.status, tail.reason or head.reason, tail.extra,
                  tail.final_state)


def _gain_step_runs(progress, overrides, kp0, t_step, t_final, gains_after):
    """The common start at kp0 up to t_step, and its continuations at each gain (kp0 included)."""
    over = {"kp": kp0, "t_final": t_step, "wake_output_dt": 0.2, **(overrides or {})}
    start = _fig2_setup(over)
    head = _simulate(progress, start)
    out = {}
    for kp1 in dict.fromkeys((kp0, *gains_after)):
        if not head.completed:
            out[kp1] = head
            continue
        tail = _simulate(progress, start, _fig2_setup({**over, "kp": kp1, "t_final": t_final}))
        out[kp1] = _join(head, tail)
    return head, out


def fig2(out_dir, progress: Callable | None = None, *, t_final: float = 20.0,
         gains: tuple[float, float] = (12.0, 4.0), overrides: dict | None = None, t_split: float = 8.0):
    """Fig. 2: the foil with its wake, heading against time, speed against time for two gains.

    The first gain's run is computed as a start up to ``t_split`` and its continuation, which
    Fig. 5 shares (a split run equals the unsplit one to round-off).

    Parameters
    ----------
    out_dir : str or Path
        Folder of the files (``fig2.png``, ``.pdf``).
    progress : callable, optional
        ``progress(t, t_final)`` of each run.
    t_final : float
        End of the runs (T).
    gains : tuple of float
        The gains ``kp`` (L/(T rad)); the wake is drawn for the first.
    overrides : dict, optional
        Keyword arguments of ``simulate_foil`` replacing the bundled scenario's (e.g. a coarser
        ``dt`` and ``shedding_interval`` for a quick look).
    t_split : float
        Where the first gain's run is split (T; not below ``t_final``: unsplit).

    Returns
    -------
    FigureOutput
    """
    import matplotlib.pyplot as plt

    if t_split < t_final:
        first = _gain_step_runs(progress, overrides, gains[0], t_split, t_final, ())[1][gains[0]]
    else:
        first = _simulate(progress, _fig2_setup({"kp": gains[0], "t_final": t_final, **(overrides or {})}))
    runs = [first] + [_simulate(progress, _fig2_setup({"kp": kp, "t_final": t_final, **(overrides or {})}))
                      for kp in gains[1:]]
    fig = plt.figure(figsize=(12, 6.5), constrained_layout=True)
    gs = fig.add_gridspec(2, 2, width_ratios=[1.4, 1])
    ax_w = fig.add_subplot(gs[:, 0])
    plot_snapshot(runs[0].to_xarray(), ax_w)
    ax_w.set_title(f"$k_p$ = {gains[0]:g}, t = {runs[0].t[-1]:g}: foil and wake "
                   "(red counter-clockwise, blue clockwise)", fontsize=9)
    ax_h = fig.add_subplot(gs[0, 1])
    ax_s = fig.add_subplot(gs[1, 1], sharex=ax_h)
    lines = []
    for kp, r in zip(gains, runs):
        ax_h.plot(r.t, r["theta"], lw=1, label=f"$k_p$ = {kp:g}")
        ax_s.plot(r.t, r["speed"], lw=1, label=f"$k_p$ = {kp:g}")
        tail = r.t >= 0.75 * r.t[-1]
        lines.append(f"fig2: kp = {kp:g}: {r.status}, mean speed over the last quarter "
                     f"{np.mean(r['speed'][tail]):.4f}, mean heading {np.mean(r['theta'][tail]):.4f} "
                     f"(desired {r['theta_desired'][-1]:g}), vortices {int(r['n_vortices'][-1])}, "
                     f"removed {int(r['n_removed'][-1])}")
    ax_h.axhline(runs[0]["theta_desired"][-1], color="k", ls="--", lw=0.8)
    ax_h.set_ylabel("heading θ (rad)")
    ax_h.legend(fontsize=8)
    ax_s.set_ylabel("centroid speed")
    ax_s.set_xlabel("time")
    ax_s.legend(fontsize=8)
    files = save_figure(fig, out_dir, "fig2")
    plt.close(fig)
    return FigureOutput("fig2", files, "\n".join(lines))


#: Body drag ``C_D`` of Fig. 5's dissipative column; docs/foil-dissipation.md measures the
#: protocol at this value.
FIG5_DRAG_COEFFICIENT = 0.2

#: Column titles of Fig. 5 by model.
FIG5_IDEAL_TITLE = "ideal fluid (paper's model)"


def _fig5_drag_title(drag_coefficient: float) -> str:
    return f"with body drag $C_D$ = {drag_coefficient:g}"


def fig5_runs(progress: Callable | None = None, *, t_step: float = 8.0, t_final: float = 20.0,
              gains_after: tuple[float, float] = (1.0, 4.0), kp0: float = 12.0, overrides: dict | None = None,
              drag_coefficient: float = FIG5_DRAG_COEFFICIENT) -> dict:
    """The runs of Fig. 5 for both models: the ideal one (the paper's) and one with body drag.

    Each model is run once at ``kp0`` up to ``t_step`` (T) and continued from that run's final
    state with each gain of ``gains_after`` and with ``kp0`` kept, to ``t_final`` (T); both use
    the same gains, step time and numerics (the bundled Fig. 2 scenario with ``overrides``) and
    differ only in the foil's ``drag_coefficient`` (0, and ``drag_coefficient``, dimensionless).
    Runs are shared through the figure module's run cache (the ideal start and its ``kp0``
    continuation are Fig. 2's).

    Parameters
    ----------
    progress : callable, optional
        ``progress(t, t_final)`` of each run.
    t_step, t_final : float
        The gain step and the end (T).
    gains_after : tuple of float
        The gains after the step.
    kp0 : float
        The gain before it.
    overrides : dict, optional
        Keyword arguments of ``simulate_foil`` replacing the bundled scenario's numerics (not the
        drag: ``ValueError``).
    drag_coefficient : float
        ``C_D`` of the dissipative model, > 0.

    Returns
    -------
    dict
        ``{"ideal": (head, runs), "drag": (head, runs)}``: ``head`` the run to ``t_step``,
        ``runs`` a dict from each gain (``kp0`` included) to the joined run from 0 to ``t_final``.
    """
    over = dict(overrides or {})
    given = sorted(k for k in ("drag_coefficient", "drag_moment_coefficient") if k in over)
    if given:
        raise ValueError(f"fig5 sets the body drag of each column itself: {', '.join(given)} not allowed in "
                         "overrides (pass drag_coefficient=)")
    if not drag_coefficient > 0:
        raise ValueError(f"drag_coefficient must be > 0 for the dissipative column, got {drag_coefficient!r}")
    return {"ideal": _gain_step_runs(progress, over, kp0, t_step, t_final, gains_after),
            "drag": _gain_step_runs(progress, {**over, "drag_coefficient": drag_coefficient}, kp0, t_step,
                                    t_final, gains_after)}


def draw_fig5(runs: dict, *, t_step: float, kp0: float, gains_after: tuple[float, float],
              drag_coefficient: float):
    """The Fig. 5 figure from :func:`fig5_runs`: two columns, the ideal model (left) and the one
    with body drag (right), each with the foil and wake just before the gain step and at the end
    after the step to ``gains_after[0]``, and for each gain step the longitudinal velocity ``u``
    and the centroid speed against time, with the centroid speed of the run that keeps ``kp0``.
    Speed panels share their axes across both columns.

    Parameters
    ----------
    runs : dict
        Of :func:`fig5_runs`.
    t_step, kp0, gains_after, drag_coefficient
        As given to :func:`fig5_runs` (for the titles and the step's marker).

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(13, 13), constrained_layout=True)
    speed_axes = []
    columns = (("ideal", FIG5_IDEAL_TITLE, True), ("drag", _fig5_drag_title(drag_coefficient), False))
    for sub, (model, title, ideal) in zip(fig.subfigures(1, 2, squeeze=False)[0], columns):
        sub.suptitle(title, fontsize=11)
        head, split = runs[model]
        gs = sub.add_gridspec(4, 1, height_ratios=[1.25, 1.25, 1, 1])
        ax_b = sub.add_subplot(gs[0])
        plot_snapshot(head.to_xarray(), ax_b, window=10.0)
        gait = ": pumping gait" if ideal else ""
        ax_b.set_title(f"$k_p$ = {kp0:g}, just before the step (t = {t_step:g}){gait}", fontsize=9)
        after = split[gains_after[0]]
        ax_a = sub.add_subplot(gs[1])
        plot_snapshot(after.to_xarray(), ax_a, window=10.0)
        gait = ": cruising gait" if ideal else ""
        ax_a.set_title(f"after the step to $k_p$ = {gains_after[0]:g} (t = {after.t[-1]:g}){gait}", fontsize=9)
        for ax in (ax_b, ax_a):
            ax.set_xlabel("x (L)")
            ax.set_ylabel("y (L)")
        kept = split[kp0]
        after_step = kept.t >= t_step
        for row, kp1 in enumerate(gains_after):
            r = split[kp1]
            ax = sub.add_subplot(gs[2 + row])
            ax.plot(r.t, r["u"], lw=1, label="longitudinal velocity u (body origin)")
            ax.plot(r.t, r["speed"], lw=1, alpha=0.7, label="centroid speed")
            ax.plot(kept.t[after_step], kept["speed"][after_step], color="0.4", ls="--", lw=0.9,
                    label=f"centroid speed with $k_p$ kept at {kp0:g}")
            ax.axvline(t_step, color="k", ls=":", lw=0.8)
            ax.set_title(f"$k_p$: {kp0:g} → {kp1:g} at t = {t_step:g}", fontsize=9)
            ax.set_xlabel("time t (T)")
            ax.set_ylabel("velocity (L/T)")
            ax.legend(fontsize=7, loc="best")
            speed_axes.append(ax)
    # one scale for every speed panel: the columns compare directly
    lo = min(min(ax.get_ylim()[0] for ax in speed_axes), 0.0)
    hi = max(ax.get_ylim()[1] for ax in speed_axes)
    x0 = min(ax.get_xlim()[0] for ax in speed_axes)
    x1 = max(ax.get_xlim()[1] for ax in speed_axes)
    for ax in speed_axes:
        ax.set_ylim(lo, hi)
        ax.set_xlim(x0, x1)
    return fig


def _fig5_line(model_tag: str, kp0: float, kp1: float, r, t_step: float) -> str:
    before = (r.t > t_step - 2) & (r.t <= t_step)
    tail = r.t >= r.t[-1] - 2
    text = f"kept at {kp0:g}" if kp1 == kp0 else f"{kp0:g} -> {kp1:g}"
    return (f"fig5{model_tag}: kp {text}: {r.status}, mean speed before the step "
            f"{np.mean(r['speed'][before]):.4f}, over the last 2 time units {np.mean(r['speed'][tail]):.4f}")


def fig5(out_dir, progress: Callable | None = None, *, t_step: float = 8.0, t_final: float = 20.0,
         gains_after: tuple[float, float] = (1.0, 4.0), kp0: float = 12.0, overrides: dict | None = None,
         drag_coefficient: float = FIG5_DRAG_COEFFICIENT):
    """Fig. 5: deceleration without turning after the gain steps from 12 to 1 and from 12 to 4,
    in the paper's ideal model (left column) and, beside it, with body drag (right column).

    Both columns run the same protocol (:func:`fig5_runs`): the Fig. 2 start at ``kp0`` up to
    ``t_step`` (T), computed once per model and continued with each gain of ``gains_after`` and
    with ``kp0`` kept, to ``t_final`` (T). ``overrides`` are keyword arguments of
    ``simulate_foil`` replacing the bundled scenario's numerics (e.g. a coarser ``dt`` for a quick
    look), for both columns; ``drag_coefficient`` is the right column's ``C_D`` (dimensionless,
    > 0). The ideal column is the paper's model (no drag), drawn as before with the kp0 run added.

    Parameters
    ----------
    out_dir : str or Path
        Folder of the files (``fig5.png``, ``.pdf``).
    progress, t_step, t_final, gains_after, kp0, overrides, drag_coefficient
        As for :func:`fig5_runs`.

    Returns
    -------
    FigureOutput
        The summary gives the mean speeds before the step and at the end, per run.
    """
    import matplotlib.pyplot as plt

    runs = fig5_runs(progress, t_step=t_step, t_final=t_final, gains_after=gains_after, kp0=kp0,
                     overrides=overrides, drag_coefficient=drag_coefficient)
    fig = draw_fig5(runs, t_step=t_step, kp0=kp0, gains_after=gains_after, drag_coefficient=drag_coefficient)
    lines = []
    for model, tag in (("ideal", ""), ("drag", f" (body drag C_D = {drag_coefficient:g})")):
        split = runs[model][1]
        lines += [_fig5_line(tag, kp0, kp1, split[kp1], t_step) for kp1 in dict.fromkeys((*gains_after, kp0))]
    files = save_figure(fig, out_dir, "fig5")
    plt.close(fig)
    return FigureOutput("fig5", files, "\n".join(lines))


def animate(ds, path, *, fps: int = 20, window: float | None = None, progress: Callable | None = None):
    """Render the foil and wake over time from the stored wake history to ``.gif`` or ``.mp4``.

    GIF uses Pillow (always available with matplotlib); MP4 needs an ``ffmpeg`` executable.
    The file is written atomically.

    Parameters
    ----------
    ds : xarray.Dataset
        A foil run's dataset, with its wake history.
    path : str or Path
        The ``.gif`` or ``.mp4`` file; one frame per wake sample.
    fps : int
        Frames per second.
    window : float, optional
        Width of the frame around the foil (L); default: the whole path and wake.
    progress : callable, optional
        ``progress(frames_done)``, after each frame.

    Returns
    -------
    pathlib.Path
        The file written.
    """
    import matplotlib.pyplot as plt
    from matplotlib import animation

    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in (".gif", ".mp4"):
        raise ValueError(f"output must end in .gif or .mp4, got {path.name!r}")
    if suffix == ".mp4" and not animation.writers.is_available("ffmpeg"):
        raise ValueError("writing .mp4 needs ffmpeg on the PATH; write a .gif instead")
    if "wake_x" not in ds:
        raise ValueError("the dataset has no wake history (wake_x): is it a foil run?")
    attrs = dict(ds.attrs)
    tw = ds["t_wake"].values
    wx, wy, wg = ds["wake_x"].values, ds["wake_y"].values, ds["wake_gamma"].values
    ox, oy = ds["origin_x"].values, ds["origin_y"].values
    gmax = np.nanmax(np.abs(wg)) if np.isfinite(wg).any() else 1.0
    allx = np.concatenate([ox, wx[np.isfinite(wx)]])
    ally = np.concatenate([oy, wy[np.isfinite(wy)]])
    fig, ax = plt.subplots(figsize=(8, 4.5), constrained_layout=True)

    def frame(i):
        ax.clear()
        t = tw[i]
        origin = _series_at(ds, "origin_x", t) + 1j * _series_at(ds, "origin_y", t)
        draw_wake(ax, wx[i], wy[i], wg[i], scale=gmax)
        draw_foil(ax, attrs, _series_at(ds, "camber", t), origin, _series_at(ds, "theta", t))
        ax.set_aspect("equal")
        if window:
            ax.set_xlim(origin.real - window, origin.real + 0.4 * window)
            ax.set_ylim(origin.imag - 0.35 * window, origin.imag + 0.35 * window)
        else:
            ax.set_xlim(allx.min() - 2, allx.max() + 3)
            ax.set_ylim(ally.min() - 2, ally.max() + 2)
        ax.set_title(f"t = {t:.2f}", fontsize=9)
        if progress:
            progress(i + 1)
        return []

    anim = animation.FuncAnimation(fig, frame, frames=len(tw), blit=False)
    writer = animation.PillowWriter(fps=fps) if suffix == ".gif" else animation.FFMpegWriter(fps=fps)
    atomic_write(path, lambda tmp: anim.save(tmp, writer=writer))
    plt.close(fig)
    return path

"""The comparison figure of a fit: tracked against simulated path, heading and residuals.

Drawn on a :class:`matplotlib.figure.Figure` (no pyplot, no global state): the path in the plane
(the track's samples, the run at the estimate, the run at the start, dashed), the heading against
time, and the residuals of position (distance, L) and heading (rad) at the estimate.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

__all__ = ["plot_fit", "FIGURE_SUFFIXES"]

#: The file types the figure is written as (by the path's suffix).
FIGURE_SUFFIXES = (".png", ".pdf", ".svg")


def plot_fit(result, path=None):
    """Draw the comparison figure of a :class:`~headway.experiment.fitting.FitResult`.

    Parameters
    ----------
    result : FitResult
        The fit.
    path : str or Path, optional
        Where to write it (``.png``, ``.pdf`` or ``.svg``, 150 dpi, atomically).

    Returns
    -------
    matplotlib.figure.Figure
    """
    from matplotlib.figure import Figure

    from ..simulation.files import atomic_write

    tr, fit, start = result.track, result.fitted, result.start
    at_estimate = fit is not None
    if fit is None:  # the run at the estimate was refused: draw the start, and say so
        fit = start
    t = tr.t - tr.t[0]
    fig = Figure(figsize=(11.0, 5.5), layout="constrained")
    grid = fig.add_gridspec(2, 2, width_ratios=(1.1, 1.0))
    ax_path = fig.add_subplot(grid[:, 0])
    ax_path.plot(tr.x, tr.y, ".", ms=2, color="0.55", label=f"tracked ({len(tr)} samples)")
    ax_path.plot(start.x, start.y, "--", lw=1.0, color="tab:orange", label="simulated, start")
    if at_estimate:
        ax_path.plot(fit.x, fit.y, "-", lw=1.4, color="tab:blue", label="simulated, fitted")
    ax_path.plot(tr.x[:1], tr.y[:1], "o", color="k", ms=4)
    ax_path.set_aspect("equal", adjustable="datalim")
    ax_path.set(xlabel="x (L)", ylabel="y (L)", title="path in the plane")
    ax_path.legend(loc="best", fontsize=8)
    ax_h = fig.add_subplot(grid[0, 1])
    ax_h.plot(t, tr.theta, ".", ms=2, color="0.55", label="tracked")
    offset = 2 * np.pi * np.round((tr.theta[0] - fit.theta[0]) / (2 * np.pi))  # the track's turn count
    ax_h.plot(t, start.theta + offset, "--", lw=1.0, color="tab:orange", label="start")
    if at_estimate:
        ax_h.plot(t, fit.theta + offset, "-", lw=1.4, color="tab:blue", label="fitted")
    ax_h.set(ylabel="heading θ (rad)", title="heading")
    ax_h.legend(loc="best", fontsize=8)
    ax_r = fig.add_subplot(grid[1, 1], sharex=ax_h)
    dist = np.hypot(fit.x - tr.x, fit.y - tr.y)
    dth = (fit.theta - tr.theta + np.pi) % (2 * np.pi) - np.pi
    ax_r.plot(t, dist, lw=0.6, color="tab:blue")
    ax_r.set(xlabel="t (T, from the track's first sample)",
             title="residuals at the estimate" if at_estimate else "residuals at the start (no run at the estimate)")
    ax_r.set_ylabel("position |Δr| (L)", color="tab:blue")
    ax_r2 = ax_r.twinx()
    ax_r2.plot(t, dth, lw=0.6, color="tab:red", alpha=0.6)
    ax_r2.set_ylabel("heading Δθ (rad)", color="tab:red")
    shown = [e for e in result.estimates if not e.key.startswith("initial.")] or list(result.estimates)
    fitted = "; ".join(f"{e.key} = {e.value:.5g} ± {e.std_error:.2g}" for e in shown[:4])
    more = f" (and {len(result.estimates) - len(shown[:4])} more)" if len(result.estimates) > len(shown[:4]) else ""
    fig.suptitle(f"{tr.source}: {fitted}{more} (standard errors)", fontsize=9)
    if path is not None:
        p = Path(path)
        fmt = p.suffix.lower().lstrip(".")
        if f".{fmt}" not in FIGURE_SUFFIXES:
            raise ValueError(f"{p}: the figure must end in {' or '.join(FIGURE_SUFFIXES)}")
        atomic_write(p, lambda tmp: fig.savefig(tmp, dpi=150, format=fmt))
    return fig

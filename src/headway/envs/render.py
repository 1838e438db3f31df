"""Frames of the environments: the vehicle seen from above, drawn off screen into an RGB array.

Each frame is a fresh matplotlib figure on the Agg canvas (no window, no pyplot state), framed on
the vehicle, with its path so far and an arrow along the requested direction of travel; the foil's
frame adds its wake (red: counter-clockwise vortices, blue: clockwise, area by strength). Lab
frame, x to the right, y up, equal scales.
"""
from __future__ import annotations

import math

import numpy as np

__all__ = ["draw_cart_frame", "draw_foil_frame", "FRAME_SIZE"]

#: ``(width, height)`` of a frame in pixels.
FRAME_SIZE = (480, 360)
_DPI = 80


def _canvas():
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    w, h = FRAME_SIZE
    fig = Figure(figsize=(w / _DPI, h / _DPI), dpi=_DPI)
    FigureCanvasAgg(fig)
    ax = fig.add_axes((0.0, 0.0, 1.0, 1.0))
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    return fig, ax


def _pixels(fig) -> np.ndarray:
    fig.canvas.draw()
    return np.asarray(fig.canvas.buffer_rgba())[:, :, :3].copy()


def _frame(ax, x: float, y: float, half_width: float, trail, theta_d: float, text: str):
    w, h = FRAME_SIZE
    ax.set_xlim(x - half_width, x + half_width)
    ax.set_ylim(y - half_width * h / w, y + half_width * h / w)
    if len(trail) > 1:
        p = np.asarray(trail, dtype=float)
        ax.plot(p[:, 0], p[:, 1], color="0.6", lw=1.0, zorder=1)
    r = 0.35 * half_width
    ax.annotate("", xy=(x + r * math.cos(theta_d), y + r * math.sin(theta_d)), xytext=(x, y),
                arrowprops=dict(arrowstyle="->", color="tab:green", lw=1.5), zorder=4)
    ax.text(0.01, 0.99, text, transform=ax.transAxes, va="top", fontsize=8, family="monospace")


def draw_cart_frame(params, x: float, y: float, theta: float, c: float, theta_d: float, trail, *, t: float,
                    speed: float) -> np.ndarray:
    """One frame of the cart: body, wheel and mass at ``(x, y, theta)`` with offset ``c`` (L, rad).

    Parameters
    ----------
    params : CartParameters
    x, y : float
        Lab position of the cart's centre of mass (L).
    theta : float
        Heading (rad, counter-clockwise from the lab x axis).
    c : float
        The mass's offset (L).
    theta_d : float
        Requested direction (rad).
    trail : sequence of (float, float)
        Past positions of the centre of mass (L).
    t : float
        Time shown (T).
    speed : float
        Speed shown (L/T).

    Returns
    -------
    numpy.ndarray of uint8, shape (H, W, 3)
        :data:`FRAME_SIZE`.
    """
    from ..plotting.figures import draw_cart

    fig, ax = _canvas()
    size = abs(params.a) + abs(params.b) + 1.0
    e = math.remainder(theta - theta_d, 2 * math.pi)
    _frame(ax, x, y, 2.5 * size, trail, theta_d,
           f"t = {t:8.1f}   speed = {speed:.4f}\nc = {c:+.3f}   heading error = {e:+.3f}")
    draw_cart(ax, params, x, y, theta, c)
    return _pixels(fig)


def draw_foil_frame(foil, camber: float, origin: complex, theta: float, centroid: complex, theta_d: float,
                    wake: np.ndarray, gamma: np.ndarray, trail, *, t: float, speed: float) -> np.ndarray:
    """One frame of the foil at heading ``theta`` (rad) with its wake.

    Parameters
    ----------
    foil : FoilParameters
    camber : float
        ``s`` (L).
    origin : complex
        Lab position of the body origin ``Z = 0`` (L).
    theta : float
        Heading (rad, counter-clockwise).
    centroid : complex
        Lab position of the centroid (L); the frame is centred on it.
    theta_d : float
        Requested direction (rad).
    wake : numpy.ndarray of complex
        Lab positions of the vortices (L).
    gamma : numpy.ndarray
        Their circulations (L^2/T).
    trail : sequence of (float, float)
        Past centroid positions (L).
    t : float
        Time shown (T).
    speed : float
        Speed shown (L/T).

    Returns
    -------
    numpy.ndarray of uint8, shape (H, W, 3)
        :data:`FRAME_SIZE`.
    """
    from ..plotting.foil import draw_foil, draw_wake

    fig, ax = _canvas()
    _frame(ax, centroid.real, centroid.imag, 6.0, trail, theta_d,
           f"t = {t:7.3f}   speed = {speed:.3f}   vortices = {len(gamma)}\ncamber = {camber:+.3f}   heading error = "
           f"{math.remainder(theta - theta_d, 2 * math.pi):+.3f}")
    if len(gamma):
        draw_wake(ax, np.real(wake), np.imag(wake), gamma)
    draw_foil(ax, foil.as_dict(), camber, origin, theta)
    return _pixels(fig)

"""Body drag: the dissipation that the ideal model leaves out, as a named option (off by default).

A quadratic drag force on the body, applied at its centroid, and a rotational damping moment::

    F = -1/2 rho C_D l |V| V                  (lab frame; V the centroid's lab velocity)
    M = -1/2 rho C_M l^4 |Omega| Omega        (about the centroid; Omega the heading rate)

with ``l`` the chord of the current shape (from the trailing point to the boundary point farthest
from it), ``C_D = drag_coefficient`` and ``C_M = drag_moment_coefficient`` (dimensionless, >= 0).
With them the total impulse of body and fluid is no longer conserved but balanced by the applied
force: ``dP/dt = F`` and, about the lab origin, ``dL/dt = M + Im(conj(z_c) F)``, ``z_c`` the
centroid's lab position. The drag dissipates ``F . V + M Omega <= 0`` of power.

Quadratic drag keeps the time-rescaling symmetry of the ideal model: stretching time by ``f``
divides velocities by ``f`` and forces by ``f^2``, as it does ``dP/dt``.
"""
from __future__ import annotations

from functools import lru_cache
from typing import NamedTuple

import numpy as np
from scipy.optimize import minimize_scalar

from .dynamics import FoilModel, centroid_velocity

__all__ = ["chord", "drag_load", "has_drag", "DragLoad"]


def has_drag(model: FoilModel) -> bool:
    """Whether the model has body drag or rotational damping.

    Parameters
    ----------
    model : FoilModel

    Returns
    -------
    bool
    """
    return bool(model.drag_coefficient or model.drag_moment_coefficient)


def chord(model: FoilModel, camber: float) -> float:
    """Chord of the foil at camber ``s`` (L): the distance from the trailing point to the boundary
    point farthest from it (the diameter for the circle). Computed only for models with drag, and
    cached: the shape data of the ideal model does not pay for it.

    Parameters
    ----------
    model : FoilModel
    camber : float
        ``s`` (L).

    Returns
    -------
    float
        The chord ``l`` (L).
    """
    return _chord(model, float(camber))


@lru_cache(maxsize=256)  # the RK stages of a frozen shape reuse it; an actuated one rarely repeats
def _chord(model: FoilModel, camber: float) -> float:
    shape = model.data(camber).shape
    return 2.0 * shape.r_c if model.family == "circle" else _farthest_from_trailing_point(shape, model.nodes)


def _farthest_from_trailing_point(shape, n: int) -> float:
    """The largest distance from the trailing point to the boundary: the best of ``n`` nodes,
    refined on the continuous boundary between its neighbours."""
    nodes = np.exp(2j * np.pi * np.arange(n) / n)
    dist = np.abs(shape.map(nodes) - shape.Z_T)
    k = int(np.argmax(dist))
    phi0, h = 2 * np.pi * k / n, 2 * np.pi / n
    res = minimize_scalar(lambda phi: -abs(shape.map(np.exp(1j * phi)) - shape.Z_T), bounds=(phi0 - h, phi0 + h),
                          method="bounded", options={"xatol": 1e-12})
    return float(max(-res.fun, dist[k]))


class DragLoad(NamedTuple):
    """The drag on the body at one instant.

    Parameters
    ----------
    force : complex
        ``F = dP/dt``, lab frame (M L/T^2).
    moment : float
        ``M`` about the centroid (M L^2/T^2).
    torque : float
        ``dL/dt = M + Im(conj(z_c) F)``, about the lab origin (M L^2/T^2).
    power : float
        ``F . V + M Omega`` (M L^2/T^3), <= 0.
    """

    force: complex
    moment: float
    torque: float
    power: float


def drag_load(model: FoilModel, x0: complex, theta: float, camber: float, U: complex, Omega: float,
              camber_rate: float) -> DragLoad:
    """The drag on the body at one instant.

    Parameters
    ----------
    model : FoilModel
        Its ``drag_coefficient``, ``drag_moment_coefficient`` and ``rho``.
    x0 : complex
        Lab position of ``Z = 0`` (L).
    theta : float
        Heading (rad, counter-clockwise).
    camber : float
        ``s`` (L).
    U : complex
        Velocity of ``Z = 0``, body axes (L/T).
    Omega : float
        Heading rate (1/T).
    camber_rate : float
        ``ds/dt`` (L/T).

    Returns
    -------
    DragLoad
    """
    d = model.data(camber)
    rot = np.exp(1j * theta)
    V = rot * centroid_velocity(model, camber, U, Omega, camber_rate)
    l = chord(model, camber)
    half_rho_l = 0.5 * model.rho * l
    F = -half_rho_l * model.drag_coefficient * abs(V) * V
    M = -half_rho_l * l**3 * model.drag_moment_coefficient * abs(Omega) * Omega
    zc = x0 + rot * d.centroid
    dL = M + float(np.imag(np.conj(zc) * F))
    power = float(np.real(np.conj(F) * V)) + M * Omega
    return DragLoad(complex(F), float(M), float(dL), power)

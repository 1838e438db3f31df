"""What the cart can be asked to do: the cruise invariant and the lateral reach of a mission.

While the cart cruises at a nearly constant forward speed ``U``, its angular momentum about the
wheel contact obeys ``p1' = -u (A theta' + m c')`` (:mod:`headway.models.cart`), and with
``p1 = (B + m c^2) theta' - m c u + m (a+b) c'`` the ``m c u`` terms cancel: at ``u = U``

    (B + m c^2) theta' + m (a+b) c' + A U theta = const            (exact at constant u)

Dropping the small ``m c^2 theta'`` and integrating once, with ``d`` the lateral displacement of
the wheel contact from the cruise line (``d' = U sin(theta - theta_ref)``, the wheel cannot slip
sideways), gives the **cruise invariant**

    I = m (a+b) c + B theta + A d  ~  const.

Consequences (tested in ``tests/laws/test_navigation_cart.py``):

* a heading held off the cruise heading makes the mass drift at
  ``c' = -A U (theta - theta_ref) / (m (a+b))``, for ever (the drift measured in
  docs/navigation.md);
* back on the cruise heading after moving sideways by ``d``, the mass rests at
  ``c = c_ref - A d / (m (a+b))``: a lane change is flown, but it moves the mass;
* so a cart whose mass travels ``|c| <= c_max`` can move sideways by at most
  ``m |a+b| c_max / |A|`` from its cruise line at constant speed (:func:`lateral_reach`). Larger
  heading changes need the speed to change while the mass is off centre (exactly, with
  ``theta' = c' = 0`` at both ends, ``A int u dtheta = m int c du``).

Lengths in L, angles in rad, speeds in L/T (any consistent units, as in the model).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..models.cart import CartParameters

__all__ = ["cruise_invariant", "lateral_reach", "mass_offset_for_displacement", "MissionInfeasible",
           "check_mission", "wheel_position"]


def wheel_position(p: CartParameters, x, y, theta):
    """Lab position of the wheel contact (L): a distance ``a`` behind the cart's centre of mass.

    Parameters
    ----------
    p : CartParameters
    x, y : float or array_like
        Lab position of the cart's centre of mass (L).
    theta : float or array_like
        Heading (rad, counter-clockwise from the lab x axis).

    Returns
    -------
    x, y : float or numpy.ndarray
        The wheel contact (L).
    """
    return x - p.a * np.cos(theta), y - p.a * np.sin(theta)


def cruise_invariant(p: CartParameters, x, y, theta, c, *, theta_ref: float = 0.0, origin=(0.0, 0.0)):
    """``I = m (a+b) c + B theta + A d`` (M L^2), ``d`` the wheel's lateral displacement (L).

    ``I`` is constant to second order in the deviations while the forward speed is constant.

    Parameters
    ----------
    p : CartParameters
    x, y : float or array_like
        Lab position of the cart's centre of mass (L).
    theta : float or array_like
        Heading (rad), counted in ``I`` relative to ``theta_ref``.
    c : float or array_like
        The mass's offset (L).
    theta_ref : float
        The cruise heading (rad).
    origin : (float, float)
        A point of the cruise line (L); ``d`` is measured from the line through it at angle
        ``theta_ref``, positive to its left.

    Returns
    -------
    float or numpy.ndarray
        ``I`` (M L^2).
    """
    wx, wy = wheel_position(p, np.asarray(x, float), np.asarray(y, float), np.asarray(theta, float))
    d = -(wx - origin[0]) * math.sin(theta_ref) + (wy - origin[1]) * math.cos(theta_ref)
    return p.m * (p.a + p.b) * np.asarray(c, float) + p.B * (np.asarray(theta, float) - theta_ref) + p.A * d


def mass_offset_for_displacement(p: CartParameters, d: float) -> float:
    """Change of the mass offset (L) that goes with a lateral displacement ``d`` (L) at cruise.

    Parameters
    ----------
    p : CartParameters
    d : float
        Lateral displacement of the wheel contact from the cruise line (L, positive to the left).

    Returns
    -------
    float
        ``-A d / (m (a+b))`` (L); ``inf`` when the mass does not turn the cart and ``d != 0``.
    """
    if p.m == 0 or p.a + p.b == 0:
        return math.inf if d else 0.0
    return -p.A * d / (p.m * (p.a + p.b))


def lateral_reach(p: CartParameters, c_max: float) -> float:
    """Largest lateral displacement (L) from the cruise line with the mass within ``|c| <= c_max``.

    Parameters
    ----------
    p : CartParameters
    c_max : float
        The mass's travel (L).

    Returns
    -------
    float
        ``m |a+b| c_max / |A|`` (L); ``inf`` for ``A = 0``.
    """
    if p.A == 0:
        return math.inf
    return abs(p.m * (p.a + p.b)) * c_max / abs(p.A)


@dataclass
class MissionInfeasible(ValueError):
    """A waypoint the cart cannot reach with its mass on the rail (cruise-invariant estimate).

    Parameters
    ----------
    index : int
        The waypoint's index in the mission.
    waypoint : (float, float)
        Its lab position (L).
    displacement : float
        Its signed distance from the cruise line (L, positive to the left).
    offset : float
        The mass offset it needs (L).
    c_max : float
        The rail (L).
    reach : float
        The cart's lateral reach (:func:`lateral_reach`, L).
    """

    index: int
    waypoint: tuple[float, float]
    displacement: float
    offset: float
    c_max: float
    reach: float

    def __str__(self):
        return (f"infeasible for the cart: waypoint {self.index} lies {self.displacement:+.4g} to the side of "
                f"its cruise line (the first leg), which needs the mass at c ~ {self.offset:+.4g} by the cruise "
                f"invariant, beyond the rail |c| <= {self.c_max:g}; the cart can move sideways by at most "
                f"{self.reach:.4g} from its cruise line (docs/navigation.md)")


def check_mission(p: CartParameters, start, waypoints, c_max: float) -> list[float]:
    """Estimated mass offset (L) at each waypoint of a mission; raise if one is beyond ``c_max``.

    The cart is taken to cruise on the first leg (from ``start`` to the first waypoint) with its
    mass centred (the judicious start), so waypoint ``k`` at signed distance ``d_k`` from that
    line needs ``c_k = -A d_k / (m (a+b))``. An estimate to first order in the heading
    deviations; the run itself checks the rail (``simulation.c_limit``).

    Parameters
    ----------
    p : CartParameters
    start : (float, float)
        The cart's start (L).
    waypoints : sequence of (float, float)
        The mission's waypoints (lab frame, L).
    c_max : float
        The rail (L).

    Returns
    -------
    list of float
        The estimated offset at each waypoint (L).

    Raises
    ------
    MissionInfeasible
        For the first waypoint whose estimated offset exceeds ``c_max``.
    """
    pts = [tuple(map(float, w)) for w in waypoints]
    sx, sy = map(float, start)
    fx, fy = pts[0]
    ang = math.atan2(fy - sy, fx - sx) if (fx, fy) != (sx, sy) else 0.0
    reach = lateral_reach(p, c_max)
    out = []
    for k, (wx, wy) in enumerate(pts):
        d = -(wx - sx) * math.sin(ang) + (wy - sy) * math.cos(ang)
        c = mass_offset_for_displacement(p, d)
        if abs(c) > c_max:
            raise MissionInfeasible(k, (wx, wy), d, c, c_max, reach)
        out.append(c)
    return out

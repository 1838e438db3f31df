"""What a steering law for the cart works with: spin, settled heading, kinematic rotation, thrust.

Exact relations of the reduced cart (:mod:`headway.models.cart`, same symbols and conventions:
``theta`` counter-clockwise from the lab x axis, ``c`` the mass's offset to the left, ``p1`` the
angular momentum about the wheel contact, ``p2`` the forward linear momentum), derived here from
``p1' = -u P_lat`` and ``p2' = theta' P_lat`` and tested against integrations of the full model
(tests/laws/test_steering.py). Write ``k = m (a+b)``, ``Delta(c) = B (m+M) + m M c^2``.

**Kinematic rotation.** ``g(c) = (m+M) k / Delta(c)``, ``Phi(c) = int_0^c g`` (closed form:
:func:`kinematic_rotation`). With ``q = p1 - k c'`` the heading rate is ``theta' = [(m+M) q + m c
p2] / Delta``, so with no momentum the heading is slaved to the offset, ``theta = theta_0 -
Phi(c)``: moving the mass to the left turns the cart to the right, reversibly, and by less than
``Phi(inf)`` (1.35 rad for the paper's cart) however far the mass goes.

**Spin.** ``N = (m+M) p1 + m c p2`` obeys, exactly,

    N' = -A p2 theta',        theta' = N / Delta(c) - g(c) c'

(the terms in ``u`` cancel because ``(m+M) u - m c theta' = p2``). At constant ``p2 > 0`` and a
resting mass the spin decays at the rate ``A p2 / Delta(c)`` (:func:`relaxation_rate`): this is
the Chaplygin sleigh settling into straight motion. ``N = 0`` in every steady straight motion,
whatever the speed and wherever the mass rests.

**Settled heading.** ``theta_inf = theta + N / (A p2)`` (:func:`settled_heading`) is the heading the
cart settles on if the mass is held and the speed kept; from the two lines above, exactly,

    d theta_inf / dt = (N / A) d(1/p2) / dt.

So the settled heading changes only while the forward momentum changes *and* the cart spins:
between two straight motions ``int p2 d theta = 0`` (heading changes at a constant speed are
impossible, the exact form of the cruise invariant of docs/navigation.md), any motion of the mass
at a constant speed is a lane change with the heading kept, and a turn is the area ``int (N/A)
d(1/p2)`` of a loop in the plane of spin and inverse momentum: make the cart spin (a mass move at
speed: ``Delta N = A p2 Delta Phi`` for a quick one), change its speed while it spins, let the spin
decay. A quick mass move at a low momentum ``P_low`` followed by a return to ``P_high`` turns it
by ``(Phi(c_from) - Phi(c_to)) (1 - P_low / P_high)`` (:func:`ratchet_rotation`).

**Thrust of an oscillating mass.** Averaged over a small oscillation ``c = c_b + alpha sin(Omega
t)`` about straight motion at speed ``U`` (second order in ``alpha``; Bizyaev, Borisov and Mamaev
2017 for the open-loop acceleration of a sleigh by a transversely oscillating point mass)::

    <p2'> = k alpha^2 Omega^4 (A k - m B_eff) / (2 (A^2 U^2 + B_eff^2 Omega^2)),
    B_eff = Delta(c_b) / (m+M),    A k - m B_eff = m (a b M - J) - m^2 M c_b^2 / (m+M)

(:func:`gait_thrust`). Forward thrust needs ``J < a b M`` and ``|c_b|`` below
:func:`critical_offset`, ``sqrt((m+M)(a b M - J) / (m M))`` (2.449 for the paper's cart);
beyond it the same oscillation brakes the cart. Near centre and at the speeds where ``A U << B
Omega``, ``p2' ~ w(c) c'^2`` pointwise (:func:`thrust_weight`), the mass's motion through
``|c| < c_crit`` pushing and beyond it braking. Nothing else slows the cart: there is no
dissipation, and at ``c_b = 0`` every oscillation, of any shape, pushes it forward.

Units: lengths L, masses M, time T; ``p1`` in M L^2/T, ``p2`` in M L/T, ``N`` in M^2 L^2/T,
angles in rad.
"""
from __future__ import annotations

import math

import numpy as np

from .cart import CartParameters

__all__ = ["kinematic_rotation", "kinematic_rotation_rate", "offset_for_rotation", "spin", "settled_heading",
           "relaxation_rate", "thrust_weight", "critical_offset", "gait_thrust", "ratchet_rotation"]


def _coefficients(p: CartParameters) -> tuple[float, float]:
    """(scale, s): Phi(c) = scale atan(s c), from Delta = B (m+M) (1 + s^2 c^2)."""
    if p.m == 0 or p.a + p.b == 0:
        return 0.0, 0.0
    s = math.sqrt(p.m * p.M / (p.B * (p.m + p.M)))
    return p.m * (p.a + p.b) / (p.B * s), s


def _delta(p: CartParameters, c):
    return p.B * (p.m + p.M) + p.m * p.M * np.asarray(c) ** 2


def kinematic_rotation_rate(p: CartParameters, c):
    """g(c) = (m+M) m (a+b) / Delta(c) (rad/L): the heading turned per unit offset at zero momentum.

    Parameters
    ----------
    p : CartParameters
    c : float or array_like
        The mass's offset (L).

    Returns
    -------
    float or numpy.ndarray
        ``g(c)`` (rad/L).
    """
    return (p.m + p.M) * p.m * (p.a + p.b) / _delta(p, c)


def kinematic_rotation(p: CartParameters, c):
    """Phi(c) = int_0^c g (rad): with no momentum, moving the mass from 0 to ``c`` (L) turns the cart by -Phi(c).

    Closed form ``(m (a+b) / (B s)) atan(s c)``, ``s = sqrt(m M / (B (m+M)))``; odd in ``c``,
    bounded by ``pi m (a+b) / (2 B s)``.

    Parameters
    ----------
    p : CartParameters
    c : float or array_like
        The mass's offset (L).

    Returns
    -------
    numpy.ndarray
        ``Phi(c)`` (rad; a 0-d array for a scalar ``c``).
    """
    scale, s = _coefficients(p)
    return scale * np.arctan(s * np.asarray(c, dtype=float))


def offset_for_rotation(p: CartParameters, phi: float) -> float:
    """The offset ``c`` (L) with ``Phi(c) = phi`` (rad); ``ValueError`` beyond the reach ``Phi(inf)``.

    Parameters
    ----------
    p : CartParameters
    phi : float
        Kinematic rotation (rad).

    Returns
    -------
    float
        The offset (L).
    """
    scale, s = _coefficients(p)
    if scale == 0.0:
        if phi == 0.0:
            return 0.0
        raise ValueError("the mass does not turn this cart (m = 0 or a + b = 0)")
    x = phi / scale
    if abs(x) >= math.pi / 2:
        raise ValueError(f"a kinematic rotation of {phi:.4g} rad is beyond the reach {scale * math.pi / 2:.4g} rad")
    return math.tan(x) / s


def spin(p: CartParameters, p1, p2, c):
    """N = (m+M) p1 + m c p2 (M^2 L^2/T); zero in every steady straight motion; N' = -A p2 theta'.

    Parameters
    ----------
    p : CartParameters
    p1, p2 : float or array_like
        Angular momentum about the wheel contact (M L^2/T) and forward linear momentum (M L/T).
    c : float or array_like
        The mass's offset (L).

    Returns
    -------
    float or numpy.ndarray
        ``N`` (M^2 L^2/T).
    """
    return (p.m + p.M) * np.asarray(p1) + p.m * np.asarray(c) * np.asarray(p2)


def settled_heading(p: CartParameters, theta, p1, p2, c):
    """theta_inf = theta + N / (A p2) (rad): where the heading settles with the mass held and p2 kept.

    Exactly ``d theta_inf/dt = (N/A) d(1/p2)/dt`` (module docstring). Undefined (inf) at ``p2 = 0``.

    Parameters
    ----------
    p : CartParameters
    theta : float or array_like
        Heading (rad, counter-clockwise from the lab x axis).
    p1, p2 : float or array_like
        The momenta (M L^2/T, M L/T).
    c : float or array_like
        The mass's offset (L).

    Returns
    -------
    numpy.ndarray
        ``theta_inf`` (rad).
    """
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.asarray(theta) + spin(p, p1, p2, c) / (p.A * np.asarray(p2))


def relaxation_rate(p: CartParameters, p2, c):
    """A p2 / Delta(c) (1/T): the rate at which the spin decays with the mass at rest at ``c``.

    Parameters
    ----------
    p : CartParameters
    p2 : float or array_like
        Forward linear momentum (M L/T).
    c : float or array_like
        The mass's offset (L).

    Returns
    -------
    numpy.ndarray
        The decay rate (1/T).
    """
    return p.A * np.asarray(p2) / _delta(p, c)


def thrust_weight(p: CartParameters, c):
    """w(c) = g(c) (A g(c) - m) (M/L): at low speed ``p2' ~ w(c) c'^2``; positive inside ``critical_offset``.

    Parameters
    ----------
    p : CartParameters
    c : float or array_like
        The mass's offset (L).

    Returns
    -------
    float or numpy.ndarray
        ``w(c)`` (M/L).
    """
    g = kinematic_rotation_rate(p, c)
    return g * (p.A * g - p.m)


def critical_offset(p: CartParameters) -> float:
    """|c| (L) where an oscillating mass stops pushing and starts braking: sqrt((m+M)(a b M - J) / (m M)).

    0 when ``J >= a b M`` (the cart is never pushed forward) or ``m = 0``.

    Parameters
    ----------
    p : CartParameters

    Returns
    -------
    float
        ``c_crit`` (L).
    """
    if p.m == 0:
        return 0.0
    x = (p.m + p.M) * (p.a * p.b * p.M - p.J) / (p.m * p.M)
    return math.sqrt(x) if x > 0 else 0.0


def gait_thrust(p: CartParameters, c_bias, amplitude, frequency, speed):
    """Mean dp2/dt (M L/T^2) of ``c = c_bias + amplitude sin(frequency t)`` about straight motion at ``speed``.

    Second order in ``amplitude``.

    Parameters
    ----------
    p : CartParameters
    c_bias : float or array_like
        Centre of the oscillation (L).
    amplitude : float or array_like
        Its amplitude (L).
    frequency : float or array_like
        Its frequency (rad/T).
    speed : float or array_like
        Forward speed of the straight motion (L/T).

    Returns
    -------
    float or numpy.ndarray
        ``<p2'>`` (M L/T^2): > 0 pushes the cart forward, < 0 brakes it.
    """
    k = p.m * (p.a + p.b)
    b_eff = _delta(p, c_bias) / (p.m + p.M)
    om2 = np.asarray(frequency, dtype=float) ** 2
    d = (p.A * np.asarray(speed)) ** 2 + b_eff**2 * om2
    return k * np.asarray(amplitude) ** 2 * om2**2 * (p.A * k - p.m * b_eff) / (2.0 * d)


def ratchet_rotation(p: CartParameters, c_from: float, c_to: float, p_low: float, p_high: float) -> float:
    """Turn (rad) of a quick mass move ``c_from -> c_to`` at forward momentum ``p_low``, then ``p_high``.

    The move turns the cart by ``Phi(c_from) - Phi(c_to)`` and spins it with ``N = -A p_low (that)``;
    a quick change of momentum to ``p_high`` keeps ``(1 - p_low/p_high)`` of the turn once the spin
    has decayed (``d theta_inf = (N/A) d(1/p2)``).

    Parameters
    ----------
    p : CartParameters
    c_from, c_to : float
        The mass's offset before and after the move (L).
    p_low, p_high : float
        Forward momentum during the move and after it (M L/T).

    Returns
    -------
    float
        The heading change once the spin has decayed (rad, counter-clockwise).
    """
    r = float(kinematic_rotation(p, c_from) - kinematic_rotation(p, c_to))
    return r * (1.0 - p_low / p_high)

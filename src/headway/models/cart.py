"""The cart with a laterally moving mass, reduced to its nonholonomic momentum.

A Chaplygin-sleigh variant (paper, Section 2). Conventions:

* ``(x, y)`` is the lab position of the **cart's** centre of mass (mass ``M``, moment of inertia
  ``J`` about it); ``theta`` is the counter-clockwise angle from the lab x axis to the cart's
  longitudinal (forward) axis.
* The wheel contact lies a distance ``a`` **behind** the centre of mass and cannot slip
  sideways: ``-sin(theta) x' + cos(theta) y' - a theta' = 0``. ``a < 0`` puts the wheel ahead.
* The point mass ``m`` sits at body coordinates ``(b, c)``: ``b`` forward (constant), ``c`` to the
  left (the input). ``m = 0`` is the classical Chaplygin sleigh.
* ``u = cos(theta) x' + sin(theta) y'`` is the forward speed of the cart's centre of mass; its
  lateral velocity is ``a theta'``.

Reduced equations (derived in :mod:`headway.models.cart_symbolic` and tested against it)::

    A     = (a+b) m + a M
    B     = J + m (a+b)^2 + a^2 M              moment of inertia about the wheel contact
    Delta = B (m+M) + m M c^2                  > 0
    p1 = (B + m c^2) theta' - m c u + m (a+b) c'     angular momentum about the wheel contact
    p2 = (m+M) u - m c theta'                         forward linear momentum
    P_lat = A theta' + m c'                           lateral linear momentum
    theta' = [(m+M)(p1 - m (a+b) c') + m c p2] / Delta
    u      = [(B + m c^2) p2 + m c (p1 - m (a+b) c')] / Delta
    p1' = -u P_lat,    p2' = theta' P_lat             (c'' does not enter)
    x' = u cos(theta) - a theta' sin(theta),   y' = u sin(theta) + a theta' cos(theta)

The state vector used by the integrators is ``(x, y, theta, p1, p2, c, c')``; ``c''`` comes from the
control law. Units are any consistent set (lengths L, masses M, time T); momenta p1 in M L^2/T,
p2 in M L/T.

The formulas are written once, as scalar functions that numba compiles (:func:`reduced_rates`, the
right-hand side of every cart integrator, the per-run one through :func:`state_derivative` and the
compiled batch) and that plain Python runs too (:func:`wheel_moments`, :func:`reduced_dynamics`,
also on numpy arrays: the functions of ``p`` below evaluate whole time series with them).
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np
from numba import njit
from numba.extending import register_jitable

from ..validation import check_number

__all__ = [
    "CartParameters",
    "STATE_NAMES",
    "wheel_moments",
    "reduced_dynamics",
    "reduced_rates",
    "velocities",
    "nonholonomic_momentum",
    "momentum_rates",
    "state_derivative",
    "state_from_velocities",
    "lateral_momentum",
    "energy",
    "constraint_residual",
    "centre_of_mass_velocity",
    "judicious_offset_estimate",
]

STATE_NAMES = ("x", "y", "theta", "p1", "p2", "c", "c_dot")


# --------------------------------------------------------------------------
# the equations, once: scalars in compiled code, scalars or arrays in Python
# --------------------------------------------------------------------------
# register_jitable: a plain Python function when called from Python (so it broadcasts over
# arrays), compiled inline when called from numba code.


@register_jitable
def wheel_moments(a, b, M, J, m):
    """(A, B): first moment (M L) and moment of inertia (M L^2) about the wheel contact, mass at c = 0.

    Parameters
    ----------
    a, b : float or numpy.ndarray
        Wheel-to-centre-of-mass distance and the mass's forward body coordinate (L), as in
        :class:`CartParameters`.
    M : float or numpy.ndarray
        Mass of the cart (M).
    J : float or numpy.ndarray
        Its moment of inertia about its centre of mass (M L^2).
    m : float or numpy.ndarray
        Moving mass (M).

    Returns
    -------
    A, B : float or numpy.ndarray
        ``(a+b) m + a M`` (M L) and ``J + m (a+b)^2 + a^2 M`` (M L^2).
    """
    apb = a + b
    return apb * m + a * M, J + m * (apb * apb) + (a * a) * M


@register_jitable
def _lateral(A, m, theta_dot, c_dot):
    # lateral linear momentum P_lat = A theta' + m c'
    return A * theta_dot + m * c_dot


@register_jitable
def _reconstruct(a, cos_theta, sin_theta, u, theta_dot):
    # lab velocity of the cart's centre of mass: the constraint fixes its lateral part to a theta'
    return u * cos_theta - a * theta_dot * sin_theta, u * sin_theta + a * theta_dot * cos_theta


@register_jitable
def reduced_dynamics(a, b, M, J, m, p1, p2, c, c_dot):
    """(theta', u, p1', p2') from the parameters, the momenta and the mass's offset and rate.

    Parameters
    ----------
    a, b, M, J, m : float or numpy.ndarray
        The cart's parameters (L, L, M, M L^2, M), as in :class:`CartParameters`.
    p1, p2 : float or numpy.ndarray
        Angular momentum about the wheel contact (M L^2/T) and forward linear momentum (M L/T).
    c, c_dot : float or numpy.ndarray
        The mass's lateral offset (L, positive to the left) and its rate (L/T).

    Returns
    -------
    theta_dot, u, p1_dot, p2_dot : float or numpy.ndarray
        Heading rate (1/T, counter-clockwise), forward speed of the cart's centre of mass (L/T),
        and the momenta's rates (M L^2/T^2, M L/T^2); broadcast like the arguments.
    """
    A, B = wheel_moments(a, b, M, J, m)
    delta = B * (m + M) + m * M * c * c
    q = p1 - m * (a + b) * c_dot
    theta_dot = ((m + M) * q + m * c * p2) / delta
    u = ((B + m * c * c) * p2 + m * c * q) / delta
    plat = _lateral(A, m, theta_dot, c_dot)
    return theta_dot, u, -u * plat, theta_dot * plat


# an explicit signature: compiled (or loaded from the cache) once, and integer parameters are
# converted instead of compiling a variant per argument type
@njit("UniTuple(float64, 5)(float64, float64, float64, float64, float64, float64, float64, float64, float64, "
      "float64)", fastmath=False, error_model="numpy", cache=True)
def reduced_rates(a, b, M, J, m, theta, p1, p2, c, c_dot):  # pragma: no cover - compiled
    """(x', y', theta', p1', p2'): the reduced equations' right-hand side (scalars, compiled).

    ``c''`` does not enter.

    Parameters
    ----------
    a, b, M, J, m : float
        The cart's parameters (L, L, M, M L^2, M), as in :class:`CartParameters`.
    theta : float
        Heading (rad, counter-clockwise from the lab x axis).
    p1, p2 : float
        Angular momentum about the wheel contact (M L^2/T) and forward linear momentum (M L/T).
    c, c_dot : float
        The mass's lateral offset (L) and its rate (L/T).

    Returns
    -------
    x_dot, y_dot, theta_dot, p1_dot, p2_dot : float
        Lab velocity of the cart's centre of mass (L/T), heading rate (1/T) and the momenta's
        rates (M L^2/T^2, M L/T^2).
    """
    theta_dot, u, p1_dot, p2_dot = reduced_dynamics(a, b, M, J, m, p1, p2, c, c_dot)
    x_dot, y_dot = _reconstruct(a, math.cos(theta), math.sin(theta), u, theta_dot)
    return x_dot, y_dot, theta_dot, p1_dot, p2_dot


@dataclass(frozen=True)
class CartParameters:
    """Physical parameters of the cart.

    Parameters
    ----------
    a : float
        Distance from the wheel contact forward to the cart's centre of mass (L); may be negative.
    b : float
        Forward body coordinate of the moving mass, measured from the cart's centre of mass (L);
        may be negative.
    M : float
        Mass of the cart (M), > 0.
    J : float
        Moment of inertia of the cart about its own centre of mass (M L^2), > 0.
    m : float
        Moving point mass (M), >= 0; 0 gives the classical Chaplygin sleigh.
    """

    a: float = 3.0
    b: float = 2.0
    M: float = 1.0
    J: float = 4.0
    m: float = 0.5

    def __post_init__(self):
        check_number("a", self.a)
        check_number("b", self.b)
        check_number("M", self.M, minimum=0.0, strict=True)
        check_number("J", self.J, minimum=0.0, strict=True)
        check_number("m", self.m, minimum=0.0)

    @property
    def A(self) -> float:
        """First moment about the wheel, (a+b) m + a M (M L)."""
        return wheel_moments(self.a, self.b, self.M, self.J, self.m)[0]

    @property
    def B(self) -> float:
        """Moment of inertia about the wheel contact with the mass at c = 0 (M L^2)."""
        return wheel_moments(self.a, self.b, self.M, self.J, self.m)[1]

    def as_dict(self) -> dict:
        """The parameters as a plain dict (for attributes and files)."""
        return asdict(self)


def velocities(p: CartParameters, p1, p2, c, c_dot):
    """Heading rate theta' (1/T) and forward speed u (L/T) from the nonholonomic momentum.

    Parameters
    ----------
    p : CartParameters
    p1, p2 : float or numpy.ndarray
        Angular momentum about the wheel contact (M L^2/T) and forward linear momentum (M L/T).
    c, c_dot : float or numpy.ndarray
        The mass's offset (L) and its rate (L/T).

    Returns
    -------
    theta_dot, u : float or numpy.ndarray
        Heading rate (1/T) and forward speed of the cart's centre of mass (L/T).
    """
    theta_dot, u, _, _ = reduced_dynamics(p.a, p.b, p.M, p.J, p.m, p1, p2, c, c_dot)
    return theta_dot, u


def nonholonomic_momentum(p: CartParameters, u, theta_dot, c, c_dot):
    """(p1, p2): angular momentum about the wheel contact and forward linear momentum.

    Parameters
    ----------
    p : CartParameters
    u : float or numpy.ndarray
        Forward speed of the cart's centre of mass (L/T).
    theta_dot : float or numpy.ndarray
        Heading rate (1/T).
    c, c_dot : float or numpy.ndarray
        The mass's offset (L) and its rate (L/T).

    Returns
    -------
    p1, p2 : float or numpy.ndarray
        M L^2/T and M L/T.
    """
    p1 = (p.B + p.m * c * c) * theta_dot - p.m * c * u + p.m * (p.a + p.b) * c_dot
    p2 = (p.m + p.M) * u - p.m * c * theta_dot
    return p1, p2


def lateral_momentum(p: CartParameters, theta_dot, c_dot):
    """Lateral linear momentum A theta' + m c' (M L/T); the wheel force is its rate.

    Parameters
    ----------
    p : CartParameters
    theta_dot : float or numpy.ndarray
        Heading rate (1/T).
    c_dot : float or numpy.ndarray
        Rate of the mass's offset (L/T).

    Returns
    -------
    float or numpy.ndarray
        ``P_lat`` (M L/T).
    """
    return _lateral(p.A, p.m, theta_dot, c_dot)


def momentum_rates(p: CartParameters, p1, p2, c, c_dot):
    """(p1', p2') = (-u P_lat, theta' P_lat); independent of c''.

    Parameters
    ----------
    p : CartParameters
    p1, p2 : float or numpy.ndarray
        The momenta (M L^2/T, M L/T).
    c, c_dot : float or numpy.ndarray
        The mass's offset (L) and its rate (L/T).

    Returns
    -------
    p1_dot, p2_dot : float or numpy.ndarray
        M L^2/T^2 and M L/T^2.
    """
    _, _, p1_dot, p2_dot = reduced_dynamics(p.a, p.b, p.M, p.J, p.m, p1, p2, c, c_dot)
    return p1_dot, p2_dot


def state_derivative(p: CartParameters, state, c_ddot):
    """Derivative of the state ``(x, y, theta, p1, p2, c, c')`` for a given ``c''`` (L/T^2).

    One compiled call of :func:`reduced_rates` (the per-run integrator calls this for every
    right-hand side, so nothing else happens here).

    Parameters
    ----------
    p : CartParameters
    state : sequence of float
        ``(x, y, theta, p1, p2, c, c_dot)`` (:data:`STATE_NAMES`; lab frame).
    c_ddot : float
        The mass's acceleration, the control input (L/T^2).

    Returns
    -------
    tuple of float
        ``(x', y', theta', p1', p2', c', c'')``.
    """
    x, y, th, p1, p2, c, cd = state
    return (*reduced_rates(p.a, p.b, p.M, p.J, p.m, th, p1, p2, c, cd), cd, c_ddot)


def state_from_velocities(p: CartParameters, x, y, theta, u, omega, c, c_dot):
    """The state vector for given position, forward speed ``u`` and heading rate ``omega``.

    Parameters
    ----------
    p : CartParameters
    x, y : float
        Lab position of the cart's centre of mass (L).
    theta : float
        Heading (rad, counter-clockwise from the lab x axis).
    u : float
        Forward speed of the cart's centre of mass (L/T).
    omega : float
        Heading rate (1/T).
    c, c_dot : float
        The mass's offset (L) and its rate (L/T).

    Returns
    -------
    numpy.ndarray
        ``(x, y, theta, p1, p2, c, c_dot)``, shape ``(7,)``.
    """
    p1, p2 = nonholonomic_momentum(p, u, omega, c, c_dot)
    return np.array([x, y, theta, p1, p2, c, c_dot], dtype=float)


def energy(p: CartParameters, u, theta_dot, c, c_dot):
    """Kinetic energy of cart and mass (M L^2/T^2), from the Lagrangian on the constraint.

    Body-frame velocity of the cart's centre of mass: (u, a theta'); of the mass:
    (u - c theta', (a+b) theta' + c').

    Parameters
    ----------
    p : CartParameters
    u : float or numpy.ndarray
        Forward speed of the cart's centre of mass (L/T).
    theta_dot : float or numpy.ndarray
        Heading rate (1/T).
    c, c_dot : float or numpy.ndarray
        The mass's offset (L) and its rate (L/T).

    Returns
    -------
    float or numpy.ndarray
        Kinetic energy (M L^2/T^2).
    """
    cart = 0.5 * p.M * (u * u + (p.a * theta_dot) ** 2) + 0.5 * p.J * theta_dot**2
    mass = 0.5 * p.m * ((u - c * theta_dot) ** 2 + ((p.a + p.b) * theta_dot + c_dot) ** 2)
    return cart + mass


def centre_of_mass_velocity(p: CartParameters, theta, u, theta_dot):
    """Lab velocity (x', y') of the cart's centre of mass (the reconstruction equation).

    Parameters
    ----------
    p : CartParameters
    theta : float or numpy.ndarray
        Heading (rad).
    u : float or numpy.ndarray
        Forward speed (L/T).
    theta_dot : float or numpy.ndarray
        Heading rate (1/T).

    Returns
    -------
    x_dot, y_dot : float or numpy.ndarray
        ``u cos(theta) - a theta' sin(theta)``, ``u sin(theta) + a theta' cos(theta)`` (L/T).
    """
    return _reconstruct(p.a, np.cos(theta), np.sin(theta), u, theta_dot)


def constraint_residual(p: CartParameters, theta, x_dot, y_dot, theta_dot):
    """Lateral velocity of the wheel contact, -sin(theta) x' + cos(theta) y' - a theta' (L/T).

    Zero on every admissible motion. The reduced integrator builds x', y' from the constraint,
    so there it checks the reconstruction; for the unreduced Lagrange-d'Alembert integrator it
    measures drift off the constraint.

    Parameters
    ----------
    p : CartParameters
    theta : float or numpy.ndarray
        Heading (rad).
    x_dot, y_dot : float or numpy.ndarray
        Lab velocity of the cart's centre of mass (L/T).
    theta_dot : float or numpy.ndarray
        Heading rate (1/T).

    Returns
    -------
    float or numpy.ndarray
        The residual (L/T).
    """
    return -np.sin(theta) * x_dot + np.cos(theta) * y_dot - p.a * theta_dot


def judicious_offset_estimate(p: CartParameters, theta0: float, theta_desired: float) -> float:
    """Linearised estimate of the initial mass offset c(0) that lets c and c' decay.

    From rest with c'(0) = 0 the angular momentum about the wheel starts at p1 = 0 and changes
    only at second order in the speed (p1' = -u P_lat), so B theta' + m (a+b) c' ~ 0 while the cart
    is slow: a heading change theta_desired - theta0 goes with an offset change -B/(m (a+b)) times
    it. For c to end at 0, c(0) ~ B (theta_desired - theta0) / (m (a+b)). A starting guess for the
    root finder only.

    Parameters
    ----------
    p : CartParameters
    theta0 : float
        Initial heading (rad).
    theta_desired : float
        Desired heading (rad).

    Returns
    -------
    float
        The estimate of c(0) (L); 0 when the mass does not turn the cart (``m = 0`` or ``a + b = 0``).
    """
    if p.m == 0 or p.a + p.b == 0:
        return 0.0
    return p.B * (theta_desired - theta0) / (p.m * (p.a + p.b))

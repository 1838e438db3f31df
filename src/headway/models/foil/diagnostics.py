"""What one foil state answers: its kinematics and its invariants, as output variables.

:func:`diagnostics` evaluates, for one state between events and the camber rate in force, every
per-sample output of a foil run that the physics defines (the driver adds the control's own
variables). The invariant checks are computed *independently* of the velocity solve of relation
(star), so a run can be judged by them:

* ``circulation_total``: the circulation around a circle enclosing body and wake, from the complex
  potential in the circle plane (``Re oint W' dsigma`` on ``|sigma| = 1.5 max |sigma_k|``): 0 by
  Kelvin's theorem (the bound circulation cancels the wake's);
* ``impulse_x, impulse_y, angular_impulse``: total linear (lab axes) and angular (about the lab
  origin) impulse from the far-field dipole and the Saffman/Kirchhoff integrals
  (:func:`~headway.models.foil.dynamics.independent_impulse`): constant along a run;
* ``energy``: kinetic energy of body and fluid while no vortex exists (NaN otherwise: a point
  vortex has infinite self-energy).

Frames: ``x, y`` is the lab position of the centroid, ``origin_x, origin_y`` that of the body
origin ``Z = 0``; ``u, v`` the velocity of ``Z = 0`` in body axes; ``omega`` the heading rate;
``speed`` the centroid's lab speed. Angles in rad, counter-clockwise.
"""
from __future__ import annotations

import math

import numpy as np

from . import kernels
from .dynamics import FoilModel, FoilState, body_velocity_of, centroid_velocity, independent_impulse, kinetic_energy
from .geometry import circle_nodes
from .potential import potential_derivative

__all__ = ["diagnostics", "circulation_total", "centroid", "DIAGNOSTIC_VARIABLES"]

#: The variables :func:`diagnostics` returns, in order.
DIAGNOSTIC_VARIABLES = (
    "x", "y", "theta", "camber", "camber_rate", "u", "v", "omega", "speed", "origin_x", "origin_y",
    "n_vortices", "n_removed", "circulation_total", "bound_circulation", "impulse_x", "impulse_y",
    "angular_impulse", "energy",
)


def centroid(model: FoilModel, state: FoilState) -> complex:
    """Lab position of the foil's centroid (complex, L).

    Parameters
    ----------
    model : FoilModel
    state : FoilState

    Returns
    -------
    complex
        ``x + i y`` of the centroid, lab frame (L).
    """
    return state.x0 + np.exp(1j * state.theta) * model.data(state.camber).centroid


def circulation_total(model: FoilModel, state: FoilState, U: complex, Omega: float, ring_nodes: int = 512) -> float:
    """Circulation around a circle enclosing body and wake (L^2/T): 0 by Kelvin's theorem.

    ``Re oint W'(sigma) dsigma`` on ``|sigma| = 1.5 max |sigma_k|`` of the body-motion potential
    and the vortices with their images (the shape-change potential carries no circulation).

    Parameters
    ----------
    model : FoilModel
    state : FoilState
    U : complex
        Velocity of ``Z = 0``, body axes (L/T).
    Omega : float
        Angular velocity (1/T).
    ring_nodes : int
        Quadrature nodes on the ring.

    Returns
    -------
    float
        The circulation (L^2/T); 0 without vortices.
    """
    if not state.sigma.size:
        return 0.0
    d = model.data(state.camber)
    ring = 1.5 * float(np.max(np.abs(state.sigma))) * circle_nodes(ring_nodes)
    dW = potential_derivative(d.shape, ring, U, Omega, 0.0)
    dW = dW + kernels.induced_dw(ring, state.sigma, state.gamma)
    return float(np.real(2 * np.pi * np.mean(dW * 1j * ring)))


def diagnostics(model: FoilModel, state: FoilState, camber_rate: float) -> dict[str, float]:
    """Every physical output variable of ``state`` under the camber rate ``camber_rate`` (L/T).

    Parameters
    ----------
    model : FoilModel
    state : FoilState
    camber_rate : float
        ``ds/dt`` (L/T).

    Returns
    -------
    dict of str -> float
        Keyed by :data:`DIAGNOSTIC_VARIABLES` (units: L, rad, L/T, 1/T, L^2/T for circulations,
        M L/T and M L^2/T for impulses with the density's mass unit, M L^2/T^2 for the energy;
        ``x, y`` the centroid, lab frame; ``u, v`` the body-axes velocity of ``Z = 0``).
    """
    st = state
    U, Om = body_velocity_of(model, st.x0, st.theta, st.camber, st.sigma, st.gamma, st.impulse,
                             st.angular_impulse, camber_rate)
    zc = centroid(model, st)
    P, L = independent_impulse(model, st, U, Om, camber_rate)
    if st.sigma.size:
        circ, energy = circulation_total(model, st, U, Om), math.nan
    else:
        circ, energy = 0.0, kinetic_energy(model, st.camber, U, Om, camber_rate)
    return dict(
        x=zc.real, y=zc.imag, theta=st.theta, camber=st.camber, camber_rate=camber_rate, u=U.real, v=U.imag,
        omega=Om, speed=abs(centroid_velocity(model, st.camber, U, Om, camber_rate)), origin_x=st.x0.real,
        origin_y=st.x0.imag, n_vortices=st.n_vortices, n_removed=st.n_removed, circulation_total=circ,
        bound_circulation=-float(np.sum(st.gamma)), impulse_x=P.real, impulse_y=P.imag, angular_impulse=L,
        energy=energy,
    )

"""Hydrodynamic loads on a foil whose motion and camber are prescribed, computed two ways.

The body's rigid motion and its camber are given functions of time (an external agent holds
them), the fluid is at rest at infinity, and the vortices shed from the trailing edge move
freely.  This module answers, for one state, the velocities of the vortices and the force,
moment and power of the fluid on the body, once from the **rate of change of the fluid
impulse** (and of the fluid energy) and once from the **pressure integral** around the body.

Frames and signs
----------------
Those of :mod:`headway.models.foil.dynamics`: lab point ``z = x0 + exp(i theta) Z``, ``U = u + i v``
the velocity of the body origin ``Z = 0`` in body axes, ``Omega = d theta/dt`` counter-clockwise,
camber ``s`` with rate ``s'``, circulation counter-clockwise positive.  "A body moving at ``W``
through fluid at rest" and "a body held in a free stream ``-W``" are the same flow seen from two
frames; this module works in the first (lab frame, fluid at rest at infinity), so a foil
advancing at the lab velocity ``W`` meets the free stream ``U_inf = -W``.

* ``force`` is the force of the fluid on the body, lab axes (M L/T^2 per unit span);
* ``moment`` is the moment of the fluid forces on the body about the body origin ``Z = 0``,
  counter-clockwise positive (M L^2/T^2); :meth:`Loads.moment_about` moves it to another point;
* ``power`` is the power the body puts **into the fluid** (M L^2/T^3): positive when the body
  works on the fluid.  For a rigid motion it is ``-(F . V_0 + M_0 Omega)`` (``V_0`` the lab
  velocity of ``Z = 0``); a camber change adds ``s' Q_f``, ``Q_f`` the generalised force the
  fluid opposes to the camber (the load the camber actuator pushes against).

Kinematics (:class:`Kinematics`) carry ``x0, theta, s``, their rates and their accelerations.
``dU`` is the rate of the body-axes components of ``U``; the lab acceleration of ``Z = 0`` is
``exp(i theta) (dU + i Omega U)``.

Route (a): the impulse rate, and the energy rate
------------------------------------------------
The fluid impulse (everything but the body's own momentum) is, in body axes about ``Z = 0``::

    I_f = M_a V + B_a s' + sum_k Gamma_k [Re p_k, Im p_k, l_k],     V = [u, v, Omega],

``M_a`` the added-mass tensor and ``B_a`` the fluid shape-change impulse (Kirchhoff integrals),
``p_k = -i rho r_c (sigma_k - 1/conj(sigma_k))`` and ``l_k`` the impulse and couple of vortex
``k`` with its image and its bound sheet (:func:`~headway.models.foil.impulse.vortex_unit_impulses`).
Body and fluid together gain the impulse the agent gives them; the body alone gains what the
agent and the fluid give it; so the fluid force on the body is ``F = -dP_f/dt`` and its moment
about the lab origin ``-dL_f/dt`` (Lamb, *Hydrodynamics*, Sec. 119-124 for the potential part;
Saffman, *Vortex Dynamics*, ch. 3, for the impulse of the vortices; the free vortices are
force-free because they move with the regularised local velocity).  In lab axes
``P_f = exp(i theta) P_b`` and ``L_f = L_b + Im(conj(x0) P_f)``, which gives::

    F   = -exp(i theta) (dP_b/dt + i Omega P_b),
    M_0 = -(dL_b/dt + Im(conj(U) P_b))                    (about Z = 0; the last term is Munk's),

with ``dI_f/dt = s' (dM_a/ds) V + M_a V' + s'^2 dB_a/ds + s'' B_a + sum_k Gamma_k d[p_k, l_k]/dt``,
the vortex terms differentiated along the circle-plane rates ``sigma_k'``.  Camber derivatives
of shape-only quantities are sixth-order central differences (step 2e-3).

The power of route (a) is the rate of change of the fluid's kinetic energy
``E_f = T_a + E_v`` (the fluid parts of :func:`~headway.models.foil.energy.energy_parts`):
``T_a = V.M_a V/2 + s' B_a.V + C_a s'^2/2`` differentiated in time, and the renormalised vortex
energy ``E_v = (rho/4 pi)[-sum_{j != k} G_j G_k log|s_j - s_k| + sum_{j,k} G_j G_k
log|s_j conj(s_k) - 1| + sum_k G_k^2 log|F'(s_k)|]`` (``G = Gamma``, ``s = sigma``) differentiated
along the vortex motion: ``dE_v/dt = sum_k 2 Re(D_k sigma_k') + s' (rho/4 pi) sum_k Gamma_k^2
Re(dF'/ds / F')(sigma_k)`` with ``D_k = -(i rho/2) Gamma_k A_k`` and ``A_k`` the vortex-induced,
Routh-corrected ``dW/dsigma`` at vortex ``k`` (its own logarithm left out).  In the circle plane
the vortex energy depends on the shape only through the Routh term.  For a frozen shape this
power equals ``-(F . V_0 + M_0 Omega)`` of the impulse rate: a check of one derivation by the
other (tested).

Route (b): the pressure integral
--------------------------------
Unsteady Bernoulli in the lab frame, zero at infinity, at the boundary point labelled ``sigma``
(as :func:`~headway.models.foil.energy.boundary_pressure`, with the prescribed accelerations in
place of those of the free body)::

    p = -rho [Re dW/dt|_sigma - Re(conj(q) v_b) + |q|^2/2],   conj(q) = W'(sigma)/F'(sigma),
    v_b = U + i Omega F(sigma) + s' dF/ds(sigma)                                 (body axes),

with ``dW/dt|_sigma = u' w_1 + v' w_2 + Omega' w_3 + s'' w_s + s' d/ds(u w_1 + v w_2 + Omega w_3
+ s' w_s) + sum_k Gamma_k dw_v/dt``.  The force, moment and power are the principal values

    F_p = i oint p dZ,   M_p = oint p d(|Z|^2/2),   P_p = oint p Im(conj(v_b) dZ)

(``-oint p n dl`` with ``n dl = -i dZ`` out of the body; trapezoid rule on nodes placed
symmetrically about the cusp pre-image, which integrates the odd ``1/eps`` pole of a violated
Kutta condition exactly), plus the **edge suction** ``F_e = pi rho K^2 / (2 |F''(sigma_T)|) e``
at the trailing point (``K`` the Kutta functional, ``e`` the outward cusp bisector), which pulls
the edge into the fluid: ``F = F_p + F_e``, ``M_0 = M_p + Im(conj(Z_T) F_e)``, and the power into
the fluid ``P = P_p - F_e . v_T`` (``v_T`` the edge velocity).  The suction is the classical
leading-edge suction of thin-aerofoil theory, here at a cusped trailing edge between releases;
its derivation is in :mod:`headway.models.foil.energy`.

Releases
--------
A vortex of circulation ``Gamma`` released at ``sigma_n`` appears in an instant: the fluid
impulse jumps by ``Gamma [p(sigma_n), l(sigma_n)]``, so the fluid gives the body the impulse
``J_a = -Gamma [p_n, l_n]`` (route (a), :func:`event_impulse`): an impulsive force, reported as
such and not smoothed (the time series are the smooth force between releases; the impulses are
summed separately, so the mean force over any window is exact).  The pressure route sees the
release as the impulse of the pressure ``-rho d phi/dt``, i.e. ``-(Lamb's boundary impulse of the
jump of phi)``, with the potential of the new vortex cut from the vortex to the trailing edge
(the shed sheet leaves the edge): ``J_b = i rho Gamma oint (Z - Z_T) phi_1' d alpha`` with
``phi_1'`` the boundary slip of the unit vortex and its image (:func:`pressure_release_impulse`).
The two differ by the momentum of the cut, ``J_a - J_b = i rho Gamma (Z_n - Z_T)`` (body axes;
angular, about ``Z = 0``: ``rho Gamma (|Z_n|^2 - |Z_T|^2)/2``), which vanishes with the release
offset.  The release impulses themselves vanish only like the square root of the offset (a
vortex near a cusp induces a bound sheet spread over the body), so their sum per unit time goes
to zero like the square root of the shedding interval (measured in docs/foil.md).

Shedding without a velocity jump
--------------------------------
The free body's release (:func:`~headway.models.foil.shedding.shed`) keeps the total impulse by a
jump of the body velocity; a prescribed body does not jump, the agent takes the impulse.  So the
Kutta strength here is that of :func:`~headway.models.foil.shedding.kutta_strength` without the
jump (``include_jump=False``), and the placement rules see that strength
(:func:`shed_prescribed`).  The state's ``impulse``, ``angular_impulse`` are kept equal to the total
impulse of body and fluid that makes relation (star) of :mod:`~headway.models.foil.dynamics`
return the prescribed velocity (:func:`with_prescribed_impulse`), so every function of a free
state (Kutta residual, energy, diagnostics) answers for the prescribed one.

Sources: the Kirchhoff/Kelvin impulse of a body and the force as its rate (Lamb, *Hydrodynamics*,
ch. VI); the impulse of vorticity and of point vortices near bodies (Saffman, *Vortex Dynamics*,
1992, ch. 3-4); the Routh-corrected energy (Routh 1881; Lin 1941); the Blasius force and the edge
suction of thin-aerofoil theory (Milne-Thomson, *Theoretical Aerodynamics*; Katz and Plotkin, *Low-
Speed Aerodynamics*, on the leading-edge suction).  Cited from memory; each formula was re-derived
here and the tests compare the two routes with each other and with closed forms.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from . import kernels
from .dynamics import FoilModel, FoilState
from .energy import (
    MAX_NODES,
    NODES_PER_GAP,
    boundary_node_count,
    boundary_nodes,
    shape_inertia,
    vortex_dw_dt,
    vortex_energy,
)
from .impulse import harmonic_extension, impulse_to_lab, vortex_unit_impulses
from .potential import rigid_potentials, shape_potential
from .shedding import PlacementContext, kutta_functional, kutta_residual, kutta_strength

__all__ = [
    "Kinematics",
    "Loads",
    "ReleaseEvent",
    "with_prescribed_impulse",
    "fluid_impulse",
    "vortex_rates",
    "impulse_loads",
    "fluid_energy",
    "fluid_energy_rate",
    "pressure_loads",
    "boundary_pressure",
    "event_impulse",
    "pressure_release_impulse",
    "release_energy",
    "shed_prescribed",
]

#: Step (L) of the camber finite differences of shape-only quantities (sixth order: error ~1e-12).
_H_S = 2e-3
_STENCIL = (-1.0 / 60, 3.0 / 20, -3.0 / 4, 0.0, 3.0 / 4, -3.0 / 20, 1.0 / 60)
#: Boundary nodes per unit of the smallest ``log|sigma_k|`` (trapezoid error ~ exp(-n log|sigma_k|)).
#: Strengths below this (L^2/T) are not released (the flow at the edge is already smooth).
_NO_SHEDDING = 1e-14


# --------------------------------------------------------------------------- kinematics
@dataclass(frozen=True)
class Kinematics:
    """The prescribed configuration of the body at one instant, with its rates and accelerations.

    Parameters
    ----------
    t : float
        Time (T).
    x0 : complex
        Lab position of the body origin ``Z = 0`` (L).
    theta : float
        Heading (rad, counter-clockwise; angle of the body +X axis, trailing to leading edge).
    camber : float
        Camber ``s`` (L).
    U : complex
        ``u + i v``: velocity of ``Z = 0`` in body axes (L/T).
    Omega : float
        ``d theta/dt`` (rad/T).
    camber_rate : float
        ``ds/dt`` (L/T).
    dU : complex
        Rate of the body-axes components of ``U`` (L/T^2); the lab acceleration of ``Z = 0`` is
        ``exp(i theta) (dU + i Omega U)``.
    dOmega : float
        ``d^2 theta/dt^2`` (rad/T^2).
    camber_acceleration : float
        ``d^2 s/dt^2`` (L/T^2).

    Attributes
    ----------
    V, dV : ndarray, shape (3,)
        ``[u, v, Omega]`` and the rates of its body-axes components.
    velocity : complex
        Lab velocity of ``Z = 0`` (L/T).
    """

    t: float
    x0: complex
    theta: float
    camber: float
    U: complex = 0j
    Omega: float = 0.0
    camber_rate: float = 0.0
    dU: complex = 0j
    dOmega: float = 0.0
    camber_acceleration: float = 0.0

    @classmethod
    def of_point(cls, t: float, z, dz, ddz, theta: float, dtheta: float, ddtheta: float, camber: float,
                 dcamber: float = 0.0, ddcamber: float = 0.0, point: complex = 0j) -> "Kinematics":
        """The kinematics from the lab motion of a body point (the pivot) and the heading.

        Parameters
        ----------
        t : float
            Time (T).
        z, dz, ddz : complex
            Lab position (L), velocity (L/T) and acceleration (L/T^2) of the body point ``point``.
        theta, dtheta, ddtheta : float
            Heading (rad), its rate and its acceleration.
        camber, dcamber, ddcamber : float
            Camber ``s`` and its first two derivatives.
        point : complex
            The body-frame position ``Z_p`` of the point whose motion is given (L); fixed in the
            body frame.

        Notes
        -----
        ``x0 = z - exp(i theta) Z_p``, ``dx0 = dz - i theta' exp(i theta) Z_p``,
        ``ddx0 = ddz - (i theta'' - theta'^2) exp(i theta) Z_p``; ``U = exp(-i theta) dx0``,
        ``dU = exp(-i theta) ddx0 - i Omega U``.

        Returns
        -------
        Kinematics
        """
        rot = complex(np.exp(1j * theta))
        zp = complex(point)
        x0 = complex(z) - rot * zp
        dx0 = complex(dz) - 1j * dtheta * rot * zp
        ddx0 = complex(ddz) - (1j * ddtheta - dtheta**2) * rot * zp
        U = dx0 / rot
        dU = ddx0 / rot - 1j * dtheta * U
        return cls(float(t), x0, float(theta), float(camber), U, float(dtheta), float(dcamber), dU,
                   float(ddtheta), float(ddcamber))

    @property
    def V(self) -> np.ndarray:
        """``[u, v, Omega]``."""
        return np.array([self.U.real, self.U.imag, self.Omega])

    @property
    def dV(self) -> np.ndarray:
        """``[u', v', Omega']`` (rates of the body-axes components)."""
        return np.array([self.dU.real, self.dU.imag, self.dOmega])

    @property
    def velocity(self) -> complex:
        """Lab velocity of ``Z = 0`` (L/T)."""
        return complex(np.exp(1j * self.theta) * self.U)

    def point_velocity(self, Z) -> complex:
        """Lab velocity of the body-frame point ``Z`` (fixed in the body frame; L/T).

        Parameters
        ----------
        Z : complex
            The point, body axes (L).

        Returns
        -------
        complex
            ``exp(i theta) (U + i Omega Z)`` (L/T).
        """
        return complex(np.exp(1j * self.theta) * (self.U + 1j * self.Omega * complex(Z)))


class Loads(NamedTuple):
    """The fluid's load on the body at one instant.

    Parameters
    ----------
    force : complex
        Force of the fluid on the body, lab axes (M L/T^2 per unit span).
    moment : float
        Its moment about the body origin ``Z = 0`` (M L^2/T^2), counter-clockwise positive.
    power : float
        Power the body puts into the fluid (M L^2/T^3); ``-(F . V_0 + M_0 Omega)`` for a rigid
        motion, plus ``camber_power`` while the camber changes.
    camber_power : float
        The camber change's share ``s' Q_f`` of ``power`` (M L^2/T^3).
    origin : complex
        Lab position of ``Z = 0`` (the point ``moment`` is about).
    """

    force: complex
    moment: float
    power: float
    camber_power: float
    origin: complex

    def moment_about(self, point: complex) -> float:
        """The moment about the lab point ``point``: ``M_0 - Im(conj(point - x0) F)``.

        Parameters
        ----------
        point : complex
            Lab position (L).

        Returns
        -------
        float
            Counter-clockwise positive (M L^2/T^2).
        """
        return float(self.moment - np.imag(np.conj(complex(point) - self.origin) * self.force))


# --------------------------------------------------------------------------- helpers
def _stencil(camber: float):
    return [camber + j * _H_S for j in range(-3, 4)]


def _d_ds(values):
    """Sixth-order central difference (per unit camber) of samples at the stencil's cambers."""
    return sum(c * v for c, v in zip(_STENCIL, values) if c) / _H_S


def _added(d) -> np.ndarray:
    """Added-mass tensor ``M_a`` (3x3, body axes, about ``Z = 0``) of a ShapeData."""
    K = d.kirchhoff[:, :3]
    return 0.5 * (K + K.T)


def _vortex_sums(shape, sigma, gamma, rho) -> np.ndarray:
    """``sum_k Gamma_k [Re p_k, Im p_k, l_k]`` (body axes, about ``Z = 0``)."""
    if sigma.size == 0:
        return np.zeros(3)
    p, l = vortex_unit_impulses(shape, sigma, rho=rho)
    return np.array([gamma @ p.real, gamma @ p.imag, gamma @ l])


def _shape_w(model: FoilModel, shape, sigma, derivative: bool):
    return shape_potential(shape, sigma, derivative, method=model.potential_method, n=model.nodes)


def _check_model(model: FoilModel):
    if model.blob or getattr(model, "viscosity", 0.0) or getattr(model, "core_radius", 0.0):
        raise ValueError("the loads are those of point vortices (no blob, no viscous cores): smoothed vortices "
                         "are not force-free, and the pressure route assumes they are")


# --------------------------------------------------------------------------- impulse
def with_prescribed_impulse(model: FoilModel, state: FoilState, kin: Kinematics) -> FoilState:
    """``state`` at the configuration of ``kin``, with the total impulse that gives its velocity.

    The body origin, heading and camber are set from ``kin``; ``impulse`` and
    ``angular_impulse`` (lab axes, about the lab origin) become ``M V + B s' + sum_k Gamma_k
    [p_k, l_k]`` of relation (star) (:mod:`~headway.models.foil.dynamics`), so that
    :func:`~headway.models.foil.dynamics.body_velocity_of` returns the prescribed ``(U, Omega)``
    and the functions of a free state (Kutta functional, energy, diagnostics) apply.

    Parameters
    ----------
    model : FoilModel
    state : FoilState
        Its wake is kept.
    kin : Kinematics
        The prescribed configuration and rates.

    Returns
    -------
    FoilState
    """
    d = model.data(kin.camber)
    tot = d.inertia @ kin.V + kin.camber_rate * d.shape_impulse + _vortex_sums(d.shape, state.sigma, state.gamma,
                                                                               model.rho)
    P, L = impulse_to_lab(complex(tot[0], tot[1]), float(tot[2]), kin.x0, kin.theta)
    return state.with_(t=kin.t, x0=kin.x0, theta=kin.theta, camber=kin.camber, impulse=P, angular_impulse=L)


def _fluid_impulse_body(model: FoilModel, state: FoilState, kin: Kinematics) -> np.ndarray:
    d = model.data(kin.camber)
    return (_added(d) @ kin.V + kin.camber_rate * d.kirchhoff[:, 3]
            + _vortex_sums(d.shape, state.sigma, state.gamma, model.rho))


def fluid_impulse(model: FoilModel, state: FoilState, kin: Kinematics):
    """Impulse of the fluid (everything but the body's own momentum), lab frame.

    ``M_a V + B_a s' + sum_k Gamma_k [p_k, l_k]`` (body axes, about ``Z = 0``; module docstring,
    route (a)), rotated to the lab axes and moved to the lab origin.

    Parameters
    ----------
    model : FoilModel
    state : FoilState
        The vortices (``sigma``, ``gamma``); the configuration is that of ``kin``.
    kin : Kinematics

    Returns
    -------
    P : complex
        Linear impulse, lab axes (M L/T).
    L : float
        Angular impulse about the lab origin (M L^2/T).
    """
    I = _fluid_impulse_body(model, state, kin)
    return impulse_to_lab(complex(I[0], I[1]), float(I[2]), kin.x0, kin.theta)


# --------------------------------------------------------------------------- vortices
class _Vortices(NamedTuple):
    q: np.ndarray          # absolute velocities, body axes
    dsigma: np.ndarray     # circle-plane rates
    induced: np.ndarray    # vortex-induced, Routh-corrected dW/dsigma at each vortex (A_k)


def _vortex_motion(model: FoilModel, state: FoilState, kin: Kinematics) -> _Vortices:
    s, g = state.sigma, state.gamma
    if s.size == 0:
        e = np.zeros(0, complex)
        return _Vortices(e, e, e)
    shape = model.data(kin.camber).shape
    dw = rigid_potentials(shape, s, derivative=True)
    dW = kin.U.real * dw[0] + kin.U.imag * dw[1] + kin.Omega * dw[2]
    if kin.camber_rate != 0.0:
        dW = dW + kin.camber_rate * _shape_w(model, shape, s, True)
    Fp = shape.dmap(s)
    induced = kernels.self_induced_dw(s, g, model.blob) + 0.25j * g / np.pi * shape.d2map(s) / Fp
    q = np.conj((dW + induced) / Fp)
    rel = q - (kin.U + 1j * kin.Omega * shape.map(s)) - kin.camber_rate * shape.dmap_ds(s)
    return _Vortices(q, rel / Fp, induced)


def vortex_rates(model: FoilModel, state: FoilState, kin: Kinematics):
    """Routh-corrected velocities of the free vortices around the prescribed body.

    ``conj(q_k) = [W~_k'(sigma_k) + (i Gamma_k / 4 pi) F''(sigma_k)/F'(sigma_k)] / F'(sigma_k)``
    with ``W~_k`` the complex potential of the prescribed body motion, the shape change and every
    vortex and image but vortex ``k``'s own logarithm (as
    :func:`~headway.models.foil.potential.vortex_velocities`, with the compiled sums), and the
    circle-plane rates ``sigma_k' = [q_k - (U + i Omega Z_k) - s' dF/ds(sigma_k)] / F'(sigma_k)``.

    Parameters
    ----------
    model : FoilModel
    state : FoilState
        The vortices.
    kin : Kinematics
        The body's prescribed motion.

    Returns
    -------
    q : ndarray of complex, shape (N,)
        Absolute velocities, body axes (L/T); lab: ``exp(i theta) q``.
    dsigma : ndarray of complex, shape (N,)
        Circle-plane rates (1/T).
    """
    v = _vortex_motion(model, state, kin)
    return v.q, v.dsigma


# --------------------------------------------------------------------------- route (a)
def _vortex_impulse_rate(model: FoilModel, kin: Kinematics, sigma, gamma, dsigma) -> np.ndarray:
    """``d/dt sum_k Gamma_k [Re p_k, Im p_k, l_k]`` along the motion (body axes, about ``Z = 0``)."""
    if sigma.size == 0:
        return np.zeros(3)
    rho, sd = model.rho, kin.camber_rate
    shape = model.data(kin.camber).shape
    r = shape.r_c
    dp = -1j * rho * (sd * shape.dr_c * (sigma - 1.0 / np.conj(sigma))
                      + r * (dsigma + np.conj(dsigma) / np.conj(sigma) ** 2))
    F = shape.map(sigma)
    dF = shape.dmap(sigma) * dsigma + sd * shape.dmap_ds(sigma)
    dG = 1j * rigid_potentials(shape, sigma, derivative=True)[2]  # H = d0 + 2 Re G, G = i w3
    dH = 2.0 * np.real(dG * dsigma)
    if sd != 0.0:
        dH = dH + sd * _d_ds([harmonic_extension(model.data(c).shape, sigma) for c in _stencil(kin.camber)])
    dl = -0.5 * rho * (2.0 * np.real(np.conj(F) * dF) - dH)
    return np.array([gamma @ dp.real, gamma @ dp.imag, gamma @ dl])


def _shape_rates(model: FoilModel, kin: Kinematics):
    """``dM_a/ds``, ``dB_a/ds``, ``dC_a/ds`` (per unit camber)."""
    data = [model.data(c) for c in _stencil(kin.camber)]
    dMa = _d_ds([_added(x) for x in data])
    dBa = _d_ds([x.kirchhoff[:, 3] for x in data])
    dCa = _d_ds([_fluid_shape_inertia(model, c) for c in _stencil(kin.camber)])
    return dMa, dBa, dCa


def _fluid_shape_inertia(model: FoilModel, camber: float) -> float:
    """``C_a``: fluid kinetic energy of the unit shape change per ``s'^2/2`` (M)."""
    d = model.data(camber)
    return shape_inertia(model, camber) - d.mass * abs(d.centroid_rate) ** 2


def impulse_loads(model: FoilModel, state: FoilState, kin: Kinematics) -> Loads:
    """Force and moment on the body from the rate of the fluid impulse; power from the energy rate.

    ``F = -exp(i theta)(dP_b/dt + i Omega P_b)``, ``M_0 = -(dL_b/dt + Im(conj(U) P_b))`` with
    ``[P_b, L_b]`` the fluid impulse of :func:`fluid_impulse` in body axes, differentiated along
    the prescribed motion and the vortex motion of :func:`vortex_rates`; the power is
    ``dE_f/dt`` of :func:`fluid_energy` along the same motion (module docstring, route (a)).
    Smooth part only: a release is an impulse (:func:`event_impulse`).

    Parameters
    ----------
    model : FoilModel
        Point vortices (``blob = 0``).
    state : FoilState
        Vortices; the configuration is that of ``kin``.
    kin : Kinematics

    Returns
    -------
    Loads
    """
    _check_model(model)
    d = model.data(kin.camber)
    V, dV, sd, sdd = kin.V, kin.dV, kin.camber_rate, kin.camber_acceleration
    Ma, Ba = _added(d), d.kirchhoff[:, 3]
    vort = _vortex_motion(model, state, kin)
    I = _fluid_impulse_body(model, state, kin)
    dI = Ma @ dV + sdd * Ba + _vortex_impulse_rate(model, kin, state.sigma, state.gamma, vort.dsigma)
    dT = V @ Ma @ dV + sdd * (Ba @ V) + sd * (Ba @ dV)
    if sd != 0.0:
        dMa, dBa, dCa = _shape_rates(model, kin)
        Ca = _fluid_shape_inertia(model, kin.camber)
        dI = dI + sd * (dMa @ V) + sd**2 * dBa
        dT = dT + 0.5 * sd * (V @ dMa @ V) + sd**2 * (dBa @ V) + Ca * sd * sdd + 0.5 * sd**3 * dCa
    Pb = complex(I[0], I[1])
    dPb = complex(dI[0], dI[1])
    force = complex(-np.exp(1j * kin.theta) * (dPb + 1j * kin.Omega * Pb))
    moment = float(-(dI[2] + np.imag(np.conj(kin.U) * Pb)))
    power = float(dT + _vortex_energy_rate(model, state, kin, vort))
    rigid = -(float(np.real(np.conj(force) * kin.velocity)) + moment * kin.Omega)
    return Loads(force, moment, power, power - rigid, kin.x0)


def _vortex_energy_rate(model: FoilModel, state: FoilState, kin: Kinematics, vort: _Vortices) -> float:
    """``dE_v/dt`` of the renormalised vortex energy along the motion (module docstring)."""
    s, g = state.sigma, state.gamma
    if s.size == 0:
        return 0.0
    rho = model.rho
    D = -0.5j * rho * g * vort.induced
    rate = float(np.sum(2.0 * np.real(D * vort.dsigma)))
    if kin.camber_rate != 0.0:
        shape = model.data(kin.camber).shape
        zeta = shape.zeta(s)
        a2, r = shape.a**2, shape.r_c
        # d/dsigma of dF/ds = (zeta_c' + sigma r_c')(1 - a^2/zeta^2) + 2 a a'/zeta
        dFs = (shape.dr_c * (1.0 - a2 / zeta**2) + (shape.dzeta_c + s * shape.dr_c) * 2.0 * a2 * r / zeta**3
               - 2.0 * shape.a * shape.da * r / zeta**2)
        rate += kin.camber_rate * rho / (4.0 * math.pi) * float(np.sum(g**2 * np.real(dFs / shape.dmap(s))))
    return rate


def fluid_energy(model: FoilModel, state: FoilState, kin: Kinematics) -> float:
    """Kinetic energy of the fluid (M L^2/T^2 per unit span), renormalised for the point vortices.

    ``T_a + E_v``: ``T_a = V.M_a V/2 + s' B_a.V + C_a s'^2/2`` (the body-motion and shape-change
    flows) and the vortex energy of :func:`~headway.models.foil.energy.vortex_energy`; no cross
    term (module docstring of :mod:`~headway.models.foil.energy`).  Its rate between releases is
    the power of route (a).

    Parameters
    ----------
    model : FoilModel
    state : FoilState
    kin : Kinematics

    Returns
    -------
    float
    """
    d = model.data(kin.camber)
    V, sd = kin.V, kin.camber_rate
    T = 0.5 * V @ _added(d) @ V + sd * (d.kirchhoff[:, 3] @ V) + 0.5 * _fluid_shape_inertia(model, kin.camber) * sd**2
    return float(T + vortex_energy(model, state.with_(camber=kin.camber)))


def fluid_energy_rate(model: FoilModel, state: FoilState, kin: Kinematics) -> float:
    """``dE_f/dt`` (M L^2/T^3): the power the body puts into the fluid by route (a).

    Parameters
    ----------
    model : FoilModel
    state : FoilState
    kin : Kinematics

    Returns
    -------
    float
    """
    return impulse_loads(model, state, kin).power


# --------------------------------------------------------------------------- route (b)
class _Boundary(NamedTuple):
    sigma: np.ndarray
    p: np.ndarray
    dZ: np.ndarray       # dZ/dalpha at the nodes
    vb: np.ndarray       # boundary velocity, body axes
    dW_T: complex        # dW/dsigma at the cusp pre-image


def _boundary(model: FoilModel, state: FoilState, kin: Kinematics, sigma=None, nodes=None) -> _Boundary:
    d = model.data(kin.camber)
    shape = d.shape
    U, Om, sd = kin.U, kin.Omega, kin.camber_rate
    if sigma is None:
        sigma = boundary_nodes(model, d, boundary_node_count(model, state, nodes))
    sigma = np.asarray(sigma, dtype=complex)
    vs, g = state.sigma, state.gamma
    w = rigid_potentials(shape, sigma)
    dw = rigid_potentials(shape, sigma, derivative=True)
    dW = U.real * dw[0] + U.imag * dw[1] + Om * dw[2]
    Wt = kin.dU.real * w[0] + kin.dU.imag * w[1] + kin.dOmega * w[2]
    if sd != 0.0 or kin.camber_acceleration != 0.0:
        dW = dW + sd * _shape_w(model, shape, sigma, True)
        Wt = Wt + kin.camber_acceleration * _shape_w(model, shape, sigma, False)
    if sd != 0.0:
        vals = []
        for c in _stencil(kin.camber):
            sh = model.data(c).shape
            wc = rigid_potentials(sh, sigma)
            vals.append(U.real * wc[0] + U.imag * wc[1] + Om * wc[2] + sd * _shape_w(model, sh, sigma, False))
        Wt = Wt + sd * _d_ds(vals)
    if vs.size:
        dW = dW + kernels.induced_dw(sigma, vs, g)
        Wt = Wt + vortex_dw_dt(sigma, vs, g, _vortex_motion(model, state, kin).dsigma)
    Fp = shape.dmap(sigma)
    vb = U + 1j * Om * shape.map(sigma) + sd * shape.dmap_ds(sigma)
    qbar = dW / Fp
    p = -model.rho * (np.real(Wt) - np.real(qbar * vb) + 0.5 * np.abs(qbar) ** 2)
    dW_T = complex("nan")
    if model.family != "circle":
        dW_T = complex(U.real * d.dw_T[0] + U.imag * d.dw_T[1] + Om * d.dw_T[2] + sd * d.dw_T[3])
        if vs.size:
            dW_T += complex(kernels.induced_dw(np.array([d.sigma_T]), vs, g)[0])
    return _Boundary(sigma, p, 1j * sigma * Fp, vb, dW_T)


def boundary_pressure(model: FoilModel, state: FoilState, kin: Kinematics, sigma) -> np.ndarray:
    """Pressure on the boundary points ``sigma`` (``|sigma| = 1``) of the prescribed body (M/T^2).

    Unsteady Bernoulli in the lab frame, zero at infinity (module docstring, route (b)); singular
    at the cusp while the Kutta condition is violated.

    Parameters
    ----------
    model : FoilModel
    state : FoilState
    kin : Kinematics
    sigma : array_like of complex
        Boundary points.

    Returns
    -------
    ndarray of float, shape of ``sigma``
    """
    return _boundary(model, state, kin, sigma=sigma).p


def pressure_loads(model: FoilModel, state: FoilState, kin: Kinematics, *, nodes: int | None = None) -> Loads:
    """Force, moment and power on the body from the pressure integral and the edge suction.

    Parameters
    ----------
    model : FoilModel
        Point vortices (``blob = 0``).
    state : FoilState
        Vortices; the configuration is that of ``kin``.
    kin : Kinematics
    nodes : int, optional
        Boundary nodes (default: ``max(model.nodes, 256)``, more when a vortex is near the body so
        that the trapezoid error ``~exp(-n min log|sigma_k|)`` stays at round-off; at most 262144).

    Returns
    -------
    Loads
        ``power = P_p - F_e . v_T`` (module docstring, route (b)), ``camber_power`` its share from
        the boundary's deformation velocity ``s' dF/ds``.
    """
    _check_model(model)
    d = model.data(kin.camber)
    shape = d.shape
    bd = _boundary(model, state, kin, nodes=nodes)
    w = 2.0 * math.pi / bd.sigma.size
    Z = shape.map(bd.sigma)
    Fb = complex(1j * np.sum(bd.p * bd.dZ) * w)
    M0 = float(np.sum(bd.p * np.real(np.conj(Z) * bd.dZ)) * w)
    P = float(np.sum(bd.p * np.imag(np.conj(bd.vb) * bd.dZ)) * w)
    Pc = 0.0
    if kin.camber_rate != 0.0:
        Pc = float(kin.camber_rate * np.sum(bd.p * np.imag(np.conj(shape.dmap_ds(bd.sigma)) * bd.dZ)) * w)
    if model.family != "circle":
        sT = d.sigma_T
        K = float(np.real(1j * sT * bd.dW_T))
        b = complex(shape.d2map(sT)) * sT**2
        Fe = math.pi * model.rho * K**2 / (2.0 * abs(b)) * b / abs(b)
        ZT = complex(shape.map(sT))
        dFT = complex(shape.dmap_ds(sT))
        vT = kin.U + 1j * kin.Omega * ZT + kin.camber_rate * dFT
        Fb += Fe
        M0 += float(np.imag(np.conj(ZT) * Fe))
        P -= float(np.real(np.conj(Fe) * vT))
        Pc -= float(kin.camber_rate * np.real(np.conj(Fe) * dFT))
    return Loads(complex(np.exp(1j * kin.theta) * Fb), M0, P, Pc, kin.x0)


# --------------------------------------------------------------------------- events
def event_impulse(model: FoilModel, before: FoilState, after: FoilState, kin: Kinematics):
    """Impulse the fluid gives the body at an event that changes the wake (route (a)).

    ``-(I_f(after) - I_f(before))`` at the unchanged configuration ``kin``: for a release
    ``-Gamma [p_n, l_n]``; also exact for a removal or an amalgamation.

    Parameters
    ----------
    model : FoilModel
    before, after : FoilState
        The wake before and after the event.
    kin : Kinematics
        The configuration at the event.

    Returns
    -------
    J : complex
        Linear impulse, lab axes (M L/T).
    H : float
        Angular impulse about the body origin ``Z = 0`` (M L^2/T).
    """
    dI = _fluid_impulse_body(model, after, kin) - _fluid_impulse_body(model, before, kin)
    return complex(-np.exp(1j * kin.theta) * complex(dI[0], dI[1])), float(-dI[2])


def pressure_release_impulse(model: FoilModel, kin: Kinematics, sigma_new: complex, gamma: float, *,
                             nodes: int | None = None):
    """Impulse of the pressure on the body when a vortex appears at ``sigma_new`` (route (b)).

    The jump of the potential on the body is that of the new vortex and its image, ``Gamma
    phi_1``, cut from the vortex to the trailing edge; the impulse of ``p = -rho d phi/dt`` is then
    ``J = -i rho Gamma oint phi_1 dZ = i rho Gamma oint (Z - Z_T) phi_1' d alpha`` and about
    ``Z = 0`` ``H = rho Gamma oint (|Z|^2 - |Z_T|^2)/2 phi_1' d alpha`` (by parts: ``phi_1`` jumps by
    ``-1`` at the edge, ``phi_1' = Re(i sigma dw_v/dsigma)`` is the smooth boundary slip).  It differs
    from :func:`event_impulse` by ``i rho Gamma (Z_n - Z_T)`` (body axes), the momentum of the cut,
    and in its angular part by ``rho Gamma (|Z_n|^2 - |Z_T|^2)/2``.

    Parameters
    ----------
    model : FoilModel
    kin : Kinematics
        The configuration at the release.
    sigma_new : complex
        Circle-plane position of the new vortex.
    gamma : float
        Its circulation (L^2/T).
    nodes : int, optional
        Boundary nodes (default: at least 1024, and enough that the trapezoid error
        ``~exp(-n log|sigma_new|)`` of the slip's peak stays at round-off).

    Returns
    -------
    J : complex
        Linear impulse, lab axes (M L/T).
    H : float
        Angular impulse about the body origin ``Z = 0`` (M L^2/T).
    """
    d = model.data(kin.camber)
    shape = d.shape
    if nodes is None:
        want = NODES_PER_GAP / max(math.log(abs(complex(sigma_new))), 1e-300)
        nodes = max(1024, int(2 ** math.ceil(math.log2(min(want, MAX_NODES)))))
    sigma = boundary_nodes(model, d, int(nodes))
    slip = np.real(1j * sigma * kernels.induced_dw(sigma, np.array([complex(sigma_new)]), np.array([1.0])))
    Z = shape.map(sigma)
    ZT = shape.Z_T
    w = 2.0 * math.pi / sigma.size
    J = 1j * model.rho * gamma * np.sum((Z - ZT) * slip) * w
    H = model.rho * gamma * np.sum(0.5 * (np.abs(Z) ** 2 - abs(ZT) ** 2) * slip) * w
    return complex(np.exp(1j * kin.theta) * J), float(H)


def release_energy(model: FoilModel, state: FoilState, camber: float, sigma_new: complex, gamma: float) -> float:
    """Jump of the fluid energy when a vortex ``gamma`` appears at ``sigma_new`` (M L^2/T^2).

    With the body's velocity held only the vortex energy changes, by the new vortex's interaction
    with every other vortex and image and by its own image and Routh term: with the renormalised
    energy written ``(rho/4 pi)[-sum_{j != k} G_j G_k log|s_j - s_k| + sum_{j,k} G_j G_k
    log|s_j conj(s_k) - 1| + sum_k G_k^2 log|F'(s_k)|]`` (``G = Gamma``, ``s = sigma``; equal to
    :func:`~headway.models.foil.energy.vortex_energy`), the jump is ``(rho/4 pi)[2 G_n sum_k G_k
    (log|s_n conj(s_k) - 1| - log|s_n - s_k|) + G_n^2 (log(|s_n|^2 - 1) + log|F'(s_n)|)]``, O(N).

    Parameters
    ----------
    model : FoilModel
    state : FoilState
        The vortices before the release.
    camber : float
        The camber at the release (L).
    sigma_new : complex
        Circle-plane position of the new vortex, ``|sigma_new| > 1``.
    gamma : float
        Its circulation (L^2/T).

    Returns
    -------
    float
    """
    s, g = state.sigma, state.gamma
    sn, gn = complex(sigma_new), float(gamma)
    shape = model.data(camber).shape
    inter = 0.0
    if s.size:
        inter = 2.0 * gn * float(g @ (np.log(np.abs(sn * np.conj(s) - 1.0)) - np.log(np.abs(sn - s))))
    own = gn**2 * (math.log(abs(sn) ** 2 - 1.0) + math.log(abs(complex(shape.dmap(sn)))))
    return float(model.rho / (4.0 * math.pi) * (inter + own))


class ReleaseEvent(NamedTuple):
    """Record of one release from a prescribed body.

    Parameters
    ----------
    t : float
        Time of the release (T).
    sigma : complex
        Circle-plane release point.
    gamma : float
        Circulation (L^2/T, counter-clockwise positive; 0: nothing released).
    residual : float
        Kutta residual just after the release (L/T).
    impulse : complex
        Impulse the fluid gives the body, route (a) (lab axes, M L/T).
    angular_impulse : float
        Its angular part about ``Z = 0`` (M L^2/T).
    pressure_impulse : complex
        The same from the pressure, route (b).
    pressure_angular_impulse : float
        Its angular part about ``Z = 0``, route (b).
    energy : float
        Jump of the fluid energy (:func:`release_energy`; M L^2/T^2).
    """

    t: float
    sigma: complex
    gamma: float
    residual: float
    impulse: complex
    angular_impulse: float
    pressure_impulse: complex
    pressure_angular_impulse: float
    energy: float = 0.0


@dataclass(frozen=True)
class _PrescribedContext(PlacementContext):
    """A placement context whose candidate strength has no body-velocity jump (prescribed body).

    ``kutta0`` is the Kutta functional of the state; with the body velocity held it does not
    depend on the candidate, so a fixed-point placement evaluates only the new vortex's own term.
    """

    kutta0: float = math.nan

    def strength(self, sigma_new: complex) -> float:
        """Kutta strength of a vortex released at ``sigma_new`` with the body velocity held:
        ``-K0 / Re(i sigma_T dw_v/dsigma(sigma_T))`` (as ``kutta_strength(..., include_jump=False)``)."""
        sT = self.sigma_T
        sn = complex(sigma_new)
        unit = (-0.5j / math.pi) * (1.0 / (sT - sn) - 1.0 / (sT - 1.0 / sn.conjugate()))
        k1 = float(np.real(1j * sT * unit))
        if k1 == 0.0 or not math.isfinite(k1):
            raise FloatingPointError(f"the release point {sigma_new!r} has no influence on the Kutta condition")
        return -self.kutta0 / k1


def _previous(model: FoilModel, state: FoilState):
    if state.n_shed == 0 or state.ids.size == 0 or state.ids[-1] != state.n_shed - 1:
        return None
    return complex(model.data(state.camber).shape.map(state.sigma[-1]))


def shed_prescribed(model: FoilModel, state: FoilState, kin: Kinematics, placement, interval: float):
    """Release one vortex from the trailing edge of a prescribed body.

    The vortex is placed by ``placement`` (a rule of
    :data:`~headway.models.foil.shedding.PLACEMENTS`, which sees candidate strengths without a
    velocity jump), its strength makes the flow at the cusp finite with the body velocity held
    (:func:`~headway.models.foil.shedding.kutta_strength` with ``include_jump=False``), and the
    state's total impulse is updated to the held velocity (:func:`with_prescribed_impulse`).

    Parameters
    ----------
    model : FoilModel
    state : FoilState
        The state just before the release.
    kin : Kinematics
        The prescribed configuration at the release.
    placement : callable ``(PlacementContext) -> complex``
    interval : float
        Shedding interval (T).

    Returns
    -------
    FoilState
        With the new vortex last (unchanged when the Kutta strength is below 1e-14).
    ReleaseEvent
    """
    _check_model(model)
    state = with_prescribed_impulse(model, state, kin)
    ctx = _PrescribedContext(model, state, kin.camber_rate, interval, _previous(model, state),
                             kutta_functional(model, state, kin.camber_rate))
    sigma_new = complex(placement(ctx))
    if not (math.isfinite(abs(sigma_new)) and abs(sigma_new) > 1.0 + 1e-9):
        raise FloatingPointError(f"release point {sigma_new!r} is not in the fluid")
    sol = kutta_strength(model, state, kin.camber_rate, sigma_new, include_jump=False)
    if abs(sol.gamma) < _NO_SHEDDING:
        return state, ReleaseEvent(kin.t, sigma_new, 0.0, kutta_residual(model, state, kin.camber_rate), 0j, 0.0,
                                   0j, 0.0)
    births = getattr(state, "births", None)  # release times, where the state tracks them
    tracked = {"births": np.append(births, kin.t)} if births is not None and births.size == state.sigma.size else {}
    new = state.with_(sigma=np.append(state.sigma, sigma_new), gamma=np.append(state.gamma, sol.gamma),
                      ids=np.append(state.ids, state.n_shed).astype(int), n_shed=state.n_shed + 1, **tracked)
    new = with_prescribed_impulse(model, new, kin)
    J, H = event_impulse(model, state, new, kin)
    Jp, Hp = pressure_release_impulse(model, kin, sigma_new, sol.gamma)
    res = kutta_residual(model, new, kin.camber_rate)
    E = release_energy(model, state, kin.camber, sigma_new, sol.gamma)
    return new, ReleaseEvent(kin.t, sigma_new, sol.gamma, res, J, H, Jp, Hp, E)

"""Energy budget of the ideal foil: renormalised energy, actuator power, event jumps.

Everything here is a pure function of a :class:`~headway.models.foil.dynamics.FoilState`, the
camber rate ``ds/dt`` in force and, for the power, the camber acceleration ``d2s/dt2``.
Conventions are those of :mod:`headway.models.foil.dynamics`: body axes ``Z``, circle plane
``sigma`` (body ``|sigma| = 1``), ``W(sigma)`` the complex potential of the absolute flow,
``V = [u, v, Omega]`` the velocity of ``Z = 0`` in body axes and the heading rate, circulation
counter-clockwise positive.  Units: lengths ``L`` in the model's length unit (``r_c = 1`` for the
default foil), time ``T``, density ``rho`` (``M/L^2``); energy ``M L^2/T^2`` per unit depth,
power ``M L^2/T^3``, generalised camber force ``M L/T^2`` (per unit camber length).

With viscous cores (:mod:`~headway.models.foil.cores`) the vortex energy gains the cores' pair
smoothing and self-energies, and between events ``dE/dt = shape_power + viscous_power``
(:func:`viscous_power`, the wake's dissipation).

1. The energy (:func:`energy`)
------------------------------
Body plus fluid, ``E = T(V, s') + E_v``:

* ``T = V.M V / 2 + s' B.V + C s'^2 / 2`` with ``M = M_a + M_b``, ``B = B_a + B_b`` the matrices
  of relation (star) (so that ``dT/dV`` is exactly the impulse that (star) conserves) and
  ``C = C_a + C_b``: ``C_a = pi rho sum_k k |c_k|^2`` the fluid kinetic energy of the unit shape
  potential ``w_s = sum c_k sigma^-k`` (its Dirichlet integral, conformally invariant, computed
  in the circle plane), ``C_b = m |dZ_c/ds|^2``.  The body part is ``m |v_c|^2/2 + I_c Omega^2/2
  + h_int Omega s'`` (the mean-axis body of ``dynamics.kinetic_energy``; the energy of the
  interior deformation about the mean axes, a function ``K(s) s'^2/2`` that the model leaves
  open, is excluded from the energy *and* from the power, so it cancels from the budget).
* ``E_v = (rho/2) [sum_k Gamma_k psi~_k + sum_k Gamma_k^2 log|F'(sigma_k)|/(2 pi)
  - psi_b sum_k Gamma_k]`` the renormalised energy of the vortex flow (vortices, images, bound
  circulation ``-sum Gamma``; ``psi~_k`` the stream function at vortex ``k`` of everything but
  its own logarithm, ``psi_b = -sum Gamma_k log|sigma_k| / 2 pi`` the constant stream function on
  the body), exactly as :func:`~headway.models.foil.dynamics.hamiltonian`.  From the identity
  ``int |grad psi|^2 = sum Gamma_k psi(sigma_k) + psi_b Gamma_body`` with each vortex's infinite
  self-energy removed in the *physical* plane: ``log|F'(sigma_k)|`` is the Routh term (Routh
  1881; C. C. Lin, PNAS 27, 1941), which turns the circle-plane regular part into the physical
  one.  The removed self-energy is ``(rho Gamma_k^2 / 4 pi) log(1/delta)`` for a core of radius
  ``delta`` measured in the length unit (plus a core-model constant); changing the unit to
  ``l`` changes ``E`` by ``(rho / 4 pi) log(l) sum Gamma_k^2``, a constant between events but a
  part of every release and removal jump.
* No cross terms between the vortex flow and the body-motion or shape-change flows:
  ``int grad(phi_j) . u_v dA = oint phi_j (u_v . n) dl = 0`` for every single-valued decaying
  ``phi_j`` (``u_v`` has no normal velocity on the body and decays like ``1/r^2`` because each
  vortex comes with its image; ``phi_s`` is single-valued outside the body, its logarithm's cut
  lies inside, and decays like ``1/r`` because the area is preserved).  Tested numerically too.

For no vortices ``E`` equals :func:`~headway.models.foil.dynamics.kinetic_energy` (for
``h_int = 0``, which that function assumes); for a frozen shape it equals
:func:`~headway.models.foil.dynamics.hamiltonian`.  It is finite at all times, also while the
Kutta condition is violated (the edge velocity ~ ``r^-1/2`` has an integrable energy density).

2. The actuator power (:func:`shape_power`), independent of ``E``
-----------------------------------------------------------------
The actuator is the generalised force ``Q`` conjugate to the camber, internal to the body (no
net force or torque), so its power is ``P = Q s'``.  Lagrange's equation for the camber of the
body alone, with the fluid's generalised force on the camber as an external force, gives

    Q = Q_b + Q_p + Q_e,

* ``Q_b = d/dt (dT_b/ds') - dT_b/ds = B_b.V' + C_b s'' + (s'^2/2) dC_b/ds - V.(dM_b/ds) V / 2``
  (``T_b = V.M_b V/2 + s' B_b.V + C_b s'^2/2``, reduced velocities: the camber equation has no
  gyroscopic terms; the ``s' (dB_b/ds).V`` terms cancel);
* ``Q_p = PV oint p (dF/ds . n) dl``: the pressure on the boundary (``n`` out of the body; the
  boundary point ``sigma`` moves by ``dF/ds`` per unit camber) that the actuator pushes against.
  Unsteady Bernoulli in the lab frame with the fluid at rest at infinity,
  ``p = -rho [d phi/dt|_lab + |q|^2/2]``, where at a boundary point

      d phi/dt|_lab = Re dW/dt|_sigma - Re(conj(q) v_b),   conj(q) = W'(sigma)/F'(sigma),
      v_b = U + i Omega F(sigma) + s' dF/ds(sigma)                 (body axes),

  (a fixed lab point moves through the circle plane at ``-v_b/F'``), and ``dW/dt|_sigma`` is
  ``u' w_1 + v' w_2 + Omega' w_3 + s'' w_s + s' (u dw_1/ds + v dw_2/ds + Omega dw_3/ds +
  s' dw_s/ds)|_sigma + sum_k Gamma_k dw_v/dt`` with ``dw_v/dt = -(i/2 pi)[-sigma_k'/(sigma -
  sigma_k) + sigma*_k'/(sigma - sigma*_k)]``, ``sigma*_k = 1/conj(sigma_k)`` (the analytic
  time derivative is single-valued although ``phi`` is not).  ``V'`` comes from differentiating
  (star) in time (:func:`body_acceleration`).  The constant of Bernoulli drops out (``dA/ds = 0``).
  While the Kutta condition does not hold, ``p ~ -1/eps^2`` at the cusp (``eps`` the circle-plane
  angle from the cusp pre-image) and the integrand is ``~ c/eps``, odd: the integral is a
  principal value, evaluated by the trapezoid rule on nodes placed symmetrically about the cusp
  (``sigma_T exp(i (j + 1/2) 2 pi / n)``), which integrates the odd pole exactly and the
  analytic remainder spectrally.
* ``Q_e = -F_e . dF/ds(sigma_T)``: the **edge suction**.  The principal value misses what the
  singular edge flow ``dw/dZ ~ c0 (Z - Z_T)^-1/2`` does at the tip: a small circle about the tip
  carries a finite momentum flux, the force ``F_e`` with
  ``conj(F_e) = (i rho/2) oint (dw/dZ)^2 dZ = -pi rho A^2 / (2 F''(sigma_T))``,
  ``A = W'(sigma_T)``; with ``K = Re(i sigma_T A)`` (the Kutta functional) this is
  ``F_e = pi rho K^2 / (2 |F''(sigma_T)|) e``, along the outward cusp bisector ``e`` (a suction:
  it pulls the edge into the fluid).  The same circle, moving with the edge velocity ``v_T``,
  carries the fluid energy flux ``oint [(e + p) u.n - e v_T.n] dl`` (``e = rho |u|^2/2``, ``n``
  out of the circle) with ``e + p = -rho d phi/dt ~ rho v_T.u`` near the moving singularity,
  which is ``-F_e . v_T``: ``F_e`` acts on the body like a force at its tip, and
  ``dT_fluid/dt = PV oint p v_n dl - F_e . v_T``.  This is the classical leading-edge suction of thin-aerofoil theory, here at a cusped
  trailing edge whose Kutta condition is violated between releases.  Relation (star) conserves
  the impulse whose rate is the far-field (Blasius) force, which contains ``F_e``, so the
  energy budget closes only with it.

``P = s' Q`` is zero whenever the shape is still, whatever the vortices do.  Signs: ``P > 0``
when the actuator delivers work to body and fluid.

The budget (tested): between events ``dE/dt = P``; at an event (release, removal, a jump of the
camber rate such as reaching the camber limit) ``E`` jumps by the energy of the new state minus
that of the old one (:func:`release_energy_change`, :func:`rate_jump_energy_change`), so

    E(t) - E(0+) = int_0^t P dt + sum of the event jumps.

Sources: the renormalised point-vortex energy with the Routh correction (Routh 1881; Lin 1941;
Saffman, *Vortex Dynamics*, 1992, ch. 3); its pairing with a moving rigid body, with no
body-vortex cross term in the energy and the energy as Hamiltonian, for the circular cylinder in
Shashikanth, Marsden, Burdick & Kelly (Phys. Fluids 14, 2002) and for an arbitrary smooth shape
in Shashikanth (Regul. Chaotic Dyn. 10, 2005; abstract read); the Kirchhoff kinetic energy and
the energy equation of a fluid bounded by moving surfaces (Lamb, *Hydrodynamics*); Blasius's
contour form of the force.  These are cited from memory, not re-read here:
every formula above was re-derived, and the budget tests are the check.  The edge-suction term
and its role in the budget are derived here.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from . import kernels
from .cores import core_energy, point_dw
from .cores import viscous_power as _viscous_power
from .dynamics import FoilModel, FoilState, body_velocity_of, evaluate, vortex_cores
from .impulse import harmonic_extension
from .potential import laurent_eval, rigid_potentials

__all__ = [
    "EnergyParts",
    "energy_parts",
    "energy",
    "viscous_power",
    "boundary_node_count",
    "boundary_nodes",
    "vortex_dw_dt",
    "NODES_PER_GAP",
    "MAX_NODES",
    "vortex_energy",
    "shape_inertia",
    "body_acceleration",
    "feedback_camber_acceleration",
    "edge_suction_force",
    "boundary_pressure",
    "PowerParts",
    "shape_power_parts",
    "shape_power",
    "release_energy_change",
    "rate_jump_energy_change",
    "impulsive_shape_work",
]

#: Step (L) of the finite differences in the camber (shape-only quantities, smooth in s).
_H_S = 2e-3
#: Boundary nodes per unit of the smallest log|sigma_k| (trapezoid error ~ exp(-n log|sigma_k|)).
NODES_PER_GAP = 48.0
MAX_NODES = 1 << 18


# --------------------------------------------------------------------------- helpers
def _shape_w(d, sigma, derivative: bool):
    """Unit shape potential ``w_s`` (or ``dw_s/dsigma``) of a :class:`ShapeData`, by its method."""
    if d.ws_closed is not None:
        A1, A2, A3 = d.ws_closed
        zp = d.shape.r_c * sigma
        zc = d.shape.zeta_c
        if derivative:
            return d.shape.r_c * (-A1 / zp**2 - A2 / (zp + zc) ** 2 - A3 * zc / (zp * (zp + zc)))
        return A1 / zp + A2 / (zp + zc) + A3 * np.log1p(zc / zp)
    return laurent_eval(d.ws_coeffs, sigma, derivative)


def _d_ds(values):
    """Sixth-order central difference from samples at ``s + j h``, ``j = -3..3`` (``h`` = 1)."""
    c = (-1.0 / 60, 3.0 / 20, -3.0 / 4, 0.0, 3.0 / 4, -3.0 / 20, 1.0 / 60)
    return sum(cj * vj for cj, vj in zip(c, values) if cj)


def _stencil(model: FoilModel, camber: float):
    """Cambers ``s + j h`` (``j = -3..3``) and ``1/h`` of the camber differences."""
    h = _H_S
    return [camber + j * h for j in range(-3, 4)], 1.0 / h


def _body_matrices(d):
    """``M_b``, ``B_b`` and ``C_b`` of the body (body axes, about ``Z = 0``)."""
    m, zc, dzc = d.mass, d.centroid, d.centroid_rate
    Mb = np.array([[m, 0.0, -m * zc.imag], [0.0, m, m * zc.real], [-m * zc.imag, m * zc.real, d.polar_moment]])
    Bb = d.shape_impulse - d.kirchhoff[:, 3]
    Cb = m * abs(dzc) ** 2
    return Mb, Bb, Cb


def shape_inertia(model: FoilModel, camber: float) -> float:
    """``C = C_a + C_b`` (M): the kinetic energy of body and fluid per ``(ds/dt)^2 / 2`` with the
    body origin at rest and no vortices.

    ``C_a = pi rho sum_k k |c_k|^2`` (the Dirichlet integral of the unit shape potential
    ``w_s = sum_k c_k sigma^-k`` over the fluid, in the circle plane), ``C_b = m |dZ_c/ds|^2``
    (the mean-axis body).

    Parameters
    ----------
    model : FoilModel
    camber : float
        ``s`` (L).

    Returns
    -------
    float
    """
    d = model.data(camber)
    c = d.ws_coeffs
    k = np.arange(1, c.size + 1)
    Ca = math.pi * model.rho * float(np.sum(k * np.abs(c) ** 2))
    return Ca + _body_matrices(d)[2]


# --------------------------------------------------------------------------- energy
class EnergyParts(NamedTuple):
    """The energy of a state, by part (M L^2/T^2 per unit depth).

    Parameters
    ----------
    body : float
        Kinetic energy of the mean-axis body, ``V.M_b V/2 + s' B_b.V + C_b s'^2/2``.
    fluid_potential : float
        Fluid kinetic energy of the body-motion and shape-change flows,
        ``V.M_a V/2 + s' B_a.V + C_a s'^2/2``.
    vortex : float
        Renormalised energy of the vortex flow (images and bound circulation included).
    total : float
        The sum: :func:`energy`.
    """

    body: float
    fluid_potential: float
    vortex: float
    total: float


def vortex_energy(model: FoilModel, state: FoilState) -> float:
    """Renormalised kinetic energy of the vortex flow (M L^2/T^2), independent of the body velocity.

    ``(rho/2)[sum_k Gamma_k psi~_k + sum_k Gamma_k^2 log|F'(sigma_k)|/(2 pi) - psi_b sum_k Gamma_k]``
    (module docstring, part 1).  The share of one vortex alone (with its image) is
    ``(rho Gamma^2 / 4 pi) log((|sigma|^2 - 1) |F'(sigma)|)``, which is ``(rho Gamma^2 / 4 pi)
    log(2 d)`` for a vortex at a distance ``d`` (in the length unit) from a locally flat wall.

    Parameters
    ----------
    model : FoilModel
    state : FoilState

    Returns
    -------
    float
    """
    s, g = state.sigma, state.gamma
    if s.size == 0:
        return 0.0
    shape = model.data(state.camber).shape
    img = 1.0 / np.conj(s)
    psi = np.empty(s.size)
    block = max(1, 1_000_000 // s.size)  # O(N^2) work in row blocks of about 1e6 pairs
    for i0 in range(0, s.size, block):
        rows = s[i0:i0 + block, None]
        diff = np.abs(rows - s[None, :])
        diff[np.arange(diff.shape[0]), np.arange(i0, i0 + diff.shape[0])] = 1.0  # own logarithm left out
        psi[i0:i0 + block] = -(np.log(diff) @ g - np.log(np.abs(rows - img[None, :])) @ g) / (2 * np.pi)
    psi_b = -(g @ np.log(np.abs(s))) / (2 * np.pi)
    routh = g**2 * np.log(np.abs(shape.dmap(s))) / (2 * np.pi)
    return float(0.5 * model.rho * (g @ psi + routh.sum() - psi_b * g.sum()))


def energy_parts(model: FoilModel, state: FoilState, camber_rate: float = 0.0) -> EnergyParts:
    """Kinetic energy of body and fluid with the vortices, renormalised, by part.

    Parameters
    ----------
    model : FoilModel
    state : FoilState
    camber_rate : float
        ``ds/dt`` (L/T) in force at this instant; the body velocity follows from relation (star).

    Returns
    -------
    EnergyParts
    """
    U, Om = body_velocity_of(model, state.x0, state.theta, state.camber, state.sigma, state.gamma,
                             state.impulse, state.angular_impulse, camber_rate)
    d = model.data(state.camber)
    V = np.array([U.real, U.imag, Om])
    Mb, Bb, Cb = _body_matrices(d)
    Ma = d.inertia - Mb
    Ba = d.kirchhoff[:, 3]
    sd = float(camber_rate)
    Ca = shape_inertia(model, state.camber) - Cb
    body = 0.5 * V @ Mb @ V + sd * (Bb @ V) + 0.5 * Cb * sd**2
    fluid = 0.5 * V @ Ma @ V + sd * (Ba @ V) + 0.5 * Ca * sd**2
    ev = vortex_energy(model, state)
    core2 = vortex_cores(model, state)
    if core2 is not None:  # Gaussian cores: their pair smoothing and self-energies
        ev += core_energy(model, state.sigma, state.gamma, core2)
    return EnergyParts(float(body), float(fluid), ev, float(body + fluid + ev))


def viscous_power(model: FoilModel, state: FoilState) -> float:
    """Rate of change of the energy by the diffusion of the vortex cores (M L^2/T^3, <= 0).

    ``-rho nu int omega^2 dA`` of the Gaussian wake (:func:`headway.models.foil.cores.viscous_power`);
    0 for point vortices or ``viscosity = 0``. Between events ``dE/dt = shape_power + viscous_power``.

    Parameters
    ----------
    model : FoilModel
    state : FoilState
        Its vortices and their release times.

    Returns
    -------
    float
    """
    core2 = vortex_cores(model, state)
    if core2 is None:
        return 0.0
    return _viscous_power(model, state.sigma, state.gamma, core2)


def energy(model: FoilModel, state: FoilState, camber_rate: float = 0.0) -> float:
    """Renormalised kinetic energy of body, fluid and vortices (M L^2/T^2 per unit depth).

    ``V.M V/2 + s' B.V + C s'^2/2 + E_v`` with ``V`` from relation (star) at the camber rate
    ``camber_rate`` (module docstring, part 1).  Finite at all times.

    Parameters
    ----------
    model, state, camber_rate
        As for :func:`energy_parts`.

    Returns
    -------
    float
        ``EnergyParts.total``.
    """
    return energy_parts(model, state, camber_rate).total


def release_energy_change(model: FoilModel, state_before: FoilState, state_after: FoilState,
                          camber_rate: float = 0.0) -> float:
    """Energy jump at an event that changes the wake: ``energy(after) - energy(before)``.

    For a release it contains the new vortex's renormalised self-energy with its image,
    ``(rho Gamma^2 / 4 pi) log((|sigma|^2 - 1)|F'(sigma)|)`` (finite; negative for a vortex
    born close to the edge), its interaction with the other vortices, images and bound
    circulation, and the change of ``T`` by the impulse-preserving jump of the body velocity; for
    a removal (or a merger, or far-wake amalgamation) the same terms of the vortices that go.  The
    camber rate is the one in force at the event (continuous across it).  The renormalisation is
    the same on both sides (each vortex's self-energy removed at the model's length unit), so the
    jump changes by ``(rho/4 pi) log(l) (sum Gamma_after^2 - sum Gamma_before^2)`` under a change
    of that unit to ``l``.

    Parameters
    ----------
    model : FoilModel
    state_before, state_after : FoilState
        The states just before and just after the event.
    camber_rate : float
        ``ds/dt`` (L/T) in force at the event.

    Returns
    -------
    float
        The jump (M L^2/T^2).
    """
    return energy(model, state_after, camber_rate) - energy(model, state_before, camber_rate)


def rate_jump_energy_change(model: FoilModel, state: FoilState, rate_before: float, rate_after: float) -> float:
    """Energy jump when the camber rate jumps at one instant (camber limit reached, gain or
    setpoint step, start from rest): ``energy(state, after) - energy(state, before)``.

    The actuator's impulsive work; :func:`impulsive_shape_work` computes it independently.

    Parameters
    ----------
    model : FoilModel
    state : FoilState
    rate_before, rate_after : float
        ``ds/dt`` just before and after (L/T).

    Returns
    -------
    float
        The jump (M L^2/T^2).
    """
    return energy(model, state, rate_after) - energy(model, state, rate_before)


def impulsive_shape_work(model: FoilModel, state: FoilState, rate_before: float, rate_after: float) -> float:
    """Work of an impulsive camber force that changes ``ds/dt`` from ``rate_before`` to ``rate_after``.

    An impulsive internal force changes only the camber momentum ``dT/ds' = B.V + C s'`` (the
    impulse of relation (star), the configuration and the vortices do not jump), by
    ``J = B.dV + C ds'``; its work is ``J (s'_before + s'_after)/2`` (the impulse times the mean
    rate, exact for a kinetic energy quadratic in the rates).  Independent of :func:`energy`.

    Parameters
    ----------
    model : FoilModel
    state : FoilState
    rate_before, rate_after : float
        ``ds/dt`` just before and after (L/T).

    Returns
    -------
    float
        The work (M L^2/T^2).
    """
    d = model.data(state.camber)
    C = shape_inertia(model, state.camber)

    def V(rate):
        U, Om = body_velocity_of(model, state.x0, state.theta, state.camber, state.sigma, state.gamma,
                                 state.impulse, state.angular_impulse, rate)
        return np.array([U.real, U.imag, Om])

    J = d.shape_impulse @ (V(rate_after) - V(rate_before)) + C * (rate_after - rate_before)
    return float(0.5 * J * (rate_before + rate_after))


# --------------------------------------------------------------------------- kinematics
def _vortex_impulse_rate(model: FoilModel, camber: float, sigma, gamma, dsigma, camber_rate, shapes_h):
    """``d/dt sum_k Gamma_k [Re p_k, Im p_k, l_k]`` along the motion (body axes)."""
    if sigma.size == 0:
        return np.zeros(3)
    rho = model.rho
    shape = model.data(camber).shape
    sd = camber_rate
    r = shape.r_c
    dp = -1j * rho * (sd * shape.dr_c * (sigma - 1.0 / np.conj(sigma))
                      + r * (dsigma + np.conj(dsigma) / np.conj(sigma) ** 2))
    F = shape.map(sigma)
    dF = shape.dmap(sigma) * dsigma + sd * shape.dmap_ds(sigma)
    dG = 1j * rigid_potentials(shape, sigma, derivative=True)[2]  # H = d0 + 2 Re G, G = i w3
    dH = 2.0 * np.real(dG * dsigma)
    if sd != 0.0:
        shapes, inv_h = shapes_h
        dH = dH + sd * inv_h * _d_ds([harmonic_extension(sh, sigma) for sh in shapes])
    dl = -0.5 * rho * (2.0 * np.real(np.conj(F) * dF) - dH)
    return np.array([gamma @ dp.real, gamma @ dp.imag, gamma @ dl])


class _Kinematics(NamedTuple):
    U: complex
    Omega: float
    dU: complex
    dOmega: float
    dsigma: np.ndarray


def _ideal(model: FoilModel):
    if getattr(model, "drag_coefficient", 0.0) or getattr(model, "drag_moment_coefficient", 0.0):
        raise ValueError("the actuator power is that of the ideal model (no body drag): with drag the impulse "
                         "is not conserved and the drag has a generalised force on the camber too")


def _kinematics(model: FoilModel, state: FoilState, camber_rate: float, camber_acceleration: float,
                cambers, inv_h) -> _Kinematics:
    _ideal(model)
    r = evaluate(model, state, camber_rate)
    d = model.data(state.camber)
    sd, sdd = float(camber_rate), float(camber_acceleration)
    V = np.array([r.U.real, r.U.imag, r.Omega])
    # d/dt of the conserved impulse seen in body axes about Z = 0
    P = complex(state.impulse)
    Pb = P * np.exp(-1j * state.theta)
    dPb = -1j * r.Omega * Pb
    dLb = -float(np.imag(np.conj(r.U) * Pb))
    rhs = np.array([dPb.real, dPb.imag, dLb])
    if sd != 0.0:
        data = [model.data(c) for c in cambers]
        dM = inv_h * _d_ds([x.inertia for x in data])
        dB = inv_h * _d_ds([x.shape_impulse for x in data])
        rhs = rhs - sd * (dM @ V) - sd**2 * dB
        shapes = [x.shape for x in data]
    else:
        shapes = None
    if sdd != 0.0:
        rhs = rhs - sdd * d.shape_impulse
    rhs = rhs - _vortex_impulse_rate(model, state.camber, state.sigma, state.gamma, r.dsigma, sd, (shapes, inv_h))
    A = d.inertia_inv @ rhs
    return _Kinematics(r.U, r.Omega, complex(A[0], A[1]), float(A[2]), r.dsigma)


def body_acceleration(model: FoilModel, state: FoilState, camber_rate: float, camber_acceleration: float = 0.0):
    """``(dU/dt, dOmega/dt)``: the time derivative of relation (star) along the motion.

    ``M V' = d/dt[P_b, L_b] - s' (dM/ds) V - s'^2 dB/ds - s'' B - d/dt sum_k Gamma_k [p_k, l_k]``
    with ``d/dt P_b = -i Omega P_b`` and ``d/dt L_b = -Im(conj(U) P_b)`` (the conserved lab
    impulse seen from the moving body axes), the vortex impulses differentiated along the
    circle-plane rates ``sigma_k'`` and the camber; camber derivatives of shape-only quantities
    by sixth-order central differences (step 2e-3: error ~1e-12 relative).

    Parameters
    ----------
    model : FoilModel
    state : FoilState
    camber_rate : float
        ``ds/dt`` (L/T).
    camber_acceleration : float
        ``d2s/dt2`` (L/T^2).

    Returns
    -------
    dU : complex
        ``d(u + i v)/dt`` (L/T^2), the rate of the body-axes components (not the acceleration of
        the point ``Z = 0``, which is ``dU + i Omega U``).
    dOmega : float
        (1/T^2).
    """
    cambers, inv_h = _stencil(model, state.camber)
    k = _kinematics(model, state, camber_rate, camber_acceleration, cambers, inv_h)
    return k.dU, k.dOmega


def feedback_camber_acceleration(model: FoilModel, state: FoilState, camber_rate: float, kp: float, *,
                                 ki: float = 0.0, kd: float = 0.0, heading_error: float = 0.0,
                                 reference_rate: float = 0.0, clipped: bool = False) -> float:
    """``d2s/dt2`` (L/T^2) of the feedback law ``ds/dt = kp clip(e) + ki xi + kd Omega`` along the motion.

    ``s'' = kp (Omega - theta_ref') + ki e + kd Omega'`` (the clipped error's rate is 0 while the
    clip is active); ``Omega'`` is affine in ``s''`` (:func:`body_acceleration`,
    ``Omega' = a + b s''``), so the law is solved for it: ``s'' = (kp (Omega - theta_ref') + ki e
    + kd a) / (1 - kd b)``.  Gains with the law's sign folded in (as the stepper's), ``e = theta
    - theta_ref`` the unclipped heading error (rad), ``reference_rate`` the reference's own rate
    (rad/T; 0 for a constant setpoint).  While the camber is held at its limit the rate and its
    derivative are 0: do not call this there.

    Parameters
    ----------
    model : FoilModel
    state : FoilState
    camber_rate : float
        ``ds/dt`` (L/T) in force.
    kp : float
        Proportional gain, sign folded in.
    ki, kd : float
        Integral and derivative gains, sign folded in.
    heading_error : float
        ``e``, the unclipped heading error (rad).
    reference_rate : float
        ``theta_ref'`` (rad/T).
    clipped : bool
        The proportional term's error is clipped now (its rate is 0).

    Returns
    -------
    float
        ``s''`` (L/T^2).
    """
    cambers, inv_h = _stencil(model, state.camber)
    k0 = _kinematics(model, state, camber_rate, 0.0, cambers, inv_h)
    num = (0.0 if clipped else kp * (k0.Omega - reference_rate)) + ki * heading_error
    if not kd:
        return float(num)
    d = model.data(state.camber)
    b = -float((d.inertia_inv @ d.shape_impulse)[2])  # dOmega'/ds'' from (star) differentiated
    den = 1.0 - kd * b
    if den == 0.0:
        raise ZeroDivisionError("the derivative gain makes the camber acceleration indeterminate")
    return float((num + kd * k0.dOmega) / den)


# --------------------------------------------------------------------------- pressure
def boundary_node_count(model: FoilModel, state: FoilState, nodes: int | None = None) -> int:
    """Boundary nodes for the pressure quadrature of ``state``: ``nodes`` if given, else
    ``max(model.nodes, 256)`` raised (to a power of two, at most 2**18) so that the trapezoid error
    ``~exp(-n min log|sigma_k|)`` of the vortex nearest the body stays at round-off.

    Parameters
    ----------
    model : FoilModel
    state : FoilState
    nodes : int, optional
        The count to use.

    Returns
    -------
    int
    """
    if nodes is not None:
        return int(nodes)
    n = max(model.nodes, 256)
    if state.sigma.size:
        gap = float(np.min(np.log(np.abs(state.sigma))))
        want = NODES_PER_GAP / max(gap, 1e-300)
        n = max(n, int(2 ** math.ceil(math.log2(min(want, MAX_NODES)))))
    return n


def boundary_nodes(model: FoilModel, d, n: int) -> np.ndarray:
    """``n`` boundary nodes, placed symmetrically about the cusp pre-image (if any).

    Parameters
    ----------
    model : FoilModel
    d : ShapeData
        The shape's data (its ``sigma_T``).
    n : int
        Number of nodes.

    Returns
    -------
    ndarray of complex, shape (n,)
        ``sigma_T exp(i (j + 1/2) 2 pi / n)`` (equispaced from ``sigma = 1`` for the circle).
    """
    j = np.arange(n)
    if model.family == "circle":
        return np.exp(2j * np.pi * j / n)
    return d.sigma_T * np.exp(2j * np.pi * (j + 0.5) / n)


def vortex_dw_dt(sigma, vs, gamma, dvs):
    """``sum_k Gamma_k d w_v/dt`` at fixed ``sigma`` (vortices moving at ``dvs`` in the circle plane).

    Parameters
    ----------
    sigma : ndarray of complex
        Circle-plane points.
    vs : ndarray of complex, shape (N,)
        Vortex positions, circle plane.
    gamma : ndarray, shape (N,)
        Circulations (L^2/T, counter-clockwise positive).
    dvs : ndarray of complex, shape (N,)
        The vortices' circle-plane rates.

    Returns
    -------
    ndarray of complex, shape of ``sigma``
    """
    out = np.zeros(sigma.shape, dtype=complex)
    if vs.size == 0:
        return out
    img = 1.0 / np.conj(vs)
    dimg = -np.conj(dvs) / np.conj(vs) ** 2
    c = -0.5j / np.pi
    block = max(1, 2_000_000 // vs.size)
    for i0 in range(0, sigma.size, block):
        x = sigma[i0:i0 + block, None]
        out[i0:i0 + block] = c * ((-dvs / (x - vs) + dimg / (x - img)) @ gamma)
    return out


class _Boundary(NamedTuple):
    sigma: np.ndarray
    p: np.ndarray
    normal_rate: np.ndarray
    kin: _Kinematics
    dW_T: complex


def _boundary(model: FoilModel, state: FoilState, camber_rate: float, camber_acceleration: float,
              sigma=None, nodes: int | None = None) -> _Boundary:
    d = model.data(state.camber)
    shape = d.shape
    rho = model.rho
    sd, sdd = float(camber_rate), float(camber_acceleration)
    cambers, inv_h = _stencil(model, state.camber)
    kin = _kinematics(model, state, sd, sdd, cambers, inv_h)
    U, Om, dU, dOm = kin.U, kin.Omega, kin.dU, kin.dOmega
    if sigma is None:
        sigma = boundary_nodes(model, d, boundary_node_count(model, state, nodes))
    sigma = np.asarray(sigma, dtype=complex)
    vs, g = state.sigma, state.gamma
    w = rigid_potentials(shape, sigma)
    dw = rigid_potentials(shape, sigma, derivative=True)
    dW = U.real * dw[0] + U.imag * dw[1] + Om * dw[2] + sd * _shape_w(d, sigma, True)
    Wt = dU.real * w[0] + dU.imag * w[1] + dOm * w[2] + sdd * _shape_w(d, sigma, False)
    if sd != 0.0:
        data = [model.data(c) for c in cambers]
        ws = [U.real * x[0] + U.imag * x[1] + Om * x[2] for x in (rigid_potentials(q.shape, sigma) for q in data)]
        ws = [a + sd * _shape_w(q, sigma, False) for a, q in zip(ws, data)]
        Wt = Wt + sd * inv_h * _d_ds(ws)
    if vs.size:
        dW = dW + kernels.induced_dw(sigma, vs, g)
        Wt = Wt + vortex_dw_dt(sigma, vs, g, kin.dsigma)
    Fp = shape.dmap(sigma)
    vb = U + 1j * Om * shape.map(sigma) + sd * shape.dmap_ds(sigma)
    qbar = dW / Fp  # u - i v of the fluid, body axes
    p = -rho * (np.real(Wt) - np.real(qbar * vb) + 0.5 * np.abs(qbar) ** 2)
    nr = shape.normal_rate(sigma)
    dW_T = complex("nan")
    if model.family != "circle":
        sT = np.array([d.sigma_T])
        dW_T = complex(U.real * d.dw_T[0] + U.imag * d.dw_T[1] + Om * d.dw_T[2] + sd * d.dw_T[3])
        if vs.size:
            dW_T += complex(kernels.induced_dw(sT, vs, g)[0])
            core2 = vortex_cores(model, state)
            if core2 is not None:
                dW_T += complex(point_dw(sT, vs, g, core2)[0])
    return _Boundary(sigma, p, nr, kin, dW_T)


def boundary_pressure(model: FoilModel, state: FoilState, camber_rate: float, camber_acceleration: float,
                      sigma) -> np.ndarray:
    """Pressure (M/T^2, per unit depth: force per length) at boundary points ``sigma`` (``|sigma| = 1``).

    Unsteady Bernoulli, lab frame, zero at infinity (module docstring, part 2); singular at the
    cusp while the Kutta condition is violated.

    Parameters
    ----------
    model : FoilModel
    state : FoilState
    camber_rate : float
        ``ds/dt`` (L/T).
    camber_acceleration : float
        ``d2s/dt2`` (L/T^2).
    sigma : array_like of complex
        Boundary points.

    Returns
    -------
    ndarray of float, shape of ``sigma``
    """
    return _boundary(model, state, camber_rate, camber_acceleration, sigma=sigma).p


def _suction(model: FoilModel, d, dW_T: complex) -> complex:
    sT = d.sigma_T
    K = float(np.real(1j * sT * dW_T))
    b = complex(d.shape.d2map(sT)) * sT**2
    return complex(math.pi * model.rho * K**2 / (2.0 * abs(b)) * b / abs(b))


def edge_suction_force(model: FoilModel, state: FoilState, camber_rate: float) -> complex:
    """Edge suction ``F_e = pi rho K^2 / (2 |F''(sigma_T)|) e`` (body axes, M L/T^2 per unit depth).

    ``K = Re(i sigma_T W'(sigma_T))`` is the Kutta functional and ``e`` the outward cusp bisector:
    the force the singular edge flow exerts on the tip (module docstring, part 2); zero when the
    Kutta condition holds.

    Parameters
    ----------
    model : FoilModel
    state : FoilState
    camber_rate : float
        ``ds/dt`` (L/T).

    Returns
    -------
    complex
        ``F_e``, body axes.
    """
    d = model.data(state.camber)
    if model.family == "circle":
        return 0j
    U, Om = body_velocity_of(model, state.x0, state.theta, state.camber, state.sigma, state.gamma,
                             state.impulse, state.angular_impulse, camber_rate)
    dW_T = complex(U.real * d.dw_T[0] + U.imag * d.dw_T[1] + Om * d.dw_T[2] + camber_rate * d.dw_T[3])
    if state.sigma.size:
        dW_T += complex(kernels.induced_dw(np.array([d.sigma_T]), state.sigma, state.gamma)[0])
        core2 = vortex_cores(model, state)
        if core2 is not None:
            dW_T += complex(point_dw(np.array([d.sigma_T]), state.sigma, state.gamma, core2)[0])
    return _suction(model, d, dW_T)


class PowerParts(NamedTuple):
    """The actuator's power and generalised force, by part.

    Parameters
    ----------
    power : float
        ``P = s' Q`` (M L^2/T^3), positive when the actuator delivers work to body and fluid.
    force : float
        ``Q = Q_b + Q_p + Q_e`` (M L/T^2), the generalised force conjugate to the camber.
    body, pressure, suction : float
        ``Q_b`` (the body's own inertia), ``Q_p`` (principal value of the boundary pressure) and
        ``Q_e`` (edge suction).
    nodes : int
        Boundary nodes of the pressure quadrature.
    """

    power: float
    force: float
    body: float
    pressure: float
    suction: float
    nodes: int


def shape_power_parts(model: FoilModel, state: FoilState, camber_rate: float, camber_acceleration: float = 0.0,
                      *, nodes: int | None = None) -> PowerParts:
    """Power of the camber actuator and its generalised force, by part (module docstring, part 2).

    Parameters
    ----------
    model : FoilModel
        Point vortices (``blob = 0``): with a blob the vortex-vortex velocities are not those of the
        point-vortex energy.
    state : FoilState
    camber_rate : float
        ``ds/dt`` (L/T).
    camber_acceleration : float
        ``d2s/dt2`` (L/T^2) of the law at this instant (prescribed: its second derivative;
        proportional, unsaturated: ``kp Omega``).
    nodes : int, optional
        Boundary nodes (default: ``max(model.nodes, 256)``, more when a vortex is near the body so
        that the trapezoid error ``~exp(-n min log|sigma_k|)`` stays at round-off; at most 262144,
        which resolves vortices down to ``|sigma| - 1`` of about 2e-4).

    Returns
    -------
    PowerParts
    """
    d = model.data(state.camber)
    sd, sdd = float(camber_rate), float(camber_acceleration)
    bd = _boundary(model, state, sd, sdd, nodes=nodes)
    kin = bd.kin
    n = bd.sigma.size
    Qp = float(2.0 * np.pi * np.mean(bd.p * bd.normal_rate))
    V = np.array([kin.U.real, kin.U.imag, kin.Omega])
    dV = np.array([kin.dU.real, kin.dU.imag, kin.dOmega])
    Mb, Bb, Cb = _body_matrices(d)
    cambers, inv_h = _stencil(model, state.camber)
    data = [model.data(c) for c in cambers]
    mats = [_body_matrices(x) for x in data]
    dMb = inv_h * _d_ds([m[0] for m in mats])
    dCb = inv_h * _d_ds([m[2] for m in mats])
    Qb = float(Bb @ dV + Cb * sdd + 0.5 * sd**2 * dCb - 0.5 * V @ dMb @ V)
    Qe = 0.0
    if model.family != "circle":
        Fe = _suction(model, d, bd.dW_T)
        Qe = -float(np.real(np.conj(Fe) * d.shape.dmap_ds(d.sigma_T)))
    Q = Qb + Qp + Qe
    return PowerParts(sd * Q, Q, Qb, Qp, Qe, n)


def shape_power(model: FoilModel, state: FoilState, camber_rate: float, camber_acceleration: float = 0.0,
                *, nodes: int | None = None) -> float:
    """Power the camber actuator delivers to body and fluid (M L^2/T^3 per unit depth).

    ``P = (ds/dt) (Q_b + Q_p + Q_e)`` from the body's Lagrangian, the boundary pressure (unsteady
    Bernoulli, principal value) and the edge suction (module docstring, part 2); computed without
    :func:`energy`.  Between events ``dE/dt = P``.  See :func:`shape_power_parts`.

    Parameters
    ----------
    model, state, camber_rate, camber_acceleration, nodes
        As for :func:`shape_power_parts`.

    Returns
    -------
    float
        ``PowerParts.power``.
    """
    return shape_power_parts(model, state, camber_rate, camber_acceleration, nodes=nodes).power

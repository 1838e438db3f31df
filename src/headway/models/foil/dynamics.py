"""The foil and its free vortices between shedding events.

State and frames
----------------
* Lab position of a body point: ``z = x0 + exp(i theta) Z``; the body origin
  ``Z = 0`` is at ``x0`` (complex, length) and ``theta`` (rad, counter-clockwise)
  is the angle of the body +X axis (trailing edge towards leading edge).
* Vortex ``k`` is stored by its circle-plane position ``sigma_k`` (``|sigma_k| > 1``,
  normalised so that the body is ``|sigma| = 1``) and its circulation ``Gamma_k``
  (length^2/time, counter-clockwise positive).  Its body-frame position is
  ``Z_k = F(sigma_k; s)``; with the shape changing, a fixed ``sigma`` labels a
  moving body-frame point, and the circle-plane rate accounts for it.
* The conserved total impulse (body + fluid + vortices) is stored in the lab
  frame: ``impulse`` (complex, mass length/time) and ``angular_impulse`` (about
  the lab origin, mass length^2/time).  Both are zero for a start from rest, and
  they are constant through the smooth motion and through shedding events.

Between events the body velocity is algebraic, relation (star) of the model
notes (section 5.1)::

    M(s) [u, v, Omega] = [P_b, L_b] - B(s) ds/dt - sum_k Gamma_k [Re p_k, Im p_k, l_k]

with ``[P_b, L_b]`` the total impulse in body axes about ``Z = 0``; the vortices
move with their Routh-corrected velocities (section 4), and their O(N^2) mutual
sums use the compiled kernels of :mod:`headway.models.foil.kernels`.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Callable

import numpy as np

from . import kernels
from .geometry import KELLY_K, JoukowskiShape, circle_nodes, fixed_a_family, kelly_family
from .impulse import (
    boundary_impulse,
    dipole_impulse,
    harmonic_extension,
    impulse_to_body,
    impulse_to_lab,
    inertia_matrix,
    shape_impulse,
    vortex_unit_impulses,
)
from .potential import rigid_potentials, shape_potential

__all__ = [
    "FoilModel",
    "ShapeData",
    "FoilState",
    "Rates",
    "rest_state",
    "body_velocity_of",
    "body_dw",
    "evaluate",
    "state_derivative",
    "lab_vortex_positions",
    "kinetic_energy",
    "hamiltonian",
    "independent_impulse",
    "centroid_velocity",
]

FAMILIES = ("kelly", "fixed-a", "circle")


@dataclass(frozen=True)
class ShapeData:
    """Shape-only quantities of one camber value, cached by :class:`FoilModel`.

    Attributes
    ----------
    shape : JoukowskiShape
    inertia : ndarray, shape (3, 3)
        Total inertia ``M = M_a + M_b`` about ``Z = 0``, body axes.
    shape_impulse : ndarray, shape (3,)
        ``B = B_a + B_b`` per unit camber rate, body axes.
    sigma_T : complex
        Trailing-point pre-image.
    dw_T : ndarray of complex, shape (4,)
        ``dw_j/dsigma`` at ``sigma_T`` for ``w1, w2, w3, w_s``.
    centroid, centroid_rate : complex
        ``Z_c`` and ``dZ_c/ds`` in body axes.
    """

    shape: JoukowskiShape
    inertia: np.ndarray
    shape_impulse: np.ndarray
    sigma_T: complex
    dw_T: np.ndarray
    centroid: complex
    centroid_rate: complex


@dataclass(frozen=True)
class FoilModel:
    """Physical parameters of the foil and the evaluation options of its potentials.

    Parameters
    ----------
    family : {"kelly", "fixed-a", "circle"}
        Area-preserving camber family (model notes sections 2.2, 2.3): the
        Kelly-lab family with ``r_c``, ``k`` fixed and camber ``s = Im zeta_c``,
        or the fixed-``a`` family with camber ``s = kappa``.  ``"circle"`` is
        the rigid circular cylinder of radius ``r_c`` (``a = 0``, no trailing
        edge, no shedding, camber ignored): the limit that checks the
        vortex-body coupling against the classical circle results.
    r_c : float
        Circle radius (``"kelly"``; length).
    k : float
        ``a^2/(r_c^2 - |zeta_c|^2)``, ``0 < k < 1`` (``"kelly"``).
    a : float
        Joukowski parameter magnitude (``"fixed-a"``; trailing point at ``-2a``).
    eps0 : float
        Thickness parameter at zero camber (``"fixed-a"``).
    rho : float
        Density of fluid and body (equal density; mass/length^2).
    body_momentum : {"exact", "kelly_lab"}
        Body's own shape-change momentum (model notes section 5.4).
    h_int : float
        Internal angular momentum per unit camber rate (``"exact"`` only; 0 is
        the mean-axis convention).
    nodes : int
        Boundary nodes of the spectral quadratures.
    shape_method : {"auto", "closed", "fft"}
        Shape-change potential at the vortices and the trailing edge: the
        Kelly-lab closed form (fixed ``r_c`` only) or the FFT route; ``"auto"``
        picks ``"closed"`` for the Kelly family.
    blob : float
        Core radius of the vortex-vortex kernel in the circle plane (0: point
        vortices).
    """

    family: str = "kelly"
    r_c: float = 1.0
    k: float = KELLY_K
    a: float = 1.0
    eps0: float = 0.1
    rho: float = 1.0
    body_momentum: str = "exact"
    h_int: float = 0.0
    nodes: int = 256
    shape_method: str = "auto"
    blob: float = 0.0
    _cache: dict = field(default_factory=dict, repr=False, compare=False, hash=False)

    def __post_init__(self):
        if self.family not in FAMILIES:
            raise ValueError(f"family must be one of {FAMILIES}, got {self.family!r}")
        if self.shape_method not in ("auto", "closed", "fft"):
            raise ValueError(f"shape_method must be 'auto', 'closed' or 'fft', got {self.shape_method!r}")
        if self.body_momentum not in ("exact", "kelly_lab"):
            raise ValueError(f"body_momentum must be 'exact' or 'kelly_lab', got {self.body_momentum!r}")

    @property
    def potential_method(self) -> str:
        """The shape-potential method actually used (``"closed"`` or ``"fft"``)."""
        if self.shape_method != "auto":
            return self.shape_method
        return "closed" if self.family == "kelly" else "fft"

    def shape(self, camber: float) -> JoukowskiShape:
        """The foil shape at camber ``s``."""
        if self.family == "kelly":
            return kelly_family(camber, r_c=self.r_c, k=self.k)
        if self.family == "circle":
            return JoukowskiShape(r_c=self.r_c, zeta_c=0j, a=0.0)
        return fixed_a_family(camber, a=self.a, eps0=self.eps0)

    def data(self, camber: float) -> ShapeData:
        """Shape-only quantities at camber ``s`` (cached: frozen shapes reuse them)."""
        key = float(camber)
        hit = self._cache.get(key)
        if hit is not None:
            return hit
        shape = self.shape(key)
        n = self.nodes
        sT = shape.sigma_T
        if self.family == "circle":  # no trailing edge
            dw_rigid, dws = np.full(3, np.nan + 0j), np.nan + 0j
        else:
            dw_rigid = rigid_potentials(shape, np.array([sT]), derivative=True)[:, 0]
            dws = shape_potential(shape, np.array([sT]), derivative=True, method=self.potential_method, n=n)[0]
        d = ShapeData(
            shape=shape,
            inertia=inertia_matrix(shape, rho=self.rho, n=n),
            shape_impulse=shape_impulse(shape, rho=self.rho, model=self.body_momentum, h_int=self.h_int, n=n),
            sigma_T=complex(sT),
            dw_T=np.append(dw_rigid, dws),
            centroid=shape.centroid(n),
            centroid_rate=shape.centroid_rate(n),
        )
        if len(self._cache) > 64:  # RK stages of an actuated shape never repeat a camber
            self._cache.clear()
        self._cache[key] = d
        return d


@dataclass(frozen=True)
class FoilState:
    """Foil and wake at one instant between events (immutable).

    Attributes
    ----------
    t : float
        Time.
    x0 : complex
        Lab position of the body origin ``Z = 0`` (length).
    theta : float
        Heading (rad, counter-clockwise; angle of the body +X axis).
    camber : float
        Shape variable ``s`` (length).
    sigma : ndarray of complex, shape (N,)
        Circle-plane vortex positions, ``|sigma| > 1``.
    gamma : ndarray of float, shape (N,)
        Vortex circulations (counter-clockwise positive).
    ids : ndarray of int, shape (N,)
        Birth index of each vortex (0 for the first one shed).
    impulse : complex
        Conserved total linear impulse, lab axes.
    angular_impulse : float
        Conserved total angular impulse about the lab origin.
    n_shed, n_removed : int
        Vortices shed and removed so far.
    """

    t: float
    x0: complex
    theta: float
    camber: float
    sigma: np.ndarray = field(default_factory=lambda: np.zeros(0, complex))
    gamma: np.ndarray = field(default_factory=lambda: np.zeros(0))
    ids: np.ndarray = field(default_factory=lambda: np.zeros(0, int))
    impulse: complex = 0.0
    angular_impulse: float = 0.0
    n_shed: int = 0
    n_removed: int = 0

    @property
    def n_vortices(self) -> int:
        return int(self.sigma.size)

    def with_(self, **changes) -> "FoilState":
        """A copy with some fields replaced."""
        return replace(self, **changes)


@dataclass(frozen=True)
class Rates:
    """Velocities of a state for a given camber rate.

    Attributes
    ----------
    U : complex
        ``u + i v``, velocity of ``Z = 0`` in body axes.
    Omega : float
        ``d theta/dt``.
    camber_rate : float
        ``ds/dt``.
    q : ndarray of complex
        Absolute vortex velocities, body axes.
    dsigma : ndarray of complex
        Circle-plane vortex rates.
    """

    U: complex
    Omega: float
    camber_rate: float
    q: np.ndarray
    dsigma: np.ndarray


def rest_state(model: FoilModel, *, theta: float = 0.0, camber: float = 0.0, x0: complex = 0.0,
               u: float = 0.0, v: float = 0.0, omega: float = 0.0, t: float = 0.0) -> FoilState:
    """A state without vortices whose conserved impulse gives the body velocity ``(u, v, omega)``.

    The shape is at rest (camber rate 0) just before ``t``, so the total impulse
    is ``M(s) [u, v, omega]`` rotated to the lab frame (zero from rest).

    Parameters
    ----------
    model : FoilModel
    theta, camber, x0 : float, float, complex
        Heading (rad), camber, lab position of ``Z = 0``.
    u, v, omega : float
        Body-axes velocity of ``Z = 0`` and angular velocity.
    t : float
        Start time.
    """
    M = model.data(camber).inertia
    Pb = M @ np.array([u, v, omega], dtype=float)
    P, L = impulse_to_lab(complex(Pb[0], Pb[1]), Pb[2], x0, theta)
    return FoilState(t=float(t), x0=complex(x0), theta=float(theta), camber=float(camber),
                     impulse=P, angular_impulse=L)


def _vortex_impulse_sums(shape, sigma, gamma, rho):
    if sigma.size == 0:
        return np.zeros(3)
    p, l = vortex_unit_impulses(shape, sigma, rho=rho)
    return np.array([gamma @ p.real, gamma @ p.imag, gamma @ l])


def body_velocity_of(model: FoilModel, x0, theta, camber, sigma, gamma, impulse, angular_impulse,
                     camber_rate):
    """Relation (star): ``(U, Omega)`` for a configuration and camber rate."""
    d = model.data(camber)
    Pb, Lb = impulse_to_body(impulse, angular_impulse, x0, theta)
    rhs = np.array([Pb.real, Pb.imag, Lb]) - _vortex_impulse_sums(d.shape, sigma, gamma, model.rho)
    if camber_rate != 0:
        rhs = rhs - camber_rate * d.shape_impulse
    V = np.linalg.solve(d.inertia, rhs)
    return complex(V[0], V[1]), float(V[2])


def body_dw(model: FoilModel, shape: JoukowskiShape, sigma, U, Omega, camber_rate):
    """``dW/dsigma`` of the body-motion and shape-change potentials at ``sigma``."""
    w = rigid_potentials(shape, sigma, derivative=True)
    out = U.real * w[0] + U.imag * w[1] + Omega * w[2]
    if camber_rate != 0:
        out = out + camber_rate * shape_potential(shape, sigma, derivative=True, method=model.potential_method,
                                                  n=model.nodes)
    return out


def evaluate(model: FoilModel, state: FoilState, camber_rate: float) -> Rates:
    """Body velocity (star) and Routh-corrected vortex velocities of ``state``.

    Parameters
    ----------
    model : FoilModel
    state : FoilState
    camber_rate : float
        ``ds/dt`` at this instant (0 for a frozen shape).

    Returns
    -------
    Rates
    """
    return _rates(model, state.x0, state.theta, state.camber, state.sigma, state.gamma, state.impulse,
                  state.angular_impulse, camber_rate)


def _rates(model, x0, theta, camber, sigma, gamma, impulse, angular_impulse, camber_rate) -> Rates:
    d = model.data(camber)
    shape = d.shape
    U, Omega = body_velocity_of(model, x0, theta, camber, sigma, gamma, impulse, angular_impulse, camber_rate)
    if sigma.size == 0:
        e = np.zeros(0, complex)
        return Rates(U, Omega, camber_rate, e, e)
    dW = body_dw(model, shape, sigma, U, Omega, camber_rate)
    dW = dW + kernels.self_induced_dw(sigma, gamma, model.blob)
    Fp = shape.dmap(sigma)
    routh = 0.25j * gamma / np.pi * shape.d2map(sigma) / Fp
    q = np.conj((dW + routh) / Fp)
    Zk = shape.map(sigma)
    rel = q - (U + 1j * Omega * Zk)
    if camber_rate != 0:
        rel = rel - camber_rate * shape.dmap_ds(sigma)
    return Rates(U, Omega, camber_rate, q, rel / Fp)


def state_derivative(model: FoilModel, t: float, y: np.ndarray, gamma: np.ndarray, impulse: complex,
                     angular_impulse: float, camber_rate: Callable[[float, float, float], float]):
    """Time derivative of the packed state vector used by the integrator.

    Parameters
    ----------
    model : FoilModel
    t : float
    y : ndarray of complex, shape (3 + N,)
        ``[x0, theta, camber, sigma_1 .. sigma_N]`` (``theta`` and ``camber``
        real parts only).
    gamma : ndarray, shape (N,)
        Circulations (constant between events).
    impulse, angular_impulse : complex, float
        Conserved lab-frame total impulse.
    camber_rate : callable ``(t, theta, camber) -> ds/dt``
        Control law (or prescribed rate), evaluated at every stage.

    Returns
    -------
    dy : ndarray of complex, shape (3 + N,)
    rates : Rates
    """
    x0, theta, camber = y[0], y[1].real, y[2].real
    sdot = float(camber_rate(t, theta, camber))
    r = _rates(model, x0, theta, camber, y[3:], gamma, impulse, angular_impulse, sdot)
    dy = np.empty_like(y)
    dy[0] = np.exp(1j * theta) * r.U
    dy[1] = r.Omega
    dy[2] = sdot
    dy[3:] = r.dsigma
    return dy, r


def lab_vortex_positions(model: FoilModel, state: FoilState) -> np.ndarray:
    """Lab positions ``z_k = x0 + exp(i theta) F(sigma_k)`` of the vortices."""
    if state.sigma.size == 0:
        return np.zeros(0, complex)
    return state.x0 + np.exp(1j * state.theta) * model.data(state.camber).shape.map(state.sigma)


def centroid_velocity(model: FoilModel, camber: float, U: complex, Omega: float, camber_rate: float) -> complex:
    """Velocity of the centroid in body axes: ``U + i Omega Z_c + (ds/dt) dZ_c/ds``."""
    d = model.data(camber)
    return complex(U + 1j * Omega * d.centroid + camber_rate * d.centroid_rate)


def kinetic_energy(model: FoilModel, camber: float, U: complex, Omega: float, camber_rate: float = 0.0) -> float:
    """Kinetic energy of body and fluid without free vortices (mass length^2/time^2).

    Fluid: ``-(rho/2) oint phi d psi`` on the body (the Kirchhoff boundary form,
    exact for any camber rate).  Body: ``m |v_c|^2/2 + I_c Omega^2/2`` with
    ``v_c`` the centroid velocity and ``I_c`` the polar moment about the
    centroid, i.e. the body's rigid-motion energy; the energy of the interior
    deformation about the mean axes is not included (it depends on interior
    kinematics the model leaves open).  For a frozen shape this is
    ``V^T M V / 2`` exactly.
    """
    d = model.data(camber)
    shape = d.shape
    sigma = circle_nodes(model.nodes)
    w = rigid_potentials(shape, sigma)
    dw = rigid_potentials(shape, sigma, derivative=True)
    W = U.real * w[0] + U.imag * w[1] + Omega * w[2]
    dW = U.real * dw[0] + U.imag * dw[1] + Omega * dw[2]
    if camber_rate != 0:
        W = W + camber_rate * shape_potential(shape, sigma, method="fft", n=model.nodes)
        dW = dW + camber_rate * shape_potential(shape, sigma, derivative=True, method="fft", n=model.nodes)
    dpsi = np.imag(1j * sigma * dW)  # d psi / d phi along the boundary
    fluid = -0.5 * model.rho * 2 * np.pi * np.mean(np.real(W) * dpsi)
    m = shape.mass(model.rho)
    Ic = shape.polar_moment(model.rho, model.nodes) - m * abs(d.centroid) ** 2
    vc = centroid_velocity(model, camber, U, Omega, camber_rate)
    return float(fluid + 0.5 * m * abs(vc) ** 2 + 0.5 * Ic * Omega**2)


def hamiltonian(model: FoilModel, state: FoilState) -> float:
    """Renormalised kinetic energy of body, fluid and free vortices, frozen shape.

    ``H = V^T M V / 2 + (rho/2) [sum_k Gamma_k psi~_k + sum_k Gamma_k^2 log|F'(sigma_k)|/(2 pi)
    - psi_b sum_k Gamma_k]``, where ``psi~_k`` is the stream function at vortex
    ``k`` of every other vortex and of all images, and ``psi_b`` the constant
    stream function of the vortex system on the body.  The body-motion and
    vortex flows are orthogonal (the vortex flow has no normal velocity on the
    body), so there is no cross term.  Conserved by the motion with a frozen
    shape (and no shedding); O(N^2), numpy, for tests and diagnostics.
    """
    U, Omega = body_velocity_of(model, state.x0, state.theta, state.camber, state.sigma, state.gamma,
                                state.impulse, state.angular_impulse, 0.0)
    d = model.data(state.camber)
    V = np.array([U.real, U.imag, Omega])
    E = 0.5 * V @ d.inertia @ V
    s, g = state.sigma, state.gamma
    if s.size:
        diff = s[:, None] - s[None, :]
        np.fill_diagonal(diff, 1.0)
        direct = np.log(np.abs(diff)) @ g
        image = np.log(np.abs(s[:, None] - 1.0 / np.conj(s)[None, :])) @ g
        psi = -(direct - image) / (2 * np.pi)
        psi_b = -(g @ np.log(np.abs(s))) / (2 * np.pi)
        routh = g**2 * np.log(np.abs(d.shape.dmap(s))) / (2 * np.pi)
        E += 0.5 * model.rho * (g @ psi + routh.sum() - psi_b * g.sum())
    return float(E)


def independent_impulse(model: FoilModel, state: FoilState, U: complex, Omega: float, camber_rate: float):
    """Total impulse recomputed without the matrices of relation (star), lab frame.

    Linear: the far-field dipole of the complex potential
    (:func:`~headway.models.foil.impulse.dipole_impulse`).  Angular (about
    ``Z = 0``, then moved to the lab origin): the body's own angular momentum
    from its kinematics (``J_0 Omega + m Im(conj(Z_c) U)`` plus the
    shape-change part of the chosen convention), plus the Kirchhoff boundary
    integral of the body-motion and shape potentials, plus Saffman's impulse of
    the vortices and of the sheet they induce on the body,
    ``-(rho/2)[sum Gamma_k |Z_k|^2 + oint |Z|^2 gamma dl]`` (the sheet integral by
    quadrature, or, for vortices within about ``36/1024`` of the body in
    ``log|sigma|``, as ``-Gamma_k`` times the Fourier-series harmonic extension
    of ``|Z|^2``, which is what the quadrature converges to).

    Returns
    -------
    P : complex
        Linear impulse, lab axes.
    L : float
        Angular impulse about the lab origin.
    """
    d = model.data(state.camber)
    shape = d.shape
    n = model.nodes
    rho = model.rho
    s, g = state.sigma, state.gamma
    P_body = dipole_impulse(shape, U, Omega, camber_rate, s, g, rho=rho, n=max(n, 512))
    nodes = circle_nodes(n)
    w = rigid_potentials(shape, nodes)
    W = U.real * w[0] + U.imag * w[1] + Omega * w[2]
    if camber_rate != 0:
        W = W + camber_rate * shape_potential(shape, nodes, method="fft", n=n)
    L_fluid = boundary_impulse(shape, np.real(W), rho=rho)[2]
    m = shape.mass(rho)
    J0 = shape.polar_moment(rho, n)
    L_body = J0 * Omega + m * np.imag(np.conj(d.centroid) * U)
    if camber_rate != 0:
        if model.body_momentum == "exact":
            L_body += camber_rate * (m * np.imag(np.conj(d.centroid) * d.centroid_rate) + model.h_int)
        else:
            L_body += camber_rate * d.shape_impulse[2] - camber_rate * boundary_impulse(
                shape, np.real(shape_potential(shape, nodes, n=n)), rho=rho)[2]
    L_vort = 0.0
    if s.size:
        L_vort = -0.5 * rho * (g @ np.abs(shape.map(s)) ** 2)
        # The trapezoid rule on nb nodes resolves the sheet of a vortex at |sigma| to |sigma|^-nb:
        # far vortices by quadrature, vortices hugging the body by the Fourier series of |Z|^2
        # (the sheet integral of a vortex is -Gamma times the harmonic extension of |Z|^2).
        nb = 1024
        far = np.log(np.abs(s)) * nb > 36.0
        if far.any():
            nodes_b = circle_nodes(nb)
            Zb = shape.map(nodes_b)
            dWv = kernels.induced_dw(nodes_b, s[far], g[far])
            gamma_dl = np.real(1j * nodes_b * dWv)  # tangential slip of the vortex flow, per d phi
            L_vort += -0.5 * rho * 2 * np.pi * np.mean(np.abs(Zb) ** 2 * gamma_dl)
        if (~far).any():
            H = harmonic_extension(shape, s[~far], method="series", n=n)
            L_vort += 0.5 * rho * (g[~far] @ H)
    return impulse_to_lab(P_body, float(L_body + L_fluid + L_vort), state.x0, state.theta)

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

from . import kernels, rates_kernel
from .cores import core_squares, has_cores, pair_dw
from .geometry import KELLY_K, JoukowskiShape, circle_nodes, fixed_a_family, kelly_family
from .impulse import (
    body_shape_momentum,
    harmonic_extension,
    impulse_to_lab,
)
from .potential import (
    kelly_shape_coefficients,
    laurent_eval,
    rigid_potentials,
    shape_potential,
    shape_stream_coefficients,
)

__all__ = [
    "FoilModel",
    "ShapeData",
    "FoilState",
    "Rates",
    "rest_state",
    "body_velocity_of",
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

    Parameters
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
    inertia_inv : ndarray, shape (3, 3)
        ``M^{-1}``.
    kirchhoff : ndarray, shape (3, 4)
        Raw Kirchhoff impulses ``[P_x, P_y, L]`` (before symmetrisation) of the unit
        potentials ``w1, w2, w3`` and of the FFT shape potential ``w_s``.
    mass, polar_moment : float
        ``m = rho A`` and ``J_0`` about ``Z = 0``.
    ws_closed : tuple of complex or None
        ``(A1, A2, A3)`` of the closed-form shape potential (``"closed"`` method).
    ws_coeffs : ndarray of complex
        Laurent coefficients of the FFT shape potential (``"fft"`` method and diagnostics).
    """

    shape: JoukowskiShape
    inertia: np.ndarray
    shape_impulse: np.ndarray
    sigma_T: complex
    dw_T: np.ndarray
    centroid: complex
    centroid_rate: complex
    inertia_inv: np.ndarray
    kirchhoff: np.ndarray
    mass: float = 0.0
    polar_moment: float = 0.0
    ws_closed: tuple | None = None
    ws_coeffs: np.ndarray = field(kw_only=True)  # always given: keyword-only, so it may follow the defaults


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
    viscosity, core_radius : float
        Viscous cores (:mod:`~headway.models.foil.cores`): the kinematic
        viscosity ``nu`` (L^2/T) and the core radius ``delta_0`` (L) of each
        shed vortex at its release, a Gaussian blob whose core grows as
        ``delta^2 = delta_0^2 + 4 nu (t - t_birth)``; both 0: point vortices.
    drag_coefficient, drag_moment_coefficient : float
        Quadratic body drag ``C_D`` and rotational damping ``C_M`` (dimensionless,
        >= 0; 0: the ideal model), see :mod:`~headway.models.foil.drag`.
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
    viscosity: float = 0.0
    core_radius: float = 0.0
    drag_coefficient: float = 0.0
    drag_moment_coefficient: float = 0.0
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
        """The foil shape at camber ``s``.

        Parameters
        ----------
        camber : float
            ``s`` (length).

        Returns
        -------
        JoukowskiShape
            With its rates per unit ``s``.
        """
        if self.family == "kelly":
            return kelly_family(camber, r_c=self.r_c, k=self.k)
        if self.family == "circle":
            return JoukowskiShape(r_c=self.r_c, zeta_c=0j, a=0.0)
        return fixed_a_family(camber, a=self.a, eps0=self.eps0)

    def data(self, camber: float) -> ShapeData:
        """Shape-only quantities at camber ``s`` (cached: frozen shapes reuse them).

        Parameters
        ----------
        camber : float
            ``s`` (length).

        Returns
        -------
        ShapeData
        """
        key = float(camber)
        hit = self._cache.get(key)
        if hit is not None:
            return hit
        d = _shape_data(self, self.shape(key))
        if len(self._cache) > 64:  # RK stages of an actuated shape never repeat a camber
            self._cache.clear()
        self._cache[key] = d
        return d


_NODES: dict = {}


def _nodes(n: int) -> np.ndarray:
    """:func:`~headway.models.foil.geometry.circle_nodes`, computed once per ``n``."""
    z = _NODES.get(n)
    if z is None:
        z = _NODES[n] = circle_nodes(n)
        z.setflags(write=False)
    return z


def _shape_data(model: FoilModel, shape: JoukowskiShape) -> ShapeData:
    """Every shape-only quantity of one shape from one set of boundary samples.

    The same quadratures as :func:`~headway.models.foil.impulse.inertia_matrix`,
    :func:`~headway.models.foil.impulse.shape_impulse` and the centroid methods
    of the shape (trapezoid rule on ``model.nodes`` circle nodes), with the map
    evaluated once and the FFT shape potential summed on the nodes by an FFT.
    """
    n, rho = model.nodes, model.rho
    nodes = _nodes(n)
    Z = shape.map(nodes)
    dZ = 1j * nodes * shape.dmap(nodes)  # dZ/dphi
    two_pi = 2 * np.pi
    coeffs = shape_stream_coefficients(shape, n)
    # w_s on the nodes: sum_k c_k sigma_j^-k = sum_k c_k exp(-2 pi i j k/n), an FFT
    padded = np.zeros(n, dtype=complex)
    padded[1 : coeffs.size + 1] = coeffs
    phis = np.vstack([np.real(rigid_potentials(shape, nodes)), np.real(np.fft.fft(padded))[None, :]])
    P = 1j * rho * two_pi * np.mean(phis * dZ, axis=-1)
    L = rho * two_pi * np.mean(phis * np.real(np.conj(Z) * dZ), axis=-1)
    kirchhoff = np.stack([P.real, P.imag, L])  # (3, 4): columns w1, w2, w3, w_s
    Ma = kirchhoff[:, :3]
    Ma = 0.5 * (Ma + Ma.T)
    m = shape.mass(rho)
    area = shape.area
    first = complex(np.mean(np.abs(Z) ** 2 * dZ) * two_pi / 2j)
    mZc = rho * first
    J0 = float(rho * np.real(np.mean(Z * np.conj(Z) ** 2 * dZ) * two_pi / 4j))
    Mb = np.array([[m, 0.0, -mZc.imag], [0.0, m, mZc.real], [-mZc.imag, mZc.real, J0]])
    inertia = Ma + Mb
    Zc = complex(first / area)
    g = np.imag(np.conj(shape.dmap_ds(nodes)) * dZ)  # normal rate
    dZc = complex((np.mean(Z * g) * two_pi - Zc * (np.mean(g) * two_pi)) / area)
    if model.body_momentum == "exact":
        Bb = np.array([m * dZc.real, m * dZc.imag, m * np.imag(np.conj(Zc) * dZc) + model.h_int])
    else:
        Bb = body_shape_momentum(shape, rho=rho, model=model.body_momentum, h_int=model.h_int, n=n)
    closed = kelly_shape_coefficients(shape) if model.potential_method == "closed" and model.family != "circle" \
        else None
    sT = shape.sigma_T
    if model.family == "circle":  # no trailing edge
        dw_rigid, dws = np.full(3, np.nan + 0j), np.nan + 0j
    else:
        dw_rigid = rigid_potentials(shape, np.array([sT]), derivative=True)[:, 0]
        if closed is not None:
            dws = _closed_shape_dw(shape, closed, np.array([sT]))[0]
        else:
            dws = laurent_eval(coeffs, np.array([sT]), True)[0]
    return ShapeData(
        shape=shape, inertia=inertia, shape_impulse=kirchhoff[:, 3] + Bb, sigma_T=complex(sT),
        dw_T=np.append(dw_rigid, dws), centroid=Zc, centroid_rate=dZc, inertia_inv=np.linalg.inv(inertia),
        kirchhoff=kirchhoff, mass=m, polar_moment=J0, ws_closed=closed, ws_coeffs=coeffs,
    )



def _closed_shape_dw(shape: JoukowskiShape, coef, sigma):
    """``dw_s/dsigma`` of the Kelly-lab closed form (as :func:`~.potential.shape_potential`)."""
    A1, A2, A3 = coef
    zp = shape.r_c * sigma
    zc = shape.zeta_c
    return shape.r_c * (-A1 / zp**2 - A2 / (zp + zc) ** 2 - A3 * zc / (zp * (zp + zc)))


def _shape_w(model: FoilModel, d: ShapeData, sigma, derivative: bool):
    """Unit shape-change potential (or its derivative) by the model's method, cached coefficients."""
    if d.ws_closed is not None:
        if derivative:
            return _closed_shape_dw(d.shape, d.ws_closed, sigma)
        A1, A2, A3 = d.ws_closed
        zp = d.shape.r_c * sigma
        zc = d.shape.zeta_c
        return A1 / zp + A2 / (zp + zc) + A3 * np.log1p(zc / zp)
    return laurent_eval(d.ws_coeffs, sigma, derivative)


@dataclass(frozen=True)
class FoilState:
    """Foil and wake at one instant between events (immutable).

    Parameters
    ----------
    t : float
        Time (T).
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
        Total linear impulse of body and fluid, lab axes: conserved in the ideal model, changed
        only by body drag (:mod:`~headway.models.foil.drag`).
    angular_impulse : float
        Total angular impulse about the lab origin (likewise).
    n_shed, n_removed : int
        Vortices shed and removed so far.
    drag_work : float
        Work done on the body by drag since the start (M L^2/T^2, <= 0; 0 in the ideal model).
    births : ndarray of float, shape (N,)
        Release time of each vortex (T): the age of its viscous core
        (:mod:`~headway.models.foil.cores`).

    Attributes
    ----------
    n_vortices : int
        ``N``, the vortices in the wake.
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
    drag_work: float = 0.0
    births: np.ndarray = field(default_factory=lambda: np.zeros(0))

    @property
    def n_vortices(self) -> int:
        return int(self.sigma.size)

    def with_(self, **changes) -> "FoilState":
        """A copy with some fields replaced.

        Parameters
        ----------
        **changes
            Fields by name.

        Returns
        -------
        FoilState
        """
        return replace(self, **changes)


@dataclass(frozen=True)
class Rates:
    """Velocities of a state for a given camber rate.

    Parameters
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

    Returns
    -------
    FoilState
    """
    M = model.data(camber).inertia
    Pb = M @ np.array([u, v, omega], dtype=float)
    P, L = impulse_to_lab(complex(Pb[0], Pb[1]), Pb[2], x0, theta)
    return FoilState(t=float(t), x0=complex(x0), theta=float(theta), camber=float(camber),
                     impulse=P, angular_impulse=L)


class _AtVortices:
    """Map quantities at the vortices, sharing ``zeta = zeta_c + r_c sigma`` and its powers.

    The formulas are those of :class:`~headway.models.foil.geometry.JoukowskiShape`
    (``map``, ``dmap``, ``d2map``, ``dmap_ds``), of
    :func:`~headway.models.foil.potential.rigid_potentials` and of
    :func:`~headway.models.foil.impulse.vortex_unit_impulses` (closed ``H``).
    """

    __slots__ = ("s", "zp", "izp", "izq", "a2", "ratio", "F")

    def __init__(self, shape: JoukowskiShape, s: np.ndarray):
        r, zc = shape.r_c, shape.zeta_c
        self.s = s
        self.zp = r * s
        self.izp = 1.0 / self.zp
        zq = self.zp + zc  # = zeta
        self.izq = 1.0 / zq
        self.a2 = shape.a**2
        self.ratio = self.a2 * self.izq * self.izq  # a^2/zeta^2
        self.F = zq + self.a2 * self.izq

    def impulse_sums(self, shape: JoukowskiShape, gamma, rho):
        """``sum_k Gamma_k [Re p_k, Im p_k, l_k]`` (relation (star))."""
        r, zc, s = shape.r_c, shape.zeta_c, self.s
        p = -1j * rho * r * (s - 1.0 / np.conj(s))
        C = np.conj(zc) - shape.k * zc
        G = r**2 * zc * self.izp + r**2 * self.a2 * self.izp * self.izq + self.a2 * C * self.izq
        d0 = r**2 + abs(zc) ** 2 + shape.a**4 / (r**2 - abs(zc) ** 2)
        l = -0.5 * rho * (np.abs(self.F) ** 2 - (d0 + 2.0 * np.real(G)))
        return np.array([gamma @ p.real, gamma @ p.imag, gamma @ l])

    def rigid_dw(self, shape: JoukowskiShape, U: complex, Omega: float):
        """``u dw1 + v dw2 + Omega dw3`` (``d/dsigma``)."""
        r, zc = shape.r_c, shape.zeta_c
        C = np.conj(zc) - shape.k * zc
        izp2 = self.izp * self.izp
        izq2 = self.izq * self.izq
        d1 = r**2 * izp2 - self.a2 * izq2
        d2 = 1j * r**2 * izp2 + 1j * self.a2 * izq2
        dG = (-(r**2) * zc * izp2 - r**2 * self.a2 * (2 * self.zp + zc) * (izp2 * izq2)
              - self.a2 * C * izq2)
        return r * (U.real * d1 + U.imag * d2 + Omega * (-1j * dG))


def _solve_velocity(model: FoilModel, d: ShapeData, x0, theta, gamma, impulse, angular_impulse, camber_rate,
                    vortex_sums):
    P_lab = complex(impulse)
    Pb = P_lab * np.exp(-1j * theta)
    Lb = float(angular_impulse - np.imag(np.conj(complex(x0)) * P_lab))
    rhs = np.array([Pb.real, Pb.imag, Lb])
    if vortex_sums is not None:
        rhs = rhs - vortex_sums
    if camber_rate != 0:
        rhs = rhs - camber_rate * d.shape_impulse
    V = d.inertia_inv @ rhs
    return complex(V[0], V[1]), float(V[2])


def body_velocity_of(model: FoilModel, x0, theta, camber, sigma, gamma, impulse, angular_impulse,
                     camber_rate):
    """Relation (star): ``(U, Omega)`` for a configuration and camber rate.

    Parameters
    ----------
    model : FoilModel
    x0 : complex
        Lab position of the body origin (length).
    theta : float
        Heading (rad).
    camber : float
        ``s`` (length).
    sigma : ndarray of complex
        Circle-plane vortex positions.
    gamma : ndarray
        Circulations (counter-clockwise positive).
    impulse, angular_impulse : complex, float
        Total impulse, lab frame (``L`` about the lab origin).
    camber_rate : float
        ``ds/dt``.

    Returns
    -------
    U : complex
        ``u + i v``, velocity of ``Z = 0`` in body axes.
    Omega : float
        ``d theta/dt`` (rad/time).
    """
    d = model.data(camber)
    sums = _AtVortices(d.shape, sigma).impulse_sums(d.shape, gamma, model.rho) if sigma.size else None
    return _solve_velocity(model, d, x0, theta, gamma, impulse, angular_impulse, camber_rate, sums)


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
                  state.angular_impulse, camber_rate, vortex_cores(model, state))


def vortex_cores(model: FoilModel, state: FoilState, t: float | None = None):
    """The vortices' core parameters at ``t`` (default ``state.t``), or ``None`` for point vortices."""
    if not has_cores(model):
        return None
    if state.births.size != state.sigma.size:
        raise ValueError(f"a model with viscous cores needs the vortices' release times: state.births has "
                         f"{state.births.size} for {state.sigma.size} vortices")
    return core_squares(model, state.t if t is None else t, state.births)


_NO_SHAPE_FLOW = np.zeros(0, dtype=np.complex128)


def _rates(model, x0, theta, camber, sigma, gamma, impulse, angular_impulse, camber_rate, core2=None) -> Rates:
    d = model.data(camber)
    shape = d.shape
    if sigma.size == 0:
        U, Omega = _solve_velocity(model, d, x0, theta, gamma, impulse, angular_impulse, camber_rate, None)
        e = np.zeros(0, complex)
        return Rates(U, Omega, camber_rate, e, e)
    if kernels.fused_enabled():  # the compiled stage (rates_kernel); this function is its twin
        dW_self = kernels.self_induced_dw(sigma, gamma, model.blob)
        if core2 is not None:
            dW_self = dW_self + pair_dw(sigma, gamma, core2)
        closed = d.ws_closed is not None
        dW_shape = _shape_w(model, d, sigma, True) if camber_rate != 0 and not closed else _NO_SHAPE_FLOW
        A1, A2, A3 = d.ws_closed if closed else (0j, 0j, 0j)
        U, Omega, q, dsigma = rates_kernel.stage_rates(
            np.ascontiguousarray(sigma, dtype=np.complex128), np.ascontiguousarray(gamma, dtype=np.float64),
            dW_self, dW_shape, shape.r_c, shape.zeta_c, shape.a, shape.k, float(model.rho), shape.dzeta_c,
            shape.dr_c, shape.da, d.inertia_inv, d.shape_impulse, closed, complex(A1), complex(A2), complex(A3),
            complex(x0), float(theta), complex(impulse), float(angular_impulse), float(camber_rate))
        return Rates(U, Omega, camber_rate, q, dsigma)
    at = _AtVortices(shape, sigma)
    U, Omega = _solve_velocity(model, d, x0, theta, gamma, impulse, angular_impulse, camber_rate,
                               at.impulse_sums(shape, gamma, model.rho))
    dW = at.rigid_dw(shape, U, Omega)
    if camber_rate != 0:
        dW = dW + camber_rate * _shape_w(model, d, sigma, True)
    dW = dW + kernels.self_induced_dw(sigma, gamma, model.blob)
    if core2 is not None:
        dW = dW + pair_dw(sigma, gamma, core2)
    one_minus = 1.0 - at.ratio
    Fp = shape.r_c * one_minus
    d2 = 2.0 * shape.r_c**2 * at.a2 * at.izq**3
    routh = 0.25j * gamma / np.pi * d2 / Fp
    q = np.conj((dW + routh) / Fp)
    rel = q - (U + 1j * Omega * at.F)
    if camber_rate != 0:
        dF_ds = (shape.dzeta_c + sigma * shape.dr_c) * one_minus + 2.0 * shape.a * shape.da * at.izq
        rel = rel - camber_rate * dF_ds
    return Rates(U, Omega, camber_rate, q, rel / Fp)


def state_derivative(model: FoilModel, t: float, y: np.ndarray, gamma: np.ndarray, impulse: complex,
                     angular_impulse: float, camber_rate: Callable[[float, float, float], float], births=None):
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
    births : ndarray, shape (N,), optional
        Release times of the vortices (T), for a model with viscous cores (their size at ``t``).

    Returns
    -------
    dy : ndarray of complex, shape (3 + N,)
    rates : Rates
    """
    x0, theta, camber = y[0], y[1].real, y[2].real
    sdot = float(camber_rate(t, theta, camber))
    core2 = core_squares(model, t, births) if has_cores(model) and y.size > 3 else None
    r = _rates(model, x0, theta, camber, y[3:], gamma, impulse, angular_impulse, sdot, core2)
    dy = np.empty_like(y)
    dy[0] = np.exp(1j * theta) * r.U
    dy[1] = r.Omega
    dy[2] = sdot
    dy[3:] = r.dsigma
    return dy, r


def lab_vortex_positions(model: FoilModel, state: FoilState) -> np.ndarray:
    """Lab positions ``z_k = x0 + exp(i theta) F(sigma_k)`` of the vortices.

    Parameters
    ----------
    model : FoilModel
    state : FoilState

    Returns
    -------
    ndarray of complex, shape (N,)
        Lab positions (length).
    """
    if state.sigma.size == 0:
        return np.zeros(0, complex)
    return state.x0 + np.exp(1j * state.theta) * model.data(state.camber).shape.map(state.sigma)


def centroid_velocity(model: FoilModel, camber: float, U: complex, Omega: float, camber_rate: float) -> complex:
    """Velocity of the centroid in body axes: ``U + i Omega Z_c + (ds/dt) dZ_c/ds``.

    Parameters
    ----------
    model : FoilModel
    camber : float
        ``s`` (length).
    U : complex
        Velocity of ``Z = 0``, body axes.
    Omega : float
        Angular velocity (rad/time).
    camber_rate : float
        ``ds/dt``.

    Returns
    -------
    complex
        Body axes (length/time).
    """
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

    Parameters
    ----------
    model : FoilModel
    camber : float
        ``s`` (length).
    U : complex
        Velocity of ``Z = 0``, body axes.
    Omega : float
        Angular velocity (rad/time).
    camber_rate : float
        ``ds/dt``.

    Returns
    -------
    float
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

    Parameters
    ----------
    model : FoilModel
    state : FoilState

    Returns
    -------
    float
        ``H`` (mass length^2/time^2).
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

    Parameters
    ----------
    model : FoilModel
    state : FoilState
    U : complex
        Velocity of ``Z = 0``, body axes.
    Omega : float
        Angular velocity (rad/time).
    camber_rate : float
        ``ds/dt``.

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
    P_body = _dipole_impulse(model, d, U, Omega, camber_rate, s, g, max(n, 512))
    # Kirchhoff integral of the body-motion and shape potentials (linear in the velocities)
    K = d.kirchhoff
    L_fluid = K[2, 0] * U.real + K[2, 1] * U.imag + K[2, 2] * Omega + (K[2, 3] * camber_rate if camber_rate else 0.0)
    m = d.mass
    L_body = d.polar_moment * Omega + m * np.imag(np.conj(d.centroid) * U)
    if camber_rate != 0:
        if model.body_momentum == "exact":
            L_body += camber_rate * (m * np.imag(np.conj(d.centroid) * d.centroid_rate) + model.h_int)
        else:
            L_body += camber_rate * d.shape_impulse[2] - camber_rate * K[2, 3]
    L_vort = 0.0
    if s.size:
        L_vort = -0.5 * rho * (g @ np.abs(shape.map(s)) ** 2)
        # The trapezoid rule on nb nodes resolves the sheet of a vortex at |sigma| to |sigma|^-nb:
        # far vortices by quadrature, vortices hugging the body by the Fourier series of |Z|^2
        # (the sheet integral of a vortex is -Gamma times the harmonic extension of |Z|^2).
        nb = 1024
        far = np.log(np.abs(s)) * nb > 36.0
        if far.any():
            nodes_b = _nodes(nb)
            Zb = shape.map(nodes_b)
            dWv = kernels.induced_dw(nodes_b, s[far], g[far])
            gamma_dl = np.real(1j * nodes_b * dWv)  # tangential slip of the vortex flow, per d phi
            L_vort += -0.5 * rho * 2 * np.pi * np.mean(np.abs(Zb) ** 2 * gamma_dl)
        if (~far).any():
            H = harmonic_extension(shape, s[~far], method="series", n=n)
            L_vort += 0.5 * rho * (g[~far] @ H)
    return impulse_to_lab(P_body, float(L_body + L_fluid + L_vort), state.x0, state.theta)


def _dipole_impulse(model: FoilModel, d: ShapeData, U, Omega, camber_rate, s, g, nq: int) -> complex:
    """Linear impulse from the far-field dipole ``P = -2 pi rho A_1``, ``2 pi i A_1 = oint W dZ``.

    As :func:`~headway.models.foil.impulse.dipole_impulse` (contour ``|sigma| = 1.5 max(1, |sigma_k|)``,
    ``nq`` nodes), with the vortices' potential from the compiled
    :func:`~headway.models.foil.kernels.induced_w` and the shape potential by the model's method.
    """
    shape = d.shape
    R = 1.5 * max(1.0, float(np.max(np.abs(s), initial=1.0)))
    sigma = R * _nodes(nq)
    w = rigid_potentials(shape, sigma)
    W = U.real * w[0] + U.imag * w[1] + Omega * w[2]
    if camber_rate != 0:
        W = W + camber_rate * _shape_w(model, d, sigma, False)
    if s.size:
        W = W + kernels.induced_w(sigma, s, g)
    contour = 2 * np.pi * np.mean(W * shape.dmap(sigma) * 1j * sigma)  # oint W dZ
    return complex(-2 * np.pi * model.rho * contour / (2j * np.pi))

"""Added mass, body inertia, shape-change and vortex impulses, and the body-velocity law.

Conventions
-----------
* Generalised velocity ``V = [u, v, Omega]``: ``u + i v`` is the velocity of the
  body origin ``Z = 0`` in body axes, ``Omega`` the angular velocity
  (counter-clockwise).  Impulse vectors ``[P_x, P_y, L]`` are in body axes,
  with ``L`` about ``Z = 0``.  Complex numbers ``P = P_x + i P_y`` for planar
  vectors.
* Circulation ``Gamma`` positive counter-clockwise; each vortex has an image
  ``-Gamma`` at ``1/conj(sigma_k)`` (bound circulation ``-sum Gamma``).
* Density ``rho`` (mass / length^2) of fluid and body (equal density) is a
  keyword defaulting to 1.  Impulse: mass length / time; angular impulse:
  mass length^2 / time.
* Lab frame: ``z = x0 + exp(i theta) Z``.

The algebraic velocity law (spec section 5.1, relation (star); Kelly-lab
thesis eq. 3.64 as cited by the spec)::

    M(s) V = [P0, L0] - B(s) ds/dt - sum_k Gamma_k [Re p_k, Im p_k, l_k]

with ``M = M_a + M_b`` (added mass plus equal-density body inertia),
``B = B_a + B_b`` (fluid and body shape-change impulses) and the unit vortex
impulses ``p_k, l_k`` (spec section 5.2).
"""

from __future__ import annotations

import numpy as np

from .geometry import JoukowskiShape, circle_nodes
from .potential import (
    complex_potential,
    laurent_eval,
    potential_derivative,
    rigid_potentials,
    shape_potential,
)

__all__ = [
    "boundary_impulse",
    "added_mass",
    "body_inertia",
    "inertia_matrix",
    "shift_inertia",
    "kelly_inertia_matrix",
    "fluid_shape_impulse",
    "body_shape_momentum",
    "shape_impulse",
    "harmonic_extension",
    "vortex_unit_impulses",
    "kelvin_impulse",
    "body_velocity",
    "impulse_to_body",
    "impulse_to_lab",
    "dipole_impulse",
    "sheet_impulse",
]

_DEFAULT_NODES = 256


def _as_vortices(vortex_sigma, gammas):
    s = np.atleast_1d(np.asarray(vortex_sigma, dtype=complex))
    g = np.atleast_1d(np.asarray(gammas, dtype=float))
    if s.shape != g.shape:
        raise ValueError(f"vortex_sigma and gammas must have the same shape, got {s.shape} and {g.shape}")
    return s, g


def _vec(P, L):
    return np.array([complex(P).real, complex(P).imag, float(L)])


# ---------------------------------------------------------------- added mass
def boundary_impulse(shape: JoukowskiShape, phi_values, *, rho: float = 1.0) -> np.ndarray:
    """Kirchhoff impulse of exterior potential flow from boundary potential values.

    ``P = i rho oint phi dZ`` and ``L = rho oint phi d(|Z|^2/2)``, counter-
    clockwise (Lamb's ``-rho oint phi n dl`` with ``n`` out of the body; spec
    section 5.2), by the trapezoid rule on the circle nodes.

    Parameters
    ----------
    shape : JoukowskiShape
    phi_values : real array_like, shape (..., N)
        Velocity potential ``Re W`` at ``sigma_j = exp(2 pi i j/N)``.
    rho : float
        Fluid density.

    Returns
    -------
    ndarray, shape (..., 3)
        ``[P_x, P_y, L]`` (body axes, ``L`` about ``Z = 0``).
    """
    phi = np.asarray(phi_values, dtype=float)
    N = phi.shape[-1]
    sigma = circle_nodes(N)
    Z = shape.map(sigma)
    dZ = 1j * sigma * shape.dmap(sigma)  # dZ/dphi
    P = 1j * rho * 2 * np.pi * np.mean(phi * dZ, axis=-1)
    L = rho * 2 * np.pi * np.mean(phi * np.real(np.conj(Z) * dZ), axis=-1)
    return np.stack([P.real, P.imag, L], axis=-1)


def shift_inertia(M, point: complex) -> np.ndarray:
    """Re-express a 3x3 inertia matrix about another body point.

    With ``V_p = [u_p, v_p, Omega]`` the velocity of the point ``Z_p`` and the
    impulse ``[P_x, P_y, L_p]`` with ``L_p`` about ``Z_p``:
    ``V = T V_p``, ``T = [[1, 0, Y_p], [0, 1, -X_p], [0, 0, 1]]`` and
    ``M_p = T^T M T`` (``L_p = L - Im(conj(Z_p) P)``).

    Parameters
    ----------
    M : array_like, shape (3, 3)
        Inertia about ``Z = 0`` (body axes).
    point : complex
        ``Z_p`` (length), body axes.

    Returns
    -------
    ndarray, shape (3, 3)
    """
    p = complex(point)
    T = np.array([[1.0, 0.0, p.imag], [0.0, 1.0, -p.real], [0.0, 0.0, 1.0]])
    return T.T @ np.asarray(M, dtype=float) @ T


def added_mass(shape: JoukowskiShape, *, rho: float = 1.0, about: complex = 0.0,
               n: int = _DEFAULT_NODES) -> np.ndarray:
    """Added-mass tensor ``M_a`` (3x3, body axes) from Kirchhoff boundary integrals.

    Column ``j`` is the fluid impulse ``[P_x, P_y, L]`` of the unit potential
    ``w_j`` (``u = 1``, ``v = 1``, ``Omega = 1``), spec section 5.2.

    Parameters
    ----------
    shape : JoukowskiShape
    rho : float
        Fluid density.
    about : complex
        Reference point (default ``Z = 0``); see :func:`shift_inertia`.
    n : int
        Boundary nodes.

    Returns
    -------
    ndarray, shape (3, 3)
        Symmetric (mass; mass length; mass length^2).
    """
    phis = np.real(rigid_potentials(shape, circle_nodes(n)))
    M = boundary_impulse(shape, phis, rho=rho).T
    M = 0.5 * (M + M.T)  # symmetric to round-off; symmetrise exactly
    return shift_inertia(M, about) if about != 0 else M


def body_inertia(shape: JoukowskiShape, *, rho: float = 1.0, about: complex = 0.0,
                 n: int = _DEFAULT_NODES) -> np.ndarray:
    """Rigid-body inertia ``M_b`` of the uniform (equal-density) body, body axes.

    ``[[m, 0, -m Y_c], [0, m, m X_c], [-m Y_c, m X_c, J_0]]`` with ``m = rho A``,
    centroid ``Z_c = X_c + i Y_c`` and ``J_0 = rho int |Z|^2 dA`` about ``Z = 0``
    (spec section 5.2).

    Parameters
    ----------
    shape : JoukowskiShape
    rho : float
        Body density.
    about : complex
        Reference point; see :func:`shift_inertia`.
    n : int
        Boundary nodes for the centroid and polar moment.

    Returns
    -------
    ndarray, shape (3, 3)
        Symmetric (mass; mass length; mass length^2).
    """
    m = shape.mass(rho)
    mZc = rho * shape.first_moment(n)
    J0 = shape.polar_moment(rho, n)
    M = np.array([[m, 0.0, -mZc.imag], [0.0, m, mZc.real], [-mZc.imag, mZc.real, J0]])
    return shift_inertia(M, about) if about != 0 else M


def inertia_matrix(shape: JoukowskiShape, *, rho: float = 1.0, about: complex = 0.0,
                   n: int = _DEFAULT_NODES) -> np.ndarray:
    """Total inertia ``M = M_a + M_b`` (body plus fluid), 3x3, body axes.

    Symmetric positive definite.

    Parameters
    ----------
    shape, rho, about, n
        As for :func:`added_mass` (``rho`` is the density of fluid and body alike).

    Returns
    -------
    ndarray, shape (3, 3)
    """
    return added_mass(shape, rho=rho, about=about, n=n) + body_inertia(shape, rho=rho, about=about, n=n)


def kelly_inertia_matrix(shape: JoukowskiShape, *, rho: float = 1.0) -> np.ndarray:
    """Closed-form total inertia ``M`` about ``Z = 0`` (Kelly-lab "simplified" matrix).

    Xiong 2007 thesis eq. 8.10 as cited by the spec (section 5.2), scaled by
    ``rho``; valid for any foil whose circle passes through ``zeta = a``::

        M11 = 2 pi (r_c^2 - a^2),  M22 = 2 pi (r_c^2 + a^2),  M12 = 0,
        M13 + i M23 = 2 pi i (r_c^2 zeta_c + a^2 conj(zeta_c) - a^2 k zeta_c),
        M33 = pi r_c^4 (1-k^4)/2 + 2 pi a^2 (1+k^2) Re(zeta_c^2)
              + 2 pi (r_c^2 - k a^2)|zeta_c|^2 + 2 pi a^4

    (the spec's absolute value around M33 is immaterial: M33 > 0).

    Parameters
    ----------
    shape : JoukowskiShape
        A foil whose circle passes through ``zeta = a``.
    rho : float
        Density of fluid and body.

    Returns
    -------
    ndarray, shape (3, 3)
    """
    if not shape.has_cusp:
        raise ValueError("shape must pass through its cusp pre-image zeta = a for the closed-form inertia")
    r2, zc, a2, k = shape.r_c**2, shape.zeta_c, shape.a**2, shape.k
    m13 = 2j * np.pi * (r2 * zc + a2 * np.conj(zc) - a2 * k * zc)
    m33 = (np.pi * r2**2 * (1 - k**4) / 2 + 2 * np.pi * a2 * (1 + k**2) * np.real(zc**2)
           + 2 * np.pi * (r2 - k * a2) * abs(zc) ** 2 + 2 * np.pi * a2**2)
    M = np.array([[2 * np.pi * (r2 - a2), 0.0, m13.real], [0.0, 2 * np.pi * (r2 + a2), m13.imag],
                  [m13.real, m13.imag, m33]])
    return rho * M


# ------------------------------------------------------------ shape change
def fluid_shape_impulse(shape: JoukowskiShape, *, rho: float = 1.0, n: int = _DEFAULT_NODES) -> np.ndarray:
    """Fluid impulse ``B_a`` per unit ``ds/dt``: Kirchhoff integrals of ``Re w_s``.

    Parameters
    ----------
    shape : JoukowskiShape
        The shape with its rates.
    rho : float
        Fluid density.
    n : int
        Boundary nodes.

    Returns
    -------
    ndarray, shape (3,)
        ``[P_x, P_y, L]`` per unit camber rate (body axes, ``L`` about ``Z = 0``).
    """
    phi_s = np.real(shape_potential(shape, circle_nodes(n), n=n))
    return boundary_impulse(shape, phi_s, rho=rho)


def body_shape_momentum(shape: JoukowskiShape, *, rho: float = 1.0, model: str = "exact", h_int: float = 0.0,
                        n: int = _DEFAULT_NODES) -> np.ndarray:
    """Body's own momentum ``B_b`` per unit ``ds/dt`` due to shape change.

    Parameters
    ----------
    shape : JoukowskiShape
    rho : float
        Body density.
    model : {"exact", "kelly_lab"}
        ``"exact"`` (default, spec section 5.3): linear part ``rho A dZ_c/ds``,
        exact for a uniform body whatever its interior kinematics (Reynolds
        transport); angular part ``rho A Im(conj(Z_c) dZ_c/ds) + h_int``.
        ``"kelly_lab"``: the Kelly-lab coefficients (thesis eq. 8.12 as cited
        by the spec, section 5.4)
        ``L = m2 zeta_c' + m3 a'``, ``A = Re(J2 zeta_c' + J3 a')`` with
        ``m2 = pi r_c^2 (1 - 2k^2 + k^4 conj(zeta_c)^2/a^2)``,
        ``m3 = pi (2a conj(zeta_c) - 2ak zeta_c + 2 r_c^2 k^3 conj(zeta_c)/a)``,
        ``J2 = -i pi r_c^2 (conj(zeta_c) + 2k^3 zeta_c - k^5 conj(zeta_c)(r_c^2 + |zeta_c|^2)/a^2)``,
        ``J3 = -i pi (2a^3 + a conj(zeta_c)^2 + a k^2 zeta_c^2 - r_c^2 k^4 (r_c^2 + 2|zeta_c|^2)/a)``,
        times ``rho``.  Its linear part disagrees with the exact value (even in
        sign), see the spec section 5.4; kept only for comparison.
    h_int : float
        Internal angular momentum about the centroid per unit ``ds/dt``
        (``"exact"`` only).  ``0`` is the "mean-axis" convention: the
        deforming interior has no spin about its centroid.
    n : int
        Boundary nodes.

    Returns
    -------
    ndarray, shape (3,)
        ``[P_x, P_y, L]`` per unit camber rate.
    """
    if model == "exact":
        m = shape.mass(rho)
        Zc = shape.centroid(n)
        dZc = shape.centroid_rate(n)
        return np.array([m * dZc.real, m * dZc.imag, m * np.imag(np.conj(Zc) * dZc) + h_int])
    if model != "kelly_lab":
        raise ValueError(f"model must be 'exact' or 'kelly_lab', got {model!r}")
    r2, zc, a, k = shape.r_c**2, shape.zeta_c, shape.a, shape.k
    zb = np.conj(zc)
    m2 = np.pi * r2 * (1 - 2 * k**2 + k**4 * zb**2 / a**2)
    m3 = np.pi * (2 * a * zb - 2 * a * k * zc + 2 * r2 * k**3 * zb / a)
    J2 = -1j * np.pi * r2 * (zb + 2 * k**3 * zc - k**5 * zb * (r2 + abs(zc) ** 2) / a**2)
    J3 = -1j * np.pi * (2 * a**3 + a * zb**2 + a * k**2 * zc**2 - r2 * k**4 * (r2 + 2 * abs(zc) ** 2) / a)
    lin = m2 * shape.dzeta_c + m3 * shape.da
    ang = np.real(J2 * shape.dzeta_c + J3 * shape.da)
    return rho * np.array([lin.real, lin.imag, ang])


def shape_impulse(shape: JoukowskiShape, *, rho: float = 1.0, model: str = "exact", h_int: float = 0.0,
                  n: int = _DEFAULT_NODES) -> np.ndarray:
    """Total shape-change impulse ``B = B_a + B_b`` per unit ``ds/dt`` (see the two parts).

    Parameters
    ----------
    shape : JoukowskiShape
        The shape with its rates.
    rho : float
        Density of fluid and body.
    model, h_int : see :func:`body_shape_momentum`.
    n : int
        Boundary nodes.

    Returns
    -------
    ndarray, shape (3,)
        ``[P_x, P_y, L]`` per unit camber rate (body axes, ``L`` about ``Z = 0``).
    """
    return fluid_shape_impulse(shape, rho=rho, n=n) + body_shape_momentum(shape, rho=rho, model=model,
                                                                          h_int=h_int, n=n)


# ----------------------------------------------------------------- vortices
def harmonic_extension(shape: JoukowskiShape, sigma, *, method: str = "closed", n: int = _DEFAULT_NODES):
    """Harmonic extension ``H`` of ``|Z|^2`` from the body to the exterior.

    ``H(sigma) = d_0 + 2 Re sum_{j>=1} d_j sigma^-j`` with ``d_j`` the Fourier
    coefficients of ``|Z|^2`` on ``|sigma| = 1`` (spec section 5.2).

    Parameters
    ----------
    shape : JoukowskiShape
    sigma : complex array_like, ``|sigma| >= 1``
    method : {"closed", "series"}
        ``"closed"``: ``d_0 = r_c^2 + |zeta_c|^2 + a^4/(r_c^2 - |zeta_c|^2)`` and
        the sum is ``G = i w3`` in closed form (:func:`~.potential.rigid_potentials`;
        Kelly-lab thesis pp. 86-90 as cited by the spec).  ``"series"``: FFT of
        ``|Z|^2`` on ``n`` nodes.
    n : int
        Boundary nodes of ``"series"``.

    Returns
    -------
    ndarray of float (length^2)
    """
    sigma = np.asarray(sigma, dtype=complex)
    if method == "closed":
        d0 = shape.r_c**2 + abs(shape.zeta_c) ** 2 + shape.a**4 / (shape.r_c**2 - abs(shape.zeta_c) ** 2)
        G = 1j * rigid_potentials(shape, sigma)[2]
        return d0 + 2.0 * np.real(G)
    if method != "series":
        raise ValueError(f"method must be 'closed' or 'series', got {method!r}")
    nodes = circle_nodes(n)
    d = np.fft.fft(np.abs(shape.map(nodes)) ** 2) / n
    j = np.arange(1, n // 2)
    return d[0].real + 2.0 * np.real(laurent_eval(d[n - j], sigma))


def vortex_unit_impulses(shape: JoukowskiShape, vortex_sigma, *, rho: float = 1.0, method: str = "closed"):
    """Impulse and couple per unit circulation of vortex + image + bound sheet.

    ``p_k = -i rho r_c (sigma_k - 1/conj(sigma_k))`` and
    ``l_k = -(rho/2) (|F(sigma_k)|^2 - H(sigma_k))``, body axes, about ``Z = 0``
    (spec section 5.2; agree with the Kelly-lab thesis pp. 86-90 as cited).

    Parameters
    ----------
    shape : JoukowskiShape
    vortex_sigma : complex array_like, shape (N,)
        Circle-plane positions, ``|sigma_k| > 1``.
    rho : float
    method : {"closed", "series"}
        How ``H`` is evaluated (:func:`harmonic_extension`).

    Returns
    -------
    p : ndarray of complex, shape (N,)
        Linear impulse per unit ``Gamma`` (units rho * length), body axes.
    l : ndarray of float, shape (N,)
        Angular impulse about ``Z = 0`` per unit ``Gamma`` (units rho * length^2).
    """
    s = np.atleast_1d(np.asarray(vortex_sigma, dtype=complex))
    p = -1j * rho * shape.r_c * (s - 1.0 / np.conj(s))
    l = -0.5 * rho * (np.abs(shape.map(s)) ** 2 - harmonic_extension(shape, s, method=method))
    return p, l


def kelvin_impulse(shape: JoukowskiShape, U, Omega, camber_rate=0.0, vortex_sigma=(), gammas=(), *,
                   rho: float = 1.0, model: str = "exact", h_int: float = 0.0, n: int = _DEFAULT_NODES):
    """Total Kelvin impulse (body + fluid + vortices) of a configuration, body axes.

    ``[P_x, P_y, L] = M V + B ds/dt + sum_k Gamma_k [Re p_k, Im p_k, l_k]``
    (spec section 5.1).

    Parameters
    ----------
    shape : JoukowskiShape
    U : complex
        ``u + i v``, body axes.
    Omega : float
    camber_rate : float
    vortex_sigma, gammas : array_like
        Circle-plane vortex positions and circulations (counter-clockwise).
    rho, model, h_int, n : see :func:`body_shape_momentum`.

    Returns
    -------
    P : complex
        Linear impulse (body axes).
    L : float
        Angular impulse about ``Z = 0``.
    """
    s, g = _as_vortices(vortex_sigma, gammas)
    V = np.array([complex(U).real, complex(U).imag, float(Omega)])
    total = inertia_matrix(shape, rho=rho, n=n) @ V
    if camber_rate != 0:
        total = total + camber_rate * shape_impulse(shape, rho=rho, model=model, h_int=h_int, n=n)
    if s.size:
        p, l = vortex_unit_impulses(shape, s, rho=rho)
        total = total + np.array([np.sum(g * p.real), np.sum(g * p.imag), np.sum(g * l)])
    return complex(total[0], total[1]), float(total[2])


def body_velocity(shape: JoukowskiShape, camber_rate=0.0, vortex_sigma=(), gammas=(), *, impulse: complex = 0.0,
                  angular_impulse: float = 0.0, rho: float = 1.0, model: str = "exact", h_int: float = 0.0,
                  n: int = _DEFAULT_NODES):
    """Body velocity from conservation of total impulse, relation (star).

    Solves ``M V = [P0, L0] - B ds/dt - sum_k Gamma_k [Re p_k, Im p_k, l_k]``
    (spec section 5.1; Kelly-lab thesis eq. 3.64 as cited there).

    Parameters
    ----------
    shape : JoukowskiShape
    camber_rate : float
        ``ds/dt``.
    vortex_sigma, gammas : array_like
        Circle-plane vortex positions and circulations (counter-clockwise).
    impulse : complex
        Total linear impulse ``P0`` in **body axes** (0 for a start from rest;
        use :func:`impulse_to_body` to convert a lab-frame value).
    angular_impulse : float
        Total angular impulse about the body origin ``Z = 0``.
    rho, model, h_int, n : see :func:`body_shape_momentum`.

    Returns
    -------
    U : complex
        ``u + i v`` of ``Z = 0`` in body axes.
    Omega : float
    """
    s, g = _as_vortices(vortex_sigma, gammas)
    rhs = _vec(impulse, angular_impulse)
    if camber_rate != 0:
        rhs = rhs - camber_rate * shape_impulse(shape, rho=rho, model=model, h_int=h_int, n=n)
    if s.size:
        p, l = vortex_unit_impulses(shape, s, rho=rho)
        rhs = rhs - np.array([np.sum(g * p.real), np.sum(g * p.imag), np.sum(g * l)])
    V = np.linalg.solve(inertia_matrix(shape, rho=rho, n=n), rhs)
    return complex(V[0], V[1]), float(V[2])


def impulse_to_body(P_lab: complex, L_lab: float, x0: complex, theta: float):
    """Convert a lab-frame impulse (``L`` about the lab origin) to body axes about ``Z = 0``.

    ``P_b = exp(-i theta) P_lab``, ``L_b = L_lab - Im(conj(x0) P_lab)``.

    Parameters
    ----------
    P_lab : complex
        Linear impulse, lab axes (mass length/time).
    L_lab : float
        Angular impulse about the lab origin (mass length^2/time).
    x0 : complex
        Lab position of the body origin ``Z = 0`` (length).
    theta : float
        Heading (rad, counter-clockwise).

    Returns
    -------
    P_b : complex
        Linear impulse, body axes.
    L_b : float
        Angular impulse about ``Z = 0``.
    """
    P_lab = complex(P_lab)
    return P_lab * np.exp(-1j * theta), float(L_lab - np.imag(np.conj(complex(x0)) * P_lab))


def impulse_to_lab(P_body: complex, L_body: float, x0: complex, theta: float):
    """Inverse of :func:`impulse_to_body`: lab axes, ``L`` about the lab origin.

    Parameters
    ----------
    P_body : complex
        Linear impulse, body axes (mass length/time).
    L_body : float
        Angular impulse about ``Z = 0`` (mass length^2/time).
    x0 : complex
        Lab position of the body origin (length).
    theta : float
        Heading (rad).

    Returns
    -------
    P_lab : complex
    L_lab : float
        About the lab origin.
    """
    P_lab = complex(P_body) * np.exp(1j * theta)
    return P_lab, float(L_body + np.imag(np.conj(complex(x0)) * P_lab))


# -------------------------------------------------------- independent checks
def dipole_impulse(shape: JoukowskiShape, U, Omega, camber_rate=0.0, vortex_sigma=(), gammas=(), *,
                   rho: float = 1.0, radius: float | None = None, n: int = _DEFAULT_NODES) -> complex:
    """Total linear impulse from the far-field dipole of the complex potential.

    ``P = -2 pi rho A_1`` where ``W ~ A_1/Z`` at infinity (spec section 5.2,
    "far-field check"), and ``2 pi i A_1 = oint W dZ`` on any circle
    ``|sigma| = R`` enclosing every vortex.  Uses only the potentials, not
    the inertia, shape-impulse or vortex-impulse formulas of relation (star),
    so it checks them.  Valid for the equal-density body: the body's own
    linear momentum is contained in the dipole.

    Parameters
    ----------
    shape, U, Omega, camber_rate, vortex_sigma, gammas : see :func:`kelvin_impulse`.
    rho : float
    radius : float, optional
        Contour radius in the circle plane; default ``1.5 max(1, |sigma_k|)``.
    n : int
        Quadrature nodes on the contour.

    Returns
    -------
    complex
        ``P`` in body axes.
    """
    s, g = _as_vortices(vortex_sigma, gammas)
    R = radius if radius is not None else 1.5 * max(1.0, float(np.max(np.abs(s), initial=1.0)))
    sigma = R * circle_nodes(n)
    W = complex_potential(shape, sigma, U, Omega, camber_rate, s, g, n=n)
    contour = 2 * np.pi * np.mean(W * shape.dmap(sigma) * 1j * sigma)  # oint W dZ
    A1 = contour / (2j * np.pi)
    return complex(-2 * np.pi * rho * A1)


def sheet_impulse(shape: JoukowskiShape, U, Omega, vortex_sigma=(), gammas=(), *, rho: float = 1.0,
                  n: int = 1024):
    """Impulse of the extended vorticity field for a rigidly moving body (no shape change).

    The body interior is filled with its own rigid velocity field
    (vorticity ``2 Omega``), the boundary carries the vortex sheet
    ``gamma = u_t(out) - u_t(in)``, and the free vortices are point vortices::

        P = -i rho [2 Omega int_D Z dA + oint Z gamma dl + sum Gamma_k Z_k]
        L = -(rho/2) [2 Omega int_D |Z|^2 dA + oint |Z|^2 gamma dl + sum Gamma_k |Z_k|^2]

    (Saffman's impulse of a vorticity field; spec section 5.2, extended-field
    check).  Independent of the Kirchhoff integrals and of ``p_k, l_k``.  With
    shape change the angular part would depend on the interior kinematics,
    so shape change is not supported here.

    Parameters
    ----------
    shape, U, Omega, vortex_sigma, gammas : see :func:`kelvin_impulse`.
    rho : float
    n : int
        Boundary nodes (the sheet of a vortex at ``|sigma_k|`` converges like
        ``|sigma_k|^-n``).

    Returns
    -------
    P : complex
    L : float
        Body axes, ``L`` about ``Z = 0``.
    """
    s, g = _as_vortices(vortex_sigma, gammas)
    U = complex(U)
    sigma = circle_nodes(n)
    Z = shape.map(sigma)
    Zphi = 1j * sigma * shape.dmap(sigma)
    dW = potential_derivative(shape, sigma, U, Omega, 0.0, s, g, n=_DEFAULT_NODES)
    Vb = U + 1j * Omega * Z
    gamma_dl = np.real(1j * sigma * dW) - np.real(np.conj(Zphi) * Vb)  # per d phi
    first = shape.first_moment(_DEFAULT_NODES)
    second = shape.polar_moment(1.0, _DEFAULT_NODES)
    Zk = shape.map(s)
    P = -1j * rho * (2 * Omega * first + 2 * np.pi * np.mean(Z * gamma_dl) + np.sum(g * Zk))
    L = -0.5 * rho * (2 * Omega * second + 2 * np.pi * np.mean(np.abs(Z) ** 2 * gamma_dl)
                      + np.sum(g * np.abs(Zk) ** 2))
    return complex(P), float(np.real(L))

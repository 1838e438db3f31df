"""Complex potentials of the Joukowski foil in the circle plane.

Conventions
-----------
* ``W(sigma)`` is the complex potential of the **absolute** fluid velocity
  written in body coordinates: ``u_f - i v_f = dW/dZ = W'(sigma) / F'(sigma)``,
  velocities resolved in body axes (length / time).  Lab velocities are
  ``exp(i theta)`` times body ones.
* Body velocity: ``U = u + i v`` is the velocity of the body origin ``Z = 0`` in
  body axes, ``Omega = d theta/dt`` (counter-clockwise positive); the camber
  rate is ``camber_rate = ds/dt``.
* Decomposition (spec section 3.2)::

      W = u w1 + v w2 + Omega w3 + (ds/dt) w_s + sum_k Gamma_k w_v(.; sigma_k)

* Circulation ``Gamma`` is positive counter-clockwise.  Vortex ``k`` (circle
  plane ``sigma_k``, ``|sigma_k| > 1``) comes with an image ``-Gamma_k`` at
  ``1/conj(sigma_k)``, so the bound circulation is ``-sum Gamma_k`` and the
  total circulation is zero (Kelvin, start from rest).
* Units: lengths as in the shape, density ``rho`` (mass / length^2) keyword,
  default 1.

Sources: spec ``hydrofoil.md`` sections 3-4 (boundary condition, closed-form
unit potentials and the Kelly-lab shape-change potential, cited there as
Xiong 2007 thesis p. 86; the Routh-corrected vortex velocity, thesis eqs.
5.62/5.64 as cited by the spec).  The unit potentials were re-derived here
from the principal parts of ``|Z|^2`` and of ``Z`` at the poles inside the
circle; the FFT route solves the same boundary-value problem for any map.
"""

from __future__ import annotations

import numpy as np

from .geometry import JoukowskiShape, circle_nodes

__all__ = [
    "stream_to_laurent",
    "laurent_eval",
    "rigid_potentials",
    "kelly_shape_coefficients",
    "shape_stream_coefficients",
    "shape_potential",
    "potential_coefficients",
    "vortex_sum",
    "vortex_potential",
    "complex_potential",
    "potential_derivative",
    "velocity_field",
    "vortex_velocities",
    "vortex_circle_rates",
    "kutta_circulation",
    "steady_potential_derivative",
    "kutta_joukowski_force",
]

_DEFAULT_NODES = 256


# --------------------------------------------------------------------------- Laurent
def stream_to_laurent(psi) -> np.ndarray:
    """Exterior potential whose imaginary part matches boundary stream values.

    Given samples ``psi_j = psi(phi_j)`` at ``phi_j = 2 pi j / N``, returns the
    coefficients ``c_1 .. c_{N/2-1}`` of ``w(sigma) = sum_k c_k sigma^-k`` with
    ``Im w = psi - mean(psi)`` on ``|sigma| = 1``: ``c_k = 2 i X[N-k]`` where
    ``X = fft(psi)/N`` (spec section 3.2, generic route).

    Parameters
    ----------
    psi : real array_like, shape (..., N)
        Boundary stream-function samples (length^2 / time per unit mode).

    Returns
    -------
    ndarray of complex, shape (..., N//2 - 1)
    """
    psi = np.asarray(psi, dtype=float)
    N = psi.shape[-1]
    X = np.fft.fft(psi, axis=-1) / N
    k = np.arange(1, N // 2)
    return 2j * X[..., N - k]


def laurent_eval(coeffs, sigma, derivative: bool = False):
    """Evaluate ``w = sum_{k>=1} c_k sigma^-k`` or its derivative ``dw/dsigma``.

    Parameters
    ----------
    coeffs : complex array_like, shape (K,) or (M, K)
        Coefficients of ``sigma^-1 .. sigma^-K``; a leading axis evaluates
        several series at once.
    sigma : complex array_like
        Points with ``|sigma| >= 1`` (the series converge outside the circle).
    derivative : bool
        Return ``dw/dsigma = -sum k c_k sigma^-(k+1)`` instead.

    Returns
    -------
    ndarray of complex, shape ``coeffs.shape[:-1] + sigma.shape``
    """
    c = np.asarray(coeffs, dtype=complex)
    sigma = np.asarray(sigma, dtype=complex)
    inv = 1.0 / sigma
    K = c.shape[-1]
    lead = c.shape[:-1]
    out = np.zeros(lead + sigma.shape, dtype=complex)
    shape = lead + (1,) * sigma.ndim
    if derivative:
        k = np.arange(1, K + 1)
        c = -k * c
    # Horner in 1/sigma: w = inv (c1 + inv (c2 + ...)); derivative gets one more inv
    for j in range(K - 1, -1, -1):
        out = (out + c[..., j].reshape(shape)) * inv
    if derivative:
        out = out * inv
    return out


# ------------------------------------------------------------- body potentials
def rigid_potentials(shape: JoukowskiShape, sigma, derivative: bool = False) -> np.ndarray:
    """Unit rigid-motion potentials ``w1`` (u = 1), ``w2`` (v = 1), ``w3`` (Omega = 1).

    Closed forms in ``zeta' = r_c sigma`` (spec section 3.2, Kelly-lab thesis
    p. 86 as cited there; re-derived from the principal parts at the poles
    inside the circle, valid for any circle with ``|zeta_c| < r_c``)::

        w1 = -r_c^2/zeta' + a^2/(zeta' + zeta_c)
        w2 = -i r_c^2/zeta' - i a^2/(zeta' + zeta_c)
        w3 = -i G,  G = r_c^2 zeta_c/zeta' + r_c^2 a^2/(zeta'(zeta'+zeta_c))
                        + a^2 (conj(zeta_c) - k zeta_c)/(zeta' + zeta_c)

    where ``G`` is the negative-power part of ``|Z|^2`` on the circle and
    ``k = a^2/(r_c^2 - |zeta_c|^2)``.  On ``|sigma| = 1``, ``Im w`` equals
    ``Im Z``, ``-Re Z`` and ``-|Z|^2/2`` up to constants (no penetration).

    Parameters
    ----------
    shape : JoukowskiShape
    sigma : complex array_like
        Circle-plane points, ``|sigma| >= 1``.
    derivative : bool
        Return ``dw_j/dsigma`` instead.

    Returns
    -------
    ndarray of complex, shape ``(3,) + sigma.shape``
        ``w_j`` in length^2/time per unit velocity (``w3``: per unit rate).
    """
    sigma = np.asarray(sigma, dtype=complex)
    r, zc, a2 = shape.r_c, shape.zeta_c, shape.a**2
    zp = r * sigma
    zq = zp + zc
    C = np.conj(zc) - shape.k * zc
    if not derivative:
        w1 = -(r**2) / zp + a2 / zq
        w2 = -1j * r**2 / zp - 1j * a2 / zq
        G = r**2 * zc / zp + r**2 * a2 / (zp * zq) + a2 * C / zq
        return np.stack([w1, w2, -1j * G])
    d1 = r**2 / zp**2 - a2 / zq**2
    d2 = 1j * r**2 / zp**2 + 1j * a2 / zq**2
    dG = -(r**2) * zc / zp**2 - r**2 * a2 * (2 * zp + zc) / (zp * zq) ** 2 - a2 * C / zq**2
    return r * np.stack([d1, d2, -1j * dG])


def kelly_shape_coefficients(shape: JoukowskiShape):
    """Coefficients ``(A1, A2, A3)`` of the Kelly-lab closed-form shape potential.

    ``w_s = A1/zeta' + A2/(zeta' + zeta_c) + A3 log((zeta' + zeta_c)/zeta')``
    per unit ``ds/dt`` with (spec section 3.2, Kelly-lab thesis p. 86 as cited)::

        A1 = -r_c^2 (zeta_c' + 2 a a'/zeta_c - a^2 zeta_c'/zeta_c^2)
        A2 = r_c^2 zeta_c' (a^2/zeta_c^2 - k^2) + conj(zeta_c') (a^2 - k^2 zeta_c^2) - 2 a a' k zeta_c
        A3 = 2 r_c^2 (a a'/zeta_c^2 - a^2 zeta_c'/zeta_c^3)

    Valid for a shape with fixed ``r_c`` (``dr_c = 0``), a cusp on the circle,
    rates that keep it there and keep the area (hence ``k``) fixed, and
    ``zeta_c != 0``: with ``r_c`` fixed these constraints leave exactly the
    Kelly family direction.

    Parameters
    ----------
    shape : JoukowskiShape
        A Kelly-family shape with its rates (:func:`~headway.models.foil.geometry.kelly_family`).

    Returns
    -------
    A1, A2, A3 : complex
        The coefficients (per unit ``ds/dt``).

    Raises
    ------
    ValueError
        If ``shape.dr_c != 0``, ``shape.zeta_c == 0``, the shape has no cusp, or
        the rates move the cusp off the circle or change the area.
    """
    if shape.dr_c != 0.0:
        raise ValueError(f"shape.dr_c must be 0 for the closed-form shape potential, got {shape.dr_c!r}")
    if shape.zeta_c == 0:
        raise ValueError("shape.zeta_c must be nonzero for the closed-form shape potential, got 0")
    if not shape.has_cusp:
        raise ValueError("shape must pass through its cusp pre-image zeta = a for the closed-form shape potential")
    tangential = np.real(np.conj(shape.a - shape.zeta_c) * (shape.da - shape.dzeta_c))
    if abs(tangential) > 1e-9 * shape.r_c * (abs(shape.da) + abs(shape.dzeta_c) + 1.0):
        raise ValueError(
            "shape rates must keep the cusp on the circle (Re(conj(a - zeta_c)(da - dzeta_c)) = 0) "
            f"for the closed-form shape potential, got {tangential!r}"
        )
    zc2 = abs(shape.zeta_c) ** 2
    dk = (2 * shape.a * shape.da * (shape.r_c**2 - zc2)
          + 2 * shape.a**2 * np.real(np.conj(shape.zeta_c) * shape.dzeta_c))
    if abs(dk) > 1e-9 * shape.r_c**3 * (abs(shape.da) + abs(shape.dzeta_c) + 1.0):
        raise ValueError(
            "shape rates must keep k = a^2/(r_c^2 - |zeta_c|^2) fixed (area preservation) for the "
            f"closed-form shape potential; got (r_c^2 - |zeta_c|^2)^2 dk/ds = {dk!r}"
        )
    r2, zc, a, k = shape.r_c**2, shape.zeta_c, shape.a, shape.k
    dz, da = shape.dzeta_c, shape.da
    A1 = -r2 * (dz + 2 * a * da / zc - a**2 * dz / zc**2)
    A2 = r2 * dz * (a**2 / zc**2 - k**2) + np.conj(dz) * (a**2 - k**2 * zc**2) - 2 * a * da * k * zc
    A3 = 2 * r2 * (a * da / zc**2 - a**2 * dz / zc**3)
    return complex(A1), complex(A2), complex(A3)


def shape_stream_coefficients(shape: JoukowskiShape, n: int) -> np.ndarray:
    """Laurent coefficients of the shape-change potential ``w_s`` (per unit camber rate) from the
    boundary normal rate ``g``, by FFT on ``n`` boundary nodes.

    Parameters
    ----------
    shape : JoukowskiShape
        The shape with its rates; they must preserve the area (``ValueError`` otherwise).
    n : int
        Boundary nodes (even).

    Returns
    -------
    numpy.ndarray of complex, shape (n//2 - 1,)
        Coefficients of ``sigma^-1 ..`` (length^2 per unit s; :func:`laurent_eval`).
    """
    sigma = circle_nodes(n)
    g = shape.normal_rate(sigma)  # d psi_def / d phi
    G = np.fft.fft(g) / n
    scale = shape.r_c**2 * (abs(shape.dzeta_c) + abs(shape.da) + abs(shape.dr_c))
    if abs(G[0]) > 1e-10 * max(scale, 1e-300):
        raise ValueError(
            "shape rates must preserve the area (dA/ds = 0) for a single-valued shape-change potential; "
            f"got dA/ds = {2 * np.pi * G[0].real!r}"
        )
    k = np.arange(1, n // 2)
    # psi_def = sum_{m != 0} G_m/(i m) e^{i m phi}; c_{-k} = G[n-k]/(-i k); w_k = 2 i c_{-k}
    return -2.0 * G[n - k] / k


def potential_coefficients(shape: JoukowskiShape, n: int = _DEFAULT_NODES) -> np.ndarray:
    """Laurent coefficients of ``w1, w2, w3, w_s`` by the generic FFT route.

    Boundary stream values ``Im Z``, ``-Re Z``, ``-|Z|^2/2`` and the spectral
    integral of ``g = Im(conj(dF/ds) dZ/dphi)`` (mode 0 dropped: it is
    ``dA/ds``, zero for an area-preserving family) are converted by
    :func:`stream_to_laurent` (spec section 3.2).  Works for any map family.

    Parameters
    ----------
    shape : JoukowskiShape
    n : int
        Number of boundary nodes (even); the error decays like ``(|zeta_c|/r_c)^(n/2)``.

    Returns
    -------
    ndarray of complex, shape (4, n//2 - 1)
        Coefficients of ``sigma^-1 ..`` for ``w1, w2, w3, w_s``.
    """
    sigma = circle_nodes(n)
    Z = shape.map(sigma)
    psi = np.stack([Z.imag, -Z.real, -0.5 * np.abs(Z) ** 2])
    rigid = stream_to_laurent(psi)
    return np.vstack([rigid, shape_stream_coefficients(shape, n)[None, :]])


def shape_potential(shape: JoukowskiShape, sigma, derivative: bool = False, method: str = "fft",
                    n: int = _DEFAULT_NODES):
    """Unit shape-change potential ``w_s`` (per unit ``ds/dt``) or its derivative.

    Its imaginary part on ``|sigma| = 1`` is ``psi_def`` with
    ``d psi_def/d phi = Im(conj(dF/ds) dZ/dphi)``: the boundary moves with
    ``dF/ds`` at fixed ``sigma`` and the fluid does not penetrate it.

    Parameters
    ----------
    shape : JoukowskiShape
    sigma : complex array_like
        ``|sigma| >= 1``.
    derivative : bool
        Return ``dw_s/dsigma``.
    method : {"fft", "closed"}
        ``"fft"``: generic spectral route, any family.  ``"closed"``: the
        Kelly-lab closed form (:func:`kelly_shape_coefficients`; fixed ``r_c``).
    n : int
        Boundary nodes for ``"fft"``.

    Returns
    -------
    ndarray of complex, shape of ``sigma`` (length^2 per unit s).
    """
    sigma = np.asarray(sigma, dtype=complex)
    if method == "fft":
        return laurent_eval(shape_stream_coefficients(shape, n), sigma, derivative)
    if method != "closed":
        raise ValueError(f"method must be 'fft' or 'closed', got {method!r}")
    A1, A2, A3 = kelly_shape_coefficients(shape)
    zp = shape.r_c * sigma
    zc = shape.zeta_c
    if derivative:
        d = -A1 / zp**2 - A2 / (zp + zc) ** 2 - A3 * zc / (zp * (zp + zc))
        return shape.r_c * d
    return A1 / zp + A2 / (zp + zc) + A3 * np.log1p(zc / zp)


# ------------------------------------------------------------------ vortices
def vortex_sum(targets, sources, gammas) -> np.ndarray:
    """Circle-plane ``dW/dsigma`` at targets from point vortices and their images.

    ``sum_j -(i Gamma_j / 2 pi) [1/(t - sigma_j) - 1/(t - 1/conj(sigma_j))]``,
    with the direct term of any exactly coincident target/source pair left out
    (so ``vortex_sum(s, s, g)`` is the self-excluded sum at each vortex, own
    image kept).  This is the one O(N M) vortex-vortex sum of the foil code, in
    plain numpy; a compiled kernel with the same meaning may replace it.

    Parameters
    ----------
    targets : complex array_like, shape (M,)
        Circle-plane evaluation points.
    sources : complex array_like, shape (N,)
        Circle-plane vortex positions, ``|sigma_j| > 1``.
    gammas : real array_like, shape (N,)
        Circulations (length^2/time), counter-clockwise positive.

    Returns
    -------
    ndarray of complex, shape (M,)
        ``dW/dsigma`` (length/time times length of the circle plane).
    """
    t = np.atleast_1d(np.asarray(targets, dtype=complex))
    s = np.atleast_1d(np.asarray(sources, dtype=complex))
    g = np.atleast_1d(np.asarray(gammas, dtype=float))
    if s.size == 0:
        return np.zeros(t.shape, dtype=complex)
    diff = t[:, None] - s[None, :]
    same = diff == 0
    direct = np.where(same, 0.0, 1.0 / np.where(same, 1.0, diff))
    image = 1.0 / (t[:, None] - 1.0 / np.conj(s)[None, :])
    return (-0.5j / np.pi) * ((direct - image) @ g)


def vortex_potential(sigma, vortex_sigma, gammas) -> np.ndarray:
    """Complex potential of vortices plus images, ``sum_k Gamma_k w_v(sigma; sigma_k)``.

    ``w_v = -(i/2 pi) log((sigma - sigma_k)/(sigma - 1/conj(sigma_k)))``; the
    branch cut of each term runs along the segment from the vortex to its
    image, so the sum is continuous on any circle ``|sigma| = R`` enclosing all
    vortices.

    Parameters
    ----------
    sigma : complex array_like
    vortex_sigma : complex array_like, shape (N,)
    gammas : real array_like, shape (N,)

    Returns
    -------
    ndarray of complex, shape of ``sigma`` (length^2/time).
    """
    sigma = np.asarray(sigma, dtype=complex)
    s = np.atleast_1d(np.asarray(vortex_sigma, dtype=complex))
    g = np.atleast_1d(np.asarray(gammas, dtype=float))
    if s.size == 0:
        return np.zeros(sigma.shape, dtype=complex)
    x = sigma[..., None]
    logs = np.log((x - s) / (x - 1.0 / np.conj(s)))
    return (-0.5j / np.pi) * (logs @ g)


def _body_terms(shape, sigma, U, Omega, camber_rate, derivative, n, shape_method):
    sigma = np.asarray(sigma, dtype=complex)
    U = complex(U)
    w = rigid_potentials(shape, sigma, derivative)
    out = U.real * w[0] + U.imag * w[1] + Omega * w[2]
    if camber_rate != 0:
        out = out + camber_rate * shape_potential(shape, sigma, derivative, method=shape_method, n=n)
    return out


def complex_potential(shape: JoukowskiShape, sigma, U=0.0, Omega=0.0, camber_rate=0.0,
                      vortex_sigma=(), gammas=(), *, n: int = _DEFAULT_NODES, shape_method: str = "fft"):
    """Total complex potential ``W(sigma)`` of the absolute flow (length^2/time).

    Parameters
    ----------
    shape : JoukowskiShape
    sigma : complex array_like
        Circle-plane points, ``|sigma| >= 1``.
    U : complex
        Body velocity ``u + i v`` of ``Z = 0`` in body axes.
    Omega : float
        Angular velocity (rad/time, counter-clockwise positive).
    camber_rate : float
        ``ds/dt``.
    vortex_sigma, gammas : array_like
        Circle-plane vortex positions and circulations (counter-clockwise positive).
    n, shape_method : see :func:`shape_potential`.

    Returns
    -------
    numpy.ndarray of complex, shape of ``sigma``
        ``W`` (length^2/time).
    """
    out = _body_terms(shape, sigma, U, Omega, camber_rate, False, n, shape_method)
    return out + vortex_potential(sigma, vortex_sigma, gammas)


def potential_derivative(shape: JoukowskiShape, sigma, U=0.0, Omega=0.0, camber_rate=0.0,
                         vortex_sigma=(), gammas=(), *, n: int = _DEFAULT_NODES, shape_method: str = "fft"):
    """``dW/dsigma`` of the total flow at circle-plane points.

    Divide by ``F'(sigma)`` for the conjugate body-axes velocity ``u_f - i v_f``.

    Parameters
    ----------
    shape, sigma, U, Omega, camber_rate, vortex_sigma, gammas, n, shape_method
        As for :func:`complex_potential`.

    Returns
    -------
    numpy.ndarray of complex, shape of ``sigma``
        ``dW/dsigma`` (length^2/time).
    """
    sigma = np.asarray(sigma, dtype=complex)
    out = _body_terms(shape, sigma, U, Omega, camber_rate, True, n, shape_method)
    if np.size(vortex_sigma):
        flat = sigma.reshape(-1)
        out = out + vortex_sum(flat, vortex_sigma, gammas).reshape(sigma.shape)
    return out


def velocity_field(shape: JoukowskiShape, points, U=0.0, Omega=0.0, camber_rate=0.0, vortex_sigma=(),
                   gammas=(), *, x0=0.0, theta: float = 0.0, frame: str = "lab", n: int = _DEFAULT_NODES):
    """Absolute fluid velocity ``u + i v`` at arbitrary points (for streamline plots).

    Parameters
    ----------
    shape : JoukowskiShape
    points : complex array_like
        Points in the lab plane (``frame="lab"``, ``z = x0 + exp(i theta) Z``)
        or in body axes (``frame="body"``).
    U, Omega, camber_rate, vortex_sigma, gammas : see :func:`complex_potential`.
    x0 : complex
        Lab position of the body origin.
    theta : float
        Heading (rad).
    frame : {"lab", "body"}
        Frame of ``points`` and of the returned velocity.
    n : int
        Boundary nodes of the shape potential (see :func:`shape_potential`).

    Returns
    -------
    ndarray of complex, shape of ``points``
        Velocity (length/time) in the same frame; NaN inside the body.  At a
        vortex position the value is singular (infinite or NaN).
    """
    if frame not in ("lab", "body"):
        raise ValueError(f"frame must be 'lab' or 'body', got {frame!r}")
    pts = np.asarray(points, dtype=complex)
    rot = np.exp(1j * theta)
    Z = (pts - x0) / rot if frame == "lab" else pts
    sigma = shape.inverse(Z)
    inside = np.abs(sigma) < 1.0
    sigma_safe = np.where(inside, 2.0, sigma)
    with np.errstate(divide="ignore", invalid="ignore"):
        dW = potential_derivative(shape, sigma_safe, U, Omega, camber_rate, vortex_sigma, gammas, n=n)
        vel = np.conj(dW / shape.dmap(sigma_safe))
    vel = np.where(inside, np.nan + 0j, vel)
    return vel * rot if frame == "lab" else vel


def vortex_velocities(shape: JoukowskiShape, U, Omega, camber_rate, vortex_sigma, gammas, *,
                      n: int = _DEFAULT_NODES, shape_method: str = "fft") -> np.ndarray:
    """Routh-corrected absolute velocities ``q_k`` of the free vortices, body axes.

    ``conj(q_k) = [W~_k'(sigma_k) + (i Gamma_k/4 pi) F''(sigma_k)/F'(sigma_k)] / F'(sigma_k)``
    where ``W~_k`` omits only vortex k's own logarithm (keeps its image, all
    other vortices and images, body-motion and shape terms).  The second term
    is the Routh correction from the conformal map (spec section 4; Kelly-lab
    thesis eqs. 5.62/5.64 as cited there).  Lab velocity: ``exp(i theta) q_k``.

    Parameters
    ----------
    shape : JoukowskiShape
    U, Omega, camber_rate : complex, float, float
        Body velocity (body axes), angular velocity, ``ds/dt``.
    vortex_sigma : complex array_like, shape (N,)
        Circle-plane positions, ``|sigma_k| > 1``.
    gammas : real array_like, shape (N,)
        Circulations, counter-clockwise positive.
    n, shape_method : see :func:`shape_potential`.

    Returns
    -------
    ndarray of complex, shape (N,)
        ``q_k = u_k + i v_k`` (length/time), body axes.
    """
    s = np.atleast_1d(np.asarray(vortex_sigma, dtype=complex))
    g = np.atleast_1d(np.asarray(gammas, dtype=float))
    if s.size == 0:
        return np.zeros(0, dtype=complex)
    dW = _body_terms(shape, s, U, Omega, camber_rate, True, n, shape_method) + vortex_sum(s, s, g)
    Fp = shape.dmap(s)
    routh = 0.25j * g / np.pi * shape.d2map(s) / Fp
    return np.conj((dW + routh) / Fp)


def vortex_circle_rates(shape: JoukowskiShape, vortex_sigma, q, U, Omega, camber_rate) -> np.ndarray:
    """Circle-plane rates ``d sigma_k/dt`` of vortices moving with velocity ``q_k``.

    ``d sigma_k/dt = [q_k - (U + i Omega Z_k) - (ds/dt) dF/ds(sigma_k)] / F'(sigma_k)``:
    the body-relative velocity minus the explicit map deformation, pulled
    back through ``F'`` (spec section 4, circle-plane form).

    Parameters
    ----------
    shape : JoukowskiShape
    vortex_sigma : complex array_like, shape (N,)
    q : complex array_like, shape (N,)
        Absolute velocities in body axes (e.g. from :func:`vortex_velocities`).
    U, Omega, camber_rate : complex, float, float

    Returns
    -------
    ndarray of complex, shape (N,) (1/time in the normalised circle plane).
    """
    s = np.asarray(vortex_sigma, dtype=complex)
    Zk = shape.map(s)
    rel = np.asarray(q, dtype=complex) - (complex(U) + 1j * Omega * Zk) - camber_rate * shape.dmap_ds(s)
    return rel / shape.dmap(s)


# -------------------------------------------------------------- steady Kutta
def kutta_circulation(shape: JoukowskiShape, stream: complex) -> float:
    """Steady Kutta circulation of a fixed foil in a uniform stream.

    The foil is at rest; far away the fluid moves with ``stream`` (complex,
    body axes, length/time).  The body-fixed potential is
    ``W = conj(stream) F(sigma) + w_rest(sigma) - (i Gamma/2 pi) log sigma``
    with ``w_rest`` the potential of the body moving at ``-stream`` through
    fluid at rest; the Kutta condition ``W'(sigma_T) = 0`` at the cusp gives
    ``Gamma``.  For ``stream = -|V| exp(-i alpha)`` (flow from leading to
    trailing edge at angle of attack ``alpha``) this is the classical
    ``Gamma = 4 pi |V| r_c sin(alpha + beta)``, ``beta = arg(-sigma_T)``
    (positive for positive camber).

    Parameters
    ----------
    shape : JoukowskiShape
        Must have a cusp on the circle.
    stream : complex
        Free-stream velocity, body axes.

    Returns
    -------
    float
        ``Gamma`` (length^2/time), counter-clockwise positive.
    """
    if not shape.has_cusp:
        raise ValueError("shape must pass through its cusp pre-image zeta = a (no trailing point otherwise)")
    V = complex(stream)
    sT = shape.sigma_T
    w = rigid_potentials(shape, np.array([sT]), derivative=True)[:, 0]
    X = -V.real * w[0] - V.imag * w[1]  # conj(V) F'(sigma_T) = 0 at the cusp
    return float(np.real(-2j * np.pi * sT * X))


def steady_potential_derivative(shape: JoukowskiShape, sigma, stream: complex, circulation: float):
    """``dW/dsigma`` of the steady flow past a fixed foil (body-fixed frame).

    ``W = conj(stream) F(sigma) - Re(stream) w1 - Im(stream) w2 - (i Gamma/2 pi) log sigma``.

    Parameters
    ----------
    shape : JoukowskiShape
    sigma : complex array_like, ``|sigma| >= 1``
    stream : complex
        Free stream (body axes, length/time).
    circulation : float
        Bound circulation ``Gamma``, counter-clockwise positive.

    Returns
    -------
    numpy.ndarray of complex, shape of ``sigma``
        ``dW/dsigma`` (length^2/time).
    """
    sigma = np.asarray(sigma, dtype=complex)
    V = complex(stream)
    w = rigid_potentials(shape, sigma, derivative=True)
    return (np.conj(V) * shape.dmap(sigma) - V.real * w[0] - V.imag * w[1]
            - 0.5j * circulation / (np.pi * sigma))


def kutta_joukowski_force(stream: complex, circulation: float, *, rho: float = 1.0) -> complex:
    """Kutta-Joukowski force on a fixed body in a steady stream, ``F = -i rho Gamma V``.

    Parameters
    ----------
    stream : complex
        Free stream ``V`` (length/time).
    circulation : float
        ``Gamma`` (length^2/time), counter-clockwise positive.
    rho : float
        Density (mass/length^2).

    Returns
    -------
    complex
        Force per unit span ``F_x + i F_y`` (mass length/time^2 per length),
        perpendicular to the stream; for a stream in +x and ``Gamma > 0`` it
        points in -y.
    """
    return -1j * rho * circulation * complex(stream)

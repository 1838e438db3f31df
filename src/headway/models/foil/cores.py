"""Viscous vortex cores: shed vortices as Gaussian (Lamb-Oseen) blobs whose cores grow by diffusion.

The paper's model sheds point vortices into an inviscid fluid and names the viscous decay of the
shed vortices as the physics it leaves out. Here each shed vortex ``k`` may instead be a Gaussian
blob, vorticity ``omega_k = Gamma_k / (pi c_k) exp(-|sigma - sigma_k|^2 / c_k)`` in the circle
plane, whose core grows as the Lamb-Oseen vortex's does,

    delta_k^2(t) = delta_0^2 + 4 nu (t - t_k),        c_k = delta_k^2 / r_c^2,

``nu`` the kinematic viscosity (L^2/T), ``delta_0`` the core at release (L), ``t_k`` the release
time and ``r_c`` the model's length unit (``FoilModel.r_c``): far from the body, where the map is
``z ~ r_c sigma``, the physical core is ``delta_k``. Circulation and impulse are those of the point
vortex (a blob's impulse is its circulation times its centre), so the impulse and Kelvin's theorem
are untouched; only the vortex-vortex interaction and the vortices' self-energy change.

**Dynamics.** The blobs move with the velocity of the Hamiltonian system whose vortex-vortex energy
is the mutual energy of Gaussian vorticity distributions (the convolution of two Gaussians is one
with ``s_jk^2 = c_j + c_k``):

    H_jk = -(rho Gamma_j Gamma_k / 4 pi) [log |sigma_j - sigma_k|^2 + E1(|sigma_j - sigma_k|^2 / s_jk^2)],

so the direct term of the point-vortex kernel is multiplied by ``1 - exp(-|d|^2 / s_jk^2)``
(:func:`pair_dw`, the correction to add to the point-vortex velocity); images, inside the body, stay
points, and so does the Routh correction. The velocity a blob induces at a point (the trailing
edge, for the Kutta condition) uses its own ``c_k`` (:func:`point_dw`). Lamb (1932), art. 334a, for
the diffusing vortex; Leonard (1980, J. Comput. Phys. 37) for Gaussian-core vortex methods.

**Energy.** With the cores the renormalised energy of :mod:`headway.models.foil.energy` gains
(:func:`core_energy`)

    Delta E = -(rho / 4 pi) sum_{j<k} Gamma_j Gamma_k E1(x_jk) - (rho / 8 pi) sum_k Gamma_k^2 log c_k,

``x_jk = |sigma_j - sigma_k|^2 / s_jk^2``: the smoothing of each pair and each blob's self-energy
(``-(rho Gamma^2 / 4 pi) log delta + const``). The cores depend on time only, not on the shape or
the positions, so the actuator's power is unchanged and between events

    dE/dt = shape_power + viscous_power,   viscous_power = sum_k (dc_k/dt) dE/dc_k = -rho nu int omega^2 dA

(:func:`viscous_power`; ``<= 0``), the viscous dissipation of the Gaussian wake. A point vortex
diffusing from ``delta_0 = 0`` would dissipate an infinite energy (``int dt / t``), hence
``delta_0 > 0`` whenever ``nu > 0``.

Each sum has a compiled numba kernel beside its slow, obvious numpy twin (the tests compare them).
Pairs with ``x > 40`` are skipped by the compiled kernels (their factor ``exp(-x)`` is below
``5e-18``).
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit
from scipy.special import exp1

__all__ = ["has_cores", "core_squares", "pair_dw", "pair_dw_numba", "pair_dw_numpy", "point_dw", "point_dw_numba",
           "point_dw_numpy", "core_energy", "viscous_power", "X_CUT"]

#: Pairs farther apart than this many ``s_jk^2`` are left out of the compiled sums (``exp(-40) < 5e-18``).
X_CUT = 40.0

_INV_2PI = 1.0 / (2.0 * math.pi)


def has_cores(model) -> bool:
    """Whether the model's vortices are Gaussian blobs (a viscosity or an initial core set).

    Parameters
    ----------
    model : FoilModel

    Returns
    -------
    bool
    """
    return bool(getattr(model, "viscosity", 0.0) or getattr(model, "core_radius", 0.0))


def core_squares(model, t: float, births) -> np.ndarray | None:
    """Circle-plane core parameters ``c_k = (delta_0^2 + 4 nu (t - t_k)) / r_c^2`` at time ``t``.

    Parameters
    ----------
    model : FoilModel
        Its ``viscosity`` (L^2/T), ``core_radius`` (L) and ``r_c`` (L).
    t : float
        Time (T).
    births : (N,) array_like of float
        The vortices' release times (T).

    Returns
    -------
    (N,) ndarray of float or None
        ``c_k`` (circle-plane length^2, >= 0); ``None`` when the model has point vortices.
    """
    if not has_cores(model):
        return None
    b = np.asarray(births, dtype=float)
    c = (model.core_radius**2 + 4.0 * model.viscosity * (float(t) - b)) / model.r_c**2
    return np.maximum(c, 0.0)  # a vortex is never older than 0 (round-off at its release)


# -- the velocity corrections ----------------------------------------------------------------------

@njit(fastmath=False, error_model="numpy", cache=True)
def _pair_dw_serial(sx, sy, gam, c, cut):  # pragma: no cover - compiled
    n = sx.size
    re = np.zeros(n)
    im = np.zeros(n)
    for j in range(n):
        for k in range(j + 1, n):
            s2 = c[j] + c[k]
            if s2 <= 0.0:
                continue
            dx = sx[j] - sx[k]
            dy = sy[j] - sy[k]
            r2 = dx * dx + dy * dy
            x = r2 / s2
            if x > cut:
                continue
            # (i G / 2 pi) e^{-x} / d with 1/d = conj(d)/|d|^2: i conj(d) = dy + i dx
            f = math.exp(-x) * _INV_2PI / r2
            re[j] += gam[k] * f * dy
            im[j] += gam[k] * f * dx
            re[k] -= gam[j] * f * dy  # d_kj = -d_jk
            im[k] -= gam[j] * f * dx
    return re, im


def pair_dw_numba(sigma, gamma, core2):
    """Compiled :func:`pair_dw` (serial, each pair once).

    Parameters
    ----------
    sigma, gamma, core2
        As in :func:`pair_dw`.

    Returns
    -------
    ndarray of complex, shape (N,)
    """
    s = np.ascontiguousarray(np.asarray(sigma, dtype=complex))
    re, im = _pair_dw_serial(s.real.copy(), s.imag.copy(), np.asarray(gamma, dtype=float),
                             np.asarray(core2, dtype=float), X_CUT)
    return re + 1j * im


def pair_dw_numpy(sigma, gamma, core2):
    """Numpy twin of :func:`pair_dw`: the full pair matrix, no cut-off.

    Parameters
    ----------
    sigma, gamma, core2
        As in :func:`pair_dw`.

    Returns
    -------
    ndarray of complex, shape (N,)
    """
    s = np.asarray(sigma, dtype=complex)
    g = np.asarray(gamma, dtype=float)
    c = np.asarray(core2, dtype=float)
    if s.size < 2:
        return np.zeros(s.size, complex)
    d = s[:, None] - s[None, :]
    s2 = c[:, None] + c[None, :]
    np.fill_diagonal(d, 1.0)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        factor = np.where(s2 > 0, np.exp(-np.abs(d) ** 2 / np.where(s2 > 0, s2, 1.0)), 0.0)
    np.fill_diagonal(factor, 0.0)
    return (0.5j / np.pi) * ((factor / d) @ g)


def pair_dw(sigma, gamma, core2, *, backend: str = "numba"):
    """Correction to the circle-plane ``dW/dsigma`` at each blob from the other blobs' cores.

    ``sum_{k != j} (i Gamma_k / 2 pi) exp(-|d_jk|^2 / (c_j + c_k)) / d_jk``, ``d_jk = sigma_j -
    sigma_k``: added to the point-vortex sum, it turns each direct term into the Gaussian-core one.

    Parameters
    ----------
    sigma : (N,) array_like of complex
        Circle-plane positions.
    gamma : (N,) array_like of float
        Circulations (L^2/T), counter-clockwise positive.
    core2 : (N,) array_like of float
        Core parameters ``c_k`` (circle-plane length^2, :func:`core_squares`).
    backend : {"numba", "numpy"}

    Returns
    -------
    ndarray of complex, shape (N,)
        The correction to ``dW/dsigma = u - i v`` (L/T, circle plane).
    """
    if backend == "numpy":
        return pair_dw_numpy(sigma, gamma, core2)
    return pair_dw_numba(sigma, gamma, core2)


@njit(fastmath=False, error_model="numpy", cache=True)
def _point_dw_serial(tx, ty, sx, sy, gam, c, cut):  # pragma: no cover - compiled
    re = np.zeros(tx.size)
    im = np.zeros(tx.size)
    for i in range(tx.size):
        for k in range(sx.size):
            if c[k] <= 0.0:
                continue
            dx = tx[i] - sx[k]
            dy = ty[i] - sy[k]
            r2 = dx * dx + dy * dy
            x = r2 / c[k]
            if x > cut:
                continue
            f = math.exp(-x) * _INV_2PI / r2
            re[i] += gam[k] * f * dy
            im[i] += gam[k] * f * dx
    return re, im


def point_dw_numba(targets, sigma, gamma, core2):
    """Compiled :func:`point_dw` (serial).

    Parameters
    ----------
    targets, sigma, gamma, core2
        As in :func:`point_dw`.

    Returns
    -------
    ndarray of complex, shape (M,)
    """
    t = np.atleast_1d(np.asarray(targets, dtype=complex))
    s = np.asarray(sigma, dtype=complex)
    re, im = _point_dw_serial(t.real.copy(), t.imag.copy(), s.real.copy(), s.imag.copy(),
                              np.asarray(gamma, dtype=float), np.asarray(core2, dtype=float), X_CUT)
    return re + 1j * im


def point_dw_numpy(targets, sigma, gamma, core2):
    """Numpy twin of :func:`point_dw`.

    Parameters
    ----------
    targets, sigma, gamma, core2
        As in :func:`point_dw`.

    Returns
    -------
    ndarray of complex, shape (M,)
    """
    t = np.atleast_1d(np.asarray(targets, dtype=complex))
    s = np.asarray(sigma, dtype=complex)
    c = np.asarray(core2, dtype=float)
    if s.size == 0:
        return np.zeros(t.size, complex)
    d = t[:, None] - s[None, :]
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        factor = np.where(c > 0, np.exp(-np.abs(d) ** 2 / np.where(c > 0, c, 1.0)), 0.0)
    return (0.5j / np.pi) * ((factor / d) @ np.asarray(gamma, dtype=float))


def point_dw(targets, sigma, gamma, core2, *, backend: str = "numba"):
    """Correction to ``dW/dsigma`` at points (not blobs) from the blobs' cores: ``c_k`` alone.

    ``sum_k (i Gamma_k / 2 pi) exp(-|t - sigma_k|^2 / c_k) / (t - sigma_k)`` (L/T).

    Parameters
    ----------
    targets : complex or (M,) array_like of complex
        Circle-plane points.
    sigma, gamma, core2, backend
        As in :func:`pair_dw`.

    Returns
    -------
    ndarray of complex, shape (M,)
        The correction to ``dW/dsigma = u - i v`` (L/T, circle plane).
    """
    if backend == "numpy":
        return point_dw_numpy(targets, sigma, gamma, core2)
    return point_dw_numba(targets, sigma, gamma, core2)


# -- energy and dissipation ------------------------------------------------------------------------

def _pairs(sigma, core2):
    """Row blocks of the pair quantities ``(i, j, x_jk, s_jk^2)`` for ``j < k`` (numpy, O(N^2))."""
    n = sigma.size
    for i0 in range(0, n, 512):
        rows = np.arange(i0, min(n, i0 + 512))
        d = sigma[rows, None] - sigma[None, :]
        s2 = core2[rows, None] + core2[None, :]
        upper = np.arange(n)[None, :] > rows[:, None]
        with np.errstate(divide="ignore", invalid="ignore"):
            x = np.where(upper & (s2 > 0), np.abs(d) ** 2 / np.where(s2 > 0, s2, 1.0), np.inf)
        yield rows, x, s2


def core_energy(model, sigma, gamma, core2) -> float:
    """The cores' share of the renormalised energy (M L^2/T^2; module docstring).

    ``-(rho/4 pi) sum_{j<k} Gamma_j Gamma_k E1(x_jk) - (rho/8 pi) sum_k Gamma_k^2 log c_k``.

    Parameters
    ----------
    model : FoilModel
        Its density ``rho``.
    sigma, gamma, core2
        As in :func:`pair_dw` (every ``c_k > 0``).

    Returns
    -------
    float
    """
    s = np.asarray(sigma, dtype=complex)
    g = np.asarray(gamma, dtype=float)
    c = np.asarray(core2, dtype=float)
    if s.size == 0:
        return 0.0
    if np.any(c <= 0):
        raise ValueError("a vortex with a zero core has an infinite self-energy: give the cores a core_radius > 0")
    pair = 0.0
    for rows, x, _ in _pairs(s, c):
        pair += float(g[rows] @ np.where(np.isfinite(x), exp1(np.minimum(x, 700.0)), 0.0) @ g)
    rho = model.rho
    return float(-rho / (4 * np.pi) * pair - rho / (8 * np.pi) * np.sum(g**2 * np.log(c)))


def viscous_power(model, sigma, gamma, core2) -> float:
    """Rate of change of the energy by the growth of the cores (M L^2/T^3, <= 0).

    ``sum_k (dc_k/dt) dE/dc_k`` with ``dc_k/dt = 4 nu / r_c^2``: ``-(4 nu / r_c^2) [(rho/8 pi) sum_k
    Gamma_k^2 / c_k + (rho/2 pi) sum_{j<k} Gamma_j Gamma_k exp(-x_jk) / s_jk^2]``, which is
    ``-rho nu int omega^2 dA`` of the Gaussian wake (the images aside).

    Parameters
    ----------
    model : FoilModel
        Its ``viscosity``, ``r_c`` and ``rho``.
    sigma, gamma, core2
        As in :func:`pair_dw`.

    Returns
    -------
    float
        0 without a viscosity.
    """
    if not getattr(model, "viscosity", 0.0):
        return 0.0
    s = np.asarray(sigma, dtype=complex)
    g = np.asarray(gamma, dtype=float)
    c = np.asarray(core2, dtype=float)
    if s.size == 0:
        return 0.0
    pair = 0.0
    for rows, x, s2 in _pairs(s, c):
        with np.errstate(divide="ignore", invalid="ignore"):
            w = np.where(np.isfinite(x), np.exp(-np.minimum(x, 700.0)) / np.where(s2 > 0, s2, 1.0), 0.0)
        pair += float(g[rows] @ w @ g)
    rho = model.rho
    rate = 4.0 * model.viscosity / model.r_c**2
    return float(-rate * (rho / (8 * np.pi) * np.sum(g**2 / c) + rho / (2 * np.pi) * pair))

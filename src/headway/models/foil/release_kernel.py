"""Compiled release: the convective placement's fixed point with its O(1) Kutta strengths.

The placement of a new vortex (:class:`~headway.models.foil.shedding.ConvectivePlacement`) solves
``d = c dt (|V_edge| + |Gamma(d)| / (2 pi d))`` for the offset ``d`` along the cusp bisector, and
every trial offset needs the Kutta strength of a vortex released there
(:func:`~headway.models.foil.shedding.kutta_strength`). Only the part of that strength which
depends on the trial point is evaluated here: the unit vortex's own flow at the trailing point
(vortex and image, :func:`~headway.models.foil.kernels.induced_dw`), its unit impulses
(:func:`~headway.models.foil.impulse.vortex_unit_impulses`, closed harmonic extension) and the
body-velocity jump they cause, ``dV = -M^{-1} [Re p, Im p, l]``. The state's part, the Kutta
functional ``K0`` of the wake and body before the release, is O(N) and computed once by the
caller. The iteration is the same as the Python rule's (geometric-mean steps to ``tol``, then
secant polish on ``log d``), so both give the same offset to round-off; the Python rule is the
slow, obvious twin this kernel is tested against (tests/foil/test_release_kernel.py).

Conventions are those of :mod:`headway.models.foil.shedding`: circle plane ``sigma`` (body
``|sigma| = 1``), body axes, circulation counter-clockwise positive, ``Z = zeta + a^2/zeta``,
``zeta = zeta_c + r_c sigma``.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = ["unit_kutta_strength", "convective_offset"]


@njit(cache=True)
def _inverse(r, zc, a, Z):  # pragma: no cover - compiled
    """Exterior pre-image ``sigma`` of the body-frame point ``Z`` (as ``JoukowskiShape.inverse``)."""
    root = np.sqrt(Z * Z - 4.0 * a * a)
    z1 = 0.5 * (Z + root)
    z2 = 0.5 * (Z - root)
    zeta = z1 if abs(z1 - zc) >= abs(z2 - zc) else z2
    return (zeta - zc) / r


@njit(cache=True)
def unit_kutta_strength(r, zc, a, k, rho, sT, dw_T, Minv, K0, s_new):  # pragma: no cover - compiled
    """Kutta strength ``Gamma = -K0 / K1`` of a vortex released at ``s_new`` (circle plane).

    Parameters
    ----------
    r, zc, a, k : float, complex, float, float
        The shape: ``r_c``, ``zeta_c``, ``a`` and ``k = a^2 / (r_c^2 - |zeta_c|^2)``.
    rho : float
        Density.
    sT : complex
        Trailing-point pre-image.
    dw_T : ndarray of complex, shape (3,)
        ``dW/dsigma`` at ``sT`` per unit ``u``, ``v`` and ``Omega`` (``ShapeData.dw_T[:3]``).
    Minv : ndarray, shape (3, 3)
        Inverse total inertia (``ShapeData.inertia_inv``).
    K0 : float
        Kutta functional of the state before the release (L^2/T).
    s_new : complex
        Release point, ``|s_new| > 1``.

    Returns
    -------
    float
        The strength (L^2/T, counter-clockwise positive); NaN where the point has no influence.
    """
    # the unit vortex and its image at the trailing point (kernels.induced_dw, one source)
    direct = -0.5j / math.pi * (1.0 / (sT - s_new) - 1.0 / (sT - 1.0 / np.conj(s_new)))
    # its impulse and couple (impulse.vortex_unit_impulses with the closed harmonic extension)
    p = -1j * rho * r * (s_new - 1.0 / np.conj(s_new))
    zp = r * s_new
    zq = zp + zc
    F = zq + a * a / zq
    C = np.conj(zc) - k * zc
    G = r * r * zc / zp + r * r * a * a / (zp * zq) + a * a * C / zq
    d0 = r * r + abs(zc) ** 2 + a ** 4 / (r * r - abs(zc) ** 2)
    l_imp = -0.5 * rho * (abs(F) ** 2 - (d0 + 2.0 * G.real))
    # the body-velocity jump that keeps the total impulse, and its flow at the trailing point
    jump = 0j
    for i in range(3):
        dv = -(Minv[i, 0] * p.real + Minv[i, 1] * p.imag + Minv[i, 2] * l_imp)
        jump += dv * dw_T[i]
    K1 = (1j * sT * (direct + jump)).real
    if K1 == 0.0 or not math.isfinite(K1):
        return math.nan
    return -K0 / K1


@njit(cache=True)
def _log_residual(u, r, zc, a, k, rho, sT, dw_T, Minv, K0, Z_T, e, c_dt, ve, min_offset):  # pragma: no cover
    dd = math.exp(u)
    g = abs(unit_kutta_strength(r, zc, a, k, rho, sT, dw_T, Minv, K0, _inverse(r, zc, a, Z_T + dd * e)))
    return math.log(max(c_dt * (ve + g / (2.0 * math.pi * dd)), min_offset)) - u


@njit(cache=True)
def convective_offset(r, zc, a, k, rho, sT, dw_T, Minv, K0, Z_T, e, c, dt, ve, tol, max_iter,
                      min_offset):  # pragma: no cover - compiled
    """The convective rule's offset ``d`` (L) along the bisector ``e`` from the trailing point ``Z_T``.

    Parameters
    ----------
    r, zc, a, k, rho, sT, dw_T, Minv, K0
        As for :func:`unit_kutta_strength`.
    Z_T, e : complex
        Trailing point and outward unit cusp bisector (body axes).
    c, dt : float
        The rule's fraction of the interval, and the interval (T).
    ve : float
        Speed of the trailing point through the fluid at rest (L/T).
    tol, max_iter, min_offset : float, int, float
        The iteration's relative tolerance, its cap and the smallest offset (L).

    Returns
    -------
    float
        ``d`` (L); NaN if a trial point had no influence on the Kutta condition.
    """
    c_dt = c * dt
    d = c_dt * ve if ve > 0 else dt / 2
    d = max(d, min_offset)
    converged = False
    for _ in range(max_iter):
        g = abs(unit_kutta_strength(r, zc, a, k, rho, sT, dw_T, Minv, K0, _inverse(r, zc, a, Z_T + d * e)))
        if not math.isfinite(g):
            return math.nan
        target = max(c_dt * (ve + g / (2.0 * math.pi * d)), min_offset)
        new = math.sqrt(d * target)
        if abs(new - d) <= tol * d:
            d = new
            converged = True
            break
        d = new
    if not converged or d <= min_offset:
        return d
    # secant polish on log(law) - log(d), as the Python rule does
    u0 = math.log(d)
    u1 = u0 + 1e-6
    f0 = _log_residual(u0, r, zc, a, k, rho, sT, dw_T, Minv, K0, Z_T, e, c_dt, ve, min_offset)
    f1 = _log_residual(u1, r, zc, a, k, rho, sT, dw_T, Minv, K0, Z_T, e, c_dt, ve, min_offset)
    for _ in range(6):
        if f1 == f0:
            break
        u2 = u1 - f1 * (u1 - u0) / (f1 - f0)
        if not math.isfinite(u2) or abs(u2 - math.log(d)) > 1e-3:
            break
        u0, f0, u1 = u1, f1, u2
        if abs(u1 - u0) <= 1e-15 * max(1.0, abs(u1)):
            return math.exp(u1)
        f1 = _log_residual(u1, r, zc, a, k, rho, sT, dw_T, Minv, K0, Z_T, e, c_dt, ve, min_offset)
    f_d = _log_residual(math.log(d), r, zc, a, k, rho, sT, dw_T, Minv, K0, Z_T, e, c_dt, ve, min_offset)
    return math.exp(u1) if abs(f1) < abs(f_d) else d

"""Compiled Runge-Kutta stage of the foil: everything of a stage but the O(N^2) vortex sum, fused.

One call evaluates, for the vortices at ``sigma`` with circulations ``gamma``:

1. the vortex impulse sums ``sum_k Gamma_k [Re p_k, Im p_k, l_k]`` (closed harmonic extension);
2. the body velocity of relation (star), ``[u, v, Omega] = M^{-1} ([P_b, L_b] - sums - B ds/dt)``;
3. the rigid-motion flow at the vortices, ``u dw1 + v dw2 + Omega dw3``, and the shape-change flow
   ``ds/dt dw_s`` (Kelly-lab closed form, or given by the caller for the other methods);
4. with the vortices' own flow ``dW_self`` (the O(N^2) sum of
   :func:`~headway.models.foil.kernels.self_induced_dw`, passed in), the Routh-corrected
   velocities ``q`` (body axes) and the circle-plane rates ``dsigma/dt``.

It is the compiled form of :func:`headway.models.foil.dynamics._rates`, which stays the slow,
obvious twin (tests/foil/test_rates_kernel.py); the formulas are the ones of
``_AtVortices`` there, term by term. Conventions: :mod:`headway.models.foil.dynamics` (circle
plane, body axes, lab-frame impulse about the lab origin, circulation counter-clockwise).
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = ["stage_rates"]


@njit(cache=True)
def stage_rates(sigma, gamma, dW_self, dW_shape, r, zc, a, k, rho, dzc, dr, da, Minv, B, closed, A1, A2, A3,
                x0, theta, P, L, sdot):  # pragma: no cover - compiled
    """Body velocity and vortex rates of one stage.

    Parameters
    ----------
    sigma : ndarray of complex, shape (N,)
        Circle-plane vortex positions (N >= 1).
    gamma : ndarray of float, shape (N,)
        Circulations (L^2/T).
    dW_self : ndarray of complex, shape (N,)
        The vortices' own flow at each vortex (``dW/dsigma``, other vortices and all images).
    dW_shape : ndarray of complex, shape (N,)
        ``dw_s/dsigma`` at the vortices when ``closed`` is False (ignored otherwise or with
        ``sdot = 0``).
    r, zc, a, k, rho : float, complex, float, float, float
        Shape (``r_c``, ``zeta_c``, ``a``, ``k``) and density.
    dzc, dr, da : complex, float, float
        ``d zeta_c/ds``, ``d r_c/ds``, ``d a/ds``.
    Minv : ndarray, shape (3, 3)
        Inverse total inertia.
    B : ndarray, shape (3,)
        The shape-change impulse per unit camber rate (body axes).
    closed : bool
        Use the closed shape-change flow (Kelly-lab form) with the coefficients below.
    A1, A2, A3 : complex
        Its coefficients (``ShapeData.ws_closed``; ignored unless ``closed``).
    x0, theta, P, L : complex, float, complex, float
        Body origin (lab), heading (rad), total impulse (lab) and angular impulse (lab origin).
    sdot : float
        Camber rate (L/T).

    Returns
    -------
    U : complex
        ``u + i v``, body axes (L/T).
    Omega : float
        Heading rate (rad/T).
    q : ndarray of complex, shape (N,)
        Absolute vortex velocities, body axes.
    dsigma : ndarray of complex, shape (N,)
        Circle-plane rates.
    """
    n = sigma.size
    C = np.conj(zc) - k * zc
    a2 = a * a
    r2 = r * r
    d0 = r2 + abs(zc) ** 2 + a ** 4 / (r2 - abs(zc) ** 2)
    spx = 0.0
    spy = 0.0
    sl = 0.0
    izp = np.empty(n, dtype=np.complex128)
    izq = np.empty(n, dtype=np.complex128)
    Fv = np.empty(n, dtype=np.complex128)
    for j in range(n):
        s = sigma[j]
        zp = r * s
        ip = 1.0 / zp
        iq = 1.0 / (zp + zc)
        izp[j] = ip
        izq[j] = iq
        F = zp + zc + a2 * iq
        Fv[j] = F
        p = -1j * rho * r * (s - 1.0 / np.conj(s))
        G = r2 * zc * ip + r2 * a2 * ip * iq + a2 * C * iq
        lj = -0.5 * rho * (abs(F) ** 2 - (d0 + 2.0 * G.real))
        g = gamma[j]
        spx += g * p.real
        spy += g * p.imag
        sl += g * lj
    # relation (star), the impulse in body axes about Z = 0
    rot = complex(math.cos(theta), -math.sin(theta))
    Pb = P * rot
    Lb = L - (np.conj(x0) * P).imag
    rhs0 = Pb.real - spx
    rhs1 = Pb.imag - spy
    rhs2 = Lb - sl
    if sdot != 0:
        rhs0 -= sdot * B[0]
        rhs1 -= sdot * B[1]
        rhs2 -= sdot * B[2]
    u = Minv[0, 0] * rhs0 + Minv[0, 1] * rhs1 + Minv[0, 2] * rhs2
    v = Minv[1, 0] * rhs0 + Minv[1, 1] * rhs1 + Minv[1, 2] * rhs2
    Om = Minv[2, 0] * rhs0 + Minv[2, 1] * rhs1 + Minv[2, 2] * rhs2
    U = complex(u, v)
    q = np.empty(n, dtype=np.complex128)
    ds = np.empty(n, dtype=np.complex128)
    for j in range(n):
        s = sigma[j]
        ip = izp[j]
        iq = izq[j]
        ip2 = ip * ip
        iq2 = iq * iq
        zp = r * s
        d1 = r2 * ip2 - a2 * iq2
        d2 = 1j * r2 * ip2 + 1j * a2 * iq2
        dG = -r2 * zc * ip2 - r2 * a2 * (2 * zp + zc) * (ip2 * iq2) - a2 * C * iq2
        dW = r * (u * d1 + v * d2 + Om * (-1j * dG))
        if sdot != 0:
            if closed:
                dW += sdot * (r * (-A1 * ip2 - A2 * iq2 - A3 * zc * (ip * iq)))
            else:
                dW += sdot * dW_shape[j]
        dW += dW_self[j]
        ratio = a2 * iq2
        one_minus = 1.0 - ratio
        Fp = r * one_minus
        d2F = 2.0 * r2 * a2 * iq2 * iq
        routh = 0.25j * gamma[j] / math.pi * d2F / Fp
        qj = np.conj((dW + routh) / Fp)
        q[j] = qj
        rel = qj - (U + 1j * Om * Fv[j])
        if sdot != 0:
            dF_ds = (dzc + s * dr) * one_minus + 2.0 * a * da * iq
            rel -= sdot * dF_ds
        ds[j] = rel / Fp
    return U, Om, q, ds

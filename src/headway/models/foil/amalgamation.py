"""Far-wake amalgamation: fewer vortices far from the foil, the free-space moments kept exactly.

A run that sheds a vortex every ``interval`` holds ``t / interval`` vortices
(tens of thousands in a long mission), and every step costs O(N^2).  Far from
the foil the detail of the wake hardly matters to the body: a cluster of
vortices at distance ``R`` acts on it through its circulation, its centroid and
its higher moments, the ``m``-th moment weighted by ``R^-(m+1)``.  This module
replaces the vortices of each far cell by two vortices that keep the cluster's
lowest moments exactly.

Cluster replacement (:func:`merge_cluster`)
-------------------------------------------
For ``n >= 3`` point vortices of one sign, ``Gamma_k`` at lab positions ``z_k``,
with

    Gamma = sum Gamma_k,          z_c = sum Gamma_k z_k / Gamma,
    I = sum Gamma_k |z_k - z_c|^2,  J = sum Gamma_k (z_k - z_c)^2,

the replacement is two vortices of ``Gamma/2`` each at

    z_c +- d exp(i phi),   d = sqrt(I / Gamma),   phi = arg(J / Gamma) / 2.

It keeps exactly (to round-off) the circulation ``Gamma``, the linear moment
``sum Gamma_k z_k = Gamma z_c`` and the second moment ``I`` about the centroid,
hence ``sum Gamma_k |z_k - z0|^2 = Gamma |z_c - z0|^2 + I`` about *any* point
``z0``.  In free space those are the circulation, the linear impulse
``P = -i rho sum Gamma_k z_k`` and the angular impulse
``L = -(rho/2) sum Gamma_k |z_k|^2`` of the vortices (Saffman, *Vortex
Dynamics*, 1992, sec. 3.2, in complex notation), i.e. the invariants that a
vortex-method redistribution is asked to keep (cf. Cottet and Koumoutsakos,
*Vortex Methods: Theory and Practice*, 2000, on the conservation of circulation,
linear and angular impulse; the merging of far vortices at their
circulation-weighted centroid goes back at least to Spalart, NASA TM-100068,
1988).  ``phi`` is the major principal axis of the second-moment tensor
``sum Gamma_k [dx^2, dx dy; dx dy, dy^2]`` (``J/Gamma = (T_xx - T_yy) + 2 i T_xy``
for the tensor ``T`` per unit circulation), so the pair also lies along the
cluster.  Two point vortices are always collinear with their centroid, which
makes ``|J'| = I`` for the pair: the complex second moment ``J`` keeps its
direction but its magnitude goes from ``|J| <= I`` to ``I`` (nothing changes for
a cluster that already lies on a line).  A cluster of one or two vortices is
returned as it is; a cluster whose vortices all coincide (``I = 0``) becomes
one vortex at ``z_c``.

Why one sign: with circulations of one sign the weights ``Gamma_k / Gamma`` are
positive, so ``z_c`` lies in the convex hull of the cluster and
``d^2 = I / Gamma`` is a weighted mean of the ``|z_k - z_c|^2``: ``d`` is real and
no larger than the cluster's radius about ``z_c``, so the pair stays where the
cluster was.  With mixed signs ``Gamma`` may vanish (a dipole has no centroid:
``z_c`` runs off to infinity) and ``I / Gamma`` may be negative (``d``
imaginary).  The positive and negative vortices of a cell are therefore merged
separately, which keeps the cell's total circulation and moments too.

Cells (:class:`Amalgamation`)
-----------------------------
Lab positions are binned on a log-polar grid centred on the foil centroid
``z_f``: only vortices with ``r = |z - z_f| > distance`` take part; ring ``i``
spans ``distance (1 + ratio)^i <= r < distance (1 + ratio)^(i+1)`` (radial width
``ratio`` times its inner radius) and the circle is cut into
``ceil(2 pi / ratio)`` equal sectors (arc about ``ratio r``).  Cells are then
roughly square, of side ``ratio r``: their size grows in proportion to their
distance, so the relative error of each cell's far field at the body,
``O(|J - J'| / (Gamma r^2)) = O(ratio^2)``, is the same everywhere, and a wake
of length ``L_w`` occupies ``O(log(L_w / distance) / ratio)`` cells, each holding at
most two vortices of each sign after an application.  The grid moves with the
foil (it is rebuilt about ``z_f`` at every application).  A merged pair lies
within its cluster's radius about ``z_c``, so it may fall just inside
``distance`` (it is then left alone until it drifts out again).

What is not exact: the body feels the vortices through their images.  The
vortex impulse that relation (star) subtracts,
``sum Gamma_k [p_k, l_k]`` (:func:`~headway.models.foil.impulse.vortex_unit_impulses`),
differs from the free-space moments by image terms, which for a far vortex are
holomorphic or anti-holomorphic functions of ``Z`` decaying like ``1/Z``
(``p/(-i rho) = Z - zeta_c - a^2/Z - r_c^2/conj(Z - zeta_c) + O(Z^-3)``).  Their
first-order Taylor terms cancel (the centroid is kept) and their second-order
terms see only ``J`` (there are no mixed ``Z conj(Z)`` derivatives of a
harmonic function), so an amalgamation changes the vortex impulse by

    dP ~ -i rho [ -a^2 dJ / Z_c^3 - r_c^2 conj(dJ) / conj(Z_c - zeta_c)^3 ],
    dL ~ rho Re(d_1 r_c dJ / (Z_c - zeta_c)^3)   (about Z = 0),

body axes, ``dJ = J' - J`` (body axes), ``d_1`` the coefficient of
``exp(-i phi)`` in the Fourier series of ``|Z|^2`` on the body
(``H = d_0 + 2 Re sum d_j sigma^-j``), plus third-moment terms of order
``R^-4`` (tested in ``tests/foil/test_amalgamation.py``).  A fixed
cluster moved out to distance ``R`` thus changes the vortex impulse like
``R^-3``; a cell of size ``ratio R`` holding circulation ``Gamma`` like
``Gamma ratio^2 / R``.  The conserved totals ``state.impulse``,
``state.angular_impulse`` are left as they are, so the body velocity, re-solved
from them, jumps by ``-M^-1 [dP, dL]`` (:func:`amalgamation_jump`), and the total
impulse stays exactly conserved.  The energy is not conserved (the merged
vortices' mutual energy differs from the cluster's).

Frames and units: lab frame ``z = x0 + exp(i theta) Z`` for the binning and the
moments, circle plane ``sigma`` (``|sigma| > 1``) for the state, lengths in the
model's unit, circulations length^2/time, impulses mass length/time and mass
length^2/time (density ``model.rho``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from .dynamics import FoilModel, FoilState, body_velocity_of, lab_vortex_positions
from .impulse import impulse_to_lab, vortex_unit_impulses

__all__ = [
    "merge_cluster",
    "Amalgamation",
    "AmalgamationReport",
    "AmalgamationJump",
    "vortex_impulse",
    "amalgamation_jump",
    "far_cells",
]


def merge_cluster(z, gamma):
    """Replace a cluster of same-sign point vortices by two that keep its lowest moments.

    Two vortices of ``Gamma/2`` at ``z_c +- d exp(i phi)``, ``d = sqrt(I/Gamma)``,
    ``phi = arg(J/Gamma)/2`` (see the module docstring): circulation ``Gamma``,
    linear moment ``sum Gamma_k z_k`` and second moment
    ``I = sum Gamma_k |z_k - z_c|^2`` are kept to round-off.

    Parameters
    ----------
    z : complex array_like, shape (n,)
        Positions (any fixed frame; the lab frame in :class:`Amalgamation`; length).
    gamma : real array_like, shape (n,)
        Circulations (length^2/time), all of one sign and nonzero.

    Returns
    -------
    z_new : ndarray of complex
        ``z`` itself (as an array) when ``n <= 2``; otherwise the two new
        positions (``z_c + d e^{i phi}`` first), or the single point ``z_c`` when
        the cluster has no extent (``I = 0``).
    gamma_new : ndarray of float
        The matching circulations.

    Raises
    ------
    ValueError
        If the shapes differ, or the circulations are not all of one sign.
    """
    z = np.atleast_1d(np.asarray(z, dtype=complex))
    g = np.atleast_1d(np.asarray(gamma, dtype=float))
    if z.shape != g.shape or z.ndim != 1:
        raise ValueError(f"z and gamma must be 1-d of the same shape, got {z.shape} and {g.shape}")
    if z.size <= 2:
        return z.copy(), g.copy()
    if not (np.all(g > 0) or np.all(g < 0)):
        raise ValueError("a cluster must hold circulations of one sign (nonzero); merge each sign apart")
    G = float(g.sum())
    w = g / G  # positive weights summing to 1
    zc = complex(w @ z)
    dz = z - zc
    d2 = float(w @ (dz.real**2 + dz.imag**2))  # I / Gamma >= 0
    if not d2 > 0.0:
        return np.array([zc]), np.array([G])
    j = complex(w @ (dz * dz))  # J / Gamma
    phi = 0.5 * math.atan2(j.imag, j.real) if j != 0 else 0.0
    half = math.sqrt(d2) * complex(math.cos(phi), math.sin(phi))
    return np.array([zc + half, zc - half]), np.array([0.5 * G, 0.5 * G])


def far_cells(z, centre: complex, distance: float, ratio: float):
    """Log-polar cell of each point farther than ``distance`` from ``centre``.

    Parameters
    ----------
    z : complex array_like, shape (N,)
        Lab positions (length).
    centre : complex
        Lab position of the grid centre (the foil centroid).
    distance : float
        Inner radius of the grid (length).
    ratio : float
        Relative cell size: ring ``i`` spans ``distance (1+ratio)^i`` to
        ``distance (1+ratio)^(i+1)``; there are ``ceil(2 pi / ratio)`` sectors.

    Returns
    -------
    ndarray of int, shape (N,)
        ``ring * n_sectors + sector`` for the far points, ``-1`` for the others.
    """
    z = np.asarray(z, dtype=complex)
    dz = z - complex(centre)
    r = np.abs(dz)
    out = np.full(z.shape, -1, dtype=np.int64)
    far = r > distance
    if not far.any():
        return out
    n_sec = max(1, math.ceil(2.0 * math.pi / ratio))
    ring = np.floor(np.log(r[far] / distance) / math.log1p(ratio)).astype(np.int64)
    ang = np.angle(dz[far])  # (-pi, pi]
    sec = np.floor((ang + math.pi) * (n_sec / (2.0 * math.pi))).astype(np.int64) % n_sec
    out[far] = np.maximum(ring, 0) * n_sec + sec
    return out


class AmalgamationJump(NamedTuple):
    """Change of the vortices' impulse by an amalgamation and the body-velocity jump it implies.

    Parameters
    ----------
    dP : complex
        Change of ``sum Gamma_k p_k`` (vortex + image + bound sheet), lab axes
        (mass length/time).
    dL : float
        Change of ``sum Gamma_k l_k``, about the lab origin (mass length^2/time).
    dU : complex
        Jump of ``u + i v``, the velocity of ``Z = 0`` in body axes (length/time).
    dOmega : float
        Jump of the angular velocity (rad/time).
    """

    dP: complex
    dL: float
    dU: complex
    dOmega: float


class AmalgamationReport(NamedTuple):
    """What one application did.

    Parameters
    ----------
    n_before, n_after : int
        Vortices before and after.
    n_clusters : int
        Clusters replaced (cells and signs with at least three vortices).
    n_merged : int
        Vortices that took part in a replacement.
    n_skipped : int
        Clusters left alone because a new vortex would not have been in the fluid.

    Attributes
    ----------
    n_gone : int
        ``n_before - n_after``.
    """

    n_before: int
    n_after: int
    n_clusters: int
    n_merged: int
    n_skipped: int

    @property
    def n_gone(self) -> int:
        """Vortices fewer: ``n_before - n_after``."""
        return self.n_before - self.n_after


@dataclass(frozen=True)
class Amalgamation:
    """Far-wake amalgamation for :func:`~headway.simulation.foil.simulate_foil` (``amalgamation=``).

    Every ``interval`` the vortices farther than ``distance`` from the foil
    centroid are binned on a log-polar grid of relative cell size ``ratio``
    (:func:`far_cells`) and the vortices of each sign in each cell are replaced
    by two (:func:`merge_cluster`); the new lab positions are mapped back to the
    circle plane with the exterior branch of the inverse map.  Near-wake
    vortices are never touched; the conserved impulse of the state is kept, so
    the body velocity jumps by :func:`amalgamation_jump`.

    Parameters
    ----------
    distance : float
        Only vortices farther than this from the foil centroid are merged
        (length, lab frame; the default foil has ``r_c = 1`` and a chord of
        about 3.5).
    ratio : float
        Cell size over its distance from the foil centroid (> 0).
    interval : float
        Time between applications; a multiple of the run's ``dt``.
    min_margin : float
        A cluster is left alone when one of its new vortices would lie at
        ``|sigma| - 1 <= min_margin`` (cannot happen for a ``distance`` of a few
        chords; a guard).

    Notes
    -----
    Array order: the new vortices of a cluster take the slots (and birth
    indices ``ids``) of its two oldest members, the other members are dropped,
    so the arrays stay in order of birth; the newest vortex, which the
    placement rules use, is in the near wake and keeps its slot.  ``n_removed``
    is not changed (the driver counts ``n_amalgamated``).
    """

    distance: float = 8.0
    ratio: float = 0.25
    interval: float = 0.5
    min_margin: float = 1e-3

    def __post_init__(self):
        for name in ("distance", "ratio", "interval"):
            value = getattr(self, name)
            try:
                ok = math.isfinite(float(value)) and float(value) > 0
            except (TypeError, ValueError):
                ok = False
            if not ok:
                raise ValueError(f"{name} must be a finite number > 0, got {value!r}")
        if not self.min_margin >= 0:
            raise ValueError(f"min_margin must be >= 0, got {self.min_margin!r}")

    def __call__(self, model: FoilModel, state: FoilState):
        """Apply once: ``(new state, number of vortices fewer)`` (the driver's hook)."""
        new, report = self.apply(model, state)
        return new, report.n_gone

    def apply(self, model: FoilModel, state: FoilState):
        """Apply once and say what was done.

        Parameters
        ----------
        model : FoilModel
        state : FoilState

        Returns
        -------
        FoilState
            The same object when nothing was merged.
        AmalgamationReport
        """
        n = state.n_vortices
        if n < 3:
            return state, AmalgamationReport(n, n, 0, 0, 0)
        d = model.data(state.camber)
        rot = np.exp(1j * state.theta)
        z = lab_vortex_positions(model, state)
        zf = state.x0 + rot * d.centroid
        cell = far_cells(z, zf, self.distance, self.ratio)
        g = state.gamma
        key = np.where((cell >= 0) & (g != 0), 2 * cell + (g > 0), -1)
        idx = np.flatnonzero(key >= 0)
        if idx.size < 3:
            return state, AmalgamationReport(n, n, 0, 0, 0)
        order = idx[np.argsort(key[idx], kind="stable")]  # by cell and sign, then by birth
        k_sorted = key[order]
        starts = np.flatnonzero(np.r_[True, k_sorted[1:] != k_sorted[:-1]])
        ends = np.r_[starts[1:], order.size]
        sigma = state.sigma.copy()
        gamma = g.copy()
        keep = np.ones(n, dtype=bool)
        n_clusters = n_merged = n_skipped = 0
        for a, b in zip(starts, ends):
            if b - a < 3:
                continue
            members = np.sort(order[a:b])  # oldest first
            z_new, g_new = merge_cluster(z[members], g[members])
            s_new = d.shape.inverse((z_new - state.x0) / rot)
            if not np.all(np.abs(s_new) - 1.0 > self.min_margin):
                n_skipped += 1
                continue
            slots = members[: s_new.size]
            sigma[slots] = s_new
            gamma[slots] = g_new
            keep[members[s_new.size:]] = False
            n_clusters += 1
            n_merged += members.size
        if n_clusters == 0:
            return state, AmalgamationReport(n, n, 0, 0, n_skipped)
        births = state.births[keep].copy() if state.births.size == state.sigma.size else state.births
        new = state.with_(sigma=sigma[keep], gamma=gamma[keep], ids=state.ids[keep].copy(), births=births)
        return new, AmalgamationReport(n, new.n_vortices, n_clusters, n_merged, n_skipped)


def vortex_impulse(model: FoilModel, state: FoilState):
    """Impulse of the vortices with their images and bound sheets, lab frame.

    ``sum_k Gamma_k [p_k, l_k]`` of :func:`~headway.models.foil.impulse.vortex_unit_impulses`
    (the term relation (star) subtracts), rotated to lab axes and with the
    angular part moved from ``Z = 0`` to the lab origin.

    Parameters
    ----------
    model : FoilModel
    state : FoilState

    Returns
    -------
    P : complex
        Linear, lab axes (mass length/time).
    L : float
        Angular, about the lab origin (mass length^2/time).
    """
    if state.n_vortices == 0:
        return 0j, 0.0
    p, l = vortex_unit_impulses(model.data(state.camber).shape, state.sigma, rho=model.rho)
    return impulse_to_lab(complex(state.gamma @ p), float(state.gamma @ l), state.x0, state.theta)


def amalgamation_jump(model: FoilModel, before: FoilState, after: FoilState) -> AmalgamationJump:
    """Change of the vortex impulse from ``before`` to ``after`` and the body-velocity jump.

    Both states must share the body configuration (``x0``, ``theta``, camber)
    and the conserved totals, as an amalgamation leaves them.  The jump is
    ``-M^-1`` times the change of the vortex impulse in body axes, computed as
    the difference of the two velocity solves of relation (star) (the
    camber-rate term is the same on both sides and drops out; 0 is used).

    Parameters
    ----------
    model : FoilModel
    before, after : FoilState
        The states before and after the amalgamation.

    Returns
    -------
    AmalgamationJump
    """
    P0, L0 = vortex_impulse(model, before)
    P1, L1 = vortex_impulse(model, after)
    args = (before.impulse, before.angular_impulse, 0.0)
    U0, W0 = body_velocity_of(model, before.x0, before.theta, before.camber, before.sigma, before.gamma, *args)
    U1, W1 = body_velocity_of(model, after.x0, after.theta, after.camber, after.sigma, after.gamma, *args)
    return AmalgamationJump(P1 - P0, L1 - L0, U1 - U0, W1 - W0)

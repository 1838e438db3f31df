"""The camber of the Joukowski foil as the two joint angles of a three-segment robotic foil.

The paper's robotic hydrofoil (Fig. 6, Section 4) is three rigid segments joined by two actuated
joints, modelled by the Joukowski foil of camber ``s`` (:mod:`headway.models.foil.geometry`).
This module maps ``s`` to the joints by a **chord-angle construction** on the foil's mean camber
line:

1. **Chord frame.** The trailing edge is the cusp ``Z_T``; the leading edge is the boundary point
   farthest from it; the chord line joins them (length ``l``). ``xi`` runs along the chord from
   the trailing edge (0) to the leading edge (``l``), ``eta`` is normal to it, positive to the
   left of the direction trailing -> leading edge (at ``s = 0`` the chord frame is the body frame
   shifted to ``Z_T``: ``eta`` along body +Y).
2. **Mean camber line.** ``eta_c(xi)``, the midpoint of the two surfaces at the same chordwise
   station ``xi`` (:class:`MeanCamberLine`). The surfaces are sampled from the conformal map
   itself: the station's pre-image on each branch of the circle is found by bisection, to
   round-off.
3. **Segments.** The joints sit on the camber line at ``xi = l/3`` and ``xi = 2 l/3`` (the chord
   split in three); the three segments are the chords of the camber line trailing edge -> rear
   joint -> front joint -> leading edge. Their end points lie on the camber line by construction.
4. **Joint angles.** With ``psi_1, psi_2, psi_3`` the directions of the rear, middle and front
   segments (rad, counter-clockwise from the chord line), the rear joint's angle is
   ``beta_rear = psi_2 - psi_1`` and the front joint's ``beta_front = psi_3 - psi_2``: the turn of
   the segment ahead relative to the one behind it, counter-clockwise positive, walking from the
   trailing edge to the leading edge. Positive camber bows the foil towards +Y, so the chain
   turns clockwise: **s > 0 gives negative joint angles**; ``s = 0`` gives zero, and ``s -> -s``
   (the mirror image) flips their signs.

How well three rigid segments follow the camber line: :attr:`SegmentFit.max_deviation` bounds the
distance of every point of the chain from the camber line (the offset normal to the chord at the
same station, which is at least the distance). For the default Kelly-family foil (``r_c = 1``,
chord 3.48 at ``s = 0``) it grows about linearly with the camber and stays below
``0.021 |s| / 0.3`` chords for ``|s| <= 0.3``: 0.020 (0.58 % of the chord) at ``s = 0.1``, 0.069
(2.1 %) at ``s = 0.3``, the default actuator limit. The segment lengths change with camber at second order in the angles
(they are chords of a curve whose length changes): the robot's rigid segments are matched at
``s = 0``, where each is a third of the chord.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np
from scipy.optimize import brentq

from ..models.foil.geometry import JoukowskiShape, kelly_family

__all__ = ["MeanCamberLine", "SegmentFit", "three_segment_fit", "camber_to_joint_angles",
           "joint_angles_to_camber"]

_GRID = 2048  # samples of the boundary that locate the leading edge and check the branches
_BISECTIONS = 64  # halvings of the pre-image interval: below round-off of the circle angle


class MeanCamberLine:
    """The mean camber line of one Joukowski foil, in its chord frame.

    Parameters
    ----------
    shape : JoukowskiShape
        A foil with a cusp (``shape.has_cusp``), e.g. ``kelly_family(s)``.

    Attributes
    ----------
    trailing_edge, leading_edge : complex
        Body-frame points (L).
    chord : float
        Their distance (L).
    direction : complex
        Unit vector of the chord line, trailing -> leading edge, in body axes.

    Raises
    ------
    ValueError
        If the foil has no cusp, or a surface is not single-valued along the chord (a camber too
        large for a camber line to be defined this way).
    """

    def __init__(self, shape: JoukowskiShape):
        if not shape.has_cusp:
            raise ValueError("the shape has no trailing cusp (the circle does not pass through zeta = a)")
        self.shape = shape
        self._sigma_T = complex(shape.sigma_T)
        self.trailing_edge = complex(shape.Z_T)
        t = np.linspace(0.0, 2.0 * math.pi, _GRID + 1)
        rel = self._map(t) - self.trailing_edge
        j = int(np.argmax(np.abs(rel[1:-1]))) + 1

        def outward(tt):  # d/dt |Z - Z_T|^2 / 2 along the boundary
            s = self._sigma_T * np.exp(1j * tt)
            return float(np.real(np.conj(shape.map(s) - self.trailing_edge) * 1j * s * shape.dmap(s)))

        lo, hi = t[j - 1], t[j + 1]
        self._t_le = brentq(outward, lo, hi, xtol=1e-15, rtol=4 * np.finfo(float).eps) \
            if outward(lo) > 0 > outward(hi) else t[j]
        self.leading_edge = complex(self._map(self._t_le))
        d = self.leading_edge - self.trailing_edge
        self.chord = abs(d)
        self.direction = d / self.chord
        xi = np.real(rel * np.conj(self.direction))
        upper, lower = t <= self._t_le, t >= self._t_le
        if not (np.all(np.diff(xi[upper]) > 0) and np.all(np.diff(xi[lower]) < 0)):
            raise ValueError("a surface of the foil is not single-valued along its chord: no mean camber line")

    def _map(self, t):
        """Body-frame boundary points at circle angles ``t`` measured from the cusp's pre-image."""
        return self.shape.map(self._sigma_T * np.exp(1j * np.asarray(t, dtype=float)))

    def _chord_coordinates(self, t):
        w = (self._map(t) - self.trailing_edge) * np.conj(self.direction)
        return np.real(w), np.imag(w)

    def offset(self, xi) -> np.ndarray:
        """``eta_c(xi)``: the camber line's offset normal to the chord at the stations ``xi`` (L).

        Parameters
        ----------
        xi : float or array_like
            Stations along the chord from the trailing edge (L), clipped to ``[0, chord]``.

        Returns
        -------
        numpy.ndarray
            ``eta_c`` (L, to the left of the chord line looking from trailing to leading edge);
            ``eta_c(0) = eta_c(chord) = 0``.
        """
        xi = np.clip(np.asarray(xi, dtype=float), 0.0, self.chord)
        etas = []
        for lo0, hi0, rising in ((0.0, self._t_le, True), (self._t_le, 2.0 * math.pi, False)):
            lo, hi = np.full(xi.shape, lo0), np.full(xi.shape, hi0)
            for _ in range(_BISECTIONS):  # xi(t) is monotone on each branch (checked when built)
                mid = 0.5 * (lo + hi)
                below = self._chord_coordinates(mid)[0] < xi
                if rising:
                    lo, hi = np.where(below, mid, lo), np.where(below, hi, mid)
                else:
                    lo, hi = np.where(below, lo, mid), np.where(below, mid, hi)
            etas.append(self._chord_coordinates(0.5 * (lo + hi))[1])
        eta = 0.5 * (etas[0] + etas[1])
        return np.where((xi == 0.0) | (xi == self.chord), 0.0, eta)

    def point(self, xi) -> np.ndarray:
        """Body-frame points (complex, L) of the camber line at the stations ``xi``.

        Parameters
        ----------
        xi : float or array_like
            Stations along the chord from the trailing edge (L).

        Returns
        -------
        numpy.ndarray of complex
        """
        xi = np.asarray(xi, dtype=float)
        return self.trailing_edge + self.direction * (xi + 1j * self.offset(xi))


@dataclass(frozen=True)
class SegmentFit:
    """Three rigid segments fitted to a foil's mean camber line (chord-angle construction).

    Parameters
    ----------
    s : float
        Camber of the foil (L, the family's shape variable).
    joint_angles : tuple of float
        ``(beta_rear, beta_front)`` (rad): turn of the middle segment relative to the rear one, and
        of the front one relative to the middle one, counter-clockwise positive (module docstring).
    joints : ndarray of complex, shape (4,)
        Trailing edge, rear joint, front joint, leading edge (body frame, L).
    segment_lengths : ndarray, shape (3,)
        Rear, middle, front (L).
    chord : float
        Chord of the foil (L).
    max_deviation : float
        Bound on the distance of any point of the chain from the camber line (L): the largest
        offset normal to the chord between chain and camber line at equal stations.
    """

    s: float
    joint_angles: tuple
    joints: np.ndarray
    segment_lengths: np.ndarray
    chord: float
    max_deviation: float


def _chain(line: MeanCamberLine):
    xi = line.chord * np.array([0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0])
    P = xi + 1j * line.offset(xi)  # chord frame
    seg = np.diff(P)
    psi = np.angle(seg)
    return P, seg, (float(psi[1] - psi[0]), float(psi[2] - psi[1]))


def three_segment_fit(s: float, family: Callable[[float], JoukowskiShape] = kelly_family,
                      n_check: int = 64) -> SegmentFit:
    """The three-segment chain of the foil of camber ``s``, its joint angles and how close it fits.

    Parameters
    ----------
    s : float
        Camber (L).
    family : callable
        ``family(s) -> JoukowskiShape``: the camber family (default the Kelly-lab family with
        ``r_c = 1``; :func:`~headway.models.foil.geometry.fixed_a_family` works too).
    n_check : int
        Stations per segment at which the chain is compared with the camber line.

    Returns
    -------
    SegmentFit
    """
    line = MeanCamberLine(family(float(s)))
    P, seg, angles = _chain(line)
    frac = np.linspace(0.0, 1.0, int(n_check) + 1)
    dev = 0.0
    for a, b in zip(P[:-1], P[1:]):
        q = a + frac * (b - a)  # points of the segment, chord frame
        dev = max(dev, float(np.max(np.abs(q.imag - line.offset(q.real)))))
    return SegmentFit(float(s), angles, line.trailing_edge + line.direction * P, np.abs(seg), line.chord, dev)


def camber_to_joint_angles(s: float, family: Callable[[float], JoukowskiShape] = kelly_family) -> tuple[float, float]:
    """``(beta_rear, beta_front)`` (rad) of the three-segment foil for the camber ``s`` (L).

    The chord-angle construction of the module docstring: joints on the mean camber line at a
    third and two thirds of the chord, angles counter-clockwise positive from trailing to leading
    edge (negative for ``s > 0``; zero at ``s = 0``; odd in ``s``).

    Parameters
    ----------
    s : float
        Camber (L).
    family : callable
        As in :func:`three_segment_fit`.

    Returns
    -------
    beta_rear, beta_front : float
        Joint angles (rad, counter-clockwise positive).
    """
    return _chain(MeanCamberLine(family(float(s))))[2]


def joint_angles_to_camber(beta_rear: float, beta_front: float,
                           family: Callable[[float], JoukowskiShape] = kelly_family,
                           s_range: tuple[float, float] = (-0.6, 0.6)) -> float:
    """The camber ``s`` (L) whose joints bend the chain as much as ``(beta_rear, beta_front)`` (rad).

    The inverse of :func:`camber_to_joint_angles` on its total bend ``beta_rear + beta_front``
    (which falls strictly with ``s``): exact (to round-off) for angles the forward map gave, and
    for any other pair the camber of equal total bend.

    Parameters
    ----------
    beta_rear, beta_front : float
        Joint angles (rad, counter-clockwise positive).
    family : callable
        As in :func:`three_segment_fit`.
    s_range : (float, float)
        Cambers searched (L); ``ValueError`` when the bend lies outside what they give.

    Returns
    -------
    float
        The camber ``s`` (L).
    """
    target = float(beta_rear) + float(beta_front)

    def excess(s):
        return sum(camber_to_joint_angles(s, family)) - target

    lo, hi = (float(v) for v in s_range)
    f_lo, f_hi = excess(lo), excess(hi)
    if f_lo == 0.0:
        return lo
    if f_hi == 0.0:
        return hi
    if f_lo * f_hi > 0:
        raise ValueError(f"a total bend of {target:.6g} rad lies outside that of cambers in [{lo:g}, {hi:g}] "
                         f"({f_hi + target:.6g} to {f_lo + target:.6g} rad)")
    return brentq(excess, lo, hi, xtol=1e-15, rtol=4 * np.finfo(float).eps)

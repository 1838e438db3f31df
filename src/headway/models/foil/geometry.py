"""Joukowski foil geometry: the conformal map, its inverse and the camber families.

Conventions
-----------
* Circle plane: ``zeta = zeta_c + r_c * sigma`` with ``|sigma| = 1`` on the body.
  ``sigma`` is the normalised circle-plane variable used throughout the foil code.
* Body plane: ``Z = F(sigma) = zeta + a**2 / zeta`` (a Joukowski map).  The real
  parameter ``a`` is *signed*: the cusp pre-image is ``zeta = a`` and, for a
  foil, ``a < 0`` so that the trailing point ``Z_T = 2 a`` lies on the negative
  real axis and the body axis +X points from the trailing edge towards the
  leading edge.  Lab coordinates are ``z = x0 + exp(i theta) * Z``.
* Shape variable ``s`` (camber).  A :class:`JoukowskiShape` carries the
  derivatives ``dzeta_c``, ``da`` and ``dr_c`` of its parameters with respect to
  ``s``; every "rate" below is per unit ``s`` (multiply by ``ds/dt``).
* Units: lengths in the units of ``r_c``; density ``rho`` (mass / length^2) is a
  keyword defaulting to 1.

Sources: the map, the Laurent coefficients, the area formula and the two
camber families follow the model notes ``spec/hydrofoil.md`` sections 2.1-2.4;
the area-preserving family with ``r_c`` and ``k = a^2 / (r_c^2 - |zeta_c|^2)``
fixed is the Kelly-lab family (Xiong 2007 thesis eq. 8.2, as cited by the spec).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

__all__ = [
    "JoukowskiShape",
    "joukowski_shape",
    "kelly_family",
    "fixed_a_family",
    "circle_nodes",
    "KELLY_K",
]

#: Reference Kelly-lab value of ``k`` (zeta_c = 0.15, a = -0.85 at zero camber).
KELLY_K = 0.85**2 / (1.0 - 0.15**2)

_DEFAULT_NODES = 256


def circle_nodes(n: int = _DEFAULT_NODES) -> np.ndarray:
    """Equispaced nodes ``sigma_j = exp(2 pi i j / n)`` on the unit circle.

    Parameters
    ----------
    n : int
        Number of nodes (the spectral trapezoid rule on them is exponentially
        accurate for the smooth periodic integrands of the foil code).

    Returns
    -------
    ndarray of complex, shape (n,)
        Nodes, counter-clockwise from ``sigma = 1``.
    """
    n = int(n)
    if n < 8:
        raise ValueError(f"n must be an integer >= 8, got {n}")
    return np.exp(2j * np.pi * np.arange(n) / n)


@dataclass(frozen=True)
class JoukowskiShape:
    """One Joukowski map ``Z = zeta + a^2/zeta``, ``zeta = zeta_c + r_c sigma``.

    Parameters
    ----------
    r_c : float
        Circle radius (length), > 0.
    zeta_c : complex
        Circle centre in the ``zeta`` plane (length).
    a : float
        Signed Joukowski parameter (length).  For a foil the circle passes
        through the cusp pre-image ``zeta = a`` and ``a < 0`` (trailing point
        ``Z_T = 2a``).  The dataclass itself does not enforce the cusp (so that
        ellipses, ``zeta_c = 0`` and ``|a| < r_c``, can be built); use
        :func:`joukowski_shape` for a validated foil.
    dzeta_c, da, dr_c : complex, float, float
        Derivatives of ``zeta_c``, ``a`` and ``r_c`` with respect to the shape
        variable ``s`` (per unit ``s``).

    Notes
    -----
    The map is univalent on ``|sigma| >= 1`` when the circle encloses (or passes
    through) both critical points ``zeta = +-a``.
    """

    r_c: float
    zeta_c: complex
    a: float
    dzeta_c: complex = 0.0
    da: float = 0.0
    dr_c: float = 0.0

    def __post_init__(self):
        for name in ("r_c", "a", "da", "dr_c"):
            value = getattr(self, name)
            if np.imag(value) != 0 or not np.isfinite(value):
                raise ValueError(f"{name} must be a finite real number, got {value!r}")
            object.__setattr__(self, name, float(np.real(value)))
        for name in ("zeta_c", "dzeta_c"):
            value = complex(getattr(self, name))
            if not np.isfinite(value):
                raise ValueError(f"{name} must be a finite complex number, got {value!r}")
            object.__setattr__(self, name, value)
        if self.r_c <= 0:
            raise ValueError(f"r_c must be > 0, got {self.r_c!r}")
        if abs(self.zeta_c) >= self.r_c:
            raise ValueError(
                f"zeta_c must lie inside the circle (|zeta_c| < r_c = {self.r_c}), got {self.zeta_c!r}"
            )

    # ------------------------------------------------------------------ map
    def zeta(self, sigma):
        """``zeta = zeta_c + r_c sigma`` (length).

        Parameters
        ----------
        sigma : complex or array_like
            Circle-plane points (``|sigma| = 1`` on the body).

        Returns
        -------
        complex or numpy.ndarray
        """
        return self.zeta_c + self.r_c * np.asarray(sigma)

    def map(self, sigma):
        """Body-frame point ``Z = F(sigma)`` (length; complex, array-like).

        Parameters
        ----------
        sigma : complex or array_like
            Circle-plane points.

        Returns
        -------
        complex or numpy.ndarray
            ``Z`` in body axes (length).
        """
        zeta = self.zeta(sigma)
        return zeta + self.a**2 / zeta

    __call__ = map

    def dmap(self, sigma):
        """``F'(sigma) = r_c (1 - a^2/zeta^2)`` (length).

        Parameters
        ----------
        sigma : complex or array_like
            Circle-plane points.

        Returns
        -------
        complex or numpy.ndarray
        """
        zeta = self.zeta(sigma)
        return self.r_c * (1.0 - self.a**2 / zeta**2)

    def d2map(self, sigma):
        """``F''(sigma) = 2 r_c^2 a^2 / zeta^3`` (length).

        Parameters
        ----------
        sigma : complex or array_like
            Circle-plane points.

        Returns
        -------
        complex or numpy.ndarray
        """
        zeta = self.zeta(sigma)
        return 2.0 * self.r_c**2 * self.a**2 / zeta**3

    def dmap_ds(self, sigma):
        """Shape rate ``dF/ds`` at fixed ``sigma`` (length per unit s).

        ``dF/ds = (zeta_c' + sigma r_c')(1 - a^2/zeta^2) + 2 a a'/zeta``
        (spec section 2.1).  Multiplied by ``ds/dt`` it is the velocity, in body
        axes, of the boundary point labelled by ``sigma`` due to shape change.

        Parameters
        ----------
        sigma : complex or array_like
            Circle-plane points.

        Returns
        -------
        complex or numpy.ndarray
        """
        sigma = np.asarray(sigma)
        zeta = self.zeta(sigma)
        return (self.dzeta_c + sigma * self.dr_c) * (1.0 - self.a**2 / zeta**2) + (
            2.0 * self.a * self.da / zeta
        )

    def inverse(self, Z):
        """Circle-plane pre-image ``sigma = F^{-1}(Z)`` on the exterior branch.

        Solves ``zeta^2 - Z zeta + a^2 = 0`` and keeps the root farther from the
        circle centre, so ``|sigma| >= 1`` for every point of the fluid; a point
        inside the body returns ``|sigma| < 1``.

        Parameters
        ----------
        Z : complex array_like
            Body-frame points (length).

        Returns
        -------
        ndarray of complex
            ``sigma`` with ``F(sigma) = Z``.
        """
        Z = np.asarray(Z, dtype=complex)
        root = np.sqrt(Z * Z - 4.0 * self.a**2)
        z1 = 0.5 * (Z + root)
        z2 = 0.5 * (Z - root)
        pick = np.abs(z1 - self.zeta_c) >= np.abs(z2 - self.zeta_c)
        zeta = np.where(pick, z1, z2)
        return (zeta - self.zeta_c) / self.r_c

    # ------------------------------------------------------------ cusp / TE
    @property
    def sigma_T(self) -> complex:
        """Trailing-point pre-image ``sigma_T = (a - zeta_c)/r_c`` (on ``|sigma| = 1`` for a foil)."""
        return (self.a - self.zeta_c) / self.r_c

    @property
    def Z_T(self) -> complex:
        """Trailing point ``Z_T = F(sigma_T) = 2a`` in body axes (length)."""
        return complex(self.map(self.sigma_T))

    @property
    def has_cusp(self) -> bool:
        """True when the circle passes through ``zeta = a`` (to 1e-9 relative)."""
        return abs(abs(self.a - self.zeta_c) - self.r_c) <= 1e-9 * self.r_c

    @property
    def k(self) -> float:
        """``k = a^2/(r_c^2 - |zeta_c|^2)``; the area is ``pi r_c^2 (1 - k^2)``."""
        return self.a**2 / (self.r_c**2 - abs(self.zeta_c) ** 2)

    # --------------------------------------------------------------- Laurent
    def laurent_coefficients(self, n: int) -> np.ndarray:
        """Coefficients ``b_1 .. b_n`` of ``F = r_c sigma + zeta_c + sum b_j sigma^-j``.

        ``b_j = a^2 (-zeta_c)^(j-1) / r_c^j`` (length), from the geometric
        expansion of ``a^2/(zeta_c + r_c sigma)`` (spec section 2.1).

        Parameters
        ----------
        n : int
            Number of coefficients.

        Returns
        -------
        numpy.ndarray of complex, shape (n,)
            ``b_1 .. b_n``.
        """
        j = np.arange(1, int(n) + 1)
        return self.a**2 * (-self.zeta_c) ** (j - 1) / self.r_c**j

    # ------------------------------------------------------------ integrals
    @property
    def area(self) -> float:
        """Body area ``A = pi (r_c^2 - sum j |b_j|^2) = pi r_c^2 (1 - k^2)`` (length^2)."""
        return float(np.pi * self.r_c**2 * (1.0 - self.k**2))

    def area_quadrature(self, n: int = _DEFAULT_NODES) -> float:
        """Area by the trapezoid rule of ``(1/2) oint Im(conj Z dZ)`` (length^2).

        Parameters
        ----------
        n : int
            Circle nodes of the quadrature.

        Returns
        -------
        float
        """
        sigma = circle_nodes(n)
        Z = self.map(sigma)
        dZ = 1j * sigma * self.dmap(sigma)  # dZ/dphi
        return float(0.5 * np.mean(np.imag(np.conj(Z) * dZ)) * 2 * np.pi)

    def area_rate(self, n: int = _DEFAULT_NODES) -> float:
        """``dA/ds = int_0^{2 pi} g dphi`` with ``g = Im(conj(dF/ds) dZ/dphi)`` (length^2 per s).

        Zero along an area-preserving family.

        Parameters
        ----------
        n : int
            Circle nodes of the quadrature.

        Returns
        -------
        float
        """
        return float(np.mean(self.normal_rate(circle_nodes(n))) * 2 * np.pi)

    def normal_rate(self, sigma):
        """``g(phi) = Im(conj(dF/ds) dZ/dphi)`` at boundary nodes ``sigma = exp(i phi)``.

        ``g`` is the outward normal velocity of the boundary per unit ``ds/dt``
        times the arc-length density ``|dZ/dphi|`` (length^2 per unit s per
        radian); it is ``d psi_def / d phi`` in spec section 3.1.

        Parameters
        ----------
        sigma : complex or array_like
            Boundary nodes (``|sigma| = 1``).

        Returns
        -------
        numpy.ndarray
            ``g`` at each node (real).
        """
        sigma = np.asarray(sigma)
        dZ = 1j * sigma * self.dmap(sigma)
        return np.imag(np.conj(self.dmap_ds(sigma)) * dZ)

    def first_moment(self, n: int = _DEFAULT_NODES) -> complex:
        """Area moment ``int_D Z dA = (1/2i) oint |Z|^2 dZ`` (length^3), trapezoid rule.

        Equal to ``A Z_c``; finite also for a body of zero area (flat plate).

        Parameters
        ----------
        n : int
            Circle nodes of the quadrature.

        Returns
        -------
        complex
        """
        sigma = circle_nodes(n)
        Z = self.map(sigma)
        dZ = 1j * sigma * self.dmap(sigma)
        # int_D Z dA = (1/2i) oint |Z|^2 dZ
        return complex(np.mean(np.abs(Z) ** 2 * dZ) * 2 * np.pi / 2j)

    def centroid(self, n: int = _DEFAULT_NODES) -> complex:
        """Centroid ``Z_c = oint |Z|^2 dZ / (2 i A)`` in body axes (length).

        Spectral trapezoid rule on ``n`` circle nodes (error ~ (|zeta_c|/r_c)^n).

        Parameters
        ----------
        n : int
            Circle nodes of the quadrature.

        Returns
        -------
        complex
        """
        return complex(self.first_moment(n) / self.area)

    def centroid_rate(self, n: int = _DEFAULT_NODES) -> complex:
        """``dZ_c/ds`` (length per unit s).

        Reynolds transport on the moving boundary: ``d/ds int_D Z dA =
        int_0^{2pi} Z g dphi`` with ``g`` from :meth:`normal_rate`, and
        ``dZ_c/ds = (d/ds int Z dA - Z_c dA/ds) / A``.

        Parameters
        ----------
        n : int
            Circle nodes of the quadrature.

        Returns
        -------
        complex
        """
        sigma = circle_nodes(n)
        g = self.normal_rate(sigma)
        Z = self.map(sigma)
        d_moment = np.mean(Z * g) * 2 * np.pi
        d_area = np.mean(g) * 2 * np.pi
        return complex((d_moment - self.centroid(n) * d_area) / self.area)

    def polar_moment(self, rho: float = 1.0, n: int = _DEFAULT_NODES) -> float:
        """Polar moment of inertia about ``Z = 0``: ``J_0 = rho int_D |Z|^2 dA`` (mass length^2).

        ``int_D |Z|^2 dA = (1/4i) oint Z conj(Z)^2 dZ`` by Green's theorem,
        spectral trapezoid rule.

        Parameters
        ----------
        rho : float
            Body density (mass/length^2).
        n : int
            Circle nodes of the quadrature.

        Returns
        -------
        float
        """
        sigma = circle_nodes(n)
        Z = self.map(sigma)
        dZ = 1j * sigma * self.dmap(sigma)
        return float(rho * np.real(np.mean(Z * np.conj(Z) ** 2 * dZ) * 2 * np.pi / 4j))

    def mass(self, rho: float = 1.0) -> float:
        """Body mass ``m = rho A`` (equal-density body).

        Parameters
        ----------
        rho : float
            Body density (mass/length^2).

        Returns
        -------
        float
        """
        return rho * self.area

    def boundary(self, n: int = _DEFAULT_NODES, closed: bool = False) -> np.ndarray:
        """Boundary points ``Z = F(exp(i phi))`` counter-clockwise, body axes (for plotting).

        Parameters
        ----------
        n : int
            Number of distinct points.
        closed : bool
            Append the first point at the end (closed polyline).

        Returns
        -------
        numpy.ndarray of complex
            ``n`` points (``n + 1`` closed), length.
        """
        sigma = circle_nodes(n)
        Z = self.map(sigma)
        return np.append(Z, Z[0]) if closed else Z



def joukowski_shape(centre: complex, radius: float, a: float, *, dzeta_c=0.0, da=0.0, dr_c=0.0,
                    tol: float = 1e-9) -> JoukowskiShape:
    """Validated Joukowski foil for an arbitrary circle.

    Parameters
    ----------
    centre : complex
        Circle centre ``zeta_c`` (length).
    radius : float
        Circle radius ``r_c`` (length).
    a : float
        Signed Joukowski parameter, ``a < 0`` (trailing point ``Z_T = 2a`` on the
        negative real axis, body +X from trailing to leading edge).
    dzeta_c, da, dr_c : optional
        Shape-variable derivatives carried by the shape (see :class:`JoukowskiShape`).
    tol : float
        Relative tolerance on ``|a - centre| = radius``.

    Returns
    -------
    JoukowskiShape

    Raises
    ------
    ValueError
        If the circle does not pass through the cusp pre-image ``zeta = a``,
        if ``a >= 0``, or if ``Re(centre) < 0`` (then the second critical point
        ``zeta = -a`` lies outside the circle and the map is not univalent).
    """
    centre = complex(centre)
    radius = float(radius)
    a = float(a)
    if not radius > 0:
        raise ValueError(f"radius must be > 0, got {radius!r}")
    if not a < 0:
        raise ValueError(
            f"a must be < 0 (cusp pre-image zeta = a, trailing point Z_T = 2a on the negative axis), got {a!r}"
        )
    miss = abs(a - centre) - radius
    if abs(miss) > tol * radius:
        raise ValueError(
            f"radius must equal |a - centre| = {abs(a - centre)!r} so that the circle passes through "
            f"the cusp pre-image zeta = a = {a!r}; got radius = {radius!r} (centre = {centre!r})"
        )
    if centre.real < 0:
        raise ValueError(
            f"centre must have Re(centre) >= 0 so that zeta = -a lies inside the circle; got centre = {centre!r}"
        )
    return JoukowskiShape(r_c=radius, zeta_c=centre, a=a, dzeta_c=dzeta_c, da=da, dr_c=dr_c)


def kelly_family(camber: float, r_c: float = 1.0, k: float = KELLY_K) -> JoukowskiShape:
    """Area-preserving Kelly-lab camber family (spec section 2.2).

    ``r_c`` and ``k = a^2/(r_c^2 - |zeta_c|^2)`` are held fixed; the camber is
    ``s = zeta_y = Im zeta_c`` and, with ``q = sqrt(r_c^2 - zeta_y^2)``,

        zeta_x = (1-k)/(1+k) q,   a = -2k/(1+k) q.

    The circle then passes through ``zeta = a`` and the area is
    ``pi r_c^2 (1 - k^2)`` for every camber (Kelly-lab family, Xiong 2007
    thesis eq. 8.2 as cited by the spec).  Positive camber bows the foil
    towards +Y.

    Parameters
    ----------
    camber : float
        ``zeta_y`` (length), ``|camber| < r_c``.
    r_c : float
        Circle radius (length).
    k : float
        Family constant, ``0 < k < 1``; the default gives ``zeta_c = 0.15``,
        ``a = -0.85`` at zero camber for ``r_c = 1``.

    Returns
    -------
    JoukowskiShape
        With ``dzeta_c``, ``da`` the derivatives with respect to ``camber``.
    """
    camber = float(camber)
    if not 0.0 < k < 1.0:
        raise ValueError(f"k must satisfy 0 < k < 1, got {k!r}")
    if not r_c > 0:
        raise ValueError(f"r_c must be > 0, got {r_c!r}")
    if not abs(camber) < r_c:
        raise ValueError(f"camber must satisfy |camber| < r_c = {r_c!r}, got {camber!r}")
    q = np.sqrt(r_c**2 - camber**2)
    dq = -camber / q
    cx = (1.0 - k) / (1.0 + k)
    ca = -2.0 * k / (1.0 + k)
    return JoukowskiShape(
        r_c=r_c,
        zeta_c=complex(cx * q, camber),
        a=ca * q,
        dzeta_c=complex(cx * dq, 1.0),
        da=ca * dq,
    )


def _fixed_a_area(eps, kappa, a):
    r2 = (a + eps) ** 2 + kappa**2
    return np.pi * r2 * 4.0 * eps * (a + eps) / (a + 2.0 * eps) ** 2


def fixed_a_family(camber: float, a: float = 1.0, eps0: float = 0.1) -> JoukowskiShape:
    """Area-preserving fixed-``a`` camber family (spec section 2.3).

    The cusp pre-image is held at ``zeta = -a`` (``a > 0`` here, so the signed
    parameter of the returned shape is ``-a``), the centre is
    ``zeta_c = eps + i kappa`` with camber ``s = kappa``, the radius is
    ``r = |zeta_c + a|``, and ``eps(kappa)`` solves ``A(eps, kappa) = A(eps0, 0)``
    with ``A = pi r^2 4 eps (a + eps)/(a + 2 eps)^2`` (a bracketing root, then
    ``deps/dkappa = -A_kappa / A_eps``).  Chord and trailing point stay fixed;
    thickness co-varies with camber.

    Parameters
    ----------
    camber : float
        ``kappa`` (length).
    a : float
        Joukowski parameter magnitude, > 0 (trailing point at ``Z = -2a``).
    eps0 : float
        Thickness parameter at zero camber, > 0.

    Returns
    -------
    JoukowskiShape
        With ``dzeta_c``, ``dr_c`` the derivatives with respect to ``camber``
        (``da = 0``).
    """
    kappa = float(camber)
    if not a > 0:
        raise ValueError(f"a must be > 0 (magnitude; the cusp is at zeta = -a), got {a!r}")
    if not eps0 > 0:
        raise ValueError(f"eps0 must be > 0, got {eps0!r}")
    area0 = _fixed_a_area(eps0, 0.0, a)
    if kappa == 0.0:
        eps = eps0
    else:
        eps = brentq(lambda e: _fixed_a_area(e, kappa, a) - area0, 0.0, eps0, xtol=1e-15, rtol=1e-15)
    r2 = (a + eps) ** 2 + kappa**2
    f = 4.0 * eps * (a + eps) / (a + 2.0 * eps) ** 2
    df = 4.0 * a**2 / (a + 2.0 * eps) ** 3
    area_eps = np.pi * (2.0 * (a + eps) * f + r2 * df)
    area_kappa = np.pi * 2.0 * kappa * f
    deps = -area_kappa / area_eps
    r = np.sqrt(r2)
    dr = ((a + eps) * deps + kappa) / r
    return JoukowskiShape(r_c=r, zeta_c=complex(eps, kappa), a=-a, dzeta_c=complex(deps, 1.0), da=0.0, dr_c=dr)

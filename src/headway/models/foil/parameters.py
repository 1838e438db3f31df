"""The foil's physical parameters: the camber family, its fluid and its actuator limit.

Lengths are in the units of the circle radius ``r_c`` (``"kelly"``) or of the Joukowski
parameter ``a`` (``"fixed-a"``); the fluid and the body have the same density ``rho``.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass

from ...validation import ParameterError, check_choice, check_number
from .dynamics import FAMILIES, FoilModel
from .geometry import KELLY_K

__all__ = ["FoilParameters"]


@dataclass(frozen=True)
class FoilParameters:
    """The hydrofoil: an area-preserving camber family of Joukowski foils, and its camber limit.

    Parameters
    ----------
    family : {"kelly", "fixed-a", "circle"}
        ``"kelly"``: the Kelly-lab family, ``r_c`` and ``k`` fixed, camber ``s = Im zeta_c``;
        ``"fixed-a"``: the family with ``a`` fixed, camber ``s = kappa``; ``"circle"``: the rigid
        circular cylinder (no trailing edge, no shedding), a check of the vortex-body coupling.
    r_c : float
        Circle radius (``"kelly"``, ``"circle"``; L), > 0.
    k : float
        ``a^2 / (r_c^2 - |zeta_c|^2)`` (``"kelly"``), in (0, 1): the area is ``pi r_c^2 (1 - k^2)``.
    a : float
        Joukowski parameter (``"fixed-a"``; the trailing point is at ``-2a``; L), > 0.
    eps0 : float
        Thickness parameter at zero camber (``"fixed-a"``), > 0.
    rho : float
        Density of fluid and body (M/L^2), > 0.
    camber_max : float
        Actuator limit ``|s| <= camber_max`` (L), > 0; below ``r_c`` for the Kelly family.
    body_momentum : {"exact", "kelly_lab"}
        The body's own shape-change momentum (docs/foil.md).
    h_int : float
        Internal angular momentum per unit camber rate (``"exact"`` only; M L).
    drag_coefficient : float
        Quadratic body drag ``C_D`` >= 0: a force ``-1/2 rho C_D l |V| V`` at the centroid (``l``
        the chord, ``V`` the centroid velocity); 0: the ideal model (:mod:`~headway.models.foil.drag`).
    drag_moment_coefficient : float
        Rotational damping ``C_M`` >= 0: a moment ``-1/2 rho C_M l^4 |omega| omega``.
    """

    family: str = "kelly"
    r_c: float = 1.0
    k: float = KELLY_K
    a: float = 1.0
    eps0: float = 0.1
    rho: float = 1.0
    camber_max: float = 0.3
    body_momentum: str = "exact"
    h_int: float = 0.0
    drag_coefficient: float = 0.0
    drag_moment_coefficient: float = 0.0

    def __post_init__(self):
        check_choice("family", self.family, FAMILIES)
        r_c = check_number("r_c", self.r_c, minimum=0.0, strict=True)
        k = check_number("k", self.k, minimum=0.0, strict=True)
        if not k < 1.0:
            raise ParameterError("k", k, "must be in (0, 1): the area is pi r_c^2 (1 - k^2)")
        check_number("a", self.a, minimum=0.0, strict=True)
        check_number("eps0", self.eps0, minimum=0.0, strict=True)
        check_number("rho", self.rho, minimum=0.0, strict=True)
        cmax = check_number("camber_max", self.camber_max, minimum=0.0, strict=True)
        if self.family == "kelly" and not cmax < r_c:
            raise ParameterError("camber_max", cmax, f"must be < r_c = {r_c:g} (the camber is Im of the circle centre)")
        check_choice("body_momentum", self.body_momentum, ("exact", "kelly_lab"))
        check_number("h_int", self.h_int)
        check_number("drag_coefficient", self.drag_coefficient, minimum=0.0)
        check_number("drag_moment_coefficient", self.drag_moment_coefficient, minimum=0.0)

    def model(self, *, nodes: int = 256, shape_method: str = "auto", blob: float = 0.0, viscosity: float = 0.0,
              core_radius: float = 0.0) -> FoilModel:
        """The :class:`~headway.models.foil.dynamics.FoilModel` with these parameters and the given
        evaluation options and the wake's viscous cores.

        Parameters
        ----------
        nodes : int
            Boundary nodes of the spectral quadratures.
        shape_method : {"auto", "closed", "fft"}
            Shape-change potential method (:class:`~headway.models.foil.dynamics.FoilModel`).
        blob : float
            Core radius of the vortex-vortex kernel in the circle plane (0: point vortices).
        viscosity : float
            Kinematic viscosity of the viscous cores (L^2/T; :mod:`~headway.models.foil.cores`).
        core_radius : float
            Core radius of a vortex at its release (L).

        Returns
        -------
        FoilModel
        """
        return FoilModel(family=self.family, r_c=self.r_c, k=self.k, a=self.a, eps0=self.eps0, rho=self.rho,
                         body_momentum=self.body_momentum, h_int=self.h_int, nodes=nodes, shape_method=shape_method,
                         blob=blob, viscosity=viscosity, core_radius=core_radius, drag_coefficient=self.drag_coefficient,
                         drag_moment_coefficient=self.drag_moment_coefficient)

    def as_dict(self) -> dict:
        """The parameters as a plain dict (for attributes and files)."""
        return asdict(self)

"""The shedding event: Kutta condition, impulse-preserving jump, placement and removal.

At a shedding instant a new point vortex is released near the trailing point.
Its strength makes the flow at the trailing edge finite (the Kutta condition)
*after* the jump of the body velocity that keeps the total impulse unchanged;
both are linear in the strength and are solved together (model notes sections
6.1-6.2).  Where the vortex is released is a placement strategy (section 6.3,
Addendum 3).  Vortices that reach the body are removed and logged.

Conventions are those of :mod:`headway.models.foil.dynamics`: circle plane
``sigma`` (body ``|sigma| = 1``), body axes ``Z``, circulations
counter-clockwise positive, trailing point ``Z_T = F(sigma_T)``.  The outward
cusp bisector is the unit vector ``e = F''(sigma_T) sigma_T^2 / |F''(sigma_T) sigma_T^2|``
(body axes), because ``Z - Z_T ~ F''(sigma_T)(sigma - sigma_T)^2 / 2`` and the
fluid side of the cusp is ``sigma - sigma_T`` along ``sigma_T``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property
from typing import Callable, NamedTuple

import numpy as np

from . import kernels, release_kernel
from .cores import core_squares, has_cores, point_dw
from .dynamics import FoilModel, FoilState, body_velocity_of, vortex_cores
from .impulse import vortex_unit_impulses

__all__ = [
    "kutta_functional",
    "kutta_residual",
    "KuttaSolution",
    "kutta_strength",
    "PlacementContext",
    "MasonPlacement",
    "RadialPlacement",
    "ConvectivePlacement",
    "GPlacement",
    "MGPlacement",
    "PLACEMENTS",
    "make_placement",
    "ShedEvent",
    "shed",
    "Removal",
    "remove_absorbed",
    "merge_absorbed",
]


# ------------------------------------------------------------------ Kutta
def _dW_T(model: FoilModel, camber: float, U: complex, Omega: float, camber_rate: float, sigma, gamma,
          core2=None):
    """``dW/dsigma`` of the whole flow at the trailing-point pre-image (``core2``: viscous cores)."""
    d = model.data(camber)
    out = U.real * d.dw_T[0] + U.imag * d.dw_T[1] + Omega * d.dw_T[2] + camber_rate * d.dw_T[3]
    if np.size(sigma):
        out = out + kernels.induced_dw(np.array([d.sigma_T]), sigma, gamma, model.blob)[0]
        if core2 is not None:
            out = out + point_dw(np.array([d.sigma_T]), sigma, gamma, core2)[0]
    return complex(out)


def kutta_functional(model: FoilModel, state: FoilState, camber_rate: float) -> float:
    """``K = Re[i sigma_T W'(sigma_T)]`` of a state (length^2/time).

    ``W'`` is the circle-plane derivative of the complex potential of the
    absolute flow, including the shape-change term, with the body velocity from
    relation (star).  The imaginary part of ``i sigma_T W'`` vanishes by the
    no-flux condition, so the flow at the cusp is finite iff ``K = 0``.

    Parameters
    ----------
    model : FoilModel
    state : FoilState
    camber_rate : float
        ``ds/dt`` (length/time).

    Returns
    -------
    float
        ``K``.
    """
    U, Om = body_velocity_of(model, state.x0, state.theta, state.camber, state.sigma, state.gamma, state.impulse,
                             state.angular_impulse, camber_rate)
    sT = model.data(state.camber).sigma_T
    return float(np.real(1j * sT * _dW_T(model, state.camber, U, Om, camber_rate, state.sigma, state.gamma,
                                         vortex_cores(model, state))))


def _births(state: FoilState, t: float) -> np.ndarray:
    """The release times with a vortex released at ``t`` appended (kept as they are when the state
    does not track them: a state built without ``births``)."""
    if state.births.size != state.sigma.size:
        return state.births
    return np.append(state.births, float(t))


def kept_births(state: FoilState, keep) -> np.ndarray:
    """The release times of the vortices ``keep`` selects (a mask or indices)."""
    if state.births.size != state.sigma.size:
        return state.births
    return state.births[keep]


def kutta_residual(model: FoilModel, state: FoilState, camber_rate: float) -> float:
    """``|W'(sigma_T)| / r_c`` (length/time): zero iff the Kutta condition holds.

    The physical velocity ``W'/F'`` at the cusp is finite only when this is
    zero (``F'(sigma_T) = 0``); it is the circle-plane slip at the trailing
    point, recomputed from scratch (body velocity from relation (star)).

    Parameters
    ----------
    model : FoilModel
    state : FoilState
    camber_rate : float
        ``ds/dt`` (length/time).

    Returns
    -------
    float
    """
    U, Om = body_velocity_of(model, state.x0, state.theta, state.camber, state.sigma, state.gamma, state.impulse,
                             state.angular_impulse, camber_rate)
    shape = model.data(state.camber).shape
    return abs(_dW_T(model, state.camber, U, Om, camber_rate, state.sigma, state.gamma)) / shape.r_c


class KuttaSolution(NamedTuple):
    """Strength of a nascent vortex and the body-velocity jump it causes.

    Parameters
    ----------
    gamma : float
        Circulation of the new vortex (counter-clockwise positive).
    dU : complex
        Jump of ``u + i v`` (body axes).
    dOmega : float
        Jump of the angular velocity.
    K0 : float
        Kutta functional before the release.
    K1 : float
        Kutta functional per unit strength of the new vortex (with the jump
        when it was included).
    """

    gamma: float
    dU: complex
    dOmega: float
    K0: float
    K1: float


def kutta_strength(model: FoilModel, state: FoilState, camber_rate: float, sigma_new: complex, *,
                   include_jump: bool = True) -> KuttaSolution:
    """Strength of a vortex released at ``sigma_new`` under the Kutta condition.

    The new vortex changes the flow at the cusp directly and through the jump
    ``dV = -Gamma M^{-1} [Re p_new, Im p_new, l_new]`` of the body velocity that
    keeps the total impulse unchanged (relation (star)).  Both are linear in
    ``Gamma``, so ``K(Gamma) = K0 + Gamma K1`` and ``Gamma = -K0/K1`` (the
    4x4 Kutta-plus-impulse solve of the Kelly-lab code, reduced).

    Parameters
    ----------
    model : FoilModel
    state : FoilState
        The state just before the release.
    camber_rate : float
        ``ds/dt`` at the release (continuous across it).
    sigma_new : complex
        Circle-plane release point, ``|sigma_new| > 1``.
    include_jump : bool
        ``False`` solves the Kutta condition with the pre-jump body velocity
        (the "classic mistake", kept for tests): the condition is then violated
        after the jump.

    Returns
    -------
    KuttaSolution
    """
    return _kutta_unit(model, state, _kutta_base(model, state, camber_rate), sigma_new, include_jump)


def _kutta_base(model: FoilModel, state: FoilState, camber_rate: float, velocity=None) -> float:
    """``K0``, the Kutta functional of the state before the release: the part of the Kutta solve
    that does not depend on where the new vortex goes (O(N); computed once per release).
    ``velocity``: the body velocity ``(U, Omega)`` of the state if already known."""
    U, Om = velocity if velocity is not None else body_velocity_of(
        model, state.x0, state.theta, state.camber, state.sigma, state.gamma, state.impulse, state.angular_impulse,
        camber_rate)
    sT = model.data(state.camber).sigma_T
    return float(np.real(1j * sT * _dW_T(model, state.camber, U, Om, camber_rate, state.sigma, state.gamma,
                                         vortex_cores(model, state))))


def _kutta_unit(model: FoilModel, state: FoilState, K0: float, sigma_new: complex,
                include_jump: bool = True) -> KuttaSolution:
    """The Kutta solve for a release at ``sigma_new`` given ``K0`` (O(1))."""
    d = model.data(state.camber)
    sT = d.sigma_T
    s_new = np.array([complex(sigma_new)])
    direct = kernels.induced_dw(np.array([sT]), s_new, np.array([1.0]), model.blob)[0]
    if has_cores(model):  # the new vortex's own core, at its release
        direct += point_dw(np.array([sT]), s_new, np.array([1.0]), core_squares(model, state.t, [state.t]))[0]
    p, l = vortex_unit_impulses(d.shape, s_new, rho=model.rho)
    dV1 = -np.linalg.solve(d.inertia, np.array([p[0].real, p[0].imag, l[0]]))
    jump = dV1[0] * d.dw_T[0] + dV1[1] * d.dw_T[1] + dV1[2] * d.dw_T[2]
    K1 = float(np.real(1j * sT * (direct + (jump if include_jump else 0.0))))
    if K1 == 0.0 or not math.isfinite(K1):
        raise FloatingPointError(f"the release point {sigma_new!r} has no influence on the Kutta condition")
    g = -K0 / K1
    return KuttaSolution(g, complex(g * dV1[0], g * dV1[1]), float(g * dV1[2]), K0, K1)


# -------------------------------------------------------------- placement
@dataclass(frozen=True)
class PlacementContext:
    """What a placement rule may use (body axes, current shape).

    Parameters
    ----------
    model : FoilModel
    state : FoilState
        The state just before the release.
    camber_rate : float
        ``ds/dt`` (length/time).
    interval : float
        Shedding interval (time).
    previous : complex or None
        Body-frame position of the most recently shed vortex, if still present.

    Attributes
    ----------
    shape : JoukowskiShape
        The current shape.
    sigma_T, Z_T : complex
        Trailing-point pre-image and trailing point (body axes).
    bisector : complex
        Outward unit cusp bisector ``e`` (body axes).
    kutta_base : float
        The Kutta functional ``K0`` before the release.
    """

    model: FoilModel
    state: FoilState
    camber_rate: float
    interval: float
    previous: complex | None

    @property
    def shape(self):
        return self.model.data(self.state.camber).shape

    @property
    def sigma_T(self) -> complex:
        return self.model.data(self.state.camber).sigma_T

    @property
    def Z_T(self) -> complex:
        return complex(self.shape.map(self.sigma_T))

    @property
    def bisector(self) -> complex:
        """Outward unit cusp bisector ``e`` (body axes)."""
        b = complex(self.shape.d2map(self.sigma_T)) * self.sigma_T**2
        return b / abs(b)

    def on_bisector(self, distance: float) -> complex:
        """Circle-plane pre-image of ``Z_T + distance * e``.

        Parameters
        ----------
        distance : float
            From the trailing point along the bisector (length).

        Returns
        -------
        complex
            ``sigma`` (exterior branch).
        """
        return complex(self.shape.inverse(self.Z_T + distance * self.bisector))

    @cached_property
    def body_velocity(self) -> tuple[complex, float]:
        """``(U, Omega)`` of the state before the release (relation (star); body axes)."""
        s = self.state
        return body_velocity_of(self.model, s.x0, s.theta, s.camber, s.sigma, s.gamma, s.impulse,
                                s.angular_impulse, self.camber_rate)

    @cached_property
    def kutta_base(self) -> float:
        """The Kutta functional ``K0`` before the release (shared by every candidate point)."""
        return _kutta_base(self.model, self.state, self.camber_rate, self.body_velocity)

    def strength(self, sigma_new: complex) -> float:
        """Kutta strength (with the jump) of a vortex released at ``sigma_new``: the same numbers as
        :func:`kutta_strength`, with the O(N) part computed once per release.

        Parameters
        ----------
        sigma_new : complex
            Circle-plane release point.

        Returns
        -------
        float
            Circulation (length^2/time, counter-clockwise positive).
        """
        return _kutta_unit(self.model, self.state, self.kutta_base, sigma_new).gamma

    def edge_velocity(self) -> complex:
        """Velocity of the trailing point through the fluid at rest (body axes).

        ``U + i Omega Z_T + (ds/dt) dF/ds(sigma_T)``.
        """
        U, Om = self.body_velocity
        return complex(U + 1j * Om * self.Z_T + self.camber_rate * self.shape.dmap_ds(self.sigma_T))


def _mason_point(ctx: PlacementContext, previous: complex) -> complex:
    """Mason/Streitlein point from a previous vortex, branch-free form (notes 6.3, Addendum 3)."""
    e = ctx.bisector
    dv = previous - ctx.Z_T
    r = abs(dv)
    psi = float(np.angle(dv * np.conj(e)))
    psi = max(-0.95 * math.pi, min(0.95 * math.pi, psi))
    factor = 1.0 / 3.0 if abs(psi) < 1e-8 else math.sin(psi / 3.0) / math.sin(psi)
    return ctx.Z_T + r * factor * np.exp(1j * psi / 3.0) * e


def _in_fluid(sigma: complex, tol: float = 1e-9) -> bool:
    return math.isfinite(abs(sigma)) and abs(sigma) > 1.0 + tol


def _fixed_point(ctx: PlacementContext, law: Callable[[float, float], float], start: float, *, tol: float,
                 max_iter: int, min_offset: float) -> float:
    """Solve ``d = law(d, |Gamma(d)|)`` by a geometric-mean iteration (robust for d ~ Gamma^2).

    Once it has converged to ``tol``, a few secant steps on ``log(law) - log(d)`` polish the root
    to round-off: the offset is then a smooth function of the state, so that runs which differ by
    round-off (e.g. a run and its time-rescaled image) stay round-off apart instead of
    differing by ``tol``, which the chaotic start-up wake would amplify.
    """
    def residual(u):
        dd = math.exp(u)
        g = abs(ctx.strength(ctx.on_bisector(dd)))
        return math.log(max(law(dd, g), min_offset)) - u

    d = max(start, min_offset)
    for _ in range(max_iter):
        g = abs(ctx.strength(ctx.on_bisector(d)))
        target = max(law(d, g), min_offset)
        new = math.sqrt(d * target)
        if abs(new - d) <= tol * d:
            d = new
            break
        d = new
    else:
        return d
    if d <= min_offset:
        return d
    u0, u1 = math.log(d), math.log(d) + 1e-6
    f0, f1 = residual(u0), residual(u1)
    for _ in range(6):
        if f1 == f0:
            break
        u2 = u1 - f1 * (u1 - u0) / (f1 - f0)
        if not math.isfinite(u2) or abs(u2 - math.log(d)) > 1e-3:
            break  # the secant left the neighbourhood of the root: keep the iteration's value
        u0, f0, u1 = u1, f1, u2
        if abs(u1 - u0) <= 1e-15 * max(1.0, abs(u1)):
            return math.exp(u1)
        f1 = residual(u1)
    return math.exp(u1) if abs(f1) < abs(residual(math.log(d))) else d


@dataclass(frozen=True)
class MasonPlacement:
    """Kelly-lab Mason/Streitlein rule (model notes section 6.3).

    The new vortex goes to ``Z_T + |d| sin(psi/3)/sin(psi) e^{i psi/3} e`` where
    ``d = Z_prev - Z_T`` and ``psi`` is the angle of ``d`` from the bisector
    ``e`` (clipped to ``+-0.95 pi``); on the bisector this is ``d/3``.  Without
    a previous vortex, ``Z_prev`` is the image of ``seed * sigma_T`` (the
    point ``seed`` times the trailing-edge radius out along the radial line).

    Parameters
    ----------
    seed : float
        Radial factor of the first-vortex seed (Kelly lab: 1.2).
    """

    seed: float = 1.2
    name = "mason"

    def __call__(self, ctx: PlacementContext) -> complex:
        prev = ctx.previous
        if prev is None:
            prev = complex(ctx.shape.map(self.seed * ctx.sigma_T))
        sigma = complex(ctx.shape.inverse(_mason_point(ctx, prev)))
        if not _in_fluid(sigma):
            sigma = ctx.on_bisector(abs(prev - ctx.Z_T) / 3.0)
        return sigma


@dataclass(frozen=True)
class RadialPlacement:
    """Fixed radial offset: ``sigma_new = sigma_T (1 + delta)`` (model notes section 6.3).

    Lands on the cusp bisector at a physical distance of about
    ``|F''(sigma_T)| delta^2 / 2``, independent of the shedding interval.

    Parameters
    ----------
    delta : float
        Relative radial offset in the circle plane (> 0).
    """

    delta: float = 0.05
    name = "radial"

    def __call__(self, ctx: PlacementContext) -> complex:
        return complex(ctx.sigma_T * (1.0 + self.delta))


@dataclass(frozen=True)
class GPlacement:
    """Strength-consistent offset on the bisector (Addendum 3, rule "G").

    The distance ``d`` is the fixed point of ``d = c sqrt(|Gamma(d)| interval)``,
    where ``Gamma(d)`` is the Kutta strength (with the jump) of a vortex at
    ``Z_T + d e``: the distance such a vortex's own induced velocity near the
    edge, of order ``Gamma/d``, carries it in one interval.  Iterated from
    ``d = interval/2``.

    Parameters
    ----------
    c : float
        Constant of the rule (enters as ``c^2 interval``).
    tol : float
        Relative tolerance of the fixed point.
    max_iter : int
    min_offset : float
        Floor on ``d`` (length) for a vanishing shed strength.
    """

    c: float = 0.5
    tol: float = 1e-8
    max_iter: int = 60
    min_offset: float = 1e-6
    name = "g"

    def offset(self, ctx: PlacementContext) -> float:
        """Distance of the new vortex from the trailing edge (length): the fixed point of the rule.

        Parameters
        ----------
        ctx : PlacementContext

        Returns
        -------
        float
        """
        dt = ctx.interval
        return _fixed_point(ctx, lambda d, g: self.c * math.sqrt(g * dt), dt / 2, tol=self.tol,
                            max_iter=self.max_iter, min_offset=self.min_offset)

    def __call__(self, ctx: PlacementContext) -> complex:
        return ctx.on_bisector(self.offset(ctx))


@dataclass(frozen=True)
class ConvectivePlacement:
    """Offset tied to the convection of vorticity off the edge.

    ``d = c * interval * (|V_edge| + |Gamma(d)| / (2 pi d))`` on the bisector,
    solved as a fixed point: ``V_edge`` is the velocity of the trailing point
    through the fluid at rest (:meth:`PlacementContext.edge_velocity`) and
    ``|Gamma|/(2 pi d)`` the speed the nascent vortex induces at the edge.  The
    offset is then the distance vorticity convects in a fraction ``c`` of one
    interval, and shrinks with the interval; the second term keeps it nonzero
    when the edge is momentarily at rest (the start from rest).

    Parameters
    ----------
    c : float
        Fraction of the interval.
    tol, max_iter, min_offset : see :class:`GPlacement`.
    """

    c: float = 0.5
    tol: float = 1e-8
    max_iter: int = 60
    min_offset: float = 1e-6
    name = "convective"

    def __call__(self, ctx: PlacementContext) -> complex:
        dt = ctx.interval
        ve = abs(ctx.edge_velocity())
        # Start from the convective term itself: it is invariant under the time rescaling
        # (dt -> s dt, velocities -> velocities / s), so a run at another gain with its numerics
        # rescaled iterates through the same offsets and stays the exact image of the first
        # (a start of dt / 2 is not, and the 1e-8 tolerance then seeds differences that the
        # chaotic wake amplifies to per cent over a mission).
        if _compiled_release(ctx.model):
            shape, data = ctx.shape, ctx.model.data(ctx.state.camber)
            d = release_kernel.convective_offset(
                shape.r_c, shape.zeta_c, shape.a, shape.k, float(ctx.model.rho), data.sigma_T,
                np.ascontiguousarray(data.dw_T[:3]), data.inertia_inv, ctx.kutta_base, ctx.Z_T, ctx.bisector,
                float(self.c), float(dt), float(ve), float(self.tol), int(self.max_iter), float(self.min_offset))
            if math.isfinite(d):
                return ctx.on_bisector(d)
        start = self.c * dt * ve if ve > 0 else dt / 2
        d = _fixed_point(ctx, lambda d, g: self.c * dt * (ve + g / (2 * math.pi * d)), start, tol=self.tol,
                         max_iter=self.max_iter, min_offset=self.min_offset)
        return ctx.on_bisector(d)


def _compiled_release(model: FoilModel) -> bool:
    """Whether the compiled placement kernel (:mod:`~headway.models.foil.release_kernel`) serves this
    model: point vortices (no blob, no cores) of a foil with a cusp, and the compiled kernels not
    switched off (``kernels.fused_steps(False)`` or ``kernels.default_backend("numpy")`` run the Python
    twin instead)."""
    return kernels.fused_enabled() and not model.blob and not has_cores(model) and model.family != "circle"


@dataclass(frozen=True)
class MGPlacement:
    """Addendum 3 rule "MG": the first vortex by :class:`GPlacement`, later ones by Mason.

    While the most recently shed vortex is present, the new one goes to the
    Mason/Streitlein point from it; otherwise (the first vortex, or the
    previous one was removed) the G fixed point is used.  No hand-set length.

    Parameters
    ----------
    c, tol, max_iter, min_offset : see :class:`GPlacement`.
    """

    c: float = 0.5
    tol: float = 1e-8
    max_iter: int = 60
    min_offset: float = 1e-6
    name = "mg"

    def __call__(self, ctx: PlacementContext) -> complex:
        if ctx.previous is not None:
            sigma = complex(ctx.shape.inverse(_mason_point(ctx, ctx.previous)))
            if _in_fluid(sigma):
                return sigma
        return GPlacement(self.c, self.tol, self.max_iter, self.min_offset)(ctx)


#: Placement rules by name.
PLACEMENTS = {
    "mason": MasonPlacement,
    "radial": RadialPlacement,
    "convective": ConvectivePlacement,
    "g": GPlacement,
    "mg": MGPlacement,
}


def make_placement(name: str, **params):
    """A placement rule by name (``"mason"``, ``"radial"``, ``"convective"``, ``"g"``, ``"mg"``).

    Parameters
    ----------
    name : str
        A key of :data:`PLACEMENTS`.
    **params
        The rule's keyword parameters.

    Returns
    -------
    object
        The rule, called as ``rule(ctx) -> sigma`` with a :class:`PlacementContext`.
    """
    try:
        cls = PLACEMENTS[name]
    except KeyError:
        raise ValueError(f"placement must be one of {sorted(PLACEMENTS)}, got {name!r}") from None
    return cls(**params)


# ------------------------------------------------------------------ event
class ShedEvent(NamedTuple):
    """Record of one release.

    Parameters
    ----------
    t : float
        Time of the release.
    sigma : complex
        Circle-plane release point.
    gamma : float
        Strength.
    dU, dOmega : complex, float
        Body-velocity jump.
    residual : float
        :func:`kutta_residual` just after the release.
    """

    t: float
    sigma: complex
    gamma: float
    dU: complex
    dOmega: float
    residual: float


def _previous(model: FoilModel, state: FoilState):
    if state.n_shed == 0 or state.ids.size == 0 or state.ids[-1] != state.n_shed - 1:
        return None
    return complex(model.data(state.camber).shape.map(state.sigma[-1]))


#: Strengths below this (length^2/time) are not released: the flow at the edge is already smooth.
_NO_SHEDDING = 1e-14


def shed(model: FoilModel, state: FoilState, camber_rate: float, placement, interval: float):
    """Release one vortex at the trailing edge (outside any ODE right-hand side).

    The vortex is placed by ``placement``, its strength solves the Kutta
    condition together with the impulse-preserving jump
    (:func:`kutta_strength`), and it is appended to the wake.  The conserved
    impulse of the state is unchanged, so relation (star) reproduces the jump.

    Parameters
    ----------
    model : FoilModel
    state : FoilState
    camber_rate : float
        ``ds/dt`` at the release.
    placement : callable ``(PlacementContext) -> complex``
        A rule from :data:`PLACEMENTS` (or any callable of that form).
    interval : float
        Shedding interval.

    Returns
    -------
    FoilState
        With the new vortex last (unchanged when the Kutta strength is zero: nothing to shed).
    ShedEvent
    """
    ctx = PlacementContext(model, state, camber_rate, interval, _previous(model, state))
    sigma_new = complex(placement(ctx))
    if not _in_fluid(sigma_new):
        raise FloatingPointError(f"release point {sigma_new!r} is not in the fluid")
    sol = _kutta_unit(model, state, ctx.kutta_base, sigma_new)
    if abs(sol.gamma) < _NO_SHEDDING:
        # the Kutta condition already holds (e.g. a foil at rest that does not move its shape):
        # a zero-strength vortex would only sit at the edge, and the next ones would pile onto it
        return state, ShedEvent(state.t, sigma_new, 0.0, 0.0, 0.0, kutta_residual(model, state, camber_rate))
    new = state.with_(
        sigma=np.append(state.sigma, sigma_new),
        gamma=np.append(state.gamma, sol.gamma),
        ids=np.append(state.ids, state.n_shed).astype(int),
        n_shed=state.n_shed + 1,
        births=_births(state, state.t),
    )
    res = kutta_residual(model, new, camber_rate)
    return new, ShedEvent(state.t, sigma_new, sol.gamma, sol.dU, sol.dOmega, res)


class Removal(NamedTuple):
    """A vortex that reached the body: time, strength, birth index, circle-plane position.

    Parameters
    ----------
    t : float
        Time of the removal.
    gamma : float
        Its circulation (counter-clockwise positive).
    id : int
        Its birth index.
    sigma : complex
        Its circle-plane position.
    into : int
        Birth index of the vortex it was merged into (-1: deleted).
    """

    t: float
    gamma: float
    id: int
    sigma: complex
    into: int = -1


def remove_absorbed(state: FoilState, tol: float = 1e-5):
    """Remove the vortices with ``|sigma| - 1 < tol`` (reached the body).

    The impulse of the state is kept, so relation (star) re-solves the body
    velocity without them; the bound circulation follows (images).

    Parameters
    ----------
    state : FoilState
    tol : float
        Distance from the unit circle in the circle plane.

    Returns
    -------
    FoilState
    list of Removal
    """
    if state.sigma.size == 0:
        return state, []
    bad = ~(np.abs(state.sigma) - 1.0 >= tol)  # NaN positions count as absorbed
    if not bad.any():
        return state, []
    log = [Removal(state.t, float(g), int(i), complex(s))
           for g, i, s in zip(state.gamma[bad], state.ids[bad], state.sigma[bad])]
    keep = ~bad
    return state.with_(sigma=state.sigma[keep], gamma=state.gamma[keep], ids=state.ids[keep],
                       births=kept_births(state, keep), n_removed=state.n_removed + int(bad.sum())), log


def merge_absorbed(model: FoilModel, state: FoilState, tol: float = 1e-5):
    """Merge the vortices with ``|sigma| - 1 < tol`` into the newest other vortex.

    Instead of disappearing (:func:`remove_absorbed`), the circulation of a
    vortex that reached the body is added to the most recently shed vortex
    still in the fluid, which moves so that the pair's linear impulse is kept:
    with ``p(sigma) = -i rho r_c (sigma - 1/conj(sigma))`` (impulse per unit
    circulation of a vortex, its image and bound sheet, body axes),

        Gamma_m = Gamma_n + sum_b Gamma_b,   Gamma_m p(sigma_m) = Gamma_n p(sigma_n) + sum_b Gamma_b p(sigma_b),

    solved in closed form: ``sigma_m - 1/conj(sigma_m) = Q`` gives
    ``sigma_m = R exp(i arg Q)``, ``R = (|Q| + sqrt(|Q|^2 + 4))/2 > 1`` (always in
    the fluid).  Circulation of the wake and of the body and the linear vortex
    impulse (hence the body's linear velocity) are unchanged; the vortex
    angular impulse changes by a small amount that relation (star) hands to the
    body, so the conserved total impulse of the state stays exact.  The merged
    vortex keeps the newest vortex's birth index, so Mason-type placements go on
    from it.  When no other vortex is left, or the merged circulation vanishes,
    the vortices are deleted as in :func:`remove_absorbed`.

    Parameters
    ----------
    model : FoilModel
    state : FoilState
    tol : float
        Distance from the unit circle in the circle plane.

    Returns
    -------
    FoilState
        ``n_removed`` counts the merged vortices.
    list of Removal
        With ``into`` the birth index of the vortex each one was merged into.
    """
    if state.sigma.size == 0:
        return state, []
    bad = ~(np.abs(state.sigma) - 1.0 >= tol)
    if not bad.any():
        return state, []
    keep = np.flatnonzero(~bad)
    ok_gamma = np.isfinite(state.gamma[bad]).all() and np.isfinite(state.sigma[bad]).all()
    if keep.size == 0 or not ok_gamma:
        return remove_absorbed(state, tol)
    j = int(keep[-1])  # newest vortex in the fluid (vortices are stored in order of birth)
    sb, gb = state.sigma[bad], state.gamma[bad]
    g_m = float(state.gamma[j] + gb.sum())
    if g_m == 0.0 or abs(g_m) < 1e-12 * (abs(state.gamma[j]) + np.abs(gb).sum()):
        return remove_absorbed(state, tol)

    def lever(z):
        return z - 1.0 / np.conj(z)

    Q = complex((state.gamma[j] * lever(state.sigma[j]) + gb @ lever(sb)) / g_m)
    R = 0.5 * (abs(Q) + math.sqrt(abs(Q) ** 2 + 4.0))
    sigma_m = R * np.exp(1j * np.angle(Q)) if Q != 0 else state.sigma[j] / abs(state.sigma[j])
    sigma = state.sigma.copy()
    gamma = state.gamma.copy()
    sigma[j], gamma[j] = sigma_m, g_m
    into = int(state.ids[j])
    log = [Removal(state.t, float(g), int(i), complex(s), into) for g, i, s in zip(gb, state.ids[bad], sb)]
    mask = ~bad
    return state.with_(sigma=sigma[mask], gamma=gamma[mask], ids=state.ids[mask],
                       births=kept_births(state, mask), n_removed=state.n_removed + int(bad.sum())), log

"""Simulation of the shedding hydrofoil: fixed steps between shedding events, in the cart's shape.

``simulate_foil(foil, initial, control, shedding, numerics)`` takes the same kinds of objects as
``simulate_cart(cart, initial, control, numerics)``: the foil's parameters
(:class:`~headway.models.foil.parameters.FoilParameters`), its initial state
(:class:`FoilInitial`, or the ``final_state`` of an earlier run to continue it), a control law of
:mod:`headway.control.laws` (the very objects that drive the cart), the shedding
(:class:`Shedding`) and the numerics (:class:`FoilNumerics`). A keyword form,
``simulate_foil(kp=12.0, heading=0.3, t_final=2.0, ...)``, builds the objects with
:func:`foil_setup` for one-liners.

The loop: each step of length ``dt`` runs from ``t_n = n dt``. At a controller tick the law's
memory is updated (waypoint guidance, from the centroid); at an output sample the state is
recorded (:mod:`headway.models.foil.diagnostics`); when ``n`` is a multiple of ``interval / dt``
a vortex is released (Kutta condition with the impulse-preserving jump,
:mod:`headway.models.foil.shedding`); then the smooth system is advanced by the stepper
(:class:`~headway.simulation.foil_step.FoilStepper`: RK4 or RK2, the camber limit's events
located inside the step), split at the schedules' steps; then the vortices that reached the body
are removed or merged, and the far wake is amalgamated if asked. Events and schedule steps are
boundaries of integration, never hidden inside the right-hand side.

Output variables (sampled every ``output_dt``, names are a public contract), each at the sampling
time just before any release at that time: those of
:data:`~headway.models.foil.diagnostics.DIAGNOSTIC_VARIABLES` (``x, y`` centroid, lab frame;
``theta``; ``camber``, ``camber_rate``; ``u, v`` velocity of ``Z = 0`` in body axes, ``omega``;
``speed`` centroid speed; ``origin_x, origin_y``; ``n_vortices``, ``n_removed``;
``circulation_total`` (0 by Kelvin), ``bound_circulation``; ``impulse_x, impulse_y,
angular_impulse`` recomputed independently of the velocity solve; ``energy`` without vortices,
NaN otherwise) and ``theta_desired``, ``kp`` (NaN without feedback), ``kutta_residual`` (just after
the latest release, NaN before the first), ``n_amalgamated``; with the PID or waypoint law also
``heading_error_integral`` (rad T), with the waypoint law ``waypoint_index`` and
``cross_track_error`` (signed distance of the centroid from the current leg, positive to the left);
with body drag (``FoilParameters.drag_coefficient``, ``drag_moment_coefficient``) also
``drag_force_x, drag_force_y`` (lab frame), ``drag_moment`` (about the centroid), ``drag_power``
(<= 0) and its integral ``drag_work``, and ``total_impulse_x, total_impulse_y,
total_angular_impulse``: the impulse the velocity solve uses, integrated from ``dP/dt = F``, to be
compared with ``impulse_x, ...`` recomputed from the flow (the balance check).
With the opt-in energy budget (``FoilNumerics.energy_budget``; ideal model, point vortices or
viscous cores) ``energy`` is the renormalised energy of body, fluid and vortices
(:func:`~headway.models.foil.energy.energy`, finite at all times) and the run also outputs
``shape_power`` (the actuator's power), ``shape_work`` (its integral, integrated with the RK
stages), ``release_energy`` (the energy jumps at releases, removals/merges and amalgamation),
``impulsive_work`` (the energy jumps where the camber rate jumps: the camber limit's entry, schedule
steps, waypoint ticks, the law's response to a wake event), ``viscous_power`` and its integral
``viscous_work`` (the dissipation of viscous cores, ``Shedding.viscosity``; 0 without) and
``energy_residual = energy - energy[0] - shape_work - release_energy - impulsive_work -
viscous_work``, the integrator's energy error.

Extra arrays: the final wake ``vortex_x, vortex_y, vortex_gamma, vortex_id`` on ``vortex``; the
wake history ``wake_x, wake_y, wake_gamma, wake_id`` on ``(t_wake, vortex_slot)`` with ``t_wake``
every ``wake_output_dt``, slots in order of birth, NaN (id -1) padding; the release log
``shed_t, shed_gamma, shed_residual`` on ``event``; the removal log ``removed_t, removed_gamma,
removed_id`` on ``removed`` (merged vortices count as removed).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, fields, replace
from typing import Any, Callable, NamedTuple, Protocol

import numpy as np

from ..control.laws import PID, Gait, NoControl, Prescribed, Proportional, Waypoints
from ..control.schedules import Schedule
from ..models.foil.diagnostics import centroid, diagnostics
from ..models.foil.drag import drag_load
from ..models.foil.dynamics import FoilState, lab_vortex_positions, rest_state
from ..models.foil.energy import energy as foil_energy
from ..models.foil.energy import rate_jump_energy_change, release_energy_change, viscous_power
from ..models.foil.parameters import FoilParameters
from ..models.foil.shedding import PLACEMENTS, make_placement, merge_absorbed, remove_absorbed, shed
from ..validation import ParameterError, check_bool, check_choice, check_int, check_number
from .foil_checkpoint import FoilCheckpoint, checkpoint_variables
from .foil_step import FoilStepper, pack
from .interrupt import requested as interrupt_requested
from .result import Result, Stop
from .wake_record import wake_arrays

__all__ = ["FoilParameters", "FoilInitial", "Shedding", "FoilNumerics", "simulate_foil", "foil_setup",
           "OUTPUT_VARIABLES", "DRAG_VARIABLES", "ENERGY_VARIABLES", "SPEED_LOOP_VARIABLES", "rescale_time", "TIME_SCALING", "FIG2_LAW"]

OUTPUT_VARIABLES = (
    "x", "y", "theta", "theta_desired", "kp", "camber", "camber_rate", "u", "v", "omega", "speed",
    "origin_x", "origin_y", "n_vortices", "n_removed", "circulation_total", "bound_circulation",
    "impulse_x", "impulse_y", "angular_impulse", "kutta_residual", "energy", "n_amalgamated",
)

#: Further outputs of a foil with body drag (:mod:`headway.models.foil.drag`).
DRAG_VARIABLES = ("drag_force_x", "drag_force_y", "drag_moment", "drag_power", "drag_work", "total_impulse_x",
                  "total_impulse_y", "total_angular_impulse")
#: Further outputs of the gait's speed loop (``Gait(speed=...)``).
SPEED_LOOP_VARIABLES = ("speed_reference", "speed_measured", "gait_frequency")
#: The energy budget's extra variables (``FoilNumerics.energy_budget``).
ENERGY_VARIABLES = ("shape_power", "shape_work", "release_energy", "impulsive_work", "viscous_power", "viscous_work",
                    "energy_residual")

#: The paper's Fig. 2 law: ds/dt = 12 (theta - 0.3).
FIG2_LAW = Proportional(kp=Schedule.constant(12.0), heading=Schedule.constant(0.3))


@dataclass(frozen=True)
class FoilInitial:
    """Initial state of the foil, the shape at rest just before ``t = 0`` (no vortices yet).

    Parameters
    ----------
    theta : float
        Heading (rad, counter-clockwise; angle of the body +X axis, trailing edge to leading edge).
    camber : float
        Camber ``s`` (L); set by a prescribed law instead.
    u, v : float
        Velocity of the body origin ``Z = 0`` in body axes (L/T); 0: a start from rest.
    omega : float
        Heading rate (rad/T).
    """

    theta: float = 0.0
    camber: float = 0.0
    u: float = 0.0
    v: float = 0.0
    omega: float = 0.0

    def __post_init__(self):
        for f in fields(self):
            check_number(f.name, getattr(self, f.name))


class WakeAmalgamation(Protocol):
    """What :class:`Shedding` calls of a far-wake amalgamation (``Shedding.amalgamation``)."""

    @property
    def interval(self) -> float: ...

    def __call__(self, model: Any, state: FoilState, /) -> tuple[FoilState, int]: ...


@dataclass(frozen=True)
class Shedding:
    """Vortex shedding from the trailing edge, and what becomes of the wake.

    Parameters
    ----------
    enabled : bool
        Release vortices (False: the foil swims in potential flow without a wake).
    interval : float or None
        Time between releases (T), a multiple of the time step; ``None``: every step.
    placement : str
        Where a new vortex is placed (:data:`~headway.models.foil.shedding.PLACEMENTS`:
        ``"convective"`` (default), ``"mason"``, ``"radial"``, ``"g"``, ``"mg"``).
    placement_params : dict
        Keyword parameters of the rule (``{"delta": 0.05}`` for ``"radial"``, ...).
    removal : {"delete", "merge"}
        A vortex that reaches the body (``|sigma| - 1 < removal_tol``) is removed with its image,
        or merged into the newest vortex (:func:`~headway.models.foil.shedding.merge_absorbed`).
    removal_tol : float
        Distance to the body, in ``|sigma| - 1``, that counts as reached (> 0).
    amalgamation : object or None
        Far-wake amalgamation, e.g. :class:`~headway.models.foil.amalgamation.Amalgamation`: an
        object with an ``interval`` (T, a multiple of the step) called as ``amalgamation(model,
        state) -> (state, n_gone)`` after the removal.
    blob : float
        Core radius of the vortex-vortex kernel in the circle plane (0: point vortices).
    viscosity : float
        Kinematic viscosity ``nu`` (L^2/T) of the viscous cores (:mod:`~headway.models.foil.cores`):
        each shed vortex is a Gaussian (Lamb-Oseen) blob whose core grows as ``delta^2 =
        core_radius^2 + 4 nu (t - t_birth)``; circulation and impulse unchanged, the dissipation
        in the energy budget (``viscous_work``). 0 (default): the paper's point vortices.
    core_radius : float or None
        Core radius ``delta_0`` (L) of a vortex at its release; ``None``: ``sqrt(4 nu interval)``
        with a viscosity (the core a vortex diffuses to over one release interval), 0 without.
        A core with ``viscosity = 0`` is a fixed Gaussian core.
    """

    enabled: bool = True
    interval: float | None = None
    placement: str = "convective"
    placement_params: dict = field(default_factory=dict)
    removal: str = "delete"
    removal_tol: float = 1e-5
    amalgamation: WakeAmalgamation | None = None
    blob: float = 0.0
    viscosity: float = 0.0
    core_radius: float | None = None

    def __post_init__(self):
        check_bool("enabled", self.enabled)
        if self.interval is not None:
            check_number("interval", self.interval, minimum=0.0, strict=True)
        check_choice("placement", self.placement, sorted(PLACEMENTS))
        if not isinstance(self.placement_params, dict):
            raise ParameterError("placement_params", self.placement_params, "must be a dict of keyword parameters")
        check_choice("removal", self.removal, ("delete", "merge"))
        check_number("removal_tol", self.removal_tol, minimum=0.0, strict=True)
        check_number("blob", self.blob, minimum=0.0)
        check_number("viscosity", self.viscosity, minimum=0.0)
        if self.core_radius is not None:
            check_number("core_radius", self.core_radius, minimum=0.0)
        if (self.viscosity or self.core_radius) and self.blob:
            raise ParameterError("blob", self.blob, "must be 0 with viscous cores (viscosity, core_radius): one core "
                                 "model at a time")
        if self.amalgamation is not None and not (callable(self.amalgamation)
                                                  and hasattr(self.amalgamation, "interval")):
            raise ParameterError("amalgamation", self.amalgamation, "must be None or a callable with an interval")

    def rule(self):
        """The placement rule object."""
        return make_placement(self.placement, **self.placement_params)


@dataclass(frozen=True)
class FoilNumerics:
    """Numerical settings of a foil run.

    Parameters
    ----------
    t_final : float
        End time (T), a multiple of ``dt``.
    dt : float
        Time step (T), > 0.
    output_dt : float
        Output sampling (T), a multiple of ``dt``.
    integrator : {"rk4", "rk2"}
        Classical RK4 or the explicit midpoint rule.
    wake_output_dt : float or None
        Sampling of the wake history (T; ``None``: ``10 output_dt``), a multiple of ``dt``.
    max_speed : float
        The run stops as diverged when the centroid speed exceeds this at an output sample (L/T)
        (the body origin itself moves fast while the camber changes, so it is not used).
    max_vortices : int
        ... or when the wake holds more vortices than this.
    nodes : int
        Boundary nodes of the spectral quadratures.
    shape_method : {"auto", "closed", "fft"}
        Shape-change potential at the vortices and the trailing edge (see ``FoilModel``).
    substeps : int
        Runge-Kutta steps per time step ``dt`` (>= 1; default 1): the releases, samples and ticks
        stay on the ``dt`` grid while the smooth motion between them is integrated ``substeps``
        times more finely. It separates the integrator's error from the shedding's discretisation
        (a convergence study at a fixed release interval), and it is what closes the energy budget
        after strong releases (docs/foil.md).
    energy_budget : bool
        Output the energy budget (``energy`` with vortices, ``shape_power``, ``shape_work``,
        ``release_energy``, ``impulsive_work``, ``energy_residual``; module docstring). Off by
        default: the energy is O(N^2) and the power's pressure quadrature is costly. Only for the
        ideal model with point vortices (refused with body drag or ``blob > 0``).
    """

    t_final: float = 6.0
    dt: float = 0.005
    output_dt: float = 0.05
    integrator: str = "rk4"
    wake_output_dt: float | None = None
    max_speed: float = 100.0
    max_vortices: int = 20000
    nodes: int = 256
    shape_method: str = "auto"
    energy_budget: bool = False
    substeps: int = 1

    def __post_init__(self):
        dt = check_number("dt", self.dt, minimum=0.0, strict=True)
        t_final = check_number("t_final", self.t_final, minimum=0.0, strict=True)
        output_dt = check_number("output_dt", self.output_dt, minimum=0.0, strict=True)
        steps("t_final", t_final, dt)
        steps("output_dt", output_dt, dt)
        if output_dt > t_final:
            raise ParameterError("output_dt", output_dt, f"must be <= t_final = {t_final:g}")
        if self.wake_output_dt is not None:
            steps("wake_output_dt", check_number("wake_output_dt", self.wake_output_dt, minimum=0.0, strict=True), dt)
        check_choice("integrator", self.integrator, ("rk4", "rk2"))
        check_number("max_speed", self.max_speed, minimum=0.0, strict=True)
        check_int("max_vortices", self.max_vortices, minimum=1)
        check_int("nodes", self.nodes, minimum=8)
        check_choice("shape_method", self.shape_method, ("auto", "closed", "fft"))
        check_bool("energy_budget", self.energy_budget)
        check_int("substeps", self.substeps, minimum=1)


class EventSteps(NamedTuple):
    """A foil run's grid of events, in steps of ``dt``: the end, releases, samples, wake samples and
    amalgamation (0: none), and the release interval and wake sampling themselves (T)."""

    n_steps: int
    interval: float
    m_shed: int
    q_out: int
    wake_dt: float
    q_wake: int
    q_amal: int


def event_steps(num, shedding) -> EventSteps:
    """The grid of events of a run with numerics ``num`` and ``shedding`` (each a multiple of
    ``dt``, else :class:`ParameterError` naming it)."""
    dt = num.dt
    interval = dt if shedding.interval is None else float(shedding.interval)
    wake_dt = 10 * num.output_dt if num.wake_output_dt is None else num.wake_output_dt
    amal = shedding.amalgamation
    return EventSteps(steps("t_final", num.t_final, dt), interval, steps("shedding.interval", interval, dt),
                      steps("output_dt", num.output_dt, dt), wake_dt, steps("wake_output_dt", wake_dt, dt),
                      steps("shedding.amalgamation.interval", amal.interval, dt) if amal is not None else 0)


def steps(name: str, value: float, dt: float) -> int:
    """``value / dt`` as a positive integer, or :class:`ParameterError` naming ``name``."""
    n = value / dt
    m = int(round(n))
    if m < 1 or abs(n - m) > 1e-9 * max(1.0, n):
        raise ParameterError(name, value, f"must be a positive multiple of dt = {dt!r} (the time step)")
    return m


# -- the keyword form ----------------------------------------------------------------------------

_LAW_KEYS = ("law", "kp", "heading", "sign", "heading_error_max", "ki", "kd", "waypoints", "tick", "stop_when_done",
             "offset", "amplitude", "frequency", "phase")
_SHEDDING_KEYS = {"shedding": "enabled", "shedding_interval": "interval", "placement": "placement",
                  "placement_params": "placement_params", "removal": "removal", "removal_tol": "removal_tol",
                  "amalgamation": "amalgamation", "blob": "blob", "viscosity": "viscosity",
                  "core_radius": "core_radius"}


def foil_setup(**keywords):
    """The objects of :func:`simulate_foil` from flat keywords: ``(foil, initial, control, shedding, numerics)``.

    Keywords: the fields of :class:`FoilParameters`, :class:`FoilInitial` and :class:`FoilNumerics`
    by name; the law as ``law`` (``"proportional"`` (default), ``"pid"``, ``"waypoints"``,
    ``"prescribed"``, ``"none"``) with its fields (``kp = 12``, ``heading = 0.3``, ``sign``,
    ``heading_error_max``, ``ki``, ``kd``, ``waypoints`` (a ``LineOfSight``), ``tick``,
    ``stop_when_done``; ``offset``, ``amplitude``, ``frequency = 0``, ``phase``); the shedding as
    ``shedding`` (enabled), ``shedding_interval``, ``placement``, ``placement_params``,
    ``removal``, ``removal_tol``, ``amalgamation``, ``blob``, ``viscosity``, ``core_radius``;
    ``initial_state`` (a ``FoilState``)
    replaces the initial state. An unknown keyword is a ``TypeError``.

    Parameters
    ----------
    **keywords
        The flat keywords above.

    Returns
    -------
    tuple
        ``(foil, initial, control, shedding, numerics)``: :class:`FoilParameters`,
        :class:`FoilInitial` (or the ``initial_state``), the law, :class:`Shedding`,
        :class:`FoilNumerics`.
    """
    groups = {"foil": {}, "initial": {}, "numerics": {}, "law": {}, "shedding": {}}
    names = {"foil": {f.name for f in fields(FoilParameters)}, "initial": {f.name for f in fields(FoilInitial)},
             "numerics": {f.name for f in fields(FoilNumerics)}}
    state = keywords.pop("initial_state", None)
    for k, v in keywords.items():
        if k in _LAW_KEYS:
            groups["law"][k] = v
        elif k in _SHEDDING_KEYS:
            groups["shedding"][_SHEDDING_KEYS[k]] = v
        else:
            for g in ("foil", "initial", "numerics"):
                if k in names[g]:
                    groups[g][k] = v
                    break
            else:
                raise TypeError(f"simulate_foil() got an unexpected keyword argument {k!r}")
    law = _law_from_keywords(**groups["law"])
    initial = state if state is not None else FoilInitial(**groups["initial"])
    return (FoilParameters(**groups["foil"]), initial, law, Shedding(**groups["shedding"]),
            FoilNumerics(**groups["numerics"]))


def _law_from_keywords(law="proportional", kp=12.0, heading=0.3, sign=1, heading_error_max=math.inf, ki=0.0, kd=0.0,
                       waypoints=None, tick=None, stop_when_done=True, offset=0.0, amplitude=0.0, frequency=0.0,
                       phase=0.0):
    check_choice("law", law, ("proportional", "pid", "gait", "waypoints", "prescribed", "none"))
    if law == "gait":
        return Gait(kp, heading, sign, amplitude, frequency, phase, heading_error_max=heading_error_max)
    if law == "proportional":
        return Proportional(kp, heading, sign, heading_error_max=heading_error_max)
    if law == "pid":
        return PID(kp, heading, sign, ki, kd, heading_error_max=heading_error_max)
    if law == "waypoints":
        if waypoints is None:
            raise ParameterError("waypoints", None, "law = 'waypoints' needs waypoints= (a LineOfSight guidance)")
        return Waypoints(waypoints, kp, sign, ki, kd, tick, stop_when_done, heading_error_max)
    if law == "prescribed":
        return Prescribed(offset, amplitude, frequency, phase)
    return NoControl()


# -- the run -------------------------------------------------------------------------------------


def simulate_foil(foil: FoilParameters | None = None, initial: FoilInitial | FoilState | None = None,
                  control=None, shedding: Shedding | None = None, numerics: FoilNumerics | None = None, *,
                  progress: Callable[[float, float], None] | None = None, **keywords) -> Result:
    """Simulate the free hydrofoil, shedding from its trailing edge, under a camber law.

    Parameters
    ----------
    foil : FoilParameters, optional
        The foil (default: the paper's Kelly-lab foil, ``camber_max = 0.3``).
    initial : FoilInitial, FoilState or FoilCheckpoint, optional
        The start (default: at rest, heading 0, camber 0); or ``Result.checkpoint`` of an earlier
        run (:class:`~headway.simulation.foil_checkpoint.FoilCheckpoint`, also read from its file by
        :func:`~headway.simulation.foil_checkpoint.checkpoint_from_dataset`): the run goes on from
        its last sample with the law's memory, the Kutta residual and the energy budget taken up,
        and, on the same grid, reproduces the unsplit run to round-off; or a state such as
        ``Result.final_state`` of an earlier run at a time ``t0`` that is a multiple of ``dt``:
        the run then goes on from ``t0`` to ``t_final`` (absolute times) on the same grid of
        steps, releases and samples as one run from 0 would, so that a run split at ``t0``
        reproduces the unsplit one to round-off whatever the controls do after ``t0`` (e.g. a gain
        step). The foil, ``dt``, the shedding interval and placement must be those of the earlier
        run (not checked); the law's own memory (PID integral, waypoint index) starts afresh. The
        first sample repeats the earlier run's last one, except ``kutta_residual``, NaN until the
        first release of the continued run.
    control : control law, optional
        :class:`~headway.control.laws.Proportional` (default: the paper's Fig. 2 law ``ds/dt = 12
        (theta - 0.3)``), ``PID``, ``Gait``, ``Waypoints``, ``Prescribed`` or ``NoControl``; the camber rate
        ``ds/dt`` (L/T) is the law's input. Feedback laws are limited by ``foil.camber_max``.
    shedding : Shedding, optional
        Default: a release every step, convective placement, absorbed vortices deleted.
    numerics : FoilNumerics, optional
        Default: ``t_final = 6``, ``dt = 0.005``, ``output_dt = 0.05``, RK4.
    progress : callable, optional
        ``progress(t, t_final)``, called after every output sample.
    **keywords
        Instead of the objects: flat keywords for :func:`foil_setup`.

    Returns
    -------
    Result
        ``kind="foil"``, the variables listed in the module docstring, the parameters and numerics
        in ``attrs``, and ``stop`` / ``status`` ``"completed"`` or ``"diverged"`` (with ``reason``;
        the samples up to the failure are kept); ``final_state`` is the state at the last sample.

    Examples
    --------
    The paper's Fig. 2 law from rest, a vortex released every step, for a tenth of a time unit on
    a coarse grid:

    >>> from headway import FoilNumerics, simulate_foil
    >>> result = simulate_foil(numerics=FoilNumerics(t_final=0.1, dt=0.01, output_dt=0.05, nodes=64))
    >>> result.status, result["n_vortices"].tolist()
    ('completed', [0, 5, 10])
    >>> round(result.final("camber"), 3)      # ds/dt = 12 (theta - 0.3) drives it to -camber_max
    -0.3

    The same run in the keyword form:

    >>> simulate_foil(kp=12.0, heading=0.3, t_final=0.1, dt=0.01, output_dt=0.05, nodes=64)
    Result(foil, completed, 3 samples, t = 0 .. 0.1; law = proportional, kp = 12, heading = 0.3; ...)
    """
    if isinstance(shedding, bool):  # the keyword form's ``shedding = True/False`` (release or not)
        keywords["shedding"], shedding = shedding, None
    if keywords:
        if any(o is not None for o in (foil, initial, control, shedding, numerics)):
            raise TypeError("simulate_foil() takes either the parameter objects or keywords, not both")
        foil, initial, control, shedding, numerics = foil_setup(**keywords)
    foil = FoilParameters() if foil is None else foil
    initial = FoilInitial() if initial is None else initial
    control = FIG2_LAW if control is None else control
    shedding = Shedding() if shedding is None else shedding
    num = FoilNumerics() if numerics is None else numerics
    for name, obj, cls in (("foil", foil, FoilParameters), ("initial", initial, (FoilInitial, FoilState, FoilCheckpoint)),
                           ("shedding", shedding, Shedding), ("numerics", num, FoilNumerics)):
        if not isinstance(obj, cls):
            raise ParameterError(name, obj, f"must be a {cls.__name__ if isinstance(cls, type) else 'FoilInitial, FoilState or FoilCheckpoint'}")
    return _FoilRun(foil, initial, control, shedding, num, progress).run()


class _FoilRun:
    """One run: the loop joining the stepper, the events and the recorder."""

    def __init__(self, foil, initial, law, shedding, num, progress) -> None:
        self.wall0 = time.perf_counter()
        self.foil, self.law, self.shedding, self.num, self.progress = foil, law, shedding, num, progress
        self.initial = initial
        dt = num.dt
        self.n_steps, self.interval, self.m_shed, self.q_out, self.wake_dt, self.q_wake, self.q_amal = (
            event_steps(num, shedding))
        self.rule = shedding.rule()
        nu = float(shedding.viscosity)
        self.core_radius = (float(shedding.core_radius) if shedding.core_radius is not None
                            else math.sqrt(4.0 * nu * self.interval))
        self.model = foil.model(nodes=num.nodes, shape_method=num.shape_method, blob=shedding.blob, viscosity=nu,
                                core_radius=self.core_radius)
        if not hasattr(law, "feedback"):
            raise ParameterError("control", law, "must be a control law of headway.control.laws")

        cp = initial if isinstance(initial, FoilCheckpoint) else None
        if cp is not None:
            initial = cp.state
        if isinstance(initial, FoilState):
            state = initial
            self.n_start = steps("initial.t", state.t, dt) if state.t != 0 else 0
            if self.n_start >= self.n_steps:
                raise ParameterError("numerics.t_final", num.t_final, f"must be later than the time of the initial state (initial_state.t = {state.t!r})")
            state = state.with_(t=self.n_start * dt)
        else:
            camber = law.value(0.0) if isinstance(law, Prescribed) else initial.camber
            if law.feedback and abs(camber) > foil.camber_max:
                raise ParameterError("initial.camber", camber, f"must satisfy |camber| <= camber_max = {foil.camber_max:g}")
            state = rest_state(self.model, theta=initial.theta, camber=camber, u=initial.u, v=initial.v,
                               omega=initial.omega)
            self.n_start = 0
        self.state = state
        if isinstance(law, Waypoints):
            zc0 = centroid(self.model, state)
            x_start, y_start = cp.waypoint_start if cp is not None and cp.waypoint_start else (zc0.real, zc0.imag)
            tick = dt if law.tick is None else law.tick
            law = Waypoints(law.guidance.starting_at(x_start, y_start), law.kp, law.sign, law.ki, law.kd, tick,
                            law.stop_when_done, law.heading_error_max)
            self.q_tick = steps("control.tick", tick, dt)
        elif getattr(law, "speed", None) is not None:  # the gait's speed loop
            if law.tick is None:
                law = replace(law, tick=max(1, round(law.window / (20 * dt))) * dt)
            self.q_tick = steps("control.tick", law.tick, dt)
        else:
            self.q_tick = 0
        self.law = law
        self.ctl: Any = law.controller() if law.feedback else None  # the law's memory (Controller), if any
        self.xi = np.zeros(law.n_states)
        self.budget = bool(num.energy_budget)
        if self.budget and (foil.drag_coefficient or foil.drag_moment_coefficient):
            raise ParameterError("numerics.energy_budget", True, "needs the ideal model: not with body drag "
                                 "(foil.drag_coefficient / drag_moment_coefficient), whose impulse and camber force "
                                 "the actuator power does not include")
        if self.budget and shedding.blob > 0:
            raise ParameterError("numerics.energy_budget", True, "needs point vortices or viscous cores "
                                 "(shedding.blob = 0): with a blob the vortex velocities are not those of the "
                                 "point-vortex energy")
        if nu > 0 and self.core_radius == 0:
            raise ParameterError("shedding.core_radius", 0.0, "must be > 0 with a viscosity: a point vortex that "
                                 "diffuses dissipates an infinite energy")
        self.stepper = FoilStepper(self.model, law, foil.camber_max, num.integrator, budget=self.budget)
        self.release_energy = 0.0  # the budget's running sums (with the stepper's shape_work, impulsive_work)
        self.last_rate: float | None = None
        self.energy0: float | None = None
        self.breaks = sorted(set(law.breakpoints(0.0, num.t_final)))

        names = OUTPUT_VARIABLES + (("heading_error_integral",) if law.n_states else ()) + (
            DRAG_VARIABLES if self.stepper.drag else ()) + (ENERGY_VARIABLES if self.budget else ()) + (
            ("waypoint_index", "cross_track_error") if isinstance(law, Waypoints) else ()) + (
            SPEED_LOOP_VARIABLES if getattr(law, "speed", None) is not None else ())
        self.rec: dict[str, list[float]] = {name: [] for name in names}
        self.t_rec: list[float] = []
        self.wake_t: list[float] = []
        self.wake: list[tuple] = []
        self.shed_log: list = []
        self.removed_log: list = []
        self.last_residual = math.nan
        self.n_amalgamated = 0
        self.first_id = state.n_shed  # the birth index of the first vortex this run releases
        if cp is not None:
            self.restore(cp)

    def restore(self, cp: FoilCheckpoint):
        """Take up the memory of the run a checkpoint was taken from."""
        if len(cp.heading_error_integral) != self.law.n_states:
            raise ParameterError("initial.heading_error_integral", cp.heading_error_integral,
                                 f"must hold {self.law.n_states} value(s) for the law {self.law.name!r}")
        self.xi = np.asarray(cp.heading_error_integral, dtype=float).reshape(self.law.n_states)
        if self.ctl is not None:
            self.ctl.index, self.ctl.theta_d = int(cp.waypoint_index), float(cp.waypoint_theta_d)
            self.ctl.done, self.ctl.t_done = bool(cp.waypoint_done), float(cp.waypoint_t_done)
            if getattr(self.law, "speed", None) is not None and math.isfinite(cp.gait_frequency):
                self.ctl.frequency, self.ctl.phase = float(cp.gait_frequency), float(cp.gait_phase)
                self.ctl.speed_measured = float(cp.speed_measured)
                self.ctl.history = [tuple(map(float, row)) for row in np.asarray(cp.speed_history).reshape(-1, 3)]
        self.last_residual, self.n_amalgamated = float(cp.kutta_residual), int(cp.n_amalgamated)
        if self.budget and math.isfinite(cp.energy0):
            self.energy0, self.release_energy = float(cp.energy0), float(cp.release_energy)
            self.stepper.shape_work, self.stepper.impulsive_work = float(cp.shape_work), float(cp.impulsive_work)
            self.stepper.viscous_work = float(cp.viscous_work)
            self.last_rate = float(cp.last_rate)

    def checkpoint(self) -> FoilCheckpoint:
        """The run now, with its memory (:mod:`headway.simulation.foil_checkpoint`)."""
        ctl, stp, st = self.ctl, self.stepper, self.state
        start = self.law.guidance.start if isinstance(self.law, Waypoints) else None
        try:
            last_rate = self.stepper.state_rate(st, self.gains(st.t), st.t, self.xi)
        except (FloatingPointError, OverflowError, ValueError, ZeroDivisionError, np.linalg.LinAlgError):
            last_rate = math.nan  # a run that failed: its checkpoint is for inspection, not for going on
        return FoilCheckpoint(
            state=st, heading_error_integral=tuple(float(v) for v in self.xi),
            waypoint_index=int(ctl.index) if ctl is not None else 0,
            waypoint_theta_d=float(ctl.theta_d) if ctl is not None else math.nan,
            waypoint_done=bool(ctl.done) if ctl is not None else False,
            waypoint_t_done=float(ctl.t_done) if ctl is not None else math.nan,
            waypoint_start=tuple(start) if start is not None else None, kutta_residual=float(self.last_residual),
            n_amalgamated=int(self.n_amalgamated), shape_work=float(stp.shape_work),
            release_energy=float(self.release_energy), impulsive_work=float(stp.impulsive_work),
            viscous_work=float(stp.viscous_work),
            gait_frequency=float(ctl.frequency) if ctl is not None else math.nan,
            gait_phase=float(ctl.phase) if ctl is not None else math.nan,
            speed_measured=float(ctl.speed_measured) if ctl is not None else math.nan,
            speed_history=tuple(tuple(h) for h in ctl.history) if ctl is not None else (),
            energy0=float(self.energy0) if self.energy0 is not None else math.nan, last_rate=float(last_rate))

    # -- events -----------------------------------------------------------------------------------

    def gains(self, t: float):
        return self.ctl.gains(t) if self.ctl is not None else None

    def tick(self, n: int):
        zc = centroid(self.model, self.state)
        self.ctl.tick(n * self.num.dt, zc.real, zc.imag, self.state.theta)

    def record(self, n: int) -> float:
        """Append the sample at step ``n``; returns the centroid speed."""
        t, st = n * self.num.dt, self.state
        g = self.gains(t)
        rate = self.stepper.state_rate(st, g, t, self.xi)
        vals = diagnostics(self.model, st, rate)
        if self.budget:
            self.rate_jump(st, rate)
            E = foil_energy(self.model, st, rate)
            if self.energy0 is None:
                self.energy0 = E
            stp = self.stepper
            vals.update(energy=E, shape_power=stp.power(g, t, pack(st), self.xi, st.gamma, st.impulse,
                                                         st.angular_impulse, rate, st),
                        shape_work=stp.shape_work, release_energy=self.release_energy,
                        impulsive_work=stp.impulsive_work, viscous_power=viscous_power(self.model, st),
                        viscous_work=stp.viscous_work,
                        energy_residual=(E - self.energy0 - stp.shape_work - self.release_energy - stp.impulsive_work
                                         - stp.viscous_work))
        vals.update(theta_desired=g.reference(t) if g is not None else math.nan,
                    kp=self.law.kp(t) if g is not None else math.nan,
                    kutta_residual=self.last_residual, n_amalgamated=self.n_amalgamated)
        if self.law.n_states:
            vals["heading_error_integral"] = float(self.xi[0])
        if self.stepper.drag:
            load = drag_load(self.model, st.x0, st.theta, st.camber, complex(vals["u"], vals["v"]), vals["omega"],
                             vals["camber_rate"])
            vals.update(drag_force_x=load.force.real, drag_force_y=load.force.imag, drag_moment=load.moment,
                        drag_power=load.power, drag_work=st.drag_work, total_impulse_x=st.impulse.real,
                        total_impulse_y=st.impulse.imag, total_angular_impulse=st.angular_impulse)
        if getattr(self.law, "speed", None) is not None:
            vals.update(speed_reference=self.law.speed(t), speed_measured=self.ctl.speed_measured,
                        gait_frequency=self.ctl.frequency)
        if isinstance(self.law, Waypoints):
            vals.update(waypoint_index=self.ctl.index,
                        cross_track_error=self.law.guidance.cross_track(self.ctl.index, vals["x"], vals["y"]))
        for key in self.rec:
            self.rec[key].append(float(vals[key]))
        self.t_rec.append(t)
        if self.progress is not None:
            self.progress(t, self.num.t_final)
        return vals["speed"]

    def record_wake(self, n: int):
        self.wake_t.append(n * self.num.dt)
        self.wake.append((lab_vortex_positions(self.model, self.state), self.state.gamma.copy(), self.state.ids.copy()))

    def step(self, n: int):
        """Release, smooth step (split at schedule steps), removal and amalgamation of step ``n``."""
        dt, sh = self.num.dt, self.shedding
        t_n = n * dt
        budget = self.budget
        if budget:  # a schedule step or tick at t_n changes the rate
            self.rate_jump(self.state, self.stepper.state_rate(self.state, self.gains(t_n), t_n, self.xi))
        if sh.enabled and n % self.m_shed == 0:
            sdot = self.stepper.state_rate(self.state, self.gains(t_n), t_n, self.xi)
            before = self.state
            self.state, ev = shed(self.model, self.state, sdot, self.rule, self.interval)
            self.last_residual = ev.residual
            self.shed_log.append((ev.t, ev.gamma, ev.residual))
            if budget:
                self.release_energy += release_energy_change(self.model, before, self.state, sdot)
        t_next = (n + 1) * dt
        cuts = [b for b in self.breaks if t_n + 1e-12 < b < t_next - 1e-12]
        m = self.num.substeps
        if m > 1:  # sub-steps on the step's own grid, merged with the schedule steps inside it
            grid = [t_n + k * dt / m for k in range(1, m)]
            cuts = sorted(set(cuts) | {g for g in grid if all(abs(g - c) > 1e-12 for c in cuts)})
        edges = [t_n] + cuts + [t_next]
        st, xi = self.state, self.xi
        for ta, tb in zip(edges, edges[1:]):
            g = self.gains(ta)
            if budget:  # the law's response to the release (kd) or a schedule step inside the step
                self.rate_jump(st, self.stepper.state_rate(st, g, ta, xi))
            st, xi = self.stepper.advance(st, xi, g, ta, tb)
            if budget:
                self.last_rate = self.stepper.state_rate(st, g, tb, xi)
        st = st.with_(t=t_next)
        before, changed = st, False
        if sh.removal == "merge":
            st, gone = merge_absorbed(self.model, st, sh.removal_tol)
        else:
            st, gone = remove_absorbed(st, sh.removal_tol)
        self.removed_log.extend(gone)
        changed = bool(gone)
        if self.q_amal and (n + 1) % self.q_amal == 0:
            st, n_gone = sh.amalgamation(self.model, st)
            self.n_amalgamated += int(n_gone)
            changed = changed or bool(n_gone)
        if budget and changed:
            assert self.last_rate is not None  # set by the smooth step above
            self.release_energy += release_energy_change(self.model, before, st, self.last_rate)
        self.state, self.xi = st, xi

    def rate_jump(self, st: FoilState, rate: float):
        """Book the energy jump if the camber rate in force at ``st`` differs from the last one."""
        if self.last_rate is not None and rate != self.last_rate:
            self.stepper.impulsive_work += rate_jump_energy_change(self.model, st, self.last_rate, rate)
        self.last_rate = rate

    # -- the loop ---------------------------------------------------------------------------------

    def run(self) -> Result:
        num, law = self.num, self.law
        stop = Stop("end", num.t_final)
        n = self.n_start
        try:
            for n in range(self.n_start, self.n_steps):
                if interrupt_requested():  # a signal: keep what is done, with a last sample to resume from
                    stop = Stop("interrupted", n * num.dt)
                    if not self.t_rec or self.t_rec[-1] != n * num.dt:
                        self.record(n)
                    break
                if self.q_tick and n % self.q_tick == 0:
                    if self.ctl.done and getattr(law, "stop_when_done", False):
                        break
                    self.tick(n)
                if n % self.q_out == 0:
                    speed = self.record(n)
                    if not speed <= num.max_speed:
                        stop = Stop("max_speed", n * num.dt, speed, num.max_speed)
                        break
                if n % self.q_wake == 0:
                    self.record_wake(n)
                self.step(n)
                if self.state.n_vortices > num.max_vortices:
                    stop = Stop("max_vortices", (n + 1) * num.dt, self.state.n_vortices, num.max_vortices)
                    break
            else:
                n = self.n_steps
            if stop.code == "end":
                if self.q_tick and n % self.q_tick == 0:
                    self.tick(n)  # the last sample is a tick too
                if isinstance(law, Waypoints):
                    total = len(law.guidance.waypoints)
                    stop = (Stop("mission_complete", self.ctl.t_done, total=total) if self.ctl.done
                            else Stop("time_limit", num.t_final, reached=self.ctl.index, total=total))
                speed = self.record(n)
                if n % self.q_wake == 0:
                    self.record_wake(n)
                if not speed <= num.max_speed:
                    stop = Stop("max_speed", n * num.dt, speed, num.max_speed)
        except (FloatingPointError, OverflowError, ValueError, ZeroDivisionError, np.linalg.LinAlgError) as exc:
            stop = Stop("error", n * num.dt, message=str(exc))
        return self.result(stop)

    def result(self, stop: Stop) -> Result:
        law, st, foil, num, sh = self.law, self.state, self.foil, self.num, self.shedding
        # keep only complete records (a failure inside record() may leave a partial row)
        n_ok = min(len(self.t_rec), *(len(vv) for vv in self.rec.values()))
        series = {key: np.asarray(vv[:n_ok], dtype=float) for key, vv in self.rec.items()}
        for key in ("n_vortices", "n_removed", "n_amalgamated", "waypoint_index"):
            if key in series:
                series[key] = series[key].astype(int)
        extra = wake_arrays(self.model, st, self.wake_t, self.wake, self.shed_log, self.removed_log, self.first_id)
        checkpoint = self.checkpoint()
        extra.update(checkpoint_variables(checkpoint))
        init = self.initial_attrs()
        fb = law.feedback
        wp = law.guidance if isinstance(law, Waypoints) else None
        attrs = dict(
            vehicle="foil", **foil.as_dict(), **init, law=law.name,
            kp=law.kp.to_pairs() if fb else [[0.0, 12.0]],
            heading=law.heading.to_pairs() if fb and not wp else [[0.0, 0.3]],
            sign=int(law.sign) if fb else 1, heading_error_max=law.heading_error_max if fb else math.inf,
            ki=law.ki if fb else 0.0, kd=law.kd if fb else 0.0,
            tick=self.q_tick * num.dt if self.q_tick else num.dt,
            stop_when_done=bool(law.stop_when_done) if wp else True,
            offset=law.offset if isinstance(law, Prescribed) else 0.0,
            amplitude=(law.amplitude if isinstance(law, Prescribed) else
                       law.amplitude.to_pairs() if isinstance(law, Gait) else 0.0),
            frequency=law.frequency if isinstance(law, (Prescribed, Gait)) else 0.0,
            phase=law.phase if isinstance(law, (Prescribed, Gait)) else 0.0,
            gait_speed=law.speed.to_pairs() if getattr(law, "speed", None) is not None else "",
            speed_gain=law.speed_gain if getattr(law, "speed", None) is not None else math.nan,
            speed_window=law.window if getattr(law, "speed", None) is not None else math.nan,
            shedding=bool(sh.enabled), shedding_interval=self.interval, placement=sh.placement,
            placement_params=dict(sh.placement_params), placement_rule=repr(self.rule), t_final=num.t_final,
            dt=num.dt, output_dt=num.output_dt, integrator=num.integrator, substeps=num.substeps,
            removal_tol=sh.removal_tol,
            removal=sh.removal, t_start=self.n_start * num.dt, max_speed=num.max_speed,
            max_vortices=num.max_vortices, wake_output_dt=self.wake_dt, nodes=num.nodes,
            shape_method=self.model.potential_method, blob=sh.blob, viscosity=sh.viscosity,
            core_radius=self.core_radius,
            amalgamation=repr(sh.amalgamation) if sh.amalgamation is not None else "",
            amalgamation_interval=sh.amalgamation.interval if sh.amalgamation is not None else math.nan,
            waypoints=[list(w) for w in wp.waypoints] if wp is not None else "",
            acceptance_radius=wp.acceptance_radius if wp is not None else math.nan,
            lookahead=wp.lookahead if wp is not None else math.nan,
            waypoints_reached=int(self.ctl.index) if wp is not None else 0,
            n_shed=st.n_shed, step_splits=self.stepper.splits, wall_time_s=time.perf_counter() - self.wall0,
            status=stop.status,
        )
        return Result(kind="foil", t=np.asarray(self.t_rec[:n_ok], dtype=float), series=series, attrs=attrs,
                      extra=extra, final_state=st, stop=stop, checkpoint=checkpoint)

    def initial_attrs(self) -> dict:
        ini = self.initial.state if isinstance(self.initial, FoilCheckpoint) else self.initial
        if isinstance(ini, FoilState):  # a continuation: its velocities are in the state's impulse
            return dict(theta=ini.theta, camber=ini.camber, u=math.nan, v=math.nan, omega=math.nan)
        camber = self.law.value(0.0) if isinstance(self.law, Prescribed) else ini.camber
        return dict(theta=ini.theta, camber=camber, u=ini.u, v=ini.v, omega=ini.omega)


# -- the time-rescaling symmetry ------------------------------------------------------------------

#: How each output variable scales when time is stretched by ``f`` (``t -> f t``): the power of
#: ``f`` it is multiplied by. Lengths, angles, the camber and counts do not change; velocities,
#: rates, circulations and impulses go as 1/f, the energy as 1/f^2.
TIME_SCALING = {
    "kp": -1, "camber_rate": -1, "u": -1, "v": -1, "omega": -1, "speed": -1, "circulation_total": -1,
    "bound_circulation": -1, "impulse_x": -1, "impulse_y": -1, "angular_impulse": -1, "kutta_residual": -1,
    "energy": -2, "heading_error_integral": 1,
    "drag_force_x": -2, "drag_force_y": -2, "drag_moment": -2, "drag_power": -3, "drag_work": -2,
    "total_impulse_x": -1, "total_impulse_y": -1, "total_angular_impulse": -1,
    "vortex_gamma": -1, "t_wake": 1, "wake_gamma": -1, "shed_t": 1, "shed_gamma": -1, "shed_residual": -1,
    "removed_t": 1, "removed_gamma": -1,
}
TIME_SCALING.update(shape_power=-3, shape_work=-2, release_energy=-2, impulsive_work=-2, viscous_power=-3,
                    viscous_work=-2, energy_residual=-2)  # the energy budget (FoilNumerics.energy_budget)
TIME_SCALING.update(wake_birth_t=1, state_t=1, state_gamma=-1, state_impulse_x=-1, state_impulse_y=-1,
                    state_angular_impulse=-1, state_drag_work=-2, state_heading_error_integral=1,
                    state_waypoint_t_done=1, state_kutta_residual=-1, state_shape_work=-2,
                    state_release_energy=-2, state_impulsive_work=-2, state_viscous_work=-2, state_energy0=-2,
                    state_birth_t=1,
                    state_last_rate=-1)  # the checkpoint (foil_checkpoint)
_TIME_ATTRS = ("t_final", "dt", "output_dt", "shedding_interval", "wake_output_dt", "tick", "t_start",
               "amalgamation_interval")


def rescale_time(result: Result, factor: float) -> Result:
    """The foil run that the time-rescaling symmetry maps ``result`` to: ``t -> factor t``.

    In an ideal fluid the foil's equations are homogeneous of degree one in the rates: with the
    shape changed ``factor`` times more slowly, every velocity, circulation and impulse is
    ``1/factor`` times as large along the same path. The camber law ``ds/dt = kp e`` has the single
    time scale ``1/kp``, so the run at gain ``kp / factor`` with every time interval of the
    numerics (time step, shedding interval, controller tick, output and wake sampling, end time,
    amalgamation interval) multiplied by ``factor`` is, step for step, this run in stretched time.
    This function returns that run without integrating it: times are multiplied by ``factor``
    and each variable by ``factor`` to the power in :data:`TIME_SCALING`. It agrees with a direct
    integration to round-off (exactly, for a power of two; tested); for other factors the direct
    integration differs by round-off, which the chaotic wake can amplify to order one over a
    mission with turns (docs/navigation.md), while this mapping is exact by construction.

    Only for runs of the feedback laws without integral or derivative action (``ki = kd = 0``:
    those terms carry time scales of their own) and with gain and heading schedules whose times
    are stretched too.

    Parameters
    ----------
    result : Result
        A foil run (``ValueError`` for another vehicle, ``ki`` or ``kd`` nonzero, or viscous cores).
    factor : float
        The stretch of time, > 0.

    Returns
    -------
    Result
        The mapped run, with ``attrs["time_rescaled_by"]``; its final state, stop and checkpoint
        mapped too.
    """
    if result.kind != "foil":
        raise ValueError("rescale_time is the foil's symmetry; the cart's is sqrt(kp) (simulate_cart)")
    if float(result.attrs.get("ki", 0.0)) or float(result.attrs.get("kd", 0.0)):
        raise ValueError("rescale_time needs ki = kd = 0 (they have time scales of their own)")
    if float(result.attrs.get("viscosity", 0.0)):
        raise ValueError("rescale_time needs viscosity = 0 (the cores' diffusion has a time scale of its own)")
    if not factor > 0:
        raise ValueError(f"factor must be > 0, got {factor!r}")
    f = float(factor)
    scaling = TIME_SCALING
    series = {k: (v * f ** scaling[k] if k in scaling else v.copy()) for k, v in result.series.items()}
    extra = {k: (dims, arr * f ** TIME_SCALING[k] if k in TIME_SCALING else arr.copy())
             for k, (dims, arr) in result.extra.items()}
    attrs = dict(result.attrs)
    for k in _TIME_ATTRS:
        if isinstance(attrs.get(k), (int, float)) and not isinstance(attrs.get(k), bool):
            attrs[k] = attrs[k] * f
    for k in ("kp", "heading"):
        if isinstance(attrs.get(k), list):
            attrs[k] = [[t * f, v / f if k == "kp" else v] for t, v in attrs[k]]
    for k in ("u", "v", "omega"):
        attrs[k] = attrs[k] / f
    attrs["max_speed"] = attrs["max_speed"] / f
    attrs["time_rescaled_by"] = f * float(attrs.get("time_rescaled_by", 1.0))
    st = result.final_state
    if st is not None:
        st = st.with_(t=st.t * f, gamma=st.gamma / f, impulse=st.impulse / f, drag_work=st.drag_work / f**2,
                      angular_impulse=st.angular_impulse / f, births=st.births * f)
    stop = result.stop.rescaled(f) if result.stop is not None else None
    cp = result.checkpoint
    if cp is not None:
        cp = replace(cp, state=st, heading_error_integral=tuple(v * f for v in cp.heading_error_integral),
                     waypoint_t_done=cp.waypoint_t_done * f, kutta_residual=cp.kutta_residual / f,
                     shape_work=cp.shape_work / f**2, release_energy=cp.release_energy / f**2,
                     impulsive_work=cp.impulsive_work / f**2, viscous_work=cp.viscous_work / f**2,
                     energy0=cp.energy0 / f**2,
                     last_rate=cp.last_rate / f)
    return Result(kind="foil", t=result.t * f, series=series, attrs=attrs, status=result.status,
                  reason=result.reason, extra=extra, final_state=st, stop=stop, checkpoint=cp)

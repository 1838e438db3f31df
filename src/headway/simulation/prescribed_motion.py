"""The foil in prescribed motion: surge, heave, pitch and camber given in time, shedding as usual.

``simulate_prescribed_motion(foil, motion, shedding, numerics)`` moves the foil of
:class:`~headway.models.foil.parameters.FoilParameters` along a :class:`FoilMotion` (an external
agent holds the body to it) through fluid at rest at infinity, releases vortices from the trailing
edge as the free run does (Kutta condition, placement rules, removal, amalgamation; without the
body-velocity jump, which the agent absorbs), and outputs the hydrodynamic force, moment and
power on the body computed two independent ways (:mod:`headway.models.foil.loads`). A foil that
surges at the constant lab velocity ``W`` meets the free stream ``U_inf = -W``: this is the
experiment of a foil towed through a tank, or held in a tunnel.

The motion: a body point ``Z_p`` (the pivot, body axes, fixed in the body frame) follows the
lab path ``x_p(t) + i y_p(t)`` and the body's +X axis the heading ``theta(t)``; each of surge
``x_p``, heave ``y_p``, pitch ``theta`` and camber ``s`` is a :class:`Sinusoid`,
``offset + rate t + amplitude sin(2 pi frequency t + phase)`` (``frequency`` in cycles per time
unit). The body starts impulsively at ``t = 0`` from fluid at rest.

The loop: each step of length ``dt`` runs from ``t_n = n dt``. At an output sample the state is
recorded; when ``n`` is a multiple of ``interval / dt`` a vortex is released
(:func:`~headway.models.foil.loads.shed_prescribed`); then the vortices are advanced by RK4 or
RK2 (the body's configuration is exact at every stage); then vortices that reached the body are
removed or merged, and the far wake is amalgamated if asked.

Output variables (sampled every ``output_dt``, each at the sampling time just before any release
at that time; names are a public contract): those of
:data:`~headway.models.foil.diagnostics.DIAGNOSTIC_VARIABLES` (centroid ``x, y``, ``theta``,
``camber``, ``camber_rate``, ``u, v, omega``, ``speed``, ``origin_x, origin_y``, counts, the
circulations, the total impulse ``impulse_x, ...`` of body and fluid recomputed from the flow,
``energy``), ``pivot_x, pivot_y`` (lab position of the pivot), ``kutta_residual``,
``n_amalgamated``, and the loads:

* ``force_x, force_y`` (lab axes), ``moment`` (about the pivot, counter-clockwise), ``power``
  (into the fluid): from the rate of the fluid impulse, the power from the rate of the fluid's
  energy (route (a));
* ``pressure_force_x, pressure_force_y, pressure_moment, pressure_power``: the same from the
  pressure integral with the edge suction (route (b));
* ``thrust = F . e`` and ``lift = F . (i e)`` (route (a)), ``e`` the unit vector of the mean
  velocity of the pivot, ``rate`` of surge plus ``i`` ``rate`` of heave (lab ``+x`` if that is
  zero): thrust is the force along the direction of travel, i.e. against the free stream, and
  lift is to the left of it;
* ``camber_power``: the part of ``power`` the camber change puts in (``power + F . V_0 + M_0
  Omega``);
* ``fluid_impulse_x, fluid_impulse_y, fluid_angular_impulse``: the fluid impulse (lab axes, about
  the lab origin); ``-(difference between two samples) / (time between them)`` is the exact mean
  force over that window, releases included (the first sample is just after the impulsive start
  from rest: the start gave the body ``-fluid_impulse`` at ``t = 0``);
* ``fluid_energy``: the fluid's kinetic energy, renormalised (route (a)'s energy);
  ``release_energy``: the sum of its jumps at releases, removals and amalgamation so far;
  between two samples ``delta fluid_energy - delta release_energy`` is the exact work of
  ``power``;
* ``release_impulse_x, release_impulse_y, release_angular_impulse``: the impulse the releases
  (and removals, amalgamation) gave the body so far, route (a) (angular part about the pivot at
  each event); ``pressure_release_impulse_x, ...``: the same by route (b), the new vortex's
  potential cut to the trailing edge (removals and amalgamation as in route (a)). The series
  ``force_x, ...`` are the smooth force between releases; the mean force over a window is the
  mean of the series plus the window's increase of the release impulse over its length;
* with ``integrate_loads``: ``force_integral_x, force_integral_y, moment_integral,
  power_integral`` and ``pressure_force_integral_x, ...``, each route's load integrated in time
  with the Runge-Kutta stages from ``t = 0+``, its release impulses included (not the impulsive
  start), so that both routes' window means are differences of samples.

Extra arrays as the free run's (:mod:`headway.simulation.foil`): the final wake, the wake history,
the release log ``shed_t, shed_gamma, shed_residual`` and the removal log.

The ``attrs`` carry the parameters, the motion (``motion_*``), the numerics and, when the motion
is periodic (every moving component at one frequency) and the run covers a period, the loads
averaged over the last whole period of samples (:func:`mean_loads`).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, fields
from typing import Callable

import numpy as np

from ..models.foil.diagnostics import DIAGNOSTIC_VARIABLES, diagnostics
from ..models.foil.drag import chord as foil_chord
from ..models.foil.dynamics import FoilState, lab_vortex_positions
from ..models.foil.loads import (
    Kinematics,
    event_impulse,
    fluid_energy,
    fluid_impulse,
    impulse_loads,
    pressure_loads,
    shed_prescribed,
    vortex_rates,
    with_prescribed_impulse,
)
from ..models.foil.parameters import FoilParameters
from ..models.foil.shedding import merge_absorbed, remove_absorbed
from ..validation import ParameterError, check_number
from .foil import FoilNumerics, Shedding, event_steps
from .interrupt import requested as interrupt_requested
from .result import Result, Stop
from .wake_record import wake_arrays

__all__ = ["Sinusoid", "FoilMotion", "simulate_prescribed_motion", "mean_loads", "MOTION_VARIABLES",
           "INTEGRAL_VARIABLES", "VARIABLE_UNITS", "LAW_NAME"]

#: The law name of the mode (``[control] law`` of a scenario, ``attrs["law"]`` of a run).
LAW_NAME = "prescribed_motion"

#: The outputs of ``integrate_loads``: the time integrals of both routes' loads, releases included.
INTEGRAL_VARIABLES = (
    "force_integral_x", "force_integral_y", "moment_integral", "power_integral",
    "pressure_force_integral_x", "pressure_force_integral_y", "pressure_moment_integral", "pressure_power_integral",
)

#: The output variables beside :data:`~headway.models.foil.diagnostics.DIAGNOSTIC_VARIABLES`.
MOTION_VARIABLES = (
    "pivot_x", "pivot_y", "kutta_residual", "n_amalgamated",
    "force_x", "force_y", "moment", "power", "thrust", "lift", "camber_power",
    "pressure_force_x", "pressure_force_y", "pressure_moment", "pressure_power",
    "fluid_impulse_x", "fluid_impulse_y", "fluid_angular_impulse", "fluid_energy", "release_energy",
    "release_impulse_x", "release_impulse_y", "release_angular_impulse",
    "pressure_release_impulse_x", "pressure_release_impulse_y", "pressure_release_angular_impulse",
)


#: ``(long_name, units)`` of the outputs a prescribed-motion run adds to the foil's (the files' CF
#: attributes; symbols as the foil's ``units_note``).
VARIABLE_UNITS = {
    "pivot_x": ("lab x position of the pivot of the prescribed motion", "L"),
    "pivot_y": ("lab y position of the pivot of the prescribed motion", "L"),
    "force_x": ("lab x force of the fluid on the body, from the rate of the fluid impulse (smooth part: "
                "releases are impulses, release_impulse_x)", "M L/T^2"),
    "force_y": ("lab y force of the fluid on the body, from the rate of the fluid impulse (smooth part)",
                "M L/T^2"),
    "moment": ("moment of the fluid on the body about the pivot, counter-clockwise, from the rate of the fluid "
               "impulse (smooth part)", "M L^2/T^2"),
    "power": ("power the body puts into the fluid, from the rate of the fluid energy", "M L^2/T^3"),
    "thrust": ("force of the fluid along the direction of travel (against the free stream), from the impulse "
               "rate", "M L/T^2"),
    "lift": ("force of the fluid to the left of the direction of travel, from the impulse rate", "M L/T^2"),
    "camber_power": ("part of the power the camber change puts into the fluid", "M L^2/T^3"),
    "pressure_force_x": ("lab x force of the fluid on the body, from the pressure integral and the edge "
                         "suction", "M L/T^2"),
    "pressure_force_y": ("lab y force of the fluid on the body, from the pressure integral and the edge "
                         "suction", "M L/T^2"),
    "pressure_moment": ("moment of the fluid on the body about the pivot, from the pressure integral and the "
                        "edge suction", "M L^2/T^2"),
    "pressure_power": ("power the body puts into the fluid, from the pressure integral and the edge suction",
                       "M L^2/T^3"),
    "fluid_impulse_x": ("lab x linear impulse of the fluid (without the body's own momentum)", "M L/T"),
    "fluid_impulse_y": ("lab y linear impulse of the fluid (without the body's own momentum)", "M L/T"),
    "fluid_angular_impulse": ("angular impulse of the fluid about the lab origin", "M L^2/T"),
    "fluid_energy": ("kinetic energy of the fluid, renormalised for the point vortices", "M L^2/T^2"),
    "release_energy": ("jumps of the fluid energy at releases, removals and amalgamation since the start",
                       "M L^2/T^2"),
    "release_impulse_x": ("lab x impulse the fluid gave the body at releases, removals and amalgamation since "
                          "the start, from the fluid impulse", "M L/T"),
    "release_impulse_y": ("lab y impulse the fluid gave the body at releases, removals and amalgamation since "
                          "the start, from the fluid impulse", "M L/T"),
    "release_angular_impulse": ("angular impulse about the pivot the fluid gave the body at releases, removals "
                                "and amalgamation since the start, from the fluid impulse", "M L^2/T"),
    "pressure_release_impulse_x": ("lab x impulse of the pressure on the body at releases since the start (the "
                                   "new vortex's potential cut to the trailing edge)", "M L/T"),
    "pressure_release_impulse_y": ("lab y impulse of the pressure on the body at releases since the start",
                                   "M L/T"),
    "pressure_release_angular_impulse": ("angular impulse about the pivot of the pressure on the body at "
                                         "releases since the start", "M L^2/T"),
    "force_integral_x": ("time integral of force_x, release impulses included", "M L/T"),
    "force_integral_y": ("time integral of force_y, release impulses included", "M L/T"),
    "moment_integral": ("time integral of moment, release impulses included", "M L^2/T"),
    "power_integral": ("time integral of power: the work the body has done on the fluid", "M L^2/T^2"),
    "pressure_force_integral_x": ("time integral of pressure_force_x, release impulses by the pressure included",
                                  "M L/T"),
    "pressure_force_integral_y": ("time integral of pressure_force_y, release impulses by the pressure included",
                                  "M L/T"),
    "pressure_moment_integral": ("time integral of pressure_moment, release impulses by the pressure included",
                                 "M L^2/T"),
    "pressure_power_integral": ("time integral of pressure_power", "M L^2/T^2"),
}


@dataclass(frozen=True)
class Sinusoid:
    """One prescribed coordinate: ``q(t) = offset + rate t + amplitude sin(2 pi frequency t + phase)``.

    Parameters
    ----------
    offset : float
        Value at ``t = 0`` less the sine's (the coordinate's unit: L for surge, heave and camber,
        rad for pitch).
    rate : float
        Constant drift per unit time (a constant surge velocity is a constant free stream).
    amplitude : float
        Amplitude of the oscillation.
    frequency : float
        Cycles per time unit (1/T), >= 0.
    phase : float
        rad.
    """

    offset: float = 0.0
    rate: float = 0.0
    amplitude: float = 0.0
    frequency: float = 0.0
    phase: float = 0.0

    def __post_init__(self):
        for f in fields(self):
            check_number(f.name, getattr(self, f.name))
        check_number("frequency", self.frequency, minimum=0.0)

    @property
    def oscillates(self) -> bool:
        """Whether the sine term moves (nonzero amplitude and frequency)."""
        return self.amplitude != 0.0 and self.frequency != 0.0

    def value(self, t: float) -> float:
        """``q(t)``.

        Parameters
        ----------
        t : float
            Time (T).

        Returns
        -------
        float
            In the coordinate's unit.
        """
        return self.offset + self.rate * t + self.amplitude * math.sin(2 * math.pi * self.frequency * t + self.phase)

    def derivative(self, t: float) -> float:
        """``dq/dt``.

        Parameters
        ----------
        t : float
            Time (T).

        Returns
        -------
        float
            In the coordinate's unit per T.
        """
        w = 2 * math.pi * self.frequency
        return self.rate + self.amplitude * w * math.cos(w * t + self.phase)

    def second_derivative(self, t: float) -> float:
        """``d^2 q/dt^2``.

        Parameters
        ----------
        t : float
            Time (T).

        Returns
        -------
        float
            In the coordinate's unit per T^2.
        """
        w = 2 * math.pi * self.frequency
        return -self.amplitude * w * w * math.sin(w * t + self.phase)


def _sinusoid(value, name: str) -> Sinusoid:
    if isinstance(value, Sinusoid):
        return value
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return Sinusoid(offset=float(value))
    if isinstance(value, dict):
        try:
            return Sinusoid(**value)
        except ParameterError as exc:
            raise ParameterError(f"{name}.{exc.key}", exc.value, exc.allowed) from None
        except TypeError:
            raise ParameterError(name, value, "keys must be offset, rate, amplitude, frequency, phase") from None
    raise ParameterError(name, value, "must be a Sinusoid, a number (a constant) or a dict of its fields")


@dataclass(frozen=True)
class FoilMotion:
    """The prescribed motion of the foil: its pivot's lab path, its heading and its camber.

    A number (a constant) or a dict of the :class:`Sinusoid` fields is accepted for each
    coordinate.

    Parameters
    ----------
    surge, heave : Sinusoid
        Lab ``x`` and ``y`` of the pivot (L). ``surge = Sinusoid(rate=1)``: the foil advances at
        unit speed along ``+x`` (heading 0 points its leading edge that way), i.e. a unit free
        stream from ``+x`` to ``-x`` seen from the foil.
    pitch : Sinusoid
        Heading ``theta`` (rad, counter-clockwise; the angle of the body +X axis, trailing to
        leading edge). Advancing along ``+x`` at heading ``theta`` is an angle of attack
        ``alpha = theta`` (nose up for ``theta > 0``).
    camber : Sinusoid
        Camber ``s`` (L).
    pivot : complex
        Body-frame point ``Z_p`` that follows ``(surge, heave)`` and about which the body pitches
        and the moment is taken (L; default the body origin ``Z = 0``, near mid-chord for the
        default foil); a pair ``[X, Y]`` is accepted.
    """

    surge: Sinusoid = Sinusoid()
    heave: Sinusoid = Sinusoid()
    pitch: Sinusoid = Sinusoid()
    camber: Sinusoid = Sinusoid()
    pivot: complex = 0j

    def __post_init__(self):
        for name in ("surge", "heave", "pitch", "camber"):
            object.__setattr__(self, name, _sinusoid(getattr(self, name), name))
        p = self.pivot
        if isinstance(p, (list, tuple)) and len(p) == 2:
            p = complex(check_number("pivot[0]", p[0]), check_number("pivot[1]", p[1]))
        if not isinstance(p, (int, float, complex)) or isinstance(p, bool) or not np.isfinite(complex(p)):
            raise ParameterError("pivot", self.pivot, "must be a finite complex number or a pair [X, Y] (body axes, L)")
        object.__setattr__(self, "pivot", complex(p))

    name = LAW_NAME

    def kinematics(self, t: float) -> Kinematics:
        """The body's configuration, rates and accelerations at ``t``.

        Parameters
        ----------
        t : float
            Time (T).

        Returns
        -------
        Kinematics
            Of the body, with the pivot at the prescribed lab point.
        """
        s, h, p, c = self.surge, self.heave, self.pitch, self.camber
        return Kinematics.of_point(
            t, complex(s.value(t), h.value(t)), complex(s.derivative(t), h.derivative(t)),
            complex(s.second_derivative(t), h.second_derivative(t)), p.value(t), p.derivative(t),
            p.second_derivative(t), c.value(t), c.derivative(t), c.second_derivative(t), point=self.pivot)

    @property
    def mean_velocity(self) -> complex:
        """Mean lab velocity of the pivot, ``rate`` of surge plus ``i`` ``rate`` of heave (L/T)."""
        return complex(self.surge.rate, self.heave.rate)

    @property
    def direction(self) -> complex:
        """Unit vector of the direction of travel (of the mean velocity; lab ``+x`` without one)."""
        W = self.mean_velocity
        return W / abs(W) if W != 0 else 1.0 + 0j

    @property
    def free_stream(self) -> complex:
        """The free stream seen from the foil, ``-mean_velocity`` (L/T, lab axes)."""
        return -self.mean_velocity

    @property
    def period(self) -> float | None:
        """The period ``1/f`` when every oscillating coordinate has the one frequency ``f``; else None."""
        f = {c.frequency for c in (self.surge, self.heave, self.pitch, self.camber) if c.oscillates}
        return 1.0 / f.pop() if len(f) == 1 else None

    def as_attrs(self) -> dict:
        """The motion as flat attributes (``motion_surge_rate``, ..., ``motion_pivot``)."""
        out: dict[str, float | list[float]] = {}
        for name in ("surge", "heave", "pitch", "camber"):
            c = getattr(self, name)
            for f in fields(c):
                out[f"motion_{name}_{f.name}"] = float(getattr(c, f.name))
        out["motion_pivot"] = [self.pivot.real, self.pivot.imag]
        return out


# -- the run -------------------------------------------------------------------------------------


def simulate_prescribed_motion(foil: FoilParameters | None = None, motion: FoilMotion | None = None,
                               shedding: Shedding | None = None, numerics: FoilNumerics | None = None, *,
                               integrate_loads: bool = False,
                               progress: Callable[[float, float], None] | None = None) -> Result:
    """Move the foil along a prescribed motion through fluid at rest; output the loads on it.

    Parameters
    ----------
    foil : FoilParameters, optional
        The foil (default: the Kelly-lab foil). The ideal model: body drag is refused (the loads
        are those of the fluid); ``camber_max`` does not limit a prescribed camber.
    motion : FoilMotion, optional
        Default: a unit surge along ``+x`` at zero incidence (a unit free stream).
    shedding : Shedding, optional
        As for :func:`~headway.simulation.foil.simulate_foil` (default: a release every step,
        convective placement); point vortices only (``blob = 0``).
    numerics : FoilNumerics, optional
        ``t_final``, ``dt``, ``output_dt``, ``integrator``, ``wake_output_dt``, ``max_vortices``,
        ``nodes``, ``shape_method``; ``energy_budget`` is refused (the budget of this mode is in
        its outputs), ``max_speed`` is not used (the speed is prescribed).
    integrate_loads : bool
        Also integrate both routes' force, moment and power in time with the Runge-Kutta stages
        (outputs ``*_integral``, module docstring): exact window means for both routes, at the
        cost of a pressure quadrature at every stage (off by default).
    progress : callable, optional
        ``progress(t, t_final)``, called after every output sample.

    Returns
    -------
    Result
        ``kind="foil"``, ``attrs["law"] = "prescribed_motion"``; the variables of the module
        docstring.
    """
    foil = FoilParameters() if foil is None else foil
    motion = FoilMotion(surge=Sinusoid(rate=1.0)) if motion is None else motion
    shedding = Shedding() if shedding is None else shedding
    num = FoilNumerics() if numerics is None else numerics
    for name, obj, cls in (("foil", foil, FoilParameters), ("motion", motion, FoilMotion),
                           ("shedding", shedding, Shedding), ("numerics", num, FoilNumerics)):
        if not isinstance(obj, cls):
            raise ParameterError(name, obj, f"must be a {cls.__name__}")
    if foil.drag_coefficient or foil.drag_moment_coefficient:
        raise ParameterError("foil.drag_coefficient", foil.drag_coefficient or foil.drag_moment_coefficient,
                             "must be 0 in prescribed motion: the loads are those of the ideal fluid")
    if shedding.blob > 0:
        raise ParameterError("shedding.blob", shedding.blob, "must be 0 in prescribed motion: the two routes to the "
                             "loads hold for force-free point vortices")
    for name in ("viscosity", "core_radius"):  # viscous cores, where the shedding has them
        if getattr(shedding, name, 0.0):
            raise ParameterError(f"shedding.{name}", getattr(shedding, name), "must be 0 in prescribed motion: the "
                                 "two routes to the loads hold for force-free point vortices")
    if num.energy_budget:
        raise ParameterError("numerics.energy_budget", True, "not used in prescribed motion (its outputs carry the "
                             "fluid's energy and power)")
    c = motion.camber
    if foil.family == "kelly" and c.rate == 0.0 and abs(c.offset) + abs(c.amplitude) >= foil.r_c:
        raise ParameterError("motion.camber", c, f"must keep |camber| < r_c = {foil.r_c:g} (Kelly family)")
    return _MotionRun(foil, motion, shedding, num, progress, bool(integrate_loads)).run()


class _MotionRun:
    """One run: the RK stepper of the vortices, the events and the recorder."""

    def __init__(self, foil, motion, shedding, num, progress, integrate) -> None:
        self.wall0 = time.perf_counter()
        self.foil, self.motion, self.shedding, self.num, self.progress = foil, motion, shedding, num, progress
        self.n_steps, self.interval, self.m_shed, self.q_out, self.wake_dt, self.q_wake, self.q_amal = (
            event_steps(num, shedding))
        self.rule = shedding.rule()
        self.model = foil.model(nodes=num.nodes, shape_method=num.shape_method, blob=0.0)
        self.shed_enabled = shedding.enabled and foil.family != "circle"  # the circle has no trailing edge
        kin0 = motion.kinematics(0.0)
        self.state = with_prescribed_impulse(self.model, FoilState(t=0.0, x0=kin0.x0, theta=kin0.theta,
                                                                   camber=kin0.camber), kin0)
        self.direction = motion.direction
        self.integrate = integrate
        self.rec: dict[str, list[float]] = {name: [] for name in DIAGNOSTIC_VARIABLES + MOTION_VARIABLES
                                            + (INTEGRAL_VARIABLES if integrate else ())}
        self.t_rec: list[float] = []
        self.wake_t: list[float] = []
        self.wake: list[tuple] = []
        self.shed_log: list = []
        self.removed_log: list = []
        self.last_residual = math.nan
        self.n_amalgamated = 0
        self.J = np.zeros(3)       # route (a): [Jx, Jy, H about the pivot], summed over events
        self.Jp = np.zeros(3)      # route (b)
        self.E_events = 0.0
        self.integral = np.zeros(8)  # [F_x, F_y, M_p, P] of route (a), then of route (b): time integrals

    # -- events -----------------------------------------------------------------------------------

    def pivot(self, kin: Kinematics) -> complex:
        return complex(kin.x0 + np.exp(1j * kin.theta) * self.motion.pivot)

    def book(self, kin: Kinematics, J: complex, H0: float, Jp: complex, Hp0: float):
        """Add an event's impulses (``H`` about ``Z = 0``) to the sums, angular parts about the pivot."""
        lever = self.pivot(kin) - kin.x0
        a = [J.real, J.imag, H0 - float(np.imag(np.conj(lever) * J))]
        b = [Jp.real, Jp.imag, Hp0 - float(np.imag(np.conj(lever) * Jp))]
        self.J += a
        self.Jp += b
        self.integral[0:3] += a
        self.integral[4:7] += b

    def wake_event(self, before: FoilState, after: FoilState, kin: Kinematics) -> FoilState:
        """Book a removal or amalgamation: the same impulse by both routes, and the energy jump."""
        after = with_prescribed_impulse(self.model, after, kin)
        J, H = event_impulse(self.model, before, after, kin)
        self.book(kin, J, H, J, H)
        self.E_events += fluid_energy(self.model, after, kin) - fluid_energy(self.model, before, kin)
        return after

    def release(self, n: int):
        kin = self.motion.kinematics(n * self.num.dt)
        self.state, ev = shed_prescribed(self.model, self.state, kin, self.rule, self.interval)
        self.last_residual = ev.residual
        self.shed_log.append((ev.t, ev.gamma, ev.residual))
        if ev.gamma:
            self.book(kin, ev.impulse, ev.angular_impulse, ev.pressure_impulse, ev.pressure_angular_impulse)
            self.E_events += ev.energy

    # -- the smooth step --------------------------------------------------------------------------

    def stage(self, t: float, sigma: np.ndarray):
        """Circle-plane vortex rates at ``(t, sigma)`` and, when the loads are integrated, the
        integrands ``[F_x, F_y, M_p, P]`` of both routes (``M_p`` about the pivot)."""
        kin = self.motion.kinematics(t)
        st = self.state.with_(sigma=sigma)
        rates = vortex_rates(self.model, st, kin)[1] if sigma.size else sigma
        if not self.integrate:
            return rates, None
        zp = self.pivot(kin)
        a, b = impulse_loads(self.model, st, kin), pressure_loads(self.model, st, kin)
        return rates, np.array([a.force.real, a.force.imag, a.moment_about(zp), a.power,
                                b.force.real, b.force.imag, b.moment_about(zp), b.power])

    def advance(self, n: int):
        dt = self.num.dt
        ta, tb = n * dt, (n + 1) * dt
        y = self.state.sigma
        if y.size or self.integrate:
            f = self.stage
            if self.num.integrator == "rk4":
                k1, m1 = f(ta, y)
                k2, m2 = f(ta + dt / 2, y + dt / 2 * k1)
                k3, m3 = f(ta + dt / 2, y + dt / 2 * k2)
                k4, m4 = f(tb, y + dt * k3)
                y = y + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
                if self.integrate:
                    self.integral += dt / 6 * (m1 + 2 * m2 + 2 * m3 + m4)
            else:
                k1, _ = f(ta, y)
                k2, m2 = f(ta + dt / 2, y + dt / 2 * k1)
                y = y + dt * k2
                if self.integrate:
                    self.integral += dt * m2
            if not np.all(np.isfinite(y)):
                raise FloatingPointError(f"non-finite vortex position after the step to t = {tb:.6g}")
        kin = self.motion.kinematics(tb)
        st = with_prescribed_impulse(self.model, self.state.with_(sigma=y.copy()), kin)
        sh = self.shedding
        if st.sigma.size:
            if sh.removal == "merge":
                after, gone = merge_absorbed(self.model, st, sh.removal_tol)
            else:
                after, gone = remove_absorbed(st, sh.removal_tol)
            if gone:
                self.removed_log.extend(gone)
                st = self.wake_event(st, after, kin)
        if self.q_amal and (n + 1) % self.q_amal == 0:
            after, n_gone = sh.amalgamation(self.model, st)
            if n_gone:
                self.n_amalgamated += int(n_gone)
                st = self.wake_event(st, after, kin)
        self.state = st

    # -- the recorder -----------------------------------------------------------------------------

    def record(self, n: int):
        t = n * self.num.dt
        kin = self.motion.kinematics(t)
        st, model = self.state, self.model
        vals = diagnostics(model, st, kin.camber_rate)
        a = impulse_loads(model, st, kin)
        b = pressure_loads(model, st, kin)
        zp = self.pivot(kin)
        e = self.direction
        P, L = fluid_impulse(model, st, kin)
        vals.update(
            pivot_x=zp.real, pivot_y=zp.imag, kutta_residual=self.last_residual, n_amalgamated=self.n_amalgamated,
            force_x=a.force.real, force_y=a.force.imag, moment=a.moment_about(zp), power=a.power,
            thrust=float(np.real(np.conj(e) * a.force)), lift=float(np.imag(np.conj(e) * a.force)),
            camber_power=a.camber_power,
            pressure_force_x=b.force.real, pressure_force_y=b.force.imag, pressure_moment=b.moment_about(zp),
            pressure_power=b.power,
            fluid_impulse_x=P.real, fluid_impulse_y=P.imag, fluid_angular_impulse=L,
            fluid_energy=fluid_energy(model, st, kin), release_energy=self.E_events,
            release_impulse_x=self.J[0], release_impulse_y=self.J[1], release_angular_impulse=self.J[2],
            pressure_release_impulse_x=self.Jp[0], pressure_release_impulse_y=self.Jp[1],
            pressure_release_angular_impulse=self.Jp[2],
        )
        if self.integrate:
            vals.update(zip(INTEGRAL_VARIABLES, self.integral))
        for key in self.rec:
            self.rec[key].append(float(vals[key]))
        self.t_rec.append(t)
        if self.progress is not None:
            self.progress(t, self.num.t_final)

    def record_wake(self, n: int):
        self.wake_t.append(n * self.num.dt)
        self.wake.append((lab_vortex_positions(self.model, self.state), self.state.gamma.copy(),
                          self.state.ids.copy()))

    # -- the loop ---------------------------------------------------------------------------------

    def run(self) -> Result:
        num = self.num
        stop = Stop("end", num.t_final)
        n = 0
        try:
            for n in range(self.n_steps):
                if interrupt_requested():
                    stop = Stop("interrupted", n * num.dt)
                    if not self.t_rec or self.t_rec[-1] != n * num.dt:
                        self.record(n)
                    break
                if n % self.q_out == 0:
                    self.record(n)
                if n % self.q_wake == 0:
                    self.record_wake(n)
                if self.shed_enabled and n % self.m_shed == 0:
                    self.release(n)
                self.advance(n)
                if self.state.n_vortices > num.max_vortices:
                    stop = Stop("max_vortices", (n + 1) * num.dt, self.state.n_vortices, num.max_vortices)
                    break
            else:
                n = self.n_steps
            if stop.code == "end":
                self.record(n)
                if n % self.q_wake == 0:
                    self.record_wake(n)
        except (FloatingPointError, OverflowError, ValueError, ZeroDivisionError, np.linalg.LinAlgError) as exc:
            stop = Stop("error", n * num.dt, message=str(exc))
        return self.result(stop)

    def result(self, stop: Stop) -> Result:
        st, foil, num, sh, motion = self.state, self.foil, self.num, self.shedding, self.motion
        n_ok = min(len(self.t_rec), *(len(v) for v in self.rec.values()))
        series = {key: np.asarray(v[:n_ok], dtype=float) for key, v in self.rec.items()}
        for key in ("n_vortices", "n_removed", "n_amalgamated"):
            series[key] = series[key].astype(int)
        extra = wake_arrays(self.model, st, self.wake_t, self.wake, self.shed_log, self.removed_log)
        W = motion.mean_velocity
        chord = foil_chord(self.model, motion.camber.offset)
        attrs = dict(
            vehicle="foil", **foil.as_dict(), law=LAW_NAME, **motion.as_attrs(),
            free_stream=[-W.real, -W.imag], reference_speed=abs(W), reference_chord=chord,
            motion_period=motion.period if motion.period is not None else math.nan,
            shedding=bool(self.shed_enabled), shedding_interval=self.interval, placement=sh.placement,
            placement_params=dict(sh.placement_params), placement_rule=repr(self.rule), removal=sh.removal,
            removal_tol=sh.removal_tol, t_final=num.t_final, dt=num.dt, output_dt=num.output_dt,
            integrator=num.integrator, max_vortices=num.max_vortices, wake_output_dt=self.wake_dt, nodes=num.nodes,
            shape_method=self.model.potential_method,
            amalgamation=repr(sh.amalgamation) if sh.amalgamation is not None else "",
            amalgamation_interval=sh.amalgamation.interval if sh.amalgamation is not None else math.nan,
            n_shed=st.n_shed, wall_time_s=time.perf_counter() - self.wall0, status=stop.status,
        )
        res = Result(kind="foil", t=np.asarray(self.t_rec[:n_ok], dtype=float), series=series, attrs=attrs,
                     extra=extra, final_state=st, stop=stop)
        period = motion.period
        if period is not None and res.t.size > 1 and res.t[-1] - res.t[0] >= period - 1e-9:
            means = mean_loads(res, res.t[-1] - period)
            res.attrs["mean_window"] = [means.pop("t_start"), means.pop("t_end")]
            res.attrs.update({f"mean_{k}": v for k, v in means.items()})
        return res


def mean_loads(result: Result, t_start: float | None = None, t_end: float | None = None) -> dict:
    """Loads of a prescribed-motion run averaged over the samples from ``t_start`` to ``t_end``.

    Route (a) is exact, releases included: the mean force is ``-(fluid impulse at t_end - at
    t_start) / (t_end - t_start)``, the mean power ``(delta fluid_energy - delta release_energy) /
    (t_end - t_start)`` (the work of the smooth power; the energy the releases themselves create
    is left out). Route (b): with ``integrate_loads`` the increase of its time integrals (the
    pressure force's, and the release impulses by the pressure) over the window, otherwise the
    trapezoid mean of its samples plus the window's release impulses by the pressure (which
    misses the force's variation inside each release interval). The mean moment about the pivot
    is given only with ``integrate_loads`` (both routes; NaN otherwise).

    Parameters
    ----------
    result : Result
        A run of :func:`simulate_prescribed_motion`.
    t_start, t_end : float, optional
        The window (default: the whole run); the nearest samples are used.

    Returns
    -------
    dict
        ``force_x, force_y, thrust, lift, moment, power`` (route (a)), ``pressure_force_x,
        pressure_force_y, pressure_thrust, pressure_lift, pressure_moment, pressure_power``
        (route (b)); ``thrust_power = thrust * U`` (``U`` the mean speed: the useful power of the
        thrust), ``input_power = power + thrust_power`` (what the agent spends on the motion
        relative to the mean motion, i.e. on heave, pitch and camber), ``efficiency =
        thrust_power / input_power`` (Froude), and with ``q = rho U^2 c / 2`` (``c`` the chord at
        the mean camber): ``thrust_coefficient = thrust / q``, ``lift_coefficient = lift / q``,
        ``power_coefficient = input_power / (q U)``; plus ``t_start``, ``t_end``.
    """
    t = np.asarray(result.t, dtype=float)
    i0 = 0 if t_start is None else int(np.argmin(np.abs(t - t_start)))
    i1 = t.size - 1 if t_end is None else int(np.argmin(np.abs(t - t_end)))
    if not i1 > i0:
        raise ValueError(f"the window must hold at least two samples, got t = {t[i0]:g} .. {t[i1]:g}")
    s = result.series
    T = float(t[i1] - t[i0])

    def mean(name):
        return float(s[name][i1] - s[name][i0]) / T

    sl = slice(i0, i1 + 1)

    def trapezoid(name):
        return float(np.trapezoid(s[name][sl], t[sl])) / T

    F = complex(-mean("fluid_impulse_x"), -mean("fluid_impulse_y"))
    power = mean("fluid_energy") - mean("release_energy")
    if "pressure_force_integral_x" in s:
        Fp = complex(mean("pressure_force_integral_x"), mean("pressure_force_integral_y"))
        moment, moment_p = mean("moment_integral"), mean("pressure_moment_integral")
        power_p = mean("pressure_power_integral")
    else:
        Fp = complex(trapezoid("pressure_force_x") + mean("pressure_release_impulse_x"),
                     trapezoid("pressure_force_y") + mean("pressure_release_impulse_y"))
        moment = moment_p = math.nan
        power_p = trapezoid("pressure_power")
    a = result.attrs
    fs = a.get("free_stream", [-1.0, 0.0])
    W = -complex(fs[0], fs[1])
    e = W / abs(W) if W != 0 else 1.0 + 0j
    U = abs(W)
    thrust, lift = float(np.real(np.conj(e) * F)), float(np.imag(np.conj(e) * F))
    thrust_power = thrust * U
    input_power = power + thrust_power
    q = 0.5 * float(a.get("rho", 1.0)) * U**2 * float(a.get("reference_chord", math.nan))
    return dict(
        t_start=float(t[i0]), t_end=float(t[i1]), force_x=F.real, force_y=F.imag, thrust=thrust, lift=lift,
        moment=moment, power=power, pressure_force_x=Fp.real, pressure_force_y=Fp.imag,
        pressure_thrust=float(np.real(np.conj(e) * Fp)), pressure_lift=float(np.imag(np.conj(e) * Fp)),
        pressure_moment=moment_p, pressure_power=power_p, thrust_power=thrust_power, input_power=input_power,
        efficiency=thrust_power / input_power if input_power else math.nan,
        thrust_coefficient=thrust / q if q else math.nan, lift_coefficient=lift / q if q else math.nan,
        power_coefficient=input_power / (q * U) if q else math.nan,
    )

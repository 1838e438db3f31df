"""Steering the cart by its moving mass: any heading, any cruising speed, the mass's travel bounded.

The law :class:`Steering` (``control.law = "steering"``) drives the mass's offset ``c`` (input
``c''``) on a reference made of smooth pieces, chosen at controller ticks from the cart's state.
It rests on four facts of the reduced cart, derived and tested in
:mod:`headway.models.cart_steering` (docs/cart-control.md has the derivations):

1. A resting mass and a constant speed keep the heading: the cart cruises for ever, there being
   no dissipation, and a move of the mass at speed is a lane change (the paper's law fails exactly
   here: it asks for a heading change at a constant speed, which the mechanics forbids).
2. An oscillation ``c = c_b + alpha sin(Omega t)`` pushes the cart forward for ``|c_b|`` below
   the critical offset ``c_crit`` and brakes it beyond (Bizyaev, Borisov and Mamaev 2017 on the
   acceleration of a sleigh by an oscillating point mass; :func:`~headway.models.cart_steering.gait_thrust`):
   a **thrust gait** at the centre speeds the cart up without turning it (by symmetry), a **brake
   gait** near the end of the rail slows it down.
3. The settled heading ``theta_inf = theta + N / (A p2)`` changes only as ``(N/A) d(1/p2)``: a
   turn is bought by changing the speed while the cart spins. The **momentum ratchet**: move the
   mass out (a lane change, which spins the cart), brake while it spins (the settled heading moves
   toward that side), swing the mass back at low speed (a kinematic rotation, spinning the cart the
   other way), speed up again (the settled heading moves on the same way), let the spin decay.
   One cycle turns the cart by up to about 0.6 rad; the law measures ``theta_inf`` as it goes and
   ends the speed-up when it reaches the requested heading.
4. From rest (no momentum) the heading is slaved to the offset, ``theta = theta_0 - Phi(c)``: the
   law first turns the cart kinematically, then speeds it up.

**What the law does at a decision** (a tick with the cart coasting and nothing planned), with
``e = theta_d - theta_inf`` wrapped to ``(-pi, pi]`` and ``U = p2 / (m+M)``: slow (``U`` below
half the low speed): the kinematic turn and a thrust gait to the requested speed; ``|e| >
heading_tolerance``: one ratchet cycle at the requested speed (a small one, with a shallow brake,
when ``|e| < 0.15``); the speed off by more than ``speed_tolerance``: a thrust gait, or a brake gait
with the mass moved out and back at speed; the mass off centre: a move to the centre at speed;
else the cart coasts with the mass held at 0. Each gait's amplitude is chosen so that it lasts at
least ``min_periods`` periods, and each is ended, with an amplitude ramp of one period, when a
prediction of its end value (speed, or for the ratchet's speed-up the settled heading) reaches the
target. Every move, gait start and gait stop is a quintic blend, so ``c`` is C^2; the input is
``c'' = c_ref'' + 2 w (c_ref' - c') + w^2 (c_ref - c)`` with ``w = 2 Omega``.

**Bounds.** ``|c|`` stays within ``c_max`` (the vehicle's rail) by construction: the brake gait
runs inside ``[c_crit + d, c_max - d]`` and the thrust gaits inside ``|c| < c_crit - d``, and every
plan ends with the mass at rest; the travel does not grow with the length of a mission. The law
needs ``c_max > c_crit`` (braking is impossible otherwise) and ``J < a b M`` (the mass cannot push
the cart forward otherwise).

The law is a feedback law of the project's protocol (:mod:`headway.control.laws`) with one
extension: it reads the vehicle's whole state at its ticks and its input depends on ``c`` and
``c'`` (``observes_state = True``: the driver calls ``ctl.observe(t, state)`` at every segment
start and takes the input from ``ctl.gains(t).shape_input(t, c, c_dot)``). It is bound to the cart
it steers (:meth:`Steering.bind`) by the driver. With ``guidance`` (a
:class:`~headway.control.guidance.LineOfSight`) the desired heading is the line-of-sight heading
evaluated at the ticks, as for :class:`~headway.control.laws.Waypoints`.

Units: lengths L, time T, angles rad (counter-clockwise from the lab x axis), speeds L/T.
"""
from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field, replace
from typing import Callable

import numpy as np

from ..models import cart as cart_model
from ..models import cart_steering as cs
from ..validation import ParameterError, check_bool, check_number
from .guidance import LineOfSight
from .schedules import Schedule, as_schedule

__all__ = ["Steering", "SteeringController", "ShapeSegment", "PHASES"]

#: Phase codes of the output variable ``steering_phase``.
PHASES = {"coast": 0, "move": 1, "thrust": 2, "brake": 3}
#: The largest relative change of the forward momentum a move meant to keep the heading may cause.
_STROKE = 0.003


def _blend(s: float) -> tuple[float, float, float]:
    """Quintic smoothstep and its first two derivatives in ``s`` (0 -> 1 with zero slope and curvature)."""
    if s <= 0.0:
        return 0.0, 0.0, 0.0
    if s >= 1.0:
        return 1.0, 0.0, 0.0
    return s**3 * (10 - 15 * s + 6 * s * s), 30 * s * s * (1 - s) ** 2, 60 * s * (1 - s) * (1 - 2 * s)


def _wrap(a: float) -> float:
    return math.remainder(a, 2.0 * math.pi)


@dataclass(frozen=True)
class Steering:
    """Heading and speed control of the cart through its moving mass (module docstring).

    Parameters
    ----------
    heading : Schedule or number
        Desired heading (rad, counter-clockwise from the lab x axis); ignored with ``guidance``.
    speed : Schedule or number
        Requested cruising speed of the cart's centre of mass (L/T), > 0; a schedule changes it
        mid-run (up or down).
    frequency : float
        Frequency ``Omega`` of the thrust and brake gaits (rad/T), > 0. Everything the law does
        scales with it (a gait period is ``2 pi / Omega``; the ticks are ``ticks_per_period`` per
        period).
    heading_tolerance : float
        The law corrects the settled heading until it is within this of the request (rad).
    speed_tolerance : float
        Relative tolerance on the cruising speed.
    low_speed : float
        The ratchet brakes to this fraction of the requested speed (0 < low_speed < 1).
    min_periods : float
        A gait's amplitude is lowered so that it lasts at least this many periods.
    c_max : float or None
        Travel of the mass, ``|c| <= c_max`` (L); ``None``: the vehicle's ``c_max``, set by the
        driver (:meth:`bind`).
    guidance : LineOfSight or None
        Waypoints: the desired heading is the line-of-sight heading at the ticks.
    stop_when_done : bool
        With ``guidance``: end the run at the first tick after the last waypoint is reached.
    ticks_per_period : int
        Controller ticks per gait period (>= 4).
    params : CartParameters or None
        The cart steered (set by :meth:`bind`).

    Examples
    --------
    >>> from headway import CartParameters, Steering
    >>> cart = CartParameters(a=3.0, b=2.0, M=1.0, J=4.0, m=0.5)
    >>> law = Steering(heading=1.0, speed=0.05).bind(cart, c_max=4.0)   # the driver does this
    >>> bands = law.bands()
    >>> round(bands["c_crit"], 3)       # thrust gaits inside |c| < c_crit, brake gaits beyond it
    2.449
    >>> round(law.period, 4), round(law.tick, 4)      # 2 pi / frequency, period / ticks_per_period
    (6.2832, 1.0472)
    """

    heading: Schedule = Schedule.constant(0.0)  # a number given is made a Schedule (__post_init__)
    speed: Schedule = Schedule.constant(0.05)
    frequency: float = 1.0
    heading_tolerance: float = 0.003
    speed_tolerance: float = 0.01
    low_speed: float = 0.15
    min_periods: float = 4.0
    c_max: float | None = None
    guidance: LineOfSight | None = None
    stop_when_done: bool = True
    ticks_per_period: int = 6
    params: cart_model.CartParameters | None = field(default=None, repr=False)

    name = "steering"
    feedback = True
    n_states = 0
    observes_state = True
    heading_error_max = math.inf
    sign = 1.0
    ki = 0.0
    kd = 0.0

    def __post_init__(self):
        object.__setattr__(self, "heading", as_schedule(self.heading, "heading"))
        object.__setattr__(self, "speed", as_schedule(self.speed, "speed", positive=True))
        check_number("frequency", self.frequency, minimum=0.0, strict=True)
        check_number("heading_tolerance", self.heading_tolerance, minimum=0.0, strict=True)
        check_number("speed_tolerance", self.speed_tolerance, minimum=0.0, strict=True, maximum=0.5)
        check_number("low_speed", self.low_speed, minimum=0.0, strict=True, maximum=0.9)
        check_number("min_periods", self.min_periods, minimum=1.0)
        if self.c_max is not None:
            check_number("c_max", self.c_max, minimum=0.0, strict=True)
        if self.guidance is not None and not isinstance(self.guidance, LineOfSight):
            raise ParameterError("guidance", self.guidance, "must be a LineOfSight or None")
        check_bool("stop_when_done", self.stop_when_done)
        if isinstance(self.ticks_per_period, bool) or not isinstance(self.ticks_per_period, int) \
                or self.ticks_per_period < 4:
            raise ParameterError("ticks_per_period", self.ticks_per_period, "must be an integer >= 4")

    # -- the protocol --------------------------------------------------------------------------
    @property
    def period(self) -> float:
        """Gait period 2 pi / Omega (T)."""
        return 2.0 * math.pi / self.frequency

    @property
    def tick(self) -> float:
        """Controller tick (T)."""
        return self.period / self.ticks_per_period

    def bind(self, params: cart_model.CartParameters, c_max: float | None = None,
             start: tuple[float, float] | None = None) -> "Steering":
        """The law for the cart ``params`` with the rail ``c_max`` (L; the law's own ``c_max`` wins).

        Raises ``ValueError`` when the cart cannot be steered so: ``J >= a b M`` (no forward
        thrust), no rail given, or a rail within the critical offset (no braking).

        Parameters
        ----------
        params : CartParameters
            The cart steered.
        c_max : float, optional
            The vehicle's rail, ``|c| <= c_max`` (L); used when the law has no ``c_max`` of its own.
        start : (float, float), optional
            The initial position (lab frame, L), where the first leg of ``guidance`` begins.

        Returns
        -------
        Steering
            A copy of the law with ``params``, ``c_max`` and the guidance's start set.
        """
        guidance = self.guidance
        if guidance is not None and start is not None:
            guidance = guidance.starting_at(*start)
        c_max = self.c_max if self.c_max is not None else c_max
        c_crit = cs.critical_offset(params)
        if c_crit == 0.0:
            raise ValueError("the steering law needs J < a b M and m > 0: otherwise no motion of the mass pushes "
                             "the cart forward")
        if c_max is None or not math.isfinite(c_max):
            raise ValueError("the steering law needs the mass's travel: give vehicle.c_max (or the law's c_max)")
        if c_max <= 1.15 * c_crit:
            raise ValueError(f"the steering law brakes with the mass beyond the critical offset {c_crit:.4g}: "
                             f"vehicle.c_max = {c_max:g} must exceed {1.15 * c_crit:.4g}")
        return replace(self, params=params, c_max=float(c_max), guidance=guidance)

    def controller(self) -> "SteeringController":
        """The law's memory for one run (needs :meth:`bind` first).

        Returns
        -------
        SteeringController
        """
        if self.params is None:
            raise ValueError("Steering.params is unset: the cart's driver binds the law to the cart (Steering.bind)")
        return SteeringController(self)

    def breakpoints(self, t0: float, t1: float) -> list[float]:
        """None: requests are read at the ticks.

        Parameters
        ----------
        t0, t1 : float
            The interval (T).

        Returns
        -------
        list of float
            Empty.
        """
        return []

    def ticks(self, t0: float, t1: float) -> list[float]:
        """Controller ticks strictly inside ``(t0, t1)``: the multiples of :attr:`tick`.

        Parameters
        ----------
        t0, t1 : float
            The interval (T).

        Returns
        -------
        list of float
            Tick times (T), increasing.
        """
        h = self.tick
        n, out = math.floor(t0 / h) + 1, []
        while n * h < t1 - 1e-12 * max(1.0, abs(t1)):
            if n * h > t0 + 1e-12 * max(1.0, abs(t0)):
                out.append(n * h)
            n += 1
        return out

    def is_tick(self, t: float) -> bool:
        """Whether ``t`` is a controller tick (to round-off).

        Parameters
        ----------
        t : float
            Time (T).

        Returns
        -------
        bool
        """
        q = t / self.tick
        return abs(q - round(q)) <= 1e-9 * max(1.0, abs(q))

    def reference(self, t: float) -> float:
        """The heading schedule at ``t`` (rad; with ``guidance`` see the controller's log).

        Parameters
        ----------
        t : float
            Time (T).

        Returns
        -------
        float
            Desired heading (rad).
        """
        return self.heading(t)

    def pack(self, t_final: float):
        """Not available: the compiled batch runs the proportional law only.

        Parameters
        ----------
        t_final : float
            End of the run (T); always raises ``ValueError``.
        """
        raise ValueError("the batch integrator runs the proportional law only, not the steering law")

    def output_series(self, ctl: "SteeringController", t, y) -> tuple[np.ndarray, np.ndarray, dict]:
        """What a run of the law adds to its output, at the sample times ``t`` with states ``y``.

        Parameters
        ----------
        ctl : SteeringController
            The run's controller, with its tick log.
        t : array_like
            Sample times (T), shape ``(n,)``.
        y : array_like
            States at those times, shape ``(n, 6 or more)``: ``(x, y, theta, p1, p2, c, ...)`` of
            :mod:`headway.models.cart`.

        Returns
        -------
        theta_desired : numpy.ndarray
            The desired heading held since the last tick (rad).
        kp : numpy.ndarray
            NaN (the law has no gain).
        extra : dict of str -> numpy.ndarray
            The series ``steering_phase`` (:data:`PHASES`), ``requested_speed`` (L/T),
            ``settled_heading`` (``theta + N / (A p2)``, rad), ``spin`` (``N``, M^2 L^2/T) and, with
            ``guidance``, ``waypoint_index`` and ``cross_track_error`` (L).
        """
        t = np.asarray(t, dtype=float)
        y = np.asarray(y, dtype=float)
        if len(t) and ctl.log:
            phase, th_d, speed, index = ctl.held(t)
        else:
            phase, th_d, speed, index = (np.zeros(len(t), int), np.full(len(t), np.nan), np.full(len(t), np.nan),
                                         np.zeros(len(t), int))
        p = self.params
        assert p is not None, "bound by bind()"
        extra = {"steering_phase": phase.astype(int), "requested_speed": speed.astype(float),
                 "settled_heading": np.asarray(cs.settled_heading(p, y[:, 2], y[:, 3], y[:, 4], y[:, 5]), float),
                 "spin": np.asarray(cs.spin(p, y[:, 3], y[:, 4], y[:, 5]), float)}
        if self.guidance is not None:
            idx = index.astype(int)
            extra["waypoint_index"] = idx
            extra["cross_track_error"] = np.array([self.guidance.cross_track(int(i), a, b)
                                                   for i, a, b in zip(idx, y[:, 0], y[:, 1])])
        return th_d.astype(float), np.full(len(t), np.nan), extra

    def run_attributes(self, ctl: "SteeringController", series: dict) -> dict:
        """Attributes of a run: the law's settings, its bands (L) and, with ``guidance``, the mission's.

        Parameters
        ----------
        ctl : SteeringController
            The run's controller (its number of decisions is recorded).
        series : dict
            The run's output series (with ``guidance``: its ``waypoint_index``).

        Returns
        -------
        dict
            Attribute name -> value, for :class:`~headway.simulation.result.Result` ``attrs``.
        """
        out = {"frequency": self.frequency, "heading_schedule": self.heading.to_pairs(),
               "speed_schedule": self.speed.to_pairs(), "heading_tolerance": self.heading_tolerance,
               "speed_tolerance": self.speed_tolerance, "low_speed": self.low_speed, "c_max": self.c_max,
               "tick": self.tick, "decisions": ctl.decisions,
               **{f"steering_{k}": v for k, v in self.bands().items()}}
        if self.guidance is not None:
            g = self.guidance
            assert g.start is not None, "bind() starts the first leg"
            reached = int(series["waypoint_index"][-1]) if len(series["waypoint_index"]) else 0
            out.update(waypoints=[list(w) for w in g.waypoints], acceptance_radius=g.acceptance_radius,
                       lookahead=g.lookahead, waypoint_start=list(g.start), stop_when_done=int(self.stop_when_done),
                       waypoints_reached=reached)
        return out

    # -- geometry of the gaits ----------------------------------------------------------------
    def bands(self) -> dict:
        """Offsets and amplitudes the law uses (L), from the cart's critical offset and the rail.

        ``c_crit``; ``brake_offset`` and ``brake_amplitude`` (the brake gait's band ``[c_crit + d,
        c_max - d]``); ``thrust_limit`` (a thrust gait stays within ``|c| <= thrust_limit``);
        ``turn_offset`` (the largest bias of the ratchet's speed-up).
        """
        assert self.params is not None and self.c_max is not None, "bound by bind()"
        c_crit = cs.critical_offset(self.params)
        d = min(0.1, 0.1 * (self.c_max - c_crit))
        lo, hi = c_crit + d, self.c_max - d
        limit = min(0.85 * c_crit, self.c_max)
        return {"c_crit": c_crit, "brake_offset": 0.5 * (lo + hi), "brake_amplitude": 0.5 * (hi - lo),
                "thrust_limit": limit, "turn_offset": 0.45 * limit}


# -- the reference, piece by piece ------------------------------------------------------------------

@dataclass
class _Piece:
    """A piece of the reference offset: a hold, a quintic move or a gait with an amplitude envelope."""

    kind: str
    t0: float
    c0: float
    c1: float = math.nan
    duration: float = 0.0
    amplitude: float = 0.0
    frequency: float = 1.0
    ramp: float = 1.0
    t_stop: float = math.inf
    # gait targets, set by the planner
    target_p2: float = math.nan
    heading_target: float = math.nan
    side: float = 0.0
    progress_stop: Callable[..., bool] | None = None
    settle: float = math.nan
    t_max: float = math.inf

    def value(self, t: float) -> tuple[float, float, float]:
        """(c, c', c'') of the reference at ``t``."""
        if self.kind == "move":
            w, wd, wdd = _blend((t - self.t0) / self.duration)
            dc = self.c1 - self.c0
            return self.c0 + dc * w, dc * wd / self.duration, dc * wdd / self.duration**2
        if self.kind in ("thrust", "brake"):
            u, ud, udd = _blend((t - self.t0) / self.ramp)
            v, vd, vdd = _blend((t - self.t_stop) / self.ramp) if t > self.t_stop else (0.0, 0.0, 0.0)
            r = self.ramp
            env = u * (1.0 - v)
            envd = (ud * (1.0 - v) - u * vd) / r
            envdd = (udd * (1.0 - v) - 2.0 * ud * vd - u * vdd) / r**2
            ph = self.frequency * t
            s, co = math.sin(ph), math.cos(ph)
            a, om = self.amplitude, self.frequency
            return (self.c0 + a * env * s, a * (envd * s + env * om * co),
                    a * (envdd * s + 2.0 * envd * om * co - env * om * om * s))
        return self.c0, 0.0, 0.0

    def finished(self, t: float) -> bool:
        """A move at its end, a gait at the end of its ramp down."""
        eps = 1e-9 * max(1.0, abs(t))
        if self.kind == "move":
            return t >= self.t0 + self.duration - eps
        if self.kind in ("thrust", "brake"):
            return t >= self.t_stop + self.ramp - eps
        return False


class ShapeSegment:
    """The law frozen on one integration segment: the input from the reference and the mass's state.

    ``shape_input(t, c, c_dot) = c_ref'' + 2 w (c_ref' - c') + w^2 (c_ref - c)`` (L/T^2), ``w`` the
    tracking bandwidth (rad/T).

    Parameters
    ----------
    piece : _Piece
        The piece of the reference offset in force (a hold, a quintic move or a gait).
    bandwidth : float
        Tracking bandwidth ``w`` (rad/T; the law uses twice its gait frequency).
    theta_d : float
        Desired heading in force (rad).
    """

    shape_feedback = True

    def __init__(self, piece: _Piece, bandwidth: float, theta_d: float):
        self.piece = piece
        self.bandwidth = bandwidth
        self.theta_d = theta_d

    def reference_offset(self, t: float) -> tuple[float, float, float]:
        """(c_ref, c_ref', c_ref'') at ``t`` (L, L/T, L/T^2).

        Parameters
        ----------
        t : float
            Time (T).

        Returns
        -------
        tuple of float
        """
        return self.piece.value(t)

    def shape_input(self, t: float, c: float, c_dot: float) -> float:
        """The mass's acceleration c'' (L/T^2) at ``t`` for offset ``c`` (L) and rate ``c_dot`` (L/T).

        Parameters
        ----------
        t : float
            Time (T).
        c : float
            The mass's offset (L).
        c_dot : float
            Its rate (L/T).

        Returns
        -------
        float
            ``c''`` (L/T^2).
        """
        r, rd, rdd = self.piece.value(t)
        w = self.bandwidth
        return rdd + 2.0 * w * (rd - c_dot) + w * w * (r - c)


class SteeringController:
    """The steering law's memory during one run: the reference piece, the plan, the measurements.

    ``observe(t, state)`` at every segment start (the state ``(x, y, theta, p1, p2, c, c')`` of
    :mod:`headway.models.cart`) acts at ticks; ``gains(t)`` returns the :class:`ShapeSegment` in
    force. ``log`` holds, per tick, ``(t, phase code, theta_d, requested speed, waypoint index,
    settled heading)``.

    Parameters
    ----------
    law : Steering
        The law, bound to its cart (:meth:`Steering.bind`).
    """

    def __init__(self, law: Steering):
        assert law.params is not None, "Steering.controller() refuses an unbound law"
        self.law = law
        self.p = law.params
        self.bands = law.bands()
        self.piece: _Piece | None = None
        self.plan: deque = deque()
        self.history: deque = deque()
        self.log: list = []
        self.index = 0
        self.theta_d = math.nan
        self.done = False
        self.t_done = math.nan
        self.guidance = law.guidance
        self.decisions = 0

    # -- measurements -------------------------------------------------------------------------
    def _measure(self, t: float, y) -> dict:
        p = self.p
        th, p1, p2, c = float(y[2]), float(y[3]), float(y[4]), float(y[5])
        n = float(cs.spin(p, p1, p2, c))
        th_inf = th + n / (p.A * p2) if abs(p2) > 1e-12 else th
        return {"t": t, "x": float(y[0]), "y": float(y[1]), "theta": th, "p2": p2, "N": n, "c": c,
                "theta_inf": th_inf, "spin_heading": n / (p.A * p2) if abs(p2) > 1e-12 else 0.0}

    def _window(self, key: str, periods: float = 1.0):
        """Mean of ``key`` over the last ``periods`` gait periods and its rate over the last two (per T)."""
        T = self.law.period
        t_now = self.history[-1]["t"]
        last = [h[key] for h in self.history if h["t"] > t_now - periods * T + 1e-9]
        prev = [h[key] for h in self.history if t_now - 2 * T + 1e-9 < h["t"] <= t_now - T + 1e-9]
        mean = float(np.mean(last))
        rate = (mean - float(np.mean(prev))) / T if len(prev) == len(last) and prev else 0.0
        return mean, rate

    # -- the protocol ---------------------------------------------------------------------------
    def observe(self, t: float, state) -> None:
        """Act at a tick (or at the first call): measure, advance the piece in force, plan.

        Parameters
        ----------
        t : float
            Time (T); a call between ticks does nothing (but the first).
        state : sequence of float
            The cart's state ``(x, y, theta, p1, p2, c, c_dot)`` (lab frame; :mod:`headway.models.cart`).
        """
        if self.piece is not None and not self.law.is_tick(t):
            return
        m = self._measure(t, state)
        self.history.append(m)
        while self.history and self.history[0]["t"] < t - 2.0 * self.law.period - 1e-9:
            self.history.popleft()
        self._setpoint(m)
        if self.piece is None:
            self.piece = _Piece("coast", t, m["c"])
        self._advance(t, m)
        self.log.append((t, PHASES[self.piece.kind], self.theta_d, self.law.speed(t), self.index, m["theta_inf"]))

    def gains(self, t: float) -> ShapeSegment:
        """The law frozen on the segment that starts at ``t``.

        Parameters
        ----------
        t : float
            Start of the segment (T).

        Returns
        -------
        ShapeSegment
        """
        return ShapeSegment(self._in_force(), 2.0 * self.law.frequency, self.theta_d)

    def held(self, t):
        """Per sample time: phase code, desired heading, requested speed, waypoint index (from the tick log).

        Parameters
        ----------
        t : array_like
            Sample times (T); the log must hold at least one tick.

        Returns
        -------
        phase, theta_d, speed, index : numpy.ndarray
            Phase code (:data:`PHASES`), desired heading (rad), requested speed (L/T) and waypoint
            index in force at each time.
        """
        tt = np.array([e[0] for e in self.log])
        i = np.clip(np.searchsorted(tt, np.asarray(t) + 1e-9, side="right") - 1, 0, len(tt) - 1)
        cols = [np.array([e[k] for e in self.log]) for k in (1, 2, 3, 4)]
        return tuple(col[i] for col in cols)

    # -- setpoints ------------------------------------------------------------------------------
    def _setpoint(self, m: dict) -> None:
        if self.guidance is None:
            self.theta_d = self.law.heading(m["t"])
            return
        out = self.guidance(self.index, m["x"], m["y"], m["theta"])
        if out.done and not self.done:
            self.t_done = m["t"]
        self.index, self.done = out.waypoint_index, out.done
        if not out.done:
            self.theta_d = out.theta_desired
        elif math.isnan(self.theta_d):
            self.theta_d = m["theta"]

    # -- the state machine ------------------------------------------------------------------------
    def _in_force(self) -> _Piece:
        """The reference piece in force (the first :meth:`observe` sets one)."""
        assert self.piece is not None, "observe() sets the first piece"
        return self.piece

    def _advance(self, t: float, m: dict) -> None:
        pc = self._in_force()
        if pc.kind in ("thrust", "brake") and pc.t_stop == math.inf and self._gait_should_stop(pc, t, m):
            pc.t_stop = t
        if pc.kind == "coast":
            if self._coast_over(pc, t, m):
                self._next(t, m)
        elif pc.finished(t):
            self._next(t, m)

    def _coast_over(self, pc: _Piece, t: float, m: dict) -> bool:
        if math.isnan(pc.settle):
            return True  # a hold waiting for the next decision
        if t >= pc.t_max:
            return True
        return t > pc.t0 and abs(m["spin_heading"]) <= pc.settle

    def _next(self, t: float, m: dict) -> None:
        c_now = self._in_force().value(t)[0]
        if not self.plan:
            self._decide(t, m)
        if self.plan:
            make = self.plan.popleft()
            self.piece = make(t, c_now, m)
        else:
            self.piece = _Piece("coast", t, c_now)

    def _gait_should_stop(self, pc: _Piece, t: float, m: dict) -> bool:
        law = self.law
        T = law.period
        if t >= pc.t_max:
            return True
        if t < pc.t0 + pc.ramp:
            return False
        p2, p2_rate = self._window("p2")
        ahead = 0.5 * T + 0.5 * pc.ramp  # the window's lag and the ramp down still to come
        p2_end = p2 + p2_rate * ahead
        if pc.kind == "thrust" and p2_end >= pc.target_p2:
            return True
        if pc.kind == "brake" and p2_end <= pc.target_p2:
            return True
        if not math.isnan(pc.heading_target):
            th, th_rate = self._window("theta_inf")
            if pc.side * _wrap(pc.heading_target - (th + th_rate * ahead)) <= 0.0:
                return True
        if pc.progress_stop is not None and pc.progress_stop(self, t, m):
            return True
        return False

    # -- planning -------------------------------------------------------------------------------
    def _gait(self, kind: str, bias: float, amplitude_max: float, target_p2: float, **extra):
        """A factory of a gait piece whose amplitude makes it last about ``min_periods`` periods."""
        law, p = self.law, self.p

        def make(t, c_now, m):
            p2 = m["p2"]
            speed = max(p2 / (p.m + p.M), 0.0)
            rate = abs(float(cs.gait_thrust(p, bias, amplitude_max, law.frequency, speed)))
            need = abs(target_p2 - p2)
            amp = amplitude_max
            if rate > 0.0:
                amp = amplitude_max * math.sqrt(min(1.0, need / (law.min_periods * law.period * rate)))
            amp = max(amp, 0.05 * amplitude_max)
            t_max = t + 200.0 * law.period
            return _Piece(kind, t, c_now, amplitude=amp, frequency=law.frequency, ramp=law.period,
                          target_p2=target_p2, t_max=t_max, **extra)

        return make

    def _move(self, target, periods: float = 1.0, neutral: bool = False):
        """A factory of a quintic move to ``target`` (a number, or ``f(t, c_now, m)``) over ``periods``.

        ``neutral``: a move at speed meant to keep the heading. A quick move is a stroke (at low
        speed ``p2' ~ w(c) c'^2``) and a change of ``p2`` while the move spins the cart turns it, so
        the move is slowed until its stroke changes ``p2`` by less than ``stroke_tolerance``:
        ``int c'^2 dt = (10/7) dc^2 / T`` for the quintic.
        """
        law, p = self.law, self.p

        def make(t, c_now, m):
            c1 = target(t, c_now, m) if callable(target) else float(target)
            c1 = min(max(c1, -law.c_max), law.c_max)
            duration = periods * law.period
            if neutral and abs(m["p2"]) > 1e-12:
                cc = np.linspace(min(c_now, c1), max(c_now, c1), 9)
                w = float(np.max(np.abs(cs.thrust_weight(p, cc))))
                duration = max(duration, 10.0 / 7.0 * w * (c1 - c_now) ** 2 / (_STROKE * abs(m["p2"])))
            return _Piece("move", t, c_now, c1, duration=duration)

        return make

    def _coast(self, settle: float):
        def make(t, c_now, m):
            p2 = max(m["p2"], 1e-12)
            tau = float(1.0 / cs.relaxation_rate(self.p, p2, c_now))
            return _Piece("coast", t, c_now, settle=settle, t_max=t + 12.0 * tau)

        return make

    def _decide(self, t: float, m: dict) -> None:
        """Plan the next manoeuvre (module docstring) from the measurements at a coasting tick."""
        law, p, bands = self.law, self.p, self.bands
        self.decisions += 1
        if self.guidance is not None and self.done:
            return  # the mission is over: coast
        mass = p.m + p.M
        p_high = mass * law.speed(t)
        p2 = m["p2"]
        c = self._in_force().value(t)[0]
        tol = law.heading_tolerance
        slow = p2 < 0.5 * law.low_speed * p_high
        e = _wrap(self.theta_d - (m["theta"] if slow else m["theta_inf"]))
        limit, turn = bands["thrust_limit"], bands["turn_offset"]
        if slow:
            # no momentum: the heading is slaved to the offset; turn kinematically, then speed up
            phi = float(cs.kinematic_rotation(p, c)) - e
            phi_turn = float(cs.kinematic_rotation(p, turn))
            c_s = cs.offset_for_rotation(p, min(max(phi, -phi_turn), phi_turn))
            self.plan.extend([self._move(c_s, 2.0),
                              self._gait("thrust", c_s, limit - abs(c_s), p_high),
                              self._coast(self._settle(e))])
            return
        if abs(e) > tol:  # a ratchet cycle ends at the requested speed
            self._plan_turn(e, p_high)
            return
        if abs(p2 - p_high) > law.speed_tolerance * p_high:
            if p2 < p_high:
                if abs(c) > 0.02 * limit:
                    self.plan.extend([self._move(0.0, neutral=True), self._coast(0.3 * tol)])
                self.plan.extend([self._gait("thrust", 0.0, limit, p_high), self._coast(0.3 * tol)])
            else:
                side = (1.0 if e >= 0 else -1.0) if abs(e) > 0.3 * tol else (1.0 if self.decisions % 2 else -1.0)
                cb = side * bands["brake_offset"]
                self.plan.extend([self._move(cb, neutral=True), self._coast(0.1 * tol),
                                  self._gait("brake", cb, bands["brake_amplitude"], p_high),
                                  self._move(0.0, neutral=True), self._coast(0.3 * tol)])
            return
        if abs(c) > 0.02 * limit:
            self.plan.extend([self._move(0.0, neutral=True), self._coast(0.3 * tol)])

    def _settle(self, e: float) -> float:
        tol = self.law.heading_tolerance
        return min(max(0.05 * abs(e), 0.3 * tol), 0.01)

    def _plan_turn(self, e: float, p_high: float) -> None:
        """One ratchet cycle toward the requested heading (module docstring)."""
        law, p, bands = self.law, self.p, self.bands
        s = 1.0 if e > 0 else -1.0
        cb = s * bands["brake_offset"]
        turn = bands["turn_offset"]
        phi_b = float(cs.kinematic_rotation(p, cb))
        phi_turn = float(cs.kinematic_rotation(p, turn))
        small = abs(e) < 0.15
        if small:
            p_low = p_high * max(law.low_speed, 1.0 - 1.5 * abs(e) / abs(phi_b))
        else:
            p_low = law.low_speed * p_high
        theta_target = self.theta_d

        def enough(ctl, t, m):
            # stop braking once the swing and the speed-up can cover what is left (with a margin)
            th, _ = ctl._window("theta_inf")
            left = s * _wrap(theta_target - th)
            p2, _ = ctl._window("p2")
            cover = (abs(phi_b) + phi_turn) * (1.0 - p2 / p_high)
            return left <= 0.5 * cover

        def swing_target(t, c_now, m):
            left = s * _wrap(theta_target - m["theta_inf"])
            frac = max(1.0 - m["p2"] / p_high, 1e-3)
            phi_s = float(cs.kinematic_rotation(p, c_now)) - s * max(left, 0.0) / frac
            phi_s = min(max(phi_s, -phi_turn), phi_turn)
            return cs.offset_for_rotation(p, phi_s)

        if small:
            # a residual spin turns the cart by (spin heading) (p_high/p_low - 1) in the brake
            settle = min(0.01, 0.3 * law.heading_tolerance / max(p_high / p_low - 1.0, 1e-3))
            steps = [self._move(cb, neutral=True), self._coast(settle)]
        else:
            steps = [self._move(cb, 2.0)]
        steps += [self._gait("brake", cb, bands["brake_amplitude"], p_low,
                             progress_stop=None if small else enough),
                  self._move(swing_target, 2.0 if small else 1.0),
                  self._thrust_after_swing(p_high, theta_target, s, small),
                  self._coast(self._settle(e))]
        self.plan.extend(steps)

    def _thrust_after_swing(self, p_high: float, theta_target: float, side: float, aim: bool):
        limit = self.bands["thrust_limit"]

        def make(t, c_now, m):
            # d theta_inf = (N/A) d(1/p2): with the spin N0 the swing left, the speed-up to P turns the
            # cart by (N0/A)(1/P - 1/p2_0); aim P at what is left of the turn (N decays meanwhile, so
            # this undershoots a little and the next cycle finishes), the settled heading a backstop
            p2_0, n0 = m["p2"], m["N"]
            left = side * _wrap(theta_target - m["theta_inf"])
            target = p2_0
            if not aim:
                target = p_high
            elif left > 0.0 and side * n0 < 0.0:
                inv = 1.0 / p2_0 - self.p.A * left / abs(n0)
                target = p_high if inv <= 1.0 / p_high else 1.0 / inv
            target = max(target, p2_0 * (1.0 + 1e-3))
            return self._gait("thrust", c_now, limit - abs(c_now), target, heading_target=theta_target,
                              side=side)(t, c_now, m)

        return make

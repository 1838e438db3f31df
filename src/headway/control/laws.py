"""Control laws for the single internal degree of freedom, one protocol for every vehicle.

Both vehicles are driven through one scalar input ``q''``-like: the cart through the lateral
acceleration c'' of its mass, the foil through its camber rate ds/dt. The same law objects drive
both (and the compiled cart batch), through one protocol:

**Feedback laws** (:class:`Proportional`, :class:`PID`, :class:`Waypoints`) turn the observed heading
into the input. In one run a law's :meth:`~Proportional.controller` gives a :class:`Controller`
(its sampled-data memory); the driver calls ``controller.tick(t, x, y, theta)`` at every
controller tick (:meth:`~Proportional.ticks`, integration boundaries; only :class:`Waypoints` has
ticks), and ``controller.gains(t)`` at the start of every integration segment, which freezes the
law into a :class:`Gains` valid until the next boundary (gain and setpoint steps,
:meth:`~Proportional.breakpoints`, are boundaries too). Then

    input = Gains.input(theta, theta_rate, xi) = kp clip(theta - theta_d, +-e_max) + ki xi + kd theta_rate

with the law's sign folded into ``kp, ki, kd``; ``xi`` is the law's own state (``n_states`` of it,
integrated by the driver with the vehicle's state at the rate ``Gains.state_rate(theta) =
theta - theta_d``).

**What PID means in headway** (both vehicles): the continuous-time law
``sign (kp e + ki int_0^t e dt + kd theta')``, ``e = theta - theta_d``, with the integral a
controller state integrated with the vehicle and the derivative acting on the heading rate the
vehicle has at that instant (not on a difference of samples). Where the heading rate depends on
the input itself (the foil: its body velocity is affine in the camber rate) the driver solves that
linear relation exactly (:meth:`Gains.solve_with_rate`). The proportional term alone acts on the
error clipped to ``+-heading_error_max``; the integral accumulates the unclipped error.

**Prescribed motions** (:class:`Prescribed`, :class:`NoControl`) give the internal variable
itself: ``offset + amplitude sin(frequency t + phase)``, or frozen at its initial value.

Every law also packs itself for the compiled cart batch integrator (:meth:`~Proportional.pack`).

What a driver reads of a law (the protocol): ``name`` (the scenario's ``control.law``),
``feedback``, ``n_states``, ``breakpoints(t0, t1)``, ``ticks(t0, t1)``, ``pack(t_final)``; of a
feedback law also ``controller()`` and the fields it freezes into :class:`Gains` (``kp`` and
``heading`` schedules, ``sign``, ``ki``, ``kd``, ``heading_error_max``), which the result's
attributes record; of a prescribed law ``value``, ``rate``, ``acceleration``. A new feedback law
subclasses :class:`Proportional` (or overrides :meth:`Controller.gains`).

**State-observing laws** (the cart's :class:`~headway.control.steering.Steering`) declare
``observes_state = True``: the driver calls ``controller.observe(t, state)`` with the vehicle's whole
state at every segment start (the law acts at its ticks), and the input on the segment is
``controller.gains(t).shape_input(t, q, q_dot)``, a function of the internal variable and its rate
as well as of time. Such a law may also have ``bind(params, q_max, start)`` (the driver hands it
the vehicle's parameters, the travel of the internal variable and the start position),
``output_series(controller, t, states)`` and ``run_attributes(controller, series)``.
Gains and setpoints are :class:`~headway.control.schedules.Schedule` s; plain numbers are accepted
and turned into constant schedules. Angles in rad, counter-clockwise from the lab x axis.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import NamedTuple, cast

import numpy as np

from ..validation import ParameterError, check_bool, check_number
from .guidance import LineOfSight
from .schedules import Schedule, as_schedule
from .steering import Steering

__all__ = ["Proportional", "PID", "Gait", "Prescribed", "NoControl", "Waypoints", "Gains", "Controller", "PackedLaw",
           "as_schedule", "LAW_NONE", "LAW_FEEDBACK", "LAW_PRESCRIBED", "LAWS"]

#: Law codes of the compiled cart batch (:class:`PackedLaw`).
LAW_NONE, LAW_FEEDBACK, LAW_PRESCRIBED = 0, 1, 2


def _sign(v) -> float:
    if v not in (1, -1):
        raise ParameterError("sign", v, "must be +1 or -1")
    return float(v)


class Gains(NamedTuple):
    """A feedback law frozen on one integration segment (the law's sign folded in).

    ``input = kp clip(theta - theta_ref(t), +-e_max) + ki xi + kd theta_rate`` with the reference
    ``theta_ref(t) = theta_d + wave_amplitude sin(wave_frequency t + wave_phase)`` (a constant
    ``theta_d`` but for :class:`Gait`).

    Parameters
    ----------
    kp : float
        Proportional gain with the law's sign folded in (input units per rad).
    theta_d : float
        Desired heading on the segment (rad, counter-clockwise from the lab x axis).
    ki, kd : float
        Integral (input units per rad T) and derivative (input units per rad/T) gains, signed.
    e_max : float
        Clip of the proportional term's error (rad; ``inf``: none).
    wave_amplitude, wave_frequency, wave_phase : float
        The reference's oscillation (rad, rad/T, rad; :class:`Gait`), 0 for the other laws.
    """

    kp: float
    theta_d: float
    ki: float = 0.0
    kd: float = 0.0
    e_max: float = math.inf
    wave_amplitude: float = 0.0
    wave_frequency: float = 0.0
    wave_phase: float = 0.0

    def reference(self, t: float = 0.0) -> float:
        """The heading reference at time ``t`` (rad).

        Parameters
        ----------
        t : float
            Time (T).

        Returns
        -------
        float
            ``theta_ref(t)`` (rad).
        """
        if not self.wave_amplitude:
            return self.theta_d
        return self.theta_d + self.wave_amplitude * math.sin(self.wave_frequency * t + self.wave_phase)

    def error(self, theta: float, t: float = 0.0) -> float:
        """Heading error theta - theta_ref(t) (rad), clipped to +-e_max.

        Parameters
        ----------
        theta : float
            Heading (rad).
        t : float
            Time (T).

        Returns
        -------
        float
            The clipped error (rad).
        """
        e = theta - self.theta_d if not self.wave_amplitude else theta - self.reference(t)
        return e if self.e_max == math.inf else min(max(e, -self.e_max), self.e_max)

    def input(self, theta: float, theta_rate: float = 0.0, xi: float = 0.0, t: float = 0.0) -> float:
        """The input for heading ``theta``, heading rate ``theta_rate`` and integral ``xi`` at ``t``.

        Parameters
        ----------
        theta : float
            Heading (rad).
        theta_rate : float
            Heading rate (rad/T).
        xi : float
            Integral of the unclipped heading error (rad T).
        t : float
            Time (T).

        Returns
        -------
        float
            ``kp clip(theta - theta_ref(t), +-e_max) + ki xi + kd theta_rate``, in the vehicle's
            input units (cart: c'', L/T^2; foil: camber rate).
        """
        u = self.kp * self.error(theta, t)
        if self.ki:
            u += self.ki * xi
        if self.kd:
            u += self.kd * theta_rate
        return u

    def solve_with_rate(self, theta: float, xi: float, rate0: float, rate_per_input: float, t: float = 0.0) -> float:
        """The input ``u`` when the heading rate itself depends on it: ``theta_rate = rate0 +
        rate_per_input u`` (exact for a vehicle whose velocity is affine in its input).

        Parameters
        ----------
        theta : float
            Heading (rad).
        xi : float
            Integral of the heading error (rad T).
        rate0 : float
            Heading rate at zero input (rad/T).
        rate_per_input : float
            Derivative of the heading rate with respect to the input.
        t : float
            Time (T).

        Returns
        -------
        float
            The input ``u`` solving ``u = input(theta, rate0 + rate_per_input u, xi, t)``
            (``ZeroDivisionError`` when ``kd rate_per_input = 1``).
        """
        u0 = self.input(theta, rate0, xi, t)
        if not self.kd:
            return u0
        den = 1.0 - self.kd * rate_per_input
        if den == 0.0:
            raise ZeroDivisionError("the derivative gain makes the camber rate indeterminate (kd * dOmega/dsdot = 1)")
        return u0 / den

    def state_rate(self, theta: float, t: float = 0.0) -> float:
        """d xi / dt: the unclipped heading error.

        Parameters
        ----------
        theta : float
            Heading (rad).
        t : float
            Time (T).

        Returns
        -------
        float
            ``theta - theta_ref(t)`` (rad).
        """
        return theta - self.theta_d if not self.wave_amplitude else theta - self.reference(t)


class PackedLaw(NamedTuple):
    """A law as the compiled cart batch reads it.

    Parameters
    ----------
    code : int
        :data:`LAW_NONE`, :data:`LAW_FEEDBACK` or :data:`LAW_PRESCRIBED`.
    seg_t, seg_kp, seg_theta_d : tuple of float
        The piecewise-constant segments of a feedback law: start times (T), gains (sign folded
        in) and desired headings (rad).
    prescribed : tuple of float
        ``(offset, amplitude, frequency, phase)`` of a prescribed law (L, L, rad/T, rad).
    """

    code: int
    seg_t: tuple[float, ...] = (0.0,)
    seg_kp: tuple[float, ...] = (0.0,)
    seg_theta_d: tuple[float, ...] = (0.0,)
    prescribed: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)


@dataclass
class Controller:
    """Sampled-data memory of a feedback law during one run (mutable; the law itself is frozen).

    For :class:`Waypoints` it holds the waypoint steered to and the desired heading computed at the
    last tick, and a log of ticks ``(t, waypoint index, theta_d)``; for the other feedback laws it
    only reads their schedules.

    Parameters
    ----------
    law : Proportional
        The feedback law (any of :class:`Proportional`, :class:`PID`, :class:`Gait`, :class:`Waypoints`).
    index : int
        Waypoint steered to (:class:`Waypoints`).
    theta_d : float
        Desired heading computed at the last tick (rad; :class:`Waypoints`, NaN before the first).
    done : bool
        The last waypoint has been reached.
    t_done : float
        Tick at which it was reached (T; NaN until then).
    log : list
        The ticks: ``(t, waypoint index, theta_d)`` for :class:`Waypoints`, ``(t, speed measured,
        frequency)`` for the speed loop of a :class:`Gait`.
    frequency, phase : float
        The :class:`Gait` wave's frequency and phase now (rad/T, rad), adapted by its speed loop.
    speed_measured : float
        Mean speed over the last window (L/T; NaN until a window has passed).
    history : list of (t, x, y)
        The speed loop's tick positions over the last window (T, L, L).
    """

    law: Proportional | Waypoints
    index: int = 0
    theta_d: float = math.nan
    done: bool = False
    t_done: float = math.nan
    log: list = field(default_factory=list)
    #: The speed loop of a :class:`Gait` with a ``speed`` schedule: the wave's frequency and phase now
    #: (rad/T, rad), the measured speed (L/T; NaN until a window has passed) and the ticks' positions
    #: ``(t, x, y)`` over the last window.
    frequency: float = math.nan
    phase: float = math.nan
    speed_measured: float = math.nan
    history: list = field(default_factory=list)

    def __post_init__(self):
        if isinstance(self.law, Gait):
            self.frequency, self.phase = float(self.law.frequency), float(self.law.phase)

    def tick(self, t: float, x: float, y: float, theta: float) -> None:
        """A controller tick at ``t`` with the vehicle's reference point at ``(x, y)``, heading ``theta``.

        Parameters
        ----------
        t : float
            Time of the tick (T).
        x, y : float
            Position of the vehicle's reference point (lab frame, L).
        theta : float
            Heading (rad, counter-clockwise from the lab x axis).
        """
        law = self.law
        if isinstance(law, Waypoints):
            out = law.guidance(self.index, float(x), float(y), float(theta))
            if out.done and not self.done:
                self.t_done = t
            self.index, self.theta_d, self.done = out.waypoint_index, out.theta_desired, out.done
            self.log.append((t, self.index, self.theta_d))
        elif isinstance(law, Gait) and law.speed is not None:
            self._speed_loop(float(t), float(x), float(y))

    def _speed_loop(self, t: float, x: float, y: float) -> None:
        """The gait's speed loop at a tick: measure the mean speed, adapt the wave's frequency.

        The speed is the net distance the reference point covered over the last ``window``
        divided by it (the mean forward speed, the gait's sideways swing averaged out); the
        frequency then follows ``d omega/dt = speed_gain (U_ref(t) - U)``, integrated over the tick
        and limited to ``[frequency_min, frequency_max]``, with the wave's phase kept continuous.
        """
        law = self.law
        assert isinstance(law, Gait) and law.speed is not None and law.window is not None and law.tick is not None, \
            "tick() runs the loop of a Gait with a speed; its driver sets window and tick"
        self.history.append((t, x, y))
        start = t - law.window
        while len(self.history) > 1 and self.history[1][0] <= start + 1e-12:
            self.history.pop(0)
        t0, x0, y0 = self.history[0]
        if t0 > start + 1e-9 * max(1.0, abs(start)):
            return  # less than a window since the start: hold the wave
        self.speed_measured = math.hypot(x - x0, y - y0) / (t - t0)
        new = self.frequency + law.speed_gain * (law.speed(t) - self.speed_measured) * law.tick
        new = min(max(new, law.frequency_min), law.frequency_max)
        self.phase += (self.frequency - new) * t  # omega t + phase is continuous at t
        self.frequency = new
        self.log.append((t, self.speed_measured, new))

    def held(self, t):
        """Waypoint index and desired heading in force at the times ``t`` (right-continuous in the
        tick log; arrays, for the output of a :class:`Waypoints` run).

        Parameters
        ----------
        t : array_like
            Times (T); the log must hold at least one tick.

        Returns
        -------
        index, theta_d : numpy.ndarray
            Waypoint index and desired heading (rad) at each time.
        """
        tt = np.array([e[0] for e in self.log])
        i = np.clip(np.searchsorted(tt, np.asarray(t) + 1e-9, side="right") - 1, 0, len(tt) - 1)
        return np.array([e[1] for e in self.log])[i], np.array([e[2] for e in self.log])[i]

    def setpoint(self, t: float) -> float:
        """The desired heading in force at ``t`` (rad).

        Parameters
        ----------
        t : float
            Time (T).

        Returns
        -------
        float
            The last tick's heading (:class:`Waypoints`), else the law's ``heading(t)`` (rad).
        """
        return self.theta_d if isinstance(self.law, Waypoints) else self.law.heading(t)

    def gains(self, t: float) -> Gains:
        """The law frozen on the segment that starts at ``t``.

        Parameters
        ----------
        t : float
            Start of the segment (T).

        Returns
        -------
        Gains
        """
        law = self.law
        s = law.sign
        if isinstance(law, Gait):
            return Gains(s * law.kp(t), self.setpoint(t), s * law.ki, s * law.kd, law.heading_error_max,
                         law.amplitude(t), self.frequency, self.phase)
        return Gains(s * law.kp(t), self.setpoint(t), s * law.ki, s * law.kd, law.heading_error_max)


@dataclass(frozen=True)
class _Feedback:
    """Shared part of the feedback laws (not public: use one of the three laws)."""

    def __post_init__(self):
        object.__setattr__(self, "kp", as_schedule(self.kp, "kp"))
        object.__setattr__(self, "sign", _sign(self.sign))
        check_number("heading_error_max", self.heading_error_max, minimum=0.0, strict=True, finite=False)

    feedback = True
    #: Controller states the driver integrates with the vehicle (the PID integral: 1).
    n_states = 0

    def controller(self) -> Controller:
        """The law's memory for one run.

        Returns
        -------
        Controller
        """
        return Controller(cast("Proportional | Waypoints", self))  # _Feedback is only their shared part

    def ticks(self, t0: float, t1: float) -> list[float]:
        """Controller ticks strictly inside ``(t0, t1)`` (none: only :class:`Waypoints` samples).

        Parameters
        ----------
        t0, t1 : float
            The interval (T).

        Returns
        -------
        list of float
        """
        return []

    def reference(self, t: float) -> float:
        """The heading reference at time ``t`` (rad): the setpoint schedule, for :class:`Gait` with
        its wave (for :class:`Waypoints`: see its controller's log).

        Parameters
        ----------
        t : float
            Time (T).

        Returns
        -------
        float
        """
        return self.controller().gains(t).reference(t)

    def pack(self, t_final: float) -> PackedLaw:
        """The law for the compiled cart batch (proportional action only).

        Parameters
        ----------
        t_final : float
            End of the run (T): the gain and setpoint steps before it are packed.

        Returns
        -------
        PackedLaw
            ``ValueError`` for a law the batch does not run (:class:`PID`, :class:`Waypoints`,
            :class:`Gait`, or a clipped error).
        """
        law = cast("Proportional | Waypoints", self)  # _Feedback is only their shared part
        if law.n_states or law.heading_error_max != math.inf or law.ticks(0.0, t_final) \
                or isinstance(law, (Gait, Waypoints)):  # Waypoints: already refused by its n_states
            raise ValueError(f"the batch integrator runs the proportional law only, not {self!r}")
        times = sorted({0.0, *law.breakpoints(0.0, t_final)})
        return PackedLaw(LAW_FEEDBACK, tuple(times), tuple(law.sign * law.kp(t) for t in times),
                         tuple(law.heading(t) for t in times))


@dataclass(frozen=True)
class Proportional(_Feedback):
    """Proportional heading feedback: input = sign * kp(t) * (theta - theta_desired(t)).

    Parameters
    ----------
    kp : Schedule or number
        Gain (input units per radian: L/(T^2 rad) for the cart, L/(T rad) for the foil).
    heading : Schedule or number
        Desired heading theta_desired (rad, counter-clockwise from the lab x axis).
    sign : float
        +1 (the paper's law) or -1.
    heading_error_max : float
        The error the law acts on is clipped to ``+-heading_error_max`` (rad; ``inf``: none): a
        large turn is then flown at the bounded input ``kp heading_error_max``, with the law's
        single time scale kept (so the gain-to-speed symmetry holds).

    Examples
    --------
    >>> from headway import Proportional
    >>> law = Proportional(kp=2.0, heading=0.5)       # steer to 0.5 rad
    >>> gains = law.controller().gains(0.0)           # frozen on the segment from t = 0
    >>> round(gains.input(theta=0.6), 6)              # sign kp (theta - theta_d)
    0.2
    >>> stepped = Proportional(kp=[[0.0, 1.0], [5.0, 2.0]])   # the gain doubles at t = 5
    >>> stepped.kp(6.0), stepped.breakpoints(0.0, 10.0)
    (2.0, [5.0])
    """

    kp: Schedule
    heading: Schedule = Schedule.constant(0.0)  # a number given is made a Schedule (__post_init__)
    sign: float = 1.0
    heading_error_max: float = field(default=math.inf, kw_only=True)

    name = "proportional"
    ki = 0.0
    kd = 0.0

    def __post_init__(self):
        super().__post_init__()
        object.__setattr__(self, "heading", as_schedule(self.heading, "heading"))

    def error(self, t: float, theta: float) -> float:
        """Heading error theta - theta_desired(t) (rad), unclipped.

        Parameters
        ----------
        t : float
            Time (T).
        theta : float
            Heading (rad).

        Returns
        -------
        float
        """
        return theta - self.heading(t)

    def breakpoints(self, t0: float, t1: float) -> list[float]:
        """Times in (t0, t1) where the gain or the setpoint jumps.

        Parameters
        ----------
        t0, t1 : float
            The interval (T).

        Returns
        -------
        list of float
            Sorted times (T).
        """
        return sorted(set(self.kp.breakpoints(t0, t1)) | set(self.heading.breakpoints(t0, t1)))


@dataclass(frozen=True)
class PID(Proportional):
    """PID heading feedback: input = sign (kp(t) e + ki int_0^t e dt + kd theta'), e = theta - theta_d.

    The continuous-time law (module docstring): the integral is a controller state, the
    derivative acts on the vehicle's heading rate.

    Parameters
    ----------
    kp : Schedule or number
        Proportional gain (input units per rad).
    heading : Schedule or number
        Desired heading (rad).
    sign : float
        +1 or -1, as for :class:`Proportional`.
    heading_error_max : float
        Clip of the error of the proportional term (rad), as for :class:`Proportional`.
    ki : float
        Integral gain (input units per rad per time), >= 0; the integral starts at 0.
    kd : float
        Derivative gain (input units per rad/time), >= 0: damping that does not depend on the
        vehicle's speed.

    Examples
    --------
    >>> from headway import PID
    >>> law = PID(kp=1.0, heading=0.0, ki=0.2, kd=0.5)
    >>> law.n_states                                  # the integral of the heading error
    1
    >>> gains = law.controller().gains(0.0)
    >>> round(gains.input(theta=0.1, theta_rate=-0.2, xi=0.05), 6)   # kp e + ki xi + kd theta'
    0.01
    """

    ki: float = 0.0
    kd: float = 0.0

    name = "pid"
    n_states = 1

    def __post_init__(self):
        super().__post_init__()
        check_number("ki", self.ki, minimum=0.0)
        check_number("kd", self.kd, minimum=0.0)


@dataclass(frozen=True)
class Gait(Proportional):
    """Proportional heading feedback on a heading reference that oscillates about the course.

    ``input = sign kp(t) (theta - theta_ref(t))``, ``theta_ref(t) = heading(t) + amplitude(t)
    sin(frequency t + phase)``: the same single input and the same feedback as the paper's law, on
    a reference whose mean is the course, so the heading error has zero mean while the shape keeps
    oscillating. In an ideal fluid the P law's own oscillation dies out and the foil glides; with
    dissipation (body drag) it slows to rest. The wave keeps a gait going, and its amplitude sets
    the thrust, so the speed a drag balances (docs/foil-dissipation.md).

    Parameters
    ----------
    kp, heading, sign, heading_error_max
        As for :class:`Proportional`.
    amplitude : Schedule or number
        Amplitude of the reference's oscillation (rad), >= 0; a schedule changes the gait mid-run.
    frequency : float
        rad per time unit, > 0 (with ``speed``: the frequency the loop starts from).
    phase : float
        rad.
    speed : Schedule, number or None
        Requested speed (L/T; the foil's centroid): a speed loop adapts the wave's frequency at
        controller ticks, ``d omega/dt = speed_gain (speed(t) - U)``, ``U`` the mean speed over
        the last ``window`` (net distance over time), so the speed is held, raised and lowered
        by feedback without a calibration. ``None`` (default): the wave is fixed. The frequency
        sets the speed more than the amplitude does (docs/foil-dissipation.md).
    speed_gain : float
        Integral gain of the speed loop (rad/T per L/T per T), > 0.
    tick : float or None
        Controller tick of the speed loop (T), > 0; ``None``: the vehicle's driver sets it (the
        foil: the multiple of its time step nearest ``window / 20``).
    window : float or None
        Averaging window of the measured speed (T), > 0; ``None``: one period ``2 pi /
        frequency`` of the starting wave.
    frequency_min, frequency_max : float
        Limits of the adapted frequency (rad/T).

    Examples
    --------
    >>> import math
    >>> from headway import Gait
    >>> law = Gait(kp=1.0, heading=0.0, amplitude=0.2, frequency=2 * math.pi)
    >>> gains = law.controller().gains(0.0)
    >>> round(gains.reference(0.25), 6)               # heading + amplitude sin(frequency t + phase)
    0.2
    >>> held = Gait(kp=1.0, amplitude=0.2, frequency=6.0, speed=0.1, tick=0.05)   # speed loop
    >>> [round(t, 6) for t in held.ticks(0.0, 0.2)]
    [0.05, 0.1, 0.15]
    """

    amplitude: Schedule = Schedule.constant(0.0)
    frequency: float = 1.0
    phase: float = 0.0
    speed: Schedule | None = None
    speed_gain: float = 1.0
    tick: float | None = None
    window: float | None = None
    frequency_min: float = 0.5
    frequency_max: float = 30.0

    name = "gait"

    def __post_init__(self):
        super().__post_init__()
        object.__setattr__(self, "amplitude", as_schedule(self.amplitude, "amplitude"))
        if any(v < 0 for v in self.amplitude.values):
            raise ParameterError("amplitude", self.amplitude.to_pairs(), "must be >= 0")
        check_number("frequency", self.frequency, minimum=0.0, strict=True)
        check_number("phase", self.phase)
        if self.speed is not None:
            object.__setattr__(self, "speed", as_schedule(self.speed, "speed", positive=True))
            check_number("speed_gain", self.speed_gain, minimum=0.0, strict=True)
            lo = check_number("frequency_min", self.frequency_min, minimum=0.0, strict=True)
            hi = check_number("frequency_max", self.frequency_max, minimum=0.0, strict=True)
            if not lo <= self.frequency <= hi:
                raise ParameterError("frequency", self.frequency, f"must lie in [frequency_min, frequency_max] = "
                                     f"[{lo:g}, {hi:g}]")
            if self.window is None:
                object.__setattr__(self, "window", 2 * math.pi / self.frequency)
            check_number("window", self.window, minimum=0.0, strict=True)
            if self.tick is not None:
                check_number("tick", self.tick, minimum=0.0, strict=True)

    def breakpoints(self, t0: float, t1: float) -> list[float]:
        """Gain, setpoint and amplitude steps in (t0, t1).

        Parameters
        ----------
        t0, t1 : float
            The interval (T).

        Returns
        -------
        list of float
            Sorted times (T).
        """
        return sorted(set(super().breakpoints(t0, t1)) | set(self.amplitude.breakpoints(t0, t1)))

    def ticks(self, t0: float, t1: float) -> list[float]:
        """The speed loop's ticks strictly inside ``(t0, t1)`` (none without a ``speed``).

        Parameters
        ----------
        t0, t1 : float
            The interval (T).

        Returns
        -------
        list of float
            The multiples of ``tick`` inside it (T).
        """
        if self.speed is None:
            return []
        if self.tick is None:
            raise ValueError("Gait.tick is unset: the vehicle's driver sets its default")
        n, out = math.floor(t0 / self.tick) + 1, []
        while n * self.tick < t1 - 1e-12 * max(1.0, abs(t1)):
            if n * self.tick > t0 + 1e-12 * max(1.0, abs(t0)):
                out.append(n * self.tick)
            n += 1
        return out


@dataclass(frozen=True)
class Waypoints(_Feedback):
    """Waypoint following: heading feedback on a line-of-sight heading updated at controller ticks.

    At every tick ``t = n tick`` the guidance is evaluated at the vehicle's position and heading
    (it also advances the waypoint index); the desired heading it returns is held until the next
    tick (a sampled-data guidance, zero-order hold), so the ticks are integration boundaries.
    Between ticks the input is the PID law of :class:`PID` on that heading.

    Parameters
    ----------
    guidance : LineOfSight
        The waypoints, acceptance radius and lookahead (lab frame, L).
    kp : Schedule or number
        Proportional gain (input units per rad).
    sign : float
        +1 or -1, as for :class:`Proportional`.
    ki, kd : float
        Integral (per rad per time) and derivative (per rad/time) gains; 0 gives the P law.
    tick : float or None
        Controller tick (T), > 0; ``None``: the vehicle's default (cart: 1/40 of the period of
        the linearised heading oscillation, which scales with the gain like the time-rescaling
        symmetry does; foil: the time step).
    stop_when_done : bool
        End the run (status ``"completed"``) at the first tick after the last waypoint is reached.
    heading_error_max : float
        Clip of the error of the proportional term (rad).

    Examples
    --------
    >>> from headway import LineOfSight, Waypoints
    >>> guidance = LineOfSight(((10.0, 0.0), (10.0, 10.0)), acceptance_radius=0.5, lookahead=2.0,
    ...                        start=(0.0, 0.0))
    >>> law = Waypoints(guidance, kp=1.0, tick=0.1)
    >>> controller = law.controller()
    >>> controller.tick(0.0, 0.0, 1.0, 0.0)           # at (0, 1), heading 0: left of the first leg
    >>> round(controller.setpoint(0.0), 4)            # turn right, back onto the leg
    -0.4636
    >>> [round(t, 6) for t in law.ticks(0.0, 0.35)]
    [0.1, 0.2, 0.3]
    """

    guidance: LineOfSight
    kp: Schedule
    sign: float = 1.0
    ki: float = 0.0
    kd: float = 0.0
    tick: float | None = None
    stop_when_done: bool = True
    heading_error_max: float = math.inf

    name = "waypoints"
    n_states = 1

    def __post_init__(self):
        super().__post_init__()
        if not isinstance(self.guidance, LineOfSight):
            raise ParameterError("guidance", self.guidance, "must be a LineOfSight")
        check_number("ki", self.ki, minimum=0.0)
        check_number("kd", self.kd, minimum=0.0)
        if self.tick is not None:
            check_number("tick", self.tick, minimum=0.0, strict=True)
        check_bool("stop_when_done", self.stop_when_done)

    def ticks(self, t0: float, t1: float) -> list[float]:
        """Controller ticks strictly inside ``(t0, t1)``.

        Parameters
        ----------
        t0, t1 : float
            The interval (T).

        Returns
        -------
        list of float
            The multiples of ``tick`` inside it (T).
        """
        if self.tick is None:
            raise ValueError("Waypoints.tick is unset: the vehicle's driver sets its default")
        n = math.floor(t0 / self.tick) + 1
        out = []
        while n * self.tick < t1 - 1e-12 * max(1.0, abs(t1)):
            if n * self.tick > t0 + 1e-12 * max(1.0, abs(t0)):
                out.append(n * self.tick)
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
        if self.tick is None:
            raise ValueError("Waypoints.tick is unset: the vehicle's driver sets its default")
        q = t / self.tick
        return abs(q - round(q)) <= 1e-9 * max(1.0, abs(q))

    def breakpoints(self, t0: float, t1: float) -> list[float]:
        """Gain steps in ``(t0, t1)`` (the ticks are given by :meth:`ticks`).

        Parameters
        ----------
        t0, t1 : float
            The interval (T).

        Returns
        -------
        list of float
            Sorted times (T).
        """
        return self.kp.breakpoints(t0, t1)


@dataclass(frozen=True)
class Prescribed:
    """Prescribed motion of the internal variable q(t) = offset + amplitude sin(frequency t + phase).

    Parameters
    ----------
    offset, amplitude : float
        In the internal variable's units (L: the cart's c, the foil's camber).
    frequency : float
        rad per time unit.
    phase : float
        rad.

    Examples
    --------
    >>> import math
    >>> from headway import Prescribed
    >>> law = Prescribed(offset=0.0, amplitude=0.1, frequency=2.0)
    >>> round(law.value(math.pi / 4), 6), round(law.rate(0.0), 6), round(law.acceleration(math.pi / 4), 6)
    (0.1, 0.2, -0.4)
    """

    offset: float = 0.0
    amplitude: float = 0.0
    frequency: float = 1.0
    phase: float = 0.0

    name = "prescribed"
    feedback = False
    n_states = 0

    def __post_init__(self):
        for k in ("offset", "amplitude", "frequency", "phase"):
            check_number(k, getattr(self, k))

    def value(self, t: float) -> float:
        """q(t).

        Parameters
        ----------
        t : float
            Time (T).

        Returns
        -------
        float
            The internal variable (its units).
        """
        return self.offset + self.amplitude * math.sin(self.frequency * t + self.phase)

    def rate(self, t: float) -> float:
        """dq/dt at ``t``.

        Parameters
        ----------
        t : float
            Time (T).

        Returns
        -------
        float
            The internal variable's rate (its units per T).
        """
        return self.amplitude * self.frequency * math.cos(self.frequency * t + self.phase)

    def acceleration(self, t: float) -> float:
        """d^2q/dt^2 at ``t``.

        Parameters
        ----------
        t : float
            Time (T).

        Returns
        -------
        float
            The internal variable's acceleration (its units per T^2).
        """
        return -self.amplitude * self.frequency**2 * math.sin(self.frequency * t + self.phase)

    def breakpoints(self, t0: float, t1: float) -> list[float]:
        """None: the law is smooth in time.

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
        """None.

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

    def pack(self, t_final: float) -> PackedLaw:
        """The law for the compiled cart batch.

        Parameters
        ----------
        t_final : float
            End of the run (T; unused: the law is one sinusoid).

        Returns
        -------
        PackedLaw
        """
        return PackedLaw(LAW_PRESCRIBED, prescribed=(self.offset, self.amplitude, self.frequency, self.phase))


@dataclass(frozen=True)
class NoControl:
    """The internal variable is held fixed at its initial value (its rate is zero).

    Examples
    --------
    >>> from headway import NoControl
    >>> law = NoControl()
    >>> law.name, law.feedback, law.breakpoints(0.0, 10.0)
    ('none', False, [])
    """

    name = "none"
    feedback = False
    n_states = 0

    def breakpoints(self, t0: float, t1: float) -> list[float]:
        """None: the law is smooth in time.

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
        """None.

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

    def pack(self, t_final: float) -> PackedLaw:
        """The law for the compiled cart batch.

        Parameters
        ----------
        t_final : float
            End of the run (T; unused).

        Returns
        -------
        PackedLaw
        """
        return PackedLaw(LAW_NONE)


#: The laws by their scenario name (``control.law``).
LAWS = {cls.name: cls for cls in (Proportional, PID, Gait, Waypoints, Steering, Prescribed, NoControl)}

"""Control laws for the single internal degree of freedom.

Both vehicles are driven through one scalar input: the cart through the lateral acceleration c''
of its mass, the foil through its camber rate. The laws here are vehicle-agnostic:

* :class:`Proportional`: input = sign * kp(t) * (theta - theta_desired(t)), the paper's law (3)
  with ``sign = +1``. ``kp`` and ``theta_desired`` are piecewise-constant :class:`Schedule` s.
* :class:`PID`: input = sign * (kp(t) e + ki * integral of e dt + kd * de/dt), e = theta -
  theta_desired(t); de/dt is the heading rate (the setpoint is piecewise constant).
* :class:`Prescribed`: the internal variable follows
  ``offset + amplitude * sin(frequency * t + phase)`` (frequency in rad per time unit).
* :class:`NoControl`: the internal variable is frozen.
* :class:`Waypoints`: the P (or PID) law on a desired heading that line-of-sight guidance
  (:mod:`headway.control.guidance`) recomputes from the position at every controller tick.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from .guidance import LineOfSight
from .schedules import Schedule

__all__ = ["Proportional", "PID", "Prescribed", "NoControl", "Waypoints"]


@dataclass(frozen=True)
class Proportional:
    """Proportional heading feedback: input = sign * kp(t) * (theta - theta_desired(t)).

    Parameters
    ----------
    kp : Schedule
        Gain (input units per radian).
    heading : Schedule
        Desired heading theta_desired (rad, counter-clockwise from the lab x axis).
    sign : float
        +1 (the paper's law) or -1.
    """

    kp: Schedule
    heading: Schedule
    sign: float = 1.0

    name = "proportional"

    def error(self, t: float, theta: float) -> float:
        """Heading error theta - theta_desired(t) (rad)."""
        return theta - self.heading(t)

    def input(self, t: float, theta: float) -> float:
        """The input (c'' for the cart, ds/dt for the foil) at time ``t`` and heading ``theta``."""
        return self.sign * self.kp(t) * (theta - self.heading(t))

    def breakpoints(self, t0: float, t1: float) -> list[float]:
        """Times in (t0, t1) where the gain or the setpoint jumps."""
        return sorted(set(self.kp.breakpoints(t0, t1)) | set(self.heading.breakpoints(t0, t1)))


@dataclass(frozen=True)
class PID(Proportional):
    """PID heading feedback: input = sign * (kp(t) e + ki int_0^t e dt + kd de/dt), e = theta - theta_d.

    Parameters
    ----------
    kp : Schedule
        Proportional gain (input units per rad).
    heading : Schedule
        Desired heading (rad).
    sign : float
        +1 or -1, as for :class:`Proportional`.
    ki : float
        Integral gain (input units per rad per time); the integral starts at 0.
    kd : float
        Derivative gain (input units per rad/time), acting on the heading rate: it adds damping
        that does not depend on the vehicle's speed.
    """

    ki: float = 0.0
    kd: float = 0.0

    name = "pid"

    def input_pid(self, t: float, theta: float, integral: float, theta_dot: float) -> float:
        """The input for heading ``theta``, error integral ``integral`` (rad T) and rate ``theta_dot``."""
        e = theta - self.heading(t)
        return self.sign * (self.kp(t) * e + self.ki * integral + self.kd * theta_dot)


@dataclass(frozen=True)
class Prescribed:
    """Prescribed motion of the internal variable q(t) = offset + amplitude sin(frequency t + phase)."""

    offset: float = 0.0
    amplitude: float = 0.0
    frequency: float = 1.0
    phase: float = 0.0

    name = "prescribed"

    def value(self, t: float) -> float:
        """q(t)."""
        return self.offset + self.amplitude * math.sin(self.frequency * t + self.phase)

    def rate(self, t: float) -> float:
        """dq/dt at ``t``."""
        return self.amplitude * self.frequency * math.cos(self.frequency * t + self.phase)

    def acceleration(self, t: float) -> float:
        """d^2q/dt^2 at ``t``."""
        return -self.amplitude * self.frequency**2 * math.sin(self.frequency * t + self.phase)

    def breakpoints(self, t0: float, t1: float) -> list[float]:
        """None: the law is smooth in time."""
        return []


@dataclass(frozen=True)
class NoControl:
    """The internal variable is held fixed."""

    name = "none"

    def breakpoints(self, t0: float, t1: float) -> list[float]:
        """None: the law is smooth in time."""
        return []


@dataclass(frozen=True)
class Waypoints:
    """Waypoint following: heading feedback on a line-of-sight heading updated at controller ticks.

    At every tick ``t = n tick`` the guidance is evaluated at the vehicle's position and heading
    (it also advances the waypoint index); the desired heading it returns is held until the next
    tick (a sampled-data controller, zero-order hold), so the ticks are integration boundaries.
    Between ticks the input is the PID law of :class:`PID` on that heading:
    ``sign * (kp(t) e + ki int e dt + kd theta')``, ``e = theta - theta_desired``.

    Parameters
    ----------
    guidance : LineOfSight
        The waypoints, acceptance radius and lookahead (lab frame, L).
    kp : Schedule
        Proportional gain (input units per rad).
    sign : float
        +1 or -1, as for :class:`Proportional`.
    ki, kd : float
        Integral (per rad per time) and derivative (per rad/time) gains; 0 gives the P law.
    tick : float or None
        Controller tick (T), > 0; ``None``: the simulation's default (cart: 1/40 of the period of
        the linearised heading oscillation, which scales with the gain like the time-rescaling
        symmetry does; foil: the time step).
    stop_when_done : bool
        End the run (status ``"completed"``) at the first tick after the last waypoint is reached.
    """

    guidance: LineOfSight
    kp: Schedule
    sign: float = 1.0
    ki: float = 0.0
    kd: float = 0.0
    tick: float | None = None
    stop_when_done: bool = True

    name = "waypoints"

    def __post_init__(self):
        if self.tick is not None and not self.tick > 0:
            raise ValueError(f"tick must be > 0, got {self.tick!r}")

    def ticks(self, t0: float, t1: float) -> list[float]:
        """Controller ticks strictly inside ``(t0, t1)``."""
        n0 = math.floor(t0 / self.tick) + 1
        out = []
        n = n0
        while n * self.tick < t1 - 1e-12 * max(1.0, abs(t1)):
            if n * self.tick > t0 + 1e-12 * max(1.0, abs(t0)):
                out.append(n * self.tick)
            n += 1
        return out

    def is_tick(self, t: float) -> bool:
        """Whether ``t`` is a controller tick (to round-off)."""
        q = t / self.tick
        return abs(q - round(q)) <= 1e-9 * max(1.0, abs(q))

    def breakpoints(self, t0: float, t1: float) -> list[float]:
        """Gain steps and controller ticks in ``(t0, t1)``: the integration boundaries."""
        return sorted(set(self.kp.breakpoints(t0, t1)) | set(self.ticks(t0, t1)))

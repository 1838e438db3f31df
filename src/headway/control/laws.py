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
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from .schedules import Schedule

__all__ = ["Proportional", "PID", "Prescribed", "NoControl"]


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
        return self.offset + self.amplitude * math.sin(self.frequency * t + self.phase)

    def rate(self, t: float) -> float:
        return self.amplitude * self.frequency * math.cos(self.frequency * t + self.phase)

    def acceleration(self, t: float) -> float:
        return -self.amplitude * self.frequency**2 * math.sin(self.frequency * t + self.phase)

    def breakpoints(self, t0: float, t1: float) -> list[float]:
        return []


@dataclass(frozen=True)
class NoControl:
    """The internal variable is held fixed."""

    name = "none"

    def breakpoints(self, t0: float, t1: float) -> list[float]:
        return []

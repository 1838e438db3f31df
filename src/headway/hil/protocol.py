"""What flows through a hardware-in-the-loop run: poses in, actuator commands out, and the clock.

A motion-capture system (the paper's Fig. 6: cameras along a pool, a PC steering the robot by
radio) gives poses; the robot's actuator takes commands. headway has neither here, so both ends
are protocols with simulated and replayed implementations (:mod:`headway.hil.sources`,
:mod:`headway.hil.sinks`), and :class:`~headway.hil.loop.ControlLoop` joins them through a
control law.

Conventions: a :class:`Pose` is the vehicle's reference point ``(x, y)`` (L, lab frame; the
cart's centre of mass) and heading ``theta`` (rad, counter-clockwise from the lab x axis to the
vehicle's forward axis), stamped with the time ``t`` (T) at which it was measured. A
:class:`Command` is the input of the vehicle (the cart: the mass's lateral acceleration c'',
L/T^2, positive to the cart's left) stamped with the time it was sent. Times are those of the
run's :class:`Clock`: simulated time (deterministic) or the wall clock (seconds since the
clock was made).
"""
from __future__ import annotations

import time
from typing import NamedTuple, Protocol, runtime_checkable

__all__ = ["Pose", "Command", "PoseSource", "ActuatorSink", "Clock", "SimulatedClock", "WallClock"]


class Pose(NamedTuple):
    """One measured pose.

    Parameters
    ----------
    t : float
        Time of the measurement (T, the run's clock), not of its arrival.
    x, y : float
        Lab position of the vehicle's reference point (L).
    theta : float
        Heading (rad), counter-clockwise from the lab x axis; a source may wrap it to (-pi, pi].
    """

    t: float
    x: float
    y: float
    theta: float


class Command(NamedTuple):
    """One actuator command.

    Parameters
    ----------
    t : float
        Time the command was sent (T, the run's clock).
    command : float
        The vehicle's input (the cart: c'', L/T^2).
    seq : int
        Sequence number, 0, 1, 2, ... in the order sent (a receiver detects loss and reordering).
    stop : bool
        The watchdog's or the loop's final stop: the actuator is to hold (``command`` is the
        loop's ``stop_command``).
    """

    t: float
    command: float
    seq: int
    stop: bool = False


@runtime_checkable
class PoseSource(Protocol):
    """Where poses come from: motion capture, a replayed file or a simulated plant.

    ``read()`` returns the oldest pose not yet delivered that is available now, or ``None`` when
    none is; it never blocks. The loop calls it until ``None`` at every tick.
    """

    def read(self) -> Pose | None:
        """The next available pose, or ``None``."""


@runtime_checkable
class ActuatorSink(Protocol):
    """Where commands go: the actuator's link, a recording, a simulated plant.

    ``send(command)`` takes one :class:`Command` and never blocks for long; ``close()`` releases
    what the sink holds (sockets).
    """

    def send(self, command: Command) -> None:
        """Deliver one command.

        Parameters
        ----------
        command : Command
        """

    def close(self) -> None:
        """Release the sink's resources."""


@runtime_checkable
class Clock(Protocol):
    """The time of a run: ``now()`` (T) and ``sleep_until(t)`` (returns at once when ``t`` has passed)."""

    def now(self) -> float:
        """The current time (T)."""

    def sleep_until(self, t: float) -> None:
        """Wait until ``now() >= t``.

        Parameters
        ----------
        t : float
            The time to wait for (T).
        """


class SimulatedClock:
    """Simulated time: ``sleep_until`` jumps to the time asked, so a run is deterministic and instant.

    Parameters
    ----------
    t0 : float
        Starting time (T).
    """

    def __init__(self, t0: float = 0.0):
        self.t = float(t0)

    def now(self) -> float:
        """The simulated time (T)."""
        return self.t

    def sleep_until(self, t: float) -> None:
        """Advance the time to ``t`` (never backwards).

        Parameters
        ----------
        t : float
            The time (T).
        """
        if t > self.t:
            self.t = float(t)


class WallClock:
    """The wall clock: seconds of :func:`time.monotonic` since the clock was made."""

    def __init__(self):
        self._start = time.monotonic()

    def now(self) -> float:
        """Seconds since the clock was made."""
        return time.monotonic() - self._start

    def sleep_until(self, t: float) -> None:
        """Sleep until ``now() >= t`` (at once when it has passed).

        Parameters
        ----------
        t : float
            Seconds since the clock was made.
        """
        while True:
            wait = t - self.now()
            if wait <= 0:
                return
            time.sleep(wait)

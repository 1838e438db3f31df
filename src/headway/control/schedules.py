"""Piecewise-constant schedules of setpoints and gains.

A schedule is a list of ``(time, value)`` breakpoints with strictly increasing times; its value at
time ``t`` is the value of the last breakpoint whose time is ``<= t``. Before the first breakpoint
the first value holds (so ``[[5.0, 1.4]]`` means 1.4 from the start). Each breakpoint after the
first is a discontinuity, and simulations treat it as an explicit integration boundary.
"""
from __future__ import annotations

import math
from bisect import bisect_right
from dataclasses import dataclass

from ..validation import ParameterError, check_number

__all__ = ["Schedule", "as_schedule"]


@dataclass(frozen=True)
class Schedule:
    """A piecewise-constant function of time.

    Parameters
    ----------
    times : tuple of float
        Breakpoint times, strictly increasing (time units of the model).
    values : tuple of float
        Value from each breakpoint on.
    """

    times: tuple[float, ...]
    values: tuple[float, ...]

    def __post_init__(self):
        if len(self.times) == 0 or len(self.times) != len(self.values):
            raise ValueError("a schedule needs at least one (time, value) pair")
        for t, v in zip(self.times, self.values):
            if not (math.isfinite(t) and math.isfinite(v)):
                raise ValueError(f"schedule entries must be finite, got ({t}, {v})")
        for t0, t1 in zip(self.times, self.times[1:]):
            if not t1 > t0:
                raise ValueError(f"schedule times must be strictly increasing, got {t0} then {t1}")

    @classmethod
    def constant(cls, value: float) -> "Schedule":
        """A schedule with one value for all time.

        Parameters
        ----------
        value : float

        Returns
        -------
        Schedule
        """
        return cls((0.0,), (float(value),))

    @classmethod
    def from_pairs(cls, pairs) -> "Schedule":
        """Build from ``[[t0, v0], [t1, v1], ...]``.

        Parameters
        ----------
        pairs : iterable of (float, float)
            ``(time, value)`` breakpoints, times strictly increasing.

        Returns
        -------
        Schedule
        """
        pairs = list(pairs)
        return cls(tuple(float(p[0]) for p in pairs), tuple(float(p[1]) for p in pairs))

    def __call__(self, t: float) -> float:
        i = bisect_right(self.times, t) - 1
        return self.values[max(i, 0)]

    def breakpoints(self, t_start: float, t_end: float) -> list[float]:
        """Times strictly inside ``(t_start, t_end)`` at which the value changes.

        Parameters
        ----------
        t_start, t_end : float
            The interval (T).

        Returns
        -------
        list of float
            Breakpoint times, increasing (a breakpoint repeating the previous value is left out).
        """
        out = []
        for t, v_prev, v in zip(self.times[1:], self.values, self.values[1:]):
            if t_start < t < t_end and v != v_prev:
                out.append(t)
        return out

    def to_pairs(self) -> list[list[float]]:
        """The schedule as ``[[t0, v0], ...]`` (the scenario-file form)."""
        return [[t, v] for t, v in zip(self.times, self.values)]

    def is_constant(self) -> bool:
        """Whether every breakpoint holds the same value."""
        return len(set(self.values)) == 1


def as_schedule(value, name: str, *, positive: bool = False) -> Schedule:
    """A :class:`Schedule` from a number, a Schedule or ``[[t0, v0], [t1, v1], ...]``.

    Raises :class:`~headway.validation.ParameterError` (a ``ValueError``) naming ``name``.

    Parameters
    ----------
    value : number, Schedule or sequence of (time, value)
        The schedule or what it is built from.
    name : str
        The parameter's name, for the error.
    positive : bool
        Require every value to be > 0.

    Returns
    -------
    Schedule
    """
    if isinstance(value, Schedule):
        sched = value
    elif isinstance(value, (int, float)) and not isinstance(value, bool):
        sched = Schedule.constant(check_number(name, value))
    else:
        try:
            sched = Schedule.from_pairs(value)
        except (TypeError, ValueError, IndexError) as exc:
            raise ParameterError(name, value, "must be a number, a Schedule or [[time, value], ...] "
                                 f"with strictly increasing times ({exc})") from None
    if positive and not all(v > 0 for v in sched.values):
        raise ParameterError(name, value, "must be > 0")
    return sched

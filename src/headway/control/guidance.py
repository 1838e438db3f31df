"""Waypoint guidance: line-of-sight headings along a polyline of waypoints.

Pure functions of the vehicle's position and heading; a simulation evaluates them at controller
ticks (explicit integration boundaries) and holds the desired heading between ticks.

For the leg from waypoint ``P_k`` to ``P_{k+1}`` with path angle
``alpha = atan2(y_{k+1} - y_k, x_{k+1} - x_k)``, the cross-track error (positive to the left of the
leg, lab frame) is

    e = -(x - x_k) sin(alpha) + (y - y_k) cos(alpha)

and the line-of-sight law (Fossen, *Handbook of Marine Craft Hydrodynamics and Motion Control*,
lookahead-based steering) asks for

    theta_d = alpha - atan(e / lookahead)

so the vehicle converges on the leg from either side. The leg advances when the vehicle comes
within ``acceptance_radius`` of ``P_{k+1}``. The first leg starts at the vehicle's initial
position. Angles in rad, counter-clockwise from the lab x axis; ``theta_d`` is returned on the
branch nearest the current heading, so a schedule built from it never jumps by 2 pi.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["LineOfSight", "GuidanceOutput", "nearest_branch"]


def nearest_branch(angle: float, reference: float) -> float:
    """``angle + 2 pi n`` closest to ``reference``.

    Parameters
    ----------
    angle, reference : float
        Angles (rad).

    Returns
    -------
    float
        The angle on the branch within pi of ``reference`` (rad).
    """
    return reference + math.remainder(angle - reference, 2.0 * math.pi)


@dataclass(frozen=True)
class GuidanceOutput:
    """Desired heading (rad), the index of the waypoint being steered to, cross-track error (L).

    Parameters
    ----------
    theta_desired : float
        Line-of-sight heading (rad, counter-clockwise from the lab x axis), on the branch nearest
        the vehicle's heading.
    waypoint_index : int
        Waypoint steered to (``len(waypoints)`` once all are reached).
    cross_track_error : float
        Signed distance from the leg (L, positive to the left of it; 0 once done).
    done : bool
        Every waypoint has been reached.
    """

    theta_desired: float
    waypoint_index: int
    cross_track_error: float
    done: bool


@dataclass(frozen=True)
class LineOfSight:
    """Line-of-sight guidance through ``waypoints`` in order.

    Parameters
    ----------
    waypoints : sequence of (x, y)
        Lab positions (L), visited in order.
    acceptance_radius : float
        A waypoint counts as reached within this distance (L), > 0.
    lookahead : float
        Lookahead distance of the line-of-sight law (L), > 0: small values turn onto the leg
        sharply, large ones gently.
    start : (x, y), optional
        Start of the first leg; ``None`` (the default): the vehicle's initial position, filled in
        by the simulation (:meth:`starting_at`).
    """

    waypoints: tuple[tuple[float, float], ...]
    acceptance_radius: float
    lookahead: float
    start: tuple[float, float] | None = None

    def starting_at(self, x: float, y: float) -> "LineOfSight":
        """This guidance with the first leg starting at (x, y) unless a start was given.

        Parameters
        ----------
        x, y : float
            The vehicle's initial position (lab frame, L).

        Returns
        -------
        LineOfSight
            ``self`` if it has a start, else a copy starting at ``(x, y)``.
        """
        if self.start is not None:
            return self
        return LineOfSight(self.waypoints, self.acceptance_radius, self.lookahead, (float(x), float(y)))

    def __post_init__(self):
        if not self.waypoints:
            raise ValueError("waypoints must hold at least one point")
        if not self.acceptance_radius > 0 or not self.lookahead > 0:
            raise ValueError("acceptance_radius and lookahead must be > 0")

    def _leg(self, index: int):
        a = (self.start or (0.0, 0.0)) if index == 0 else self.waypoints[index - 1]
        return a, self.waypoints[index]

    def advance(self, index: int, x: float, y: float) -> int:
        """The waypoint index after skipping every waypoint already within the acceptance radius.

        Parameters
        ----------
        index : int
            Waypoint steered to so far.
        x, y : float
            The vehicle's position (lab frame, L).

        Returns
        -------
        int
            The first waypoint from ``index`` on farther than ``acceptance_radius`` (``len(waypoints)``
            when none is).
        """
        while index < len(self.waypoints):
            wx, wy = self.waypoints[index]
            if math.hypot(x - wx, y - wy) > self.acceptance_radius:
                break
            index += 1
        return index

    def cross_track(self, index: int, x: float, y: float) -> float:
        """Signed distance (L) of (x, y) from leg ``index`` (positive to the left); 0 once done.

        Parameters
        ----------
        index : int
            The leg, ending at waypoint ``index``.
        x, y : float
            The position (lab frame, L).

        Returns
        -------
        float
            Cross-track error (L).
        """
        if index >= len(self.waypoints):
            return 0.0
        (ax, ay), (bx, by) = self._leg(index)
        if (bx, by) == (ax, ay):
            return 0.0
        alpha = math.atan2(by - ay, bx - ax)
        return -(x - ax) * math.sin(alpha) + (y - ay) * math.cos(alpha)

    def __call__(self, index: int, x: float, y: float, theta: float) -> GuidanceOutput:
        """Guidance at position (x, y) and heading ``theta`` while steering to waypoint ``index``."""
        index = self.advance(index, x, y)
        if index >= len(self.waypoints):
            # mission complete: hold the last leg's direction
            (ax, ay), (bx, by) = self._leg(len(self.waypoints) - 1)
            alpha = math.atan2(by - ay, bx - ax) if (bx, by) != (ax, ay) else theta
            return GuidanceOutput(nearest_branch(alpha, theta), index, 0.0, True)
        (ax, ay), (bx, by) = self._leg(index)
        if math.hypot(bx - ax, by - ay) == 0.0:
            alpha = math.atan2(by - y, bx - x)
            e = 0.0
        else:
            alpha = math.atan2(by - ay, bx - ax)
            e = -(x - ax) * math.sin(alpha) + (y - ay) * math.cos(alpha)
        theta_d = alpha - math.atan(e / self.lookahead)
        return GuidanceOutput(nearest_branch(theta_d, theta), index, e, False)

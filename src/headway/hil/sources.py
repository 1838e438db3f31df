"""Pose sources without hardware: a replayed recording, and the cart simulated as a plant.

* :class:`ReplaySource` gives back recorded poses when the clock reaches the time they arrived
  (a :class:`~headway.hil.log.LoopLog`: exactly when the recorded loop read them) or were
  measured (a ``t,x,y,theta`` CSV file: :func:`write_pose_csv` writes one);
* :class:`SimulatedCart` is the cart of :mod:`headway.models.cart` as the loop's plant: it is
  both the :class:`~headway.hil.protocol.PoseSource` and the
  :class:`~headway.hil.protocol.ActuatorSink` of the loop. It holds each command until the next
  (a zero-order hold of c''), integrates the reduced equations between commands and samples,
  and measures its pose with optional Gaussian noise and a latency of a whole number of samples.
"""
from __future__ import annotations

import csv
import math
from collections import deque
from pathlib import Path

import numpy as np

from ..models.cart import CartParameters, state_derivative, state_from_velocities
from ..simulation.cart import CartInitial
from ..simulation.integrate import integrate_segments
from ..validation import check_number
from .log import LoopLog
from .protocol import Command, Pose, SimulatedClock

__all__ = ["ReplaySource", "SimulatedCart", "write_pose_csv", "read_pose_csv"]

_CSV_FIELDS = ("t", "x", "y", "theta")


def write_pose_csv(path, poses) -> Path:
    """Write poses as a ``t,x,y,theta`` CSV file (header line; numbers that read back exactly).

    Parameters
    ----------
    path : str or Path
        The file.
    poses : iterable of Pose or of (t, x, y, theta)
        Times in T, positions in L (lab frame), headings in rad.

    Returns
    -------
    pathlib.Path
        The file written.
    """
    path = Path(path)
    with path.open("w", newline="", encoding="utf-8") as f:
        w = csv.writer(f)
        w.writerow(_CSV_FIELDS)
        for p in poses:
            w.writerow([repr(float(v)) for v in p])
    return path


def read_pose_csv(path) -> list[Pose]:
    """The poses of a CSV file with columns ``t, x, y, theta`` (by name; others are ignored).

    Raises ``ValueError`` naming the missing columns.

    Parameters
    ----------
    path : str or os.PathLike

    Returns
    -------
    list of Pose
    """
    path = Path(path)
    with path.open(newline="", encoding="utf-8") as f:
        rows = csv.DictReader(f)
        missing = [k for k in _CSV_FIELDS if k not in (rows.fieldnames or ())]
        if missing:
            raise ValueError(f"{path}: columns {missing} missing (need {', '.join(_CSV_FIELDS)})")
        return [Pose(*(float(r[k]) for k in _CSV_FIELDS)) for r in rows]


class ReplaySource:
    """Recorded poses, each given back once the clock reaches its arrival time.

    Parameters
    ----------
    poses : sequence of Pose or of (t, x, y, theta)
        In the order they arrived.
    arrivals : sequence of float, optional
        Clock time each pose became available (T), non-decreasing; default: its measurement
        time ``t`` (no latency).
    clock : Clock, optional
        The run's clock; default a :class:`~headway.hil.protocol.SimulatedClock` at the first
        arrival (the loop then runs on it).

    Notes
    -----
    ``read()`` returns the next pose whose arrival time has passed (``<= clock.now()``), else
    ``None``; :attr:`exhausted` is true once every pose was given.
    """

    def __init__(self, poses, arrivals=None, *, clock=None):
        self.poses = [Pose(*(float(v) for v in p)) for p in poses]
        self.arrivals = [p.t for p in self.poses] if arrivals is None else [float(a) for a in arrivals]
        if len(self.arrivals) != len(self.poses):
            raise ValueError(f"{len(self.arrivals)} arrival times for {len(self.poses)} poses")
        if any(b < a for a, b in zip(self.arrivals, self.arrivals[1:])):
            raise ValueError("arrival times must be non-decreasing")
        self.clock = clock if clock is not None else SimulatedClock(self.arrivals[0] if self.arrivals else 0.0)
        self._next = 0

    @classmethod
    def from_csv(cls, path, *, clock=None) -> "ReplaySource":
        """Replay a ``t,x,y,theta`` CSV file, each pose available at its own time ``t``.

        Parameters
        ----------
        path : str or os.PathLike
            The file (:func:`read_pose_csv`).
        clock : Clock, optional
            As for :class:`ReplaySource`.

        Returns
        -------
        ReplaySource
        """
        return cls(read_pose_csv(path), clock=clock)

    @classmethod
    def from_log(cls, log, *, clock=None) -> "ReplaySource":
        """Replay the poses of a :class:`~headway.hil.log.LoopLog` (or its JSON-lines file) at the
        times the recorded loop read them.

        Parameters
        ----------
        log : LoopLog or str or os.PathLike
            The log, or its file.
        clock : Clock, optional
            Default: a :class:`~headway.hil.protocol.SimulatedClock` at the log's ``t_start``.

        Returns
        -------
        ReplaySource
        """
        if not isinstance(log, LoopLog):
            log = LoopLog.from_jsonl(log)
        src = cls([p for _, p in log.poses], [a for a, _ in log.poses],
                  clock=clock if clock is not None else SimulatedClock(log.t_start))
        return src

    @property
    def exhausted(self) -> bool:
        """Whether every pose has been given."""
        return self._next >= len(self.poses)

    def read(self) -> Pose | None:
        """The next pose that has arrived by now, or ``None``."""
        i = self._next
        if i < len(self.poses) and self.arrivals[i] <= self.clock.now():
            self._next = i + 1
            return self.poses[i]
        return None


class SimulatedCart:
    """The cart as a plant: zero-order hold of c'', reduced equations, sampled noisy poses.

    The plant's state ``(x, y, theta, p1, p2, c, c')`` (:mod:`headway.models.cart`) advances with
    the command received last held constant (c'' = 0 before the first), integrated by
    :func:`~headway.simulation.integrate.integrate_segments` (DOP853) from each command or sample
    to the next, so a run whose commands change only at the loop's ticks is the exact sampled-data
    system.

    Parameters
    ----------
    params : CartParameters, optional
        The cart (default :class:`~headway.models.cart.CartParameters`).
    initial : CartInitial, optional
        Initial pose, velocities and mass offset (``c`` a number); default at rest at the origin.
    clock : Clock, optional
        The run's clock, shared with the loop; default a new
        :class:`~headway.hil.protocol.SimulatedClock` at 0.
    position_noise : float
        Standard deviation of the Gaussian noise added to x and to y of each pose (L), >= 0.
    heading_noise : float
        Standard deviation of the noise added to theta (rad), >= 0.
    seed : int, optional
        Seed of the noise (``numpy.random.default_rng``): equal seeds give equal runs.
    latency : int
        Poses are delivered ``latency`` samples late (>= 0): the pose measured at one sample is
        read once ``latency`` more samples have been taken.
    sample_dt : float, optional
        Sampling interval of the pose (T): samples at ``t0 + n sample_dt``. Default ``None``: one
        sample at every read at a new clock time (so, with the loop, one per tick); needs a
        simulated clock.
    wrap_heading : bool
        Report theta wrapped to [-pi, pi), as motion capture does (the loop unwraps it).
    rtol, atol : float
        Integration tolerances.

    Notes
    -----
    Attributes: :attr:`samples` (the true, noise-free pose of every sample, in order),
    :attr:`received` (every command received), :attr:`state` and :attr:`t` (the plant now).
    """

    def __init__(self, params: CartParameters | None = None, initial: CartInitial | None = None, *, clock=None,
                 position_noise: float = 0.0, heading_noise: float = 0.0, seed: int | None = None,
                 latency: int = 0, sample_dt: float | None = None, wrap_heading: bool = False,
                 rtol: float = 1e-11, atol: float = 1e-12):
        self.params = params if params is not None else CartParameters()
        init = initial if initial is not None else CartInitial()
        if isinstance(init.c, str):
            raise ValueError('the plant needs a number for initial.c (not "auto")')
        self.clock = clock if clock is not None else SimulatedClock()
        if sample_dt is None and not isinstance(self.clock, SimulatedClock):
            raise ValueError("sample_dt is needed with a clock other than SimulatedClock (one sample per read "
                             "would sample at every read)")
        if sample_dt is not None:
            check_number("sample_dt", sample_dt, minimum=0.0, strict=True)
        check_number("position_noise", position_noise, minimum=0.0)
        check_number("heading_noise", heading_noise, minimum=0.0)
        if not (isinstance(latency, int) and latency >= 0):
            raise ValueError(f"latency must be an integer number of samples >= 0, got {latency!r}")
        p = self.params
        self._y = state_from_velocities(p, init.x, init.y, init.theta, init.u, init.omega, float(init.c), init.c_dot)
        self._t = self._t0 = float(self.clock.now())
        self._hold = 0.0
        self._sigma = np.array([position_noise, position_noise, heading_noise], dtype=float)
        self._rng = np.random.default_rng(seed)
        self._latency = latency
        self._sample_dt = sample_dt
        self._n_samples = 0
        self._wrap = bool(wrap_heading)
        self._queue: deque[Pose] = deque()
        self._tol = (float(rtol), float(atol))
        self.samples: list[Pose] = []
        self.received: list[Command] = []

    # ------------------------------------------------------------------ the plant
    @property
    def t(self) -> float:
        """Time the plant has been integrated to (T)."""
        return self._t

    @property
    def state(self) -> np.ndarray:
        """The state ``(x, y, theta, p1, p2, c, c')`` at :attr:`t` (a copy)."""
        return self._y.copy()

    @property
    def command(self) -> float:
        """The c'' held now (L/T^2)."""
        return self._hold

    def _advance(self, t: float) -> None:
        if t <= self._t:
            return
        p, u = self.params, self._hold

        def rhs_for(t0, y0):
            return lambda tt, y: state_derivative(p, y, u)

        res = integrate_segments(rhs_for, self._y, np.array([self._t, t]), rtol=self._tol[0], atol=self._tol[1])
        if res.status != "completed":
            raise RuntimeError(f"the plant's integration stopped at t = {res.t[-1]:g}: {res.stop}")
        self._y = np.array(res.y[-1], dtype=float)
        self._t = float(t)

    def _sample(self, t: float) -> None:
        self._advance(t)
        x, y, th = (float(v) for v in self._y[:3])
        self.samples.append(Pose(self._t, x, y, th))
        dx, dy, dth = self._rng.standard_normal(3) * self._sigma
        th_meas = th + dth
        if self._wrap:
            th_meas = (th_meas + math.pi) % (2.0 * math.pi) - math.pi
        self._queue.append(Pose(self._t, x + dx, y + dy, th_meas))
        self._n_samples += 1

    def _take_due_samples(self, now: float) -> None:
        if self._sample_dt is None:
            if not self.samples or now > self.samples[-1].t:
                self._sample(max(now, self._t))
            return
        while True:
            ts = self._t0 + self._n_samples * self._sample_dt
            if ts > now:
                return
            self._sample(max(ts, self._t))

    # ------------------------------------------------------------------ PoseSource
    def read(self) -> Pose | None:
        """The pose measured ``latency`` samples ago, if one is due and not yet read, else ``None``."""
        self._take_due_samples(self.clock.now())
        if len(self._queue) > self._latency:
            return self._queue.popleft()
        return None

    # ------------------------------------------------------------------ ActuatorSink
    def send(self, command: Command) -> None:
        """Hold ``command.command`` as c'' from ``command.t`` on (the plant advances to it first).

        Parameters
        ----------
        command : Command
            ``command`` in L/T^2.
        """
        t = float(command.t)
        if self._sample_dt is not None:
            self._take_due_samples(t)
        self._advance(t)
        self._hold = float(command.command)
        self.received.append(command)

    def close(self) -> None:
        """Nothing to release."""

"""The record of one control-loop run, and its file: JSON lines that replay bit for bit.

A :class:`LoopLog` holds every pose the loop received with the clock time it arrived, every
command it sent, and one :class:`TickRecord` per tick at which it commanded (the pose used,
the heading-rate estimate, the latency). :meth:`LoopLog.to_jsonl` writes it as JSON lines
(numbers as Python writes them, the shortest text that reads back as the same float), and
:meth:`LoopLog.from_jsonl` reads it back equal, so a replay from the file
(:meth:`headway.hil.sources.ReplaySource.from_log`) feeds a new loop exactly what the recorded
one got.

The file: a first line ``{"type": "header", "rate_hz", "watchdog_s", "t_start", "law"}``,
then ``{"type": "pose", "arrival", "t", "x", "y", "theta"}`` lines, ``{"type": "command", "t",
"command", "seq", "stop"}`` lines, ``{"type": "tick", ...}`` lines (the fields of
:class:`TickRecord`) and a last ``{"type": "end", "reason", "t_end"}`` line. Times in T, lengths
in L, angles in rad, as in :mod:`headway.hil.protocol`.
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import NamedTuple

import numpy as np

from .protocol import Command, Pose

__all__ = ["TickRecord", "LoopLog"]


class TickRecord(NamedTuple):
    """What the loop did at one tick at which it commanded.

    Parameters
    ----------
    tick : float
        Scheduled time of the tick, ``t_start + k / rate_hz`` (T).
    t_command : float
        Clock time the command was sent (T); equal to ``tick`` in simulated time.
    pose_t : float
        Measurement time of the pose the command used (the newest received, T).
    theta : float
        Its heading, unwrapped by the loop (rad).
    theta_rate : float
        The loop's heading-rate estimate (rad/T): the backward difference of the last two poses.
    xi : float
        The law's heading-error integral (rad T; 0 for laws without one).
    command : float
        The command sent (the cart: c'', L/T^2).
    latency : float
        ``t_command - pose_t`` (T): from the measurement to the command that answers it.
    """

    tick: float
    t_command: float
    pose_t: float
    theta: float
    theta_rate: float
    xi: float
    command: float
    latency: float


@dataclass
class LoopLog:
    """Everything one run of :class:`~headway.hil.loop.ControlLoop` received and sent.

    Parameters
    ----------
    rate_hz : float
        Control rate (ticks per unit of the clock's time).
    watchdog_s : float
        The watchdog's timeout (T).
    t_start : float
        Clock time of the first tick (T).
    law : str
        Name of the control law (``law.name``).
    poses : list of (float, Pose)
        ``(arrival, pose)``: each pose received, with the clock time of the tick that read it.
    commands : list of Command
        Every command sent, the final stop included.
    ticks : list of TickRecord
        One record per tick that sent a law's command (not the stop).
    reason : str
        Why the run ended: ``"duration"`` (its length was reached) or ``"watchdog"`` (no new pose
        for ``watchdog_s``).
    t_end : float
        Clock time the run ended, when the stop was sent (T).
    overruns : int
        Ticks begun more than one period late (the wall clock only; always 0 in simulated time).
    """

    rate_hz: float
    watchdog_s: float
    t_start: float
    law: str = ""
    poses: list = field(default_factory=list)
    commands: list = field(default_factory=list)
    ticks: list = field(default_factory=list)
    reason: str = ""
    t_end: float = math.nan
    overruns: int = 0

    @property
    def latencies(self) -> np.ndarray:
        """Latency of every law's command, pose time to command time (T)."""
        return np.array([r.latency for r in self.ticks], dtype=float)

    def latency_summary(self) -> dict:
        """``{"n", "mean", "max", "p95"}`` of :attr:`latencies` (T; NaN without ticks)."""
        lat = self.latencies
        if not lat.size:
            return {"n": 0, "mean": math.nan, "max": math.nan, "p95": math.nan}
        return {"n": int(lat.size), "mean": float(lat.mean()), "max": float(lat.max()),
                "p95": float(np.percentile(lat, 95))}

    def to_jsonl(self, path) -> Path:
        """Write the log as JSON lines (format in the module docstring).

        Parameters
        ----------
        path : str or os.PathLike

        Returns
        -------
        pathlib.Path
            The file written.
        """
        path = Path(path)
        lines = [{"type": "header", "rate_hz": self.rate_hz, "watchdog_s": self.watchdog_s,
                  "t_start": self.t_start, "law": self.law}]
        lines += [{"type": "pose", "arrival": a, **p._asdict()} for a, p in self.poses]
        lines += [{"type": "command", **c._asdict()} for c in self.commands]
        lines += [{"type": "tick", **r._asdict()} for r in self.ticks]
        lines.append({"type": "end", "reason": self.reason, "t_end": self.t_end, "overruns": self.overruns})
        with path.open("w", encoding="utf-8") as f:
            for line in lines:
                f.write(json.dumps(line) + "\n")
        return path

    @classmethod
    def from_jsonl(cls, path) -> "LoopLog":
        """Read a log written by :meth:`to_jsonl` (equal to the one written).

        Raises ``ValueError`` for a file without its header line or with an unknown line type.

        Parameters
        ----------
        path : str or os.PathLike

        Returns
        -------
        LoopLog
        """
        log = None
        with Path(path).open(encoding="utf-8") as f:
            for number, text in enumerate(f, 1):
                if not text.strip():
                    continue
                rec = json.loads(text)
                kind = rec.pop("type", None)
                if log is None:
                    if kind != "header":
                        raise ValueError(f"{path}: line {number} is not the header of a loop log")
                    log = cls(rec["rate_hz"], rec["watchdog_s"], rec["t_start"], rec.get("law", ""))
                elif kind == "pose":
                    log.poses.append((rec.pop("arrival"), Pose(**rec)))
                elif kind == "command":
                    log.commands.append(Command(**rec))
                elif kind == "tick":
                    log.ticks.append(TickRecord(**rec))
                elif kind == "end":
                    log.reason, log.t_end, log.overruns = rec["reason"], rec["t_end"], rec.get("overruns", 0)
                else:
                    raise ValueError(f"{path}: line {number} has an unknown type {kind!r}")
        if log is None:
            raise ValueError(f"{path}: empty, not a loop log")
        return log

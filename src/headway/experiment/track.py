"""A tracked planar pose: the record, the error of a bad file, and the plain ``t,x,y,theta`` CSV.

A :class:`Track` holds the pose of a vehicle in the plane at the times it was tracked, in the
units of the scenario it is compared with: ``t`` in the scenario's time unit (T), ``x``, ``y`` in
its length unit (L), ``theta`` in rad, counter-clockwise from the plane's x axis and unwrapped
(continuous, without jumps of 2 pi). The readers convert a file into it:
:func:`headway.experiment.motive.read_motive` (an OptiTrack Motive export, whose header states its
units) and :func:`read_plain` (a CSV whose columns are already in the scenario's units);
:func:`headway.experiment.read.read_track` tells them apart by the file's first cell.
"""
from __future__ import annotations

import csv
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

__all__ = ["Track", "TrackError", "read_plain", "write_plain", "cell_number", "csv_rows", "PLAIN_COLUMNS"]

#: The columns of a plain track file, in any order (other columns are ignored).
PLAIN_COLUMNS = ("t", "x", "y", "theta")


class TrackError(ValueError):
    """A track file that cannot be read, with where and what was expected.

    The four arguments are kept as attributes of the same names (``path`` as a str).

    Parameters
    ----------
    path : str or os.PathLike
        The file.
    problem : str
        What was found and what was expected.
    line, column : int or None
        1-based line and column of the offending cell (``None`` when the problem is not one cell).
    """

    def __init__(self, path, problem: str, line: int | None = None, column: int | None = None):
        self.path, self.line, self.column, self.problem = str(path), line, column, problem
        where = str(path)
        if line is not None:
            where += f", line {line}"
        if column is not None:
            where += f", column {column}"
        super().__init__(f"{where}: {problem}")

    def __reduce__(self):
        return (type(self), (self.path, self.problem, self.line, self.column))


@dataclass(frozen=True, eq=False)
class Track:
    """A vehicle's pose in the plane at the tracked times (scenario units).

    Parameters
    ----------
    t : array of float
        Times (T), strictly increasing.
    x, y : array of float
        Position of the tracked point in the plane (L): for the cart, its centre of mass.
    theta : array of float
        Heading (rad), counter-clockwise from the plane's x axis, unwrapped.
    source : str
        Where the track came from (a file name), for messages.
    frames : array of int, optional
        The motion-capture frame number of each sample.
    attrs : dict
        What the reader learnt about the file (its units, the body, the conventions used).
    """

    t: np.ndarray
    x: np.ndarray
    y: np.ndarray
    theta: np.ndarray
    source: str = ""
    frames: np.ndarray | None = None
    attrs: dict = field(default_factory=dict)

    def __post_init__(self):
        arrays = {}
        for name in ("t", "x", "y", "theta"):
            a = np.asarray(getattr(self, name), dtype=float)
            if a.ndim != 1:
                raise ValueError(f"Track.{name} must be one-dimensional, got shape {a.shape}")
            if not np.all(np.isfinite(a)):
                raise ValueError(f"Track.{name} holds values that are not finite")
            arrays[name] = a
        n = arrays["t"].size
        if n < 2:
            raise ValueError(f"a track needs at least 2 samples, got {n}")
        for name, a in arrays.items():
            if a.size != n:
                raise ValueError(f"Track.{name} has {a.size} samples, Track.t has {n}")
            object.__setattr__(self, name, a)
        if not np.all(np.diff(arrays["t"]) > 0):
            i = int(np.argmax(np.diff(arrays["t"]) <= 0))
            raise ValueError(f"Track.t must increase strictly: t[{i + 1}] = {arrays['t'][i + 1]!r} after "
                             f"t[{i}] = {arrays['t'][i]!r}")
        if self.frames is not None:
            object.__setattr__(self, "frames", np.asarray(self.frames, dtype=int))

    def __len__(self) -> int:
        return int(self.t.size)

    @property
    def duration(self) -> float:
        """Time from the first sample to the last (T)."""
        return float(self.t[-1] - self.t[0])

    @property
    def sampling_interval(self) -> float:
        """The median interval between samples (T)."""
        return float(np.median(np.diff(self.t)))


def cell_number(path, cell: str, line: int, column: int, name: str) -> float:
    """The number in a cell, or :class:`TrackError` naming its line, column and column name.

    Parameters
    ----------
    path : str or os.PathLike
        The file, for the error.
    cell : str
        The cell's text.
    line, column : int
        Its 1-based line and column.
    name : str
        The column's name.

    Returns
    -------
    float
        A finite number.
    """
    try:
        value = float(cell)
    except ValueError:
        raise TrackError(path, f"{name}: expected a number, found {cell!r}", line, column) from None
    if not math.isfinite(value):
        raise TrackError(path, f"{name}: expected a finite number, found {cell!r}", line, column)
    return value


def csv_rows(path) -> list[list[str]]:
    """The file's rows (csv), or :class:`TrackError` when it cannot be read as text.

    Parameters
    ----------
    path : str or os.PathLike

    Returns
    -------
    list of list of str
    """
    try:
        with open(path, newline="", encoding="utf-8-sig") as f:
            return list(csv.reader(f))
    except OSError as exc:
        raise TrackError(path, f"cannot be read ({exc.strerror or exc})") from None
    except UnicodeDecodeError as exc:
        raise TrackError(path, f"is not a text file (UTF-8): {exc.reason} at byte {exc.start}") from None
    except csv.Error as exc:
        raise TrackError(path, f"is not a CSV file ({exc})") from None


def read_plain(path) -> Track:
    """Read a plain track: a header row naming ``t, x, y, theta``, then one row per sample.

    The columns are in the scenario's units: ``t`` (T), ``x``, ``y`` (L) and ``theta`` (rad,
    counter-clockwise from the plane's x axis; it is unwrapped on reading). They may come in any
    order; other columns are ignored, as are empty lines and lines starting with ``#``.

    Parameters
    ----------
    path : str or os.PathLike
        The CSV file.

    Returns
    -------
    Track

    Raises
    ------
    TrackError
        The file cannot be read, a column is missing, or a cell is not a number (its line and column).
    """
    rows = csv_rows(path)
    body = [(i + 1, r) for i, r in enumerate(rows) if any(c.strip() for c in r) and not r[0].lstrip().startswith("#")]
    if not body:
        raise TrackError(path, "is empty: expected a header row t,x,y,theta and one row per sample")
    line, header = body[0]
    names = [c.strip().lower() for c in header]
    missing = [c for c in PLAIN_COLUMNS if c not in names]
    if missing:
        raise TrackError(path, f"the header row must name the columns {', '.join(PLAIN_COLUMNS)}: "
                         f"{', '.join(missing)} missing (found {', '.join(map(repr, header))})", line)
    col = {c: names.index(c) for c in PLAIN_COLUMNS}
    values: dict[str, list[float]] = {c: [] for c in PLAIN_COLUMNS}
    for line, row in body[1:]:
        for c, j in col.items():
            if j >= len(row) or not row[j].strip():
                raise TrackError(path, f"{c}: expected a number, found an empty cell", line, j + 1)
            values[c].append(cell_number(path, row[j], line, j + 1, c))
    if len(values["t"]) < 2:
        raise TrackError(path, f"holds {len(values['t'])} sample(s): a track needs at least 2")
    t = np.array(values["t"])
    bad = np.flatnonzero(np.diff(t) <= 0)
    if bad.size:
        i = int(bad[0]) + 1
        raise TrackError(path, f"t: the times must increase strictly, found {t[i]!r} after {t[i - 1]!r}",
                         body[i + 1][0], col["t"] + 1)
    return Track(t, np.array(values["x"]), np.array(values["y"]), np.unwrap(np.array(values["theta"])),
                 source=Path(path).name, attrs={"format": "plain"})


def write_plain(path, track: Track) -> Path:
    """Write ``track`` as a plain ``t,x,y,theta`` CSV (scenario units, 12 significant digits), atomically.

    Parameters
    ----------
    path : str or os.PathLike
        The file.
    track : Track

    Returns
    -------
    pathlib.Path
        The file written.
    """
    from ..simulation.files import atomic_write

    def writer(tmp):
        with open(tmp, "w", newline="", encoding="utf-8") as f:
            w = csv.writer(f)
            w.writerow(PLAIN_COLUMNS)
            for row in zip(track.t, track.x, track.y, track.theta):
                w.writerow([f"{v:.12g}" for v in row])

    return atomic_write(path, writer)

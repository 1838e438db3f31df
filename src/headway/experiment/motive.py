"""The CSV that OptiTrack Motive exports for a rigid body: read it as a planar track, write one.

The layout (Motive's export format 1.2x)::

    Format Version,1.23,Take Name,T,Capture Frame Rate,120.000000,...,Rotation Type,Quaternion,Length Units,Meters,Coordinate Space,Global
    (an empty row)
    ,Type,Rigid Body,Rigid Body,Rigid Body,Rigid Body,Rigid Body,Rigid Body,Rigid Body,Rigid Body
    ,Name,cart,cart,cart,cart,cart,cart,cart,cart
    ,ID,1,1,1,1,1,1,1,1
    ,,Rotation,Rotation,Rotation,Rotation,Position,Position,Position,Mean Marker Error
    Frame,Time (Seconds),X,Y,Z,W,X,Y,Z,
    0,0.000000,0.000000,0.382683,0.000000,0.923880,1.000000,0.050000,-2.000000,0.000150
    ...

The first row holds ``key, value`` pairs (``Rotation Type``: ``Quaternion`` or an Euler order
such as ``XYZ``; ``Length Units``: ``Meters``, ``Centimeters`` or ``Millimeters``); the rows
``Type``, ``Name``, ``ID`` (and ``Parent``, in some versions; the label may stand in the first or
the second column) say which asset and which quantity each column holds; the row above
``Frame, Time (Seconds)`` says ``Rotation`` or ``Position``, and that row the axis. Other assets
(markers, other rigid bodies) and columns (``Mean Marker Error``) are ignored. A frame where the
body was not tracked has empty cells: it is left out (the count is ``attrs["n_untracked"]``).

Conventions (``up`` and ``forward`` are parameters):

* Motive's frame is right-handed with **+Y up** by default (the ground plane is X-Z). The plane
  of the track is spanned by ``(e1, e2)`` with ``e1 x e2 = up``, so that counter-clockwise seen
  from above is the positive sense of ``theta``, as in headway: up ``"y"``: ``(x, y) = (X, -Z)``;
  up ``"z"`` (an export with the Z-up axis convention): ``(X, Y)``; up ``"x"``: ``(Y, Z)``.
  The position is projected orthogonally on the plane (its height is dropped).
* The heading is that of the body's ``forward`` axis (default its local +X: the axis the vehicle
  faced along +X when the rigid body was created), rotated into the lab frame and projected on
  the plane: ``theta = atan2(f . e2, f . e1)``, then unwrapped. Quaternions are Motive's
  ``(X, Y, Z, W)``, scalar last; Euler angles are read in degrees as intrinsic rotations in the
  order of ``Rotation Type`` (scipy's upper-case sequences). For a vehicle on the floor only the
  angle about the up axis is not zero, and every reading gives the same heading.
* Units: the positions are converted from the file's ``Length Units`` to metres and divided by
  ``length_unit``, the length of the scenario's unit L in metres; the times, in seconds, are
  divided by ``time_unit``, the length of its unit T in seconds.
"""
from __future__ import annotations

import math
import re
import warnings
from pathlib import Path

import numpy as np

from .track import Track, TrackError, cell_number, csv_rows

__all__ = ["read_motive", "write_motive", "is_motive", "UP_AXES", "BODY_AXES", "LENGTH_UNITS", "EULER_ORDERS"]

#: The plane of the track for each up axis of Motive's frame: ``(e1, e2, up)``, right-handed.
UP_AXES = {
    "y": ((1.0, 0.0, 0.0), (0.0, 0.0, -1.0), (0.0, 1.0, 0.0)),
    "z": ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)),
    "x": ((0.0, 1.0, 0.0), (0.0, 0.0, 1.0), (1.0, 0.0, 0.0)),
}

#: The body axis that points forward, in the rigid body's local frame.
BODY_AXES = {
    "x": (1.0, 0.0, 0.0), "-x": (-1.0, 0.0, 0.0),
    "y": (0.0, 1.0, 0.0), "-y": (0.0, -1.0, 0.0),
    "z": (0.0, 0.0, 1.0), "-z": (0.0, 0.0, -1.0),
}

#: Metres per unit of Motive's ``Length Units``.
LENGTH_UNITS = {"meters": 1.0, "centimeters": 0.01, "millimeters": 0.001, "inches": 0.0254, "feet": 0.3048}

#: The Euler orders a ``Rotation Type`` may name (intrinsic rotations, angles in degrees).
EULER_ORDERS = ("XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX")

_LABELS = ("type", "name", "id", "parent")
_MIN_HORIZONTAL = 0.5  # |projected forward axis| below this (tilted > 60 deg): the axes are wrong


def is_motive(path) -> bool:
    """Whether the file's first cell is ``Format Version`` (a Motive export); ``False`` if unreadable.

    Parameters
    ----------
    path : str or os.PathLike

    Returns
    -------
    bool
    """
    try:
        with open(path, encoding="utf-8-sig") as f:
            first = f.readline()
    except (OSError, UnicodeDecodeError):
        return False
    return first.split(",")[0].strip().lower() == "format version"


def _choice(name: str, value: str, table: dict) -> str:
    key = str(value).strip().lower()
    if key not in table:
        raise ValueError(f"{name} must be one of {', '.join(map(repr, table))}, not {value!r}")
    return key


def _label(row: list[str]) -> str:
    """The label of a header row (``Type``, ``Name``, ...), in its first or second column."""
    for c in row[:2]:
        if c.strip():
            return c.strip().lower()
    return ""


def _cell(row: list[str], j: int) -> str:
    return row[j].strip() if j < len(row) else ""


def read_motive(path, *, body: str | None = None, up: str = "y", forward: str = "x", length_unit: float = 1.0,
                time_unit: float = 1.0) -> Track:
    """Read one rigid body of a Motive CSV export as a planar :class:`~headway.experiment.track.Track`.

    Parameters
    ----------
    path : str or Path
        The exported file.
    body : str, optional
        The rigid body's name (its ``Name`` row); needed when the file holds several.
    up : {"y", "z", "x"}
        Motive's up axis: ``"y"`` (Motive's default, plane ``(X, -Z)``), ``"z"`` (plane ``(X, Y)``)
        or ``"x"`` (plane ``(Y, Z)``); see the module for the conventions.
    forward : {"x", "-x", "y", "-y", "z", "-z"}
        The rigid body's local axis that points forward along the vehicle (default +X).
    length_unit : float
        Length of the scenario's unit L in metres (1: the scenario is in metres).
    time_unit : float
        Length of the scenario's unit T in seconds (1: in seconds).

    Returns
    -------
    Track
        ``t`` (T, as in the file's ``Time (Seconds)`` column, divided by ``time_unit``), ``x``,
        ``y`` (L), ``theta`` (rad, counter-clockwise about the up axis, unwrapped), ``frames``;
        ``attrs`` holds the header's entries, the body, the conventions and ``n_untracked``.

    Raises
    ------
    TrackError
        Not a Motive rigid-body export, the body missing or ambiguous, a cell that is not a
        number (with its line and column), unknown units, or a forward axis that is not horizontal.
    """
    from scipy.spatial.transform import Rotation

    up_key = _choice("up", up, UP_AXES)
    fwd_key = _choice("forward", forward, BODY_AXES)
    for name, v in (("length_unit", length_unit), ("time_unit", time_unit)):
        if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
            raise ValueError(f"{name} must be a positive number, not {v!r}")
    rows = csv_rows(path)
    if not rows or _cell(rows[0], 0).lower() != "format version":
        raise TrackError(path, "expected 'Format Version' (the first row of a Motive export: key, value pairs)", 1, 1)
    meta = {}
    first = rows[0]
    for j in range(0, len(first) - 1, 2):
        if first[j].strip():
            meta[first[j].strip()] = first[j + 1].strip()
    head = next((i for i, r in enumerate(rows) if _cell(r, 0).lower() == "frame"
                 and _cell(r, 1).lower().startswith("time")), None)
    if head is None:
        raise TrackError(path, "no column header row 'Frame,Time (Seconds),X,Y,Z,...' (the row above the data)")
    time_label = rows[head][1].strip()
    m = re.fullmatch(r"time\s*\(\s*(\w+)\s*\)", time_label.lower())
    if not m or m.group(1) != "seconds":
        raise TrackError(path, f"expected the time column 'Time (Seconds)', found {time_label!r}", head + 1, 2)
    labels = {}
    for i in range(1, head):
        lab = _label(rows[i])
        if lab in _LABELS and lab not in labels:
            labels[lab] = i
    for lab in ("type", "name"):
        if lab not in labels:
            raise TrackError(path, f"no '{lab.capitalize()}' row above the column header (line {head + 1}): "
                             "expected the rows Type, Name, ID of a Motive export")
    if head - 1 in labels.values() or head < 2:
        raise TrackError(path, "expected the row of quantities (Rotation, Position) right above the column header",
                         head)
    type_row, name_row, what_row, axis_row = rows[labels["type"]], rows[labels["name"]], rows[head - 1], rows[head]
    width = max(len(type_row), len(name_row), len(what_row), len(axis_row))
    bodies = []
    for j in range(2, width):
        if _cell(type_row, j).lower() == "rigid body" and _cell(name_row, j) not in bodies:
            bodies.append(_cell(name_row, j))
    if not bodies:
        raise TrackError(path, "holds no rigid body (no column of Type 'Rigid Body'): export the rigid body's "
                         "data from Motive", labels["type"] + 1)
    if body is None:
        if len(bodies) > 1:
            raise TrackError(path, f"holds {len(bodies)} rigid bodies ({', '.join(map(repr, bodies))}): name one")
        body = bodies[0]
    elif body not in bodies:
        raise TrackError(path, f"holds no rigid body {body!r}; it holds {', '.join(map(repr, bodies))}",
                         labels["name"] + 1)
    cols: dict[str, dict[str, int]] = {"rotation": {}, "position": {}}
    for j in range(2, width):
        if _cell(type_row, j).lower() == "rigid body" and _cell(name_row, j) == body:
            what = _cell(what_row, j).lower()
            if what in cols:
                cols[what].setdefault(_cell(axis_row, j).upper(), j)
    rotation_type = meta.get("Rotation Type", "Quaternion")
    rot_axes: tuple[str, ...]
    if rotation_type.lower() == "quaternion":
        rot_axes = ("X", "Y", "Z", "W")
    elif rotation_type.upper() in EULER_ORDERS:
        rot_axes = ("X", "Y", "Z")
    else:
        raise TrackError(path, f"Rotation Type {rotation_type!r}: expected Quaternion or an Euler order "
                         f"({', '.join(EULER_ORDERS)})", 1)
    for what, axes in (("rotation", rot_axes), ("position", ("X", "Y", "Z"))):
        missing = [a for a in axes if a not in cols[what]]
        if missing:
            raise TrackError(path, f"rigid body {body!r}: no {what.capitalize()} column {', '.join(missing)} "
                             f"(a {rotation_type} export has {what.capitalize()} {', '.join(axes)})", head + 1)
    units = meta.get("Length Units")
    if units is None:
        raise TrackError(path, "the header has no 'Length Units' entry (Meters, Centimeters or Millimeters)", 1)
    if units.lower() not in LENGTH_UNITS:
        raise TrackError(path, f"Length Units {units!r}: expected one of "
                         f"{', '.join(u.capitalize() for u in LENGTH_UNITS)}", 1)
    wanted = [("Frame", 0), ("Time (Seconds)", 1)] + [(f"Rotation {a}", cols["rotation"][a]) for a in rot_axes] + \
        [(f"Position {a}", cols["position"][a]) for a in ("X", "Y", "Z")]
    data, lines, untracked = [], [], 0
    for i in range(head + 1, len(rows)):
        row = rows[i]
        if not any(c.strip() for c in row):
            continue
        cells = [_cell(row, j) for _, j in wanted]
        if not cells[0] or not cells[1]:
            raise TrackError(path, f"{'Frame' if not cells[0] else 'Time (Seconds)'}: expected a number, found an "
                             "empty cell", i + 1, 1 if not cells[0] else 2)
        if not all(cells[2:]):
            untracked += 1  # the body was not tracked in this frame
            continue
        data.append([cell_number(path, c, i + 1, j + 1, name) for c, (name, j) in zip(cells, wanted)])
        lines.append(i + 1)
    if len(data) < 2:
        raise TrackError(path, f"rigid body {body!r} is tracked in {len(data)} frame(s): a track needs at least 2")
    a = np.array(data)
    frames, seconds = a[:, 0], a[:, 1]
    if not np.all(frames == np.round(frames)):
        k = int(np.argmax(frames != np.round(frames)))
        raise TrackError(path, f"Frame: expected a whole number, found {frames[k]!r}", lines[k], 1)
    bad = np.flatnonzero(np.diff(seconds) <= 0)
    if bad.size:
        k = int(bad[0]) + 1
        raise TrackError(path, f"Time (Seconds): the times must increase, found {seconds[k]!r} after "
                         f"{seconds[k - 1]!r}", lines[k], 2)
    if rotation_type.lower() == "quaternion":
        q = a[:, 2:6]
        norm = np.linalg.norm(q, axis=1)
        if np.any(norm < 1e-6):
            k = int(np.argmax(norm < 1e-6))
            raise TrackError(path, "Rotation: the quaternion (X, Y, Z, W) is zero", lines[k], wanted[2][1] + 1)
        rot = Rotation.from_quat(q / norm[:, None])
        pos = a[:, 6:9]
    else:
        rot = Rotation.from_euler(rotation_type.upper(), a[:, 2:5], degrees=True)
        pos = a[:, 5:8]
    e1, e2, _ = (np.array(v) for v in UP_AXES[up_key])
    f = rot.apply(np.array(BODY_AXES[fwd_key]))
    fx, fy = f @ e1, f @ e2
    horizontal = np.hypot(fx, fy)
    if np.any(horizontal < _MIN_HORIZONTAL):
        k = int(np.argmax(horizontal < _MIN_HORIZONTAL))
        tilt = math.degrees(math.acos(min(1.0, horizontal[k])))
        raise TrackError(path, f"at frame {int(frames[k])} the body's forward axis ({forward}) is tilted {tilt:.0f} "
                         f"deg out of the plane normal to up = {up!r}: check the up axis and the forward axis",
                         lines[k])
    scale = LENGTH_UNITS[units.lower()] / float(length_unit)
    attrs = {"format": "motive", "body": body, "up": up_key, "forward": fwd_key, "rotation_type": rotation_type,
             "length_units": units, "length_unit": float(length_unit), "time_unit": float(time_unit),
             "n_untracked": untracked, "header": meta}
    return Track(seconds / float(time_unit), scale * (pos @ e1), scale * (pos @ e2), np.unwrap(np.arctan2(fy, fx)),
                 source=Path(path).name, frames=frames.astype(int), attrs=attrs)


def write_motive(path, track: Track, *, body: str = "cart", up: str = "y", forward: str = "x",
                 length_units: str = "Meters", length_unit: float = 1.0, time_unit: float = 1.0,
                 rotation: str = "Quaternion", height: float = 0.0, take_name: str = "synthetic") -> Path:
    """Write ``track`` in the layout of a Motive rigid-body CSV export (the inverse of :func:`read_motive`).

    The frame rate of the header is that of the median sampling interval; the numbers are
    written with 6 decimals, as Motive does; each rigid body column group ends with a
    ``Mean Marker Error`` column (0). The frame numbers are ``track.frames`` or 0, 1, 2, ...

    Parameters
    ----------
    path : str or Path
        The file to write (atomically).
    track : Track
        Pose in scenario units: ``t`` (T), ``x``, ``y`` (L), ``theta`` (rad).
    body : str
        The rigid body's name.
    up, forward : str
        The conventions of :func:`read_motive`: the body's ``forward`` axis is kept horizontal and
        turned by ``theta`` about ``up``, from the plane's x axis.
    length_units : str
        The file's ``Length Units`` (``"Meters"``, ``"Centimeters"``, ``"Millimeters"``, ...).
    length_unit, time_unit : float
        The scenario's units L and T in metres and seconds.
    rotation : str
        ``"Quaternion"`` (columns X, Y, Z, W) or an Euler order of :data:`EULER_ORDERS` (degrees).
    height : float
        Height of the tracked point above the plane (L).
    take_name : str
        The header's ``Take Name``.

    Returns
    -------
    pathlib.Path
        The file written.
    """
    from scipy.spatial.transform import Rotation

    from ..simulation.files import atomic_write

    up_key = _choice("up", up, UP_AXES)
    fwd_key = _choice("forward", forward, BODY_AXES)
    unit_key = _choice("length_units", length_units, LENGTH_UNITS)
    e1, e2, n = (np.array(v) for v in UP_AXES[up_key])
    f = np.array(BODY_AXES[fwd_key])
    if abs(f @ n) > 0.5:
        raise ValueError(f"forward = {forward!r} is the up axis {up!r}: the forward axis must lie in the plane")
    # the body's rest orientation turns its forward axis onto e1 about up; theta turns it further
    rest = math.atan2(f @ e2, f @ e1)
    rot = Rotation.from_rotvec(np.outer(np.asarray(track.theta) - rest, n))
    rot_axes: tuple[str, ...]
    if rotation.lower() == "quaternion":
        rot_axes, rot_values, rotation = ("X", "Y", "Z", "W"), rot.as_quat(), "Quaternion"
    elif rotation.upper() in EULER_ORDERS:
        with warnings.catch_warnings():  # at gimbal lock the angles chosen still give the rotation
            warnings.simplefilter("ignore", UserWarning)
            rot_values = rot.as_euler(rotation.upper(), degrees=True)
        rot_axes, rotation = ("X", "Y", "Z"), rotation.upper()
    else:
        raise ValueError(f"rotation must be 'Quaternion' or one of {', '.join(EULER_ORDERS)}, not {rotation!r}")
    scale = float(length_unit) / LENGTH_UNITS[unit_key]
    pos = scale * (np.outer(track.x, e1) + np.outer(track.y, e2) + height * n)
    seconds = np.asarray(track.t) * float(time_unit)
    frames = track.frames if track.frames is not None else np.arange(len(track))
    rate = 1.0 / float(np.median(np.diff(seconds)))
    count = len(rot_axes) + 4
    meta = ["Format Version", "1.23", "Take Name", take_name, "Take Notes", "", "Capture Frame Rate", f"{rate:.6f}",
            "Export Frame Rate", f"{rate:.6f}", "Capture Start Time", "2000-01-01 12.00.00.000 PM",
            "Capture Start Frame", str(int(frames[0])), "Total Frames in Take", str(len(frames)),
            "Total Exported Frames", str(len(frames)), "Rotation Type", rotation,
            "Length Units", unit_key.capitalize(), "Coordinate Space", "Global"]
    header = [",".join(meta), "",
              ",Type," + ",".join(["Rigid Body"] * count),
              ",Name," + ",".join([body] * count),
              ",ID," + ",".join(["1"] * count),
              ",," + ",".join(["Rotation"] * len(rot_axes) + ["Position"] * 3 + ["Mean Marker Error"]),
              "Frame,Time (Seconds)," + ",".join(rot_axes + ("X", "Y", "Z")) + ","]

    def writer(tmp):
        with open(tmp, "w", encoding="utf-8", newline="") as out:
            out.write("\n".join(header) + "\n")
            for k in range(len(frames)):
                cells = [str(int(frames[k])), f"{seconds[k]:.6f}"] + [f"{v:.6f}" for v in rot_values[k]] + \
                    [f"{v:.6f}" for v in pos[k]] + ["0.000000"]
                out.write(",".join(cells) + "\n")

    return atomic_write(path, writer)

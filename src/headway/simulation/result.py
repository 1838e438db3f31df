"""Result of one simulation: parameters plus arrays, exportable, readable back and plottable.

A :class:`Result` owns its time series (all sampled on the coordinate ``t``), any other arrays
(for example the foil's wake on a ``vortex`` dimension), its status (``"completed"``,
``"diverged"`` or ``"interrupted"``, with a reason), and the parameters and numerics that
produced it (``attrs``). Its netCDF file describes itself (units, long names, provenance:
:mod:`headway.simulation.files`) and reads back with :meth:`Result.from_netcdf`.
"""
from __future__ import annotations

import html
import json
import math
from dataclasses import asdict, dataclass, field, fields, replace
from pathlib import Path
from typing import Any

import numpy as np

from ..registry import get as get_vehicle
from .files import atomic_write, compressed, describe, provenance

__all__ = ["Result", "Stop", "atomic_write"]


#: The text of each stop code (the fields of :class:`Stop` by name); others: ``"t = ...: message"``.
_STOP_TEXT = {
    "end": "",
    "mission_complete": "mission complete: all {total} waypoints reached by t = {t:.6g}",
    "time_limit": "time limit: {reached} of {total} waypoints reached by t_final = {t:g}",
    "c_limit": "|c| = {value:.4g} exceeded c_limit = {limit:g} at t = {t:.6g}",
    "rail": ("the mass reached the end of its rail, |c| = {limit:g}, at t = {t:.6g} (a heading held off the "
             "cruise heading makes it drift: see headway.navigation.cart)"),
    "non_finite": "non-finite state at t = {t:.6g}",
    "integrator": "integrator failed near t = {t:.6g}",
    "max_speed": "t = {t:.6g}: centroid speed {value:.4g} exceeds max_speed = {limit:g}",
    "max_vortices": "t = {t:.6g}: {value:.0f} vortices exceed max_vortices = {limit:.0f}",
    "interrupted": "interrupted at t = {t:.6g}",
}


@dataclass(frozen=True)
class Stop:
    """Why a run ended, as a structured value: rendered to text only at the edge (:meth:`text`).

    Parameters
    ----------
    code : str
        ``"end"`` (``t_final`` reached), ``"mission_complete"``, ``"time_limit"`` (a waypoint run
        that reached ``t_final`` first), or a divergence: ``"c_limit"``, ``"rail"`` (the cart's mass
        at the end of its travel), ``"non_finite"``, ``"integrator"`` (the adaptive integrator
        failed), ``"max_speed"``, ``"max_vortices"``, ``"error"`` (a numerical failure, in
        ``message``); or ``"interrupted"`` (stopped from outside, e.g. by Ctrl-C: status
        ``"interrupted"``).
    t : float
        Model time of the stop (T).
    value, limit : float
        The quantity that crossed its limit, and the limit (``c_limit``, ``rail``, ``max_speed``,
        ``max_vortices``).
    reached, total : int
        Waypoints reached and in the mission (``mission_complete``, ``time_limit``).
    message : str
        Details of an ``"error"``.
    """

    code: str
    t: float = math.nan
    value: float = math.nan
    limit: float = math.nan
    reached: int = 0
    total: int = 0
    message: str = ""

    #: The codes of a run that ended normally (status ``"completed"``).
    COMPLETED = ("end", "mission_complete", "time_limit")

    @property
    def status(self) -> str:
        """``"completed"``, ``"interrupted"`` or ``"diverged"``."""
        if self.code in self.COMPLETED:
            return "completed"
        return "interrupted" if self.code == "interrupted" else "diverged"

    def text(self) -> str:
        """The human-readable reason (empty for a plain end at ``t_final``)."""
        template = _STOP_TEXT.get(self.code, "t = {t:.6g}: {message}")
        return template.format(**{f.name: getattr(self, f.name) for f in fields(self)})

    def rescaled(self, factor: float) -> "Stop":
        """The stop of the same run with time stretched by ``factor`` (speeds divided by it).

        Parameters
        ----------
        factor : float
            ``t -> factor t`` (the time-rescaling symmetry).

        Returns
        -------
        Stop
        """
        speed_like = self.code == "max_speed"
        return replace(self, t=self.t * factor, value=self.value / factor if speed_like else self.value,
                       limit=self.limit / factor if speed_like else self.limit)


def _attr_value(v: Any):
    """Map a Python value onto a netCDF-friendly attribute value."""
    if isinstance(v, bool):
        return int(v)
    if isinstance(v, (int, float, str, np.integer, np.floating)):
        return v
    if v is None:
        return ""
    if isinstance(v, complex):
        return [v.real, v.imag]
    return json.dumps(v)


def _from_attr(v: Any, is_json: bool):
    """A Python value from an attribute read back: JSON text decoded, numpy scalars and arrays as
    Python numbers and lists."""
    if is_json and isinstance(v, str):
        return json.loads(v)
    if isinstance(v, np.ndarray):
        return v.tolist()
    if isinstance(v, np.generic):
        return v.item()
    return v


#: Global attributes of a file that are no run parameter: ``Result.from_netcdf`` drops them
#: (``kind`` and ``reason`` are fields of the result; the others are written afresh).
_FILE_ONLY_ATTRS = ("kind", "reason", "stop", "json_attributes", "Conventions", "title", "units_note")


def _looks_like_json(text: str) -> bool:
    if text[:1] not in ("[", "{"):
        return False
    try:
        json.loads(text)
    except ValueError:
        return False
    return True


def _blank(v: Any) -> bool:
    return v is None or (isinstance(v, str) and not v)


def _brief(v: Any) -> str:
    """A short text of an attribute value: numbers to 4 digits, a one-step schedule as its value."""
    if isinstance(v, list) and len(v) == 1 and isinstance(v[0], (list, tuple)) and len(v[0]) == 2:
        v = v[0][1]  # [[t0, value]]: a constant schedule
    elif isinstance(v, list):
        return f"[{len(v)} entries]"
    if isinstance(v, float):
        return f"{v:.4g}"
    return str(v)


@dataclass
class Result:
    """One run's output.

    Parameters
    ----------
    kind : str
        The vehicle (``"cart"``, ``"foil"``: :mod:`headway.registry`).
    t : ndarray
        Output times (model time units), increasing.
    series : dict of str -> ndarray
        Variables sampled at ``t`` (same length as ``t``).
    attrs : dict
        Parameters, initial conditions and numerics used (scalars or JSON-able values).
    status : str
        ``"completed"``, ``"diverged"`` or ``"interrupted"``.
    reason : str
        Why a run diverged or was interrupted (empty when completed).
    extra : dict of str -> (dims, ndarray)
        Further variables with their dimension names (e.g. the final wake on ``vortex``).
    final_state : object, optional
        The model's full state at the last sample (for continuing a run; not exported as such).
    stop : Stop, optional
        Why the run ended, structured; ``status`` and ``reason`` are its rendering.
    checkpoint : object, optional
        What the run needs to go on from its last sample (the state and the run's memory, e.g. a
        :class:`~headway.simulation.foil_checkpoint.FoilCheckpoint`); a foil file holds it as
        its ``state_*`` variables.

    Attributes
    ----------
    completed : bool
        ``status == "completed"``.

    Notes
    -----
    ``result[name]`` is the array ``name``: ``t``, a series or an extra array.

    Examples
    --------
    >>> import numpy as np
    >>> from headway import Result
    >>> t = np.array([0.0, 1.0, 2.0])
    >>> result = Result("cart", t, {"theta": np.array([0.0, 0.1, 0.2]), "speed": np.array([1.0, 1.0, np.nan])},
    ...                 attrs={"law": "none"})
    >>> result.completed, float(result["theta"][-1]), result.final("speed")   # the last finite sample
    (True, 0.2, 1.0)
    >>> ds = result.to_xarray()                        # with units, long names and provenance
    >>> ds["theta"].attrs["units"], ds.attrs["law"]
    ('rad', 'none')
    >>> Result.from_xarray(ds).final("theta")
    0.2
    """

    kind: str
    t: np.ndarray
    series: dict[str, np.ndarray]
    attrs: dict[str, Any] = field(default_factory=dict)
    status: str = "completed"
    reason: str = ""
    extra: dict[str, tuple[tuple[str, ...], np.ndarray]] = field(default_factory=dict)
    final_state: Any = field(default=None, repr=False)
    stop: Stop | None = None
    checkpoint: Any = field(default=None, repr=False)

    #: Attribute keys shown by ``repr`` when present: the law and its gain and setpoint.
    SUMMARY_ATTRS = ("law", "kp", "kp_schedule", "heading", "heading_schedule", "waypoints", "requested_speed")

    def __post_init__(self):
        if self.stop is not None:
            self.status, self.reason = self.stop.status, self.stop.text()

    def __getitem__(self, name: str) -> np.ndarray:
        if name == "t":
            return self.t
        if name in self.series:
            return self.series[name]
        if name in self.extra:
            return self.extra[name][1]
        raise KeyError(name)

    @property
    def completed(self) -> bool:
        return self.status == "completed"

    # -- a short view, for notebooks -----------------------------------------------------------

    def _summary(self) -> dict[str, str]:
        """The rows of ``repr`` and the notebook table: status, samples, time range, parameters, finals."""
        t = np.asarray(self.t, dtype=float)
        status = self.status + (f" ({self.reason[:120]})" if self.reason else "")
        shown = [k for k in self.SUMMARY_ATTRS if k in self.attrs and not _blank(self.attrs[k])]
        if "waypoints" in shown:  # the line-of-sight heading replaces the setpoint
            shown = [k for k in shown if k not in ("heading", "heading_schedule")]
        params = [f"{k} = {_brief(self.attrs[k])}" for k in shown]
        try:
            names = [n for n, _ in get_vehicle(self.kind).panels if n in self.series]
        except KeyError:
            names = []
        names = names or list(self.series)[:3]
        finals = [f"{n} = {self.final(n):.4g}" for n in names]
        return {"vehicle": self.kind, "status": status, "samples": str(t.size),
                "t": f"{t[0]:g} .. {t[-1]:g}" if t.size else "none", "parameters": ", ".join(params),
                "final": ", ".join(finals)}

    def __repr__(self) -> str:
        s = self._summary()
        text = (f"Result({s['vehicle']}, {s['status']}, {s['samples']} samples, t = {s['t']}"
                + (f"; {s['parameters']}" if s["parameters"] else "")
                + (f"; final {s['final']}" if s["final"] else "") + ")")
        return text if len(text) <= 600 else text[:596] + "...)"

    def _repr_html_(self) -> str:
        rows = "".join(f"<tr><th style='text-align:left'>{html.escape(k)}</th>"
                       f"<td style='text-align:left'>{html.escape(v)}</td></tr>"
                       for k, v in self._summary().items() if v)
        return f"<table><caption>headway Result</caption>{rows}</table>"

    # -- files ---------------------------------------------------------------------------------

    def to_xarray(self):
        """The run as an :class:`xarray.Dataset` that describes itself (CF-1.10 where it applies).

        Time series on ``t``, extra arrays on their own dimensions; each variable has ``long_name``
        and ``units`` from its vehicle (:attr:`headway.registry.Vehicle.variables`). Global
        attributes: the run's ``attrs`` flattened (lists and dicts as JSON text, named in
        ``json_attributes``), ``kind``, ``status``, ``reason``, ``stop`` (the :class:`Stop` as
        JSON), ``title``, ``units_note`` and the provenance of
        :func:`~headway.simulation.files.provenance` (``Conventions``, ``history``, ``source``,
        versions, ``git_revision`` in a checkout). The scenario's TOML text is the attribute
        ``scenario_toml`` when the run's ``attrs`` carry it.
        """
        import xarray as xr

        data_vars = {k: (("t",), np.asarray(v)) for k, v in self.series.items()}
        for k, (dims, v) in self.extra.items():
            data_vars[k] = (tuple(dims), np.asarray(v))
        ds = xr.Dataset(data_vars, coords={"t": ("t", np.asarray(self.t))})
        try:
            vehicle = get_vehicle(self.kind)
            variables, units_note, fills = vehicle.variables, vehicle.units_note, vehicle.fill_values
        except KeyError:  # a result of a vehicle no longer registered: its arrays all the same
            variables, units_note, fills = {}, "", {}
        describe(ds, variables, fills)
        ds.attrs = {k: _attr_value(v) for k, v in self.attrs.items()}
        encoded = [k for k, v in self.attrs.items() if isinstance(ds.attrs[k], str) and not isinstance(v, str)
                   and v is not None]
        ds.attrs.update(kind=self.kind, status=self.status, reason=self.reason, title=f"headway {self.kind} run")
        if self.stop is not None:
            ds.attrs["stop"] = json.dumps(asdict(self.stop))
        if encoded:
            ds.attrs["json_attributes"] = " ".join(encoded)
        if units_note:
            ds.attrs["units_note"] = units_note
        ds.attrs.update(provenance(self.attrs))
        return ds

    def to_netcdf(self, path) -> Path:
        """Write the dataset to ``path`` atomically (a temporary file renamed on success), its arrays
        compressed (zlib).

        Parameters
        ----------
        path : str or os.PathLike
            The netCDF file (HDF5, written with h5netcdf).

        Returns
        -------
        pathlib.Path
            The file written.
        """
        ds = compressed(self.to_xarray())
        return atomic_write(path, lambda tmp: ds.to_netcdf(tmp, engine="h5netcdf"))

    @classmethod
    def from_xarray(cls, ds) -> "Result":
        """The result a dataset of :meth:`to_xarray` holds (``final_state`` is not in it: ``None``).

        Variables on ``t`` alone become ``series``, the others ``extra`` with their dimensions;
        global attributes become ``attrs`` (JSON text decoded back, booleans stay 0/1, a complex
        stays a pair), less those of the file itself (``kind``, ``reason``, ``stop``, ``title``,
        ``Conventions``, ``units_note``, ``json_attributes``); the provenance stays, so a result
        written again keeps its versions and extends its ``history``.

        Parameters
        ----------
        ds : xarray.Dataset
            A dataset of :meth:`to_xarray` (or read from a run's file).

        Returns
        -------
        Result
        """
        if "json_attributes" in ds.attrs:
            json_names = set(str(ds.attrs["json_attributes"]).split())
        else:  # a file from before the names were recorded: text that reads as a JSON list or table
            json_names = {k for k, v in ds.attrs.items() if isinstance(v, str) and _looks_like_json(v)}
        attrs = {k: _from_attr(v, k in json_names) for k, v in ds.attrs.items() if k not in _FILE_ONLY_ATTRS}
        series, extra = {}, {}
        for name, var in ds.variables.items():
            if name == "t":
                continue
            values = np.asarray(var.values)
            dtype, fill = var.encoding.get("dtype"), var.encoding.get("_FillValue")
            if fill is not None and dtype is not None and np.dtype(dtype).kind in "iu" and values.dtype.kind == "f":
                values = np.where(np.isnan(values), fill, values).astype(dtype)  # a padded integer array
            if var.dims == ("t",):
                series[name] = values
            else:
                extra[name] = (tuple(var.dims), values)
        stop = None
        if ds.attrs.get("stop"):
            known = {f.name for f in fields(Stop)}  # a file of another version may name others
            stop = Stop(**{k: v for k, v in json.loads(ds.attrs["stop"]).items() if k in known})
        return cls(kind=str(ds.attrs.get("kind", attrs.get("vehicle", ""))), t=np.asarray(ds["t"].values),
                   series=series, attrs=attrs, status=str(ds.attrs.get("status", "completed")),
                   reason=str(ds.attrs.get("reason", "")), extra=extra, stop=stop)

    @classmethod
    def from_netcdf(cls, path) -> "Result":
        """Read a run's file written by :meth:`to_netcdf` (see :meth:`from_xarray`).

        Parameters
        ----------
        path : str or os.PathLike
            The file.

        Returns
        -------
        Result
        """
        import xarray as xr

        with xr.open_dataset(path, engine="h5netcdf") as ds:
            return cls.from_xarray(ds.load())

    def plot(self, ax=None, **kwargs):
        """Plot the run: heading, speed and the internal degree of freedom against time.

        Parameters
        ----------
        ax : sequence of matplotlib Axes, optional
            One per panel of the vehicle (:attr:`headway.registry.Vehicle.panels`); a new figure if
            not given.
        **kwargs
            Passed to :func:`headway.plotting.timeseries.plot_result` (``label``).

        Returns
        -------
        matplotlib.figure.Figure
        """
        from ..plotting.timeseries import plot_result

        return plot_result(self, ax=ax, **kwargs)

    def final(self, name: str) -> float:
        """The last finite sample of a time series.

        Parameters
        ----------
        name : str
            A series (not ``t`` nor an extra array).

        Returns
        -------
        float
            NaN when no sample is finite.
        """
        v = np.asarray(self.series[name], dtype=float)
        ok = np.isfinite(v)
        return float(v[ok][-1]) if ok.any() else math.nan

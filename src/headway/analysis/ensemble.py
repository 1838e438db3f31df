"""Ensembles: one scenario run many times with its initial heading perturbed, summarised by branches.

Past t ≈ 10 the foil of Fig. 2 is chaotic: a perturbation of the initial heading far below the
discretisation error moves its speed at T = 20 by a few per cent, and by about 35 % where it
decides whether the start-up vortex group is captured (docs/foil-convergence.md). A single run is
then one draw from a distribution, and the result is the distribution: its mean and spread, and
its branches (clusters of the members' final states) with their probabilities.

A scenario with an ``[ensemble]`` table (:mod:`headway.io.ensemble`) runs as ``size`` members on
the sweep machinery (:func:`headway.analysis.sweep.run_sweep`: Dask, local by default, journaled
and resumable): member ``k`` is the scenario with ``initial.theta + k * perturbation``,
``k = 0 .. size - 1`` (member 0 is the scenario as written). Each member is summarised by one
value, the ``statistic`` of its ``variable`` (by default the time mean of ``speed`` over the last
tenth of the run), and the values of the completed members are clustered into branches by
:func:`gap_clusters`. Diverged and failed members are counted and kept in the file, but left out
of every statistic.

Statistics (over the completed members, n of them; a branch's over its own n_b):

* mean, standard deviation ``std`` (``ddof = 1``) and standard error of the mean ``std / sqrt(n)``;
* a branch's probability ``p = n_b / n`` with its binomial standard error ``sqrt(p (1 - p) / n)``,
  and its mean, std, standard error, minimum and maximum (a branch of one member has no std:
  NaN).

The result, :class:`Ensemble`, writes one self-describing file (:meth:`Ensemble.to_netcdf`: the
members' time series on ``(member, t)``, the values, the branches, units and long names on every
variable, provenance) and draws itself (:meth:`Ensemble.plot`).
"""
from __future__ import annotations

import copy
import dataclasses
import hashlib
import json
import math
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import numpy as np

from ..io.common import ScenarioError
from ..io.ensemble import EnsembleSpec
from ..registry import get as get_vehicle
from ..simulation.files import atomic_write, describe, provenance
from ..simulation.interrupt import Interrupted
from .sweep import SweepSpec, journal_path, run_sweep

__all__ = ["Ensemble", "Branch", "EnsembleInterrupted", "gap_clusters", "branches_of", "window_mean", "member_value",
           "member_sweep", "ensemble_fingerprint", "run_ensemble", "compare_levels", "LevelComparison",
           "STATUS_MEANINGS"]

#: The members' status codes (CF ``flag_values`` / ``flag_meanings`` of the variable ``status``).
STATUS_MEANINGS = ("completed", "diverged", "failed")


# -- one member's value -----------------------------------------------------------------------

def window_mean(t, values, window: float) -> float:
    """Trapezoidal time mean of ``values`` over the last ``window`` of ``t``: ``[t_end - window, t_end]``.

    The series is interpolated linearly at the window's start, so that the mean is over the
    window exactly (a linear series ``a + b t`` gives ``a + b (t_end - window / 2)``). Non-finite
    samples are left out; a window longer than the series is cut to it; a single sample is its
    own mean; no sample gives NaN.

    Parameters
    ----------
    t : array_like
        Sample times (T), increasing.
    values : array_like
        The samples, same length as ``t``.
    window : float
        Length of the window (T, >= 0; 0 gives the last sample).

    Returns
    -------
    float
    """
    t = np.asarray(t, dtype=float)
    v = np.asarray(values, dtype=float)
    ok = np.isfinite(t) & np.isfinite(v)
    t, v = t[ok], v[ok]
    if t.size == 0:
        return math.nan
    start = max(t[-1] - float(window), t[0])
    if t.size == 1 or start >= t[-1]:
        return float(v[-1])
    inside = t > start
    tt = np.concatenate(([start], t[inside]))
    vv = np.concatenate(([np.interp(start, t, v)], v[inside]))
    return float(np.trapezoid(vv, tt) / (tt[-1] - tt[0]))


def member_value(spec: EnsembleSpec, t, values) -> float:
    """One member's value: the ``spec.statistic`` of its series ``values`` sampled at ``t``.

    ``"final"``: the last finite sample; ``"mean"``: :func:`window_mean` over ``spec.window`` (T).

    Parameters
    ----------
    spec : EnsembleSpec
        The ``[ensemble]`` table.
    t : array_like
        Sample times (T).
    values : array_like
        The series at those times.

    Returns
    -------
    float
        In the series' units; NaN without a finite sample.
    """
    if spec.statistic == "final":
        v = np.asarray(values, dtype=float)
        v = v[np.isfinite(v)]
        return float(v[-1]) if v.size else math.nan
    return window_mean(t, values, spec.window)


# -- branches ---------------------------------------------------------------------------------

def gap_clusters(values, gap: float) -> np.ndarray:
    """Branches of 1-D values: sorted, split wherever two neighbours differ by more than a threshold.

    The threshold is ``gap * median(|values|)`` (``gap`` relative, dimensionless). This is
    single-linkage clustering cut at that distance (the flat clusters of
    ``scipy.cluster.hierarchy.fcluster(linkage(values, "single"), threshold, "distance")``): two
    values share a branch when a chain of values, each within the threshold of the next, joins
    them. Branches are numbered 0, 1, ... in increasing order of their values.

    Parameters
    ----------
    values : array_like
        One value per member; NaN for members without one.
    gap : float
        Relative gap (> 0).

    Returns
    -------
    ndarray of int
        The branch of each value; -1 where the value is NaN.
    """
    v = np.asarray(values, dtype=float)
    labels = np.full(v.shape, -1, dtype=int)
    ok = np.flatnonzero(np.isfinite(v))
    if ok.size == 0:
        return labels
    threshold = float(gap) * float(np.median(np.abs(v[ok])))
    order = ok[np.argsort(v[ok], kind="stable")]
    jumps = np.diff(v[order]) > threshold
    labels[order] = np.concatenate(([0], np.cumsum(jumps)))
    return labels


@dataclass(frozen=True)
class Branch:
    """One branch of an ensemble: the members whose values cluster together.

    Parameters
    ----------
    index : int
        Its number (0: the branch of the smallest values).
    members : tuple of int
        The members in it.
    probability : float
        Its share ``n_b / n`` of the completed members (dimensionless).
    probability_error : float
        The binomial standard error of the share, ``sqrt(p (1 - p) / n)``.
    mean, std, standard_error, minimum, maximum : float
        Of the members' values, in the variable's units (``std`` with ``ddof = 1``, NaN for one
        member; ``standard_error = std / sqrt(n_b)``).

    Attributes
    ----------
    count : int
        The number of members in the branch.
    """

    index: int
    members: tuple[int, ...]
    probability: float
    probability_error: float
    mean: float
    std: float
    standard_error: float
    minimum: float
    maximum: float

    @property
    def count(self) -> int:
        """The number of members in the branch."""
        return len(self.members)


def _std(v: np.ndarray) -> float:
    return float(np.std(v, ddof=1)) if v.size > 1 else math.nan


def branches_of(values, labels) -> tuple[Branch, ...]:
    """The :class:`Branch` records of ``values`` clustered as ``labels`` (-1: left out).

    Parameters
    ----------
    values : array_like of float
        The members' values.
    labels : array_like of int
        Each member's branch (:func:`gap_clusters`), -1 for a member left out.

    Returns
    -------
    tuple of Branch
        By branch number.
    """
    v = np.asarray(values, dtype=float)
    labels = np.asarray(labels)
    n = int((labels >= 0).sum())
    out = []
    for b in range(int(labels.max()) + 1 if n else 0):
        members = np.flatnonzero(labels == b)
        vb = v[members]
        p = members.size / n
        out.append(Branch(b, tuple(int(m) for m in members), p, math.sqrt(p * (1.0 - p) / n), float(vb.mean()),
                          _std(vb), _std(vb) / math.sqrt(vb.size), float(vb.min()), float(vb.max())))
    return tuple(out)


# -- the result -------------------------------------------------------------------------------

@dataclass
class Ensemble:
    """The members of an ensemble, their values and branches.

    Parameters
    ----------
    spec : EnsembleSpec
        The ``[ensemble]`` table.
    kind : str
        The vehicle.
    theta0 : float
        Initial heading of member 0 (rad); member ``k`` started at ``theta0 + k * spec.perturbation``.
    status : ndarray of int, shape (size,)
        0 completed, 1 diverged, 2 failed (an exception), per member (:data:`STATUS_MEANINGS`).
    values : ndarray, shape (size,)
        Each member's value (``spec.statistic`` of ``spec.variable``); NaN unless completed.
    t : ndarray
        The common output times (T) of the members' series.
    series : dict of str -> ndarray of shape (size, len(t))
        The members' time series (NaN where a member has no sample: after a divergence).
    end_time : ndarray, shape (size,)
        The time of each member's last sample (T; NaN for a failed member).
    attrs : dict
        Provenance of the scenario: ``scenario_source``, ``scenario_toml``, ``fingerprint``.
    errors : dict of int -> str
        The message of each failed member.
    report : SweepReport, optional
        What the run of the members did (computed, resumed; not written to files).

    Attributes
    ----------
    labels : ndarray of int, shape (size,)
        Each member's branch (-1: not completed), from :func:`gap_clusters` (computed).
    branches : tuple of Branch
        The branches, by increasing value (computed).
    size, n_completed, n_diverged, n_failed : int
        Members in all, completed, diverged, failed.
    headings : ndarray
        The members' initial headings (rad).
    completed : ndarray of bool
        Which members completed.
    mean, std, standard_error : float
        Of the completed members' values.
    units : str
        Units of the clustered variable.
    """

    spec: EnsembleSpec
    kind: str
    theta0: float
    status: np.ndarray
    values: np.ndarray
    t: np.ndarray
    series: dict[str, np.ndarray]
    end_time: np.ndarray
    attrs: dict[str, Any] = field(default_factory=dict)
    errors: dict[int, str] = field(default_factory=dict)
    report: Any = field(default=None, repr=False, compare=False)

    def __post_init__(self):
        self.status = np.asarray(self.status, dtype=np.int8)
        self.values = np.where(self.status == 0, np.asarray(self.values, dtype=float), math.nan)
        self.labels = gap_clusters(self.values, self.spec.gap)
        self.branches = branches_of(self.values, self.labels)

    # -- statistics ----------------------------------------------------------------------------

    @property
    def size(self) -> int:
        """The number of members."""
        return int(self.status.size)

    @property
    def headings(self) -> np.ndarray:
        """The members' initial headings (rad)."""
        return self.spec.headings(self.theta0)

    @property
    def completed(self) -> np.ndarray:
        """Which members completed (boolean, per member)."""
        return self.status == 0

    @property
    def n_completed(self) -> int:
        """The number of completed members (those in the statistics)."""
        return int(self.completed.sum())

    @property
    def n_diverged(self) -> int:
        """The number of diverged members."""
        return int((self.status == 1).sum())

    @property
    def n_failed(self) -> int:
        """The number of failed members (an exception; see :attr:`errors`)."""
        return int((self.status == 2).sum())

    @property
    def mean(self) -> float:
        """Mean of the completed members' values (the variable's units)."""
        v = self.values[self.completed]
        return float(v.mean()) if v.size else math.nan

    @property
    def std(self) -> float:
        """Standard deviation (``ddof = 1``) of the completed members' values."""
        return _std(self.values[self.completed])

    @property
    def standard_error(self) -> float:
        """Standard error of :attr:`mean`: ``std / sqrt(n)``."""
        return self.std / math.sqrt(self.n_completed) if self.n_completed else math.nan

    @property
    def units(self) -> str:
        """Units of the clustered variable (from the vehicle's table; ``""`` if unknown)."""
        return _variables(self.kind).get(self.spec.variable, ("", ""))[1]

    # -- construction --------------------------------------------------------------------------

    @classmethod
    def from_members(cls, scenario, results: dict[int, dict], report=None) -> "Ensemble":
        """The ensemble of an ensemble scenario from its members' sweep results.

        Parameters
        ----------
        scenario : Scenario
            The scenario with its ``ensemble`` table.
        results : dict of int -> dict
            Member ``k``'s result of :func:`headway.analysis.sweep.run_point` with kept series
            (``status``, ``_t``, ``_series``, ``_error``).
        report : SweepReport, optional

        Returns
        -------
        Ensemble
        """
        spec = _spec_of(scenario)
        size = spec.size
        status = np.array([int(results[k].get("status", 2)) if not results[k].get("_error") else 2
                           for k in range(size)], dtype=np.int8)
        errors = {k: str(results[k]["_error"]) for k in range(size) if results[k].get("_error")}
        times = [np.asarray(results[k].get("_t", ()), dtype=float) for k in range(size)]
        grid = max(times, key=len)
        names = sorted({n for k in range(size) for n in results[k].get("_series", {})})
        if spec.variable not in names and any(s == 0 for s in status):
            raise ScenarioError("ensemble.variable", spec.variable,
                                f"is not a time series of the {scenario.kind}'s runs; they have: {', '.join(names)}")
        series = {n: np.full((size, grid.size), math.nan) for n in names}
        values = np.full(size, math.nan)
        end_time = np.full(size, math.nan)
        for k in range(size):
            t_k, s_k = times[k], results[k].get("_series", {})
            if t_k.size == 0:
                continue
            end_time[k] = t_k[-1]
            # samples on the common grid (a diverged run may end with one off it: kept in its value)
            idx = np.clip(np.searchsorted(grid, t_k), 0, grid.size - 1)
            on = np.abs(grid[idx] - t_k) <= 1e-9 * (1.0 + np.abs(t_k))
            for n, v in s_k.items():
                series[n][k, idx[on]] = np.asarray(v, dtype=float)[on]
            if status[k] == 0:
                values[k] = member_value(spec, t_k, s_k[spec.variable])
        attrs = {"scenario_source": scenario.source, "scenario_toml": scenario.text,
                 "fingerprint": ensemble_fingerprint(scenario)}
        return cls(spec, scenario.kind, float(scenario.initial.theta), status, values, grid, series, end_time,
                   attrs, errors, report)

    # -- files ---------------------------------------------------------------------------------

    def to_xarray(self):
        """The ensemble as one self-describing :class:`xarray.Dataset`.

        Dimensions ``member``, ``t`` and ``branch``. Per member: ``initial_theta``, ``status``
        (CF flags), ``value``, ``member_branch`` (-1: not completed), ``end_time`` and every time
        series of the runs on ``(member, t)`` under its own name; per branch: ``branch_members``,
        ``branch_probability``, ``branch_probability_error``, ``branch_mean``, ``branch_std``,
        ``branch_standard_error``, ``branch_min``, ``branch_max``; scalars ``ensemble_mean``,
        ``ensemble_std``, ``ensemble_standard_error``. Every variable has ``long_name`` and
        ``units`` (the series' from the vehicle's table); the global attributes hold the
        ``[ensemble]`` table (``ensemble_*``), the counts, the scenario and the provenance of
        :func:`~headway.simulation.files.provenance`.
        """
        import xarray as xr

        variables = _variables(self.kind)
        var_long, var_units = variables.get(self.spec.variable, (self.spec.variable, ""))
        what = self.spec.describe_statistic()
        data = {n: (("member", "t"), v) for n, v in self.series.items()}
        data.update(
            initial_theta=("member", self.headings),
            status=("member", self.status),
            value=("member", self.values),
            member_branch=("member", self.labels.astype(np.int32)),
            end_time=("member", self.end_time),
            branch_members=("branch", np.array([b.count for b in self.branches], dtype=np.int32)),
            ensemble_mean=((), self.mean),
            ensemble_std=((), self.std),
            ensemble_standard_error=((), self.standard_error),
        )
        for name in ("probability", "probability_error", "mean", "std", "standard_error", "min", "max"):
            attr = {"min": "minimum", "max": "maximum"}.get(name, name)
            data[f"branch_{name}"] = ("branch", np.array([getattr(b, attr) for b in self.branches], dtype=float))
        ds = xr.Dataset(data, coords={"member": ("member", np.arange(self.size, dtype=np.int32)),
                                      "t": ("t", np.asarray(self.t, dtype=float)),
                                      "branch": ("branch", np.arange(len(self.branches), dtype=np.int32))})
        describe(ds, variables)
        eps = self.spec.perturbation
        table = {
            "member": ("ensemble member k: its initial heading is theta0 + k * perturbation", "1"),
            "branch": ("branch: a cluster of the members' values, numbered by increasing value", "1"),
            "initial_theta": (f"initial heading of the member, {self.theta0!r} + member * {eps!r}", "rad"),
            "status": ("status of the member's run", "1"),
            "value": (f"{what}: the member's value ({var_long})", var_units),
            "member_branch": ("branch of the member (-1: not completed, left out of the statistics)", "1"),
            "end_time": ("time of the member's last sample", "T"),
            "branch_members": ("number of members in the branch", "1"),
            "branch_probability": ("share of the completed members in the branch", "1"),
            "branch_probability_error": ("binomial standard error of the share, sqrt(p (1 - p) / n)", "1"),
            "branch_mean": (f"mean over the branch of the {what}", var_units),
            "branch_std": (f"standard deviation (ddof = 1) over the branch of the {what}", var_units),
            "branch_standard_error": (f"standard error of the branch mean of the {what}", var_units),
            "branch_min": (f"smallest {what} in the branch", var_units),
            "branch_max": (f"largest {what} in the branch", var_units),
            "ensemble_mean": (f"mean over the completed members of the {what}", var_units),
            "ensemble_std": (f"standard deviation (ddof = 1) over the completed members of the {what}", var_units),
            "ensemble_standard_error": (f"standard error of the mean of the {what}, std / sqrt(n)", var_units),
        }
        describe(ds, table)
        for name in self.series:  # a series the vehicle does not describe still says what it is
            if "long_name" not in ds[name].attrs:
                ds[name].attrs.update(long_name=name, units="")
        ds["status"].attrs.update(flag_values=np.arange(len(STATUS_MEANINGS), dtype=np.int8),
                                  flag_meanings=" ".join(STATUS_MEANINGS))
        ds.attrs = {
            "title": f"headway {self.kind} ensemble",
            "vehicle": self.kind,
            "ensemble_size": self.spec.size,
            "ensemble_perturbation": eps,
            "ensemble_variable": self.spec.variable,
            "ensemble_statistic": self.spec.statistic,
            "ensemble_window": self.spec.window,
            "ensemble_gap": self.spec.gap,
            "ensemble_theta0": self.theta0,
            "ensemble_description": f"{what}; member k starts at initial.theta = {self.theta0!r} + k * {eps!r} rad",
            "n_completed": self.n_completed,
            "n_diverged": self.n_diverged,
            "n_failed": self.n_failed,
            "status": "completed" if self.n_completed == self.size else "diverged",
            "member_errors": json.dumps({str(k): v for k, v in self.errors.items()}),
        }
        for k in ("scenario_source", "scenario_toml", "fingerprint"):
            if self.attrs.get(k):
                ds.attrs[k] = str(self.attrs[k])
        try:
            note = get_vehicle(self.kind).units_note
        except KeyError:
            note = ""
        if note:
            ds.attrs["units_note"] = note
        ds.attrs.update(provenance(self.attrs.get("provenance")))
        return ds

    def to_netcdf(self, path) -> Path:
        """Write :meth:`to_xarray` to ``path`` (netCDF4 via h5netcdf) atomically.

        Parameters
        ----------
        path : str or os.PathLike

        Returns
        -------
        pathlib.Path
            The file written.
        """
        ds = self.to_xarray()
        return atomic_write(path, lambda tmp: ds.to_netcdf(tmp, engine="h5netcdf"))

    @classmethod
    def from_xarray(cls, ds) -> "Ensemble":
        """The ensemble a dataset of :meth:`to_xarray` holds (branches recomputed from the values).

        Parameters
        ----------
        ds : xarray.Dataset

        Returns
        -------
        Ensemble
        """
        a = ds.attrs
        window = float(a["ensemble_window"])
        spec = EnsembleSpec(size=int(a["ensemble_size"]), perturbation=float(a["ensemble_perturbation"]),
                            variable=str(a["ensemble_variable"]), statistic=str(a["ensemble_statistic"]),
                            window=window, gap=float(a["ensemble_gap"]))
        series = {n: np.asarray(v.values) for n, v in ds.data_vars.items() if v.dims == ("member", "t")}
        errors = {int(k): v for k, v in json.loads(a.get("member_errors", "{}") or "{}").items()}
        keep = {k: a[k] for k in ("scenario_source", "scenario_toml", "fingerprint") if k in a}
        keep["provenance"] = {k: a[k] for k in ("source", "history", "git_revision") if k in a}
        keep["provenance"].update({k: v for k, v in a.items() if str(k).endswith("_version")})
        return cls(spec, str(a["vehicle"]), float(a["ensemble_theta0"]), np.asarray(ds["status"].values),
                   np.asarray(ds["value"].values), np.asarray(ds["t"].values), series,
                   np.asarray(ds["end_time"].values), keep, errors)

    @classmethod
    def from_netcdf(cls, path) -> "Ensemble":
        """Read a file written by :meth:`to_netcdf` (or by ``headway run`` on an ensemble scenario).

        Parameters
        ----------
        path : str or os.PathLike

        Returns
        -------
        Ensemble
        """
        import xarray as xr

        with xr.open_dataset(path, engine="h5netcdf") as ds:
            return cls.from_xarray(ds.load())

    # -- views ---------------------------------------------------------------------------------

    def plot(self, fig=None, **kwargs):
        """Member curves of heading and the clustered variable against time, coloured by branch,
        and a histogram of the values (:func:`headway.plotting.ensemble.plot_ensemble`).

        Parameters
        ----------
        fig : matplotlib.figure.Figure, optional
            Drawn into if given, else a new figure.
        **kwargs
            Passed to :func:`~headway.plotting.ensemble.plot_ensemble` (``out_path``).

        Returns
        -------
        matplotlib.figure.Figure
        """
        from ..plotting.ensemble import plot_ensemble

        return plot_ensemble(self, fig=fig, **kwargs)

    def summary(self) -> str:
        """The branch statistics as a text table (what ``headway run`` prints)."""
        eps = self.spec.perturbation
        units = f" ({self.units})" if self.units else ""
        lines = [f"ensemble of {self.size} {self.kind} runs: initial.theta = {self.theta0:.6g} + k * {eps:.3g} rad, "
                 f"k = 0 .. {self.size - 1}; {self.n_completed} completed, {self.n_diverged} diverged, "
                 f"{self.n_failed} failed",
                 f"{self.spec.describe_statistic()}{units}:",
                 f"  all completed   n = {self.n_completed}   mean {self.mean:.6g}   std {self.std:.3g}   "
                 f"standard error {self.standard_error:.3g}",
                 "  branch  members  probability          mean         std   std error         min         max"]
        for b in self.branches:
            lines.append(f"  {b.index:6d}  {b.count:7d}  {b.probability:5.3f} ± {b.probability_error:5.3f}  "
                         f"{b.mean:12.6g} {b.std:11.3g} {b.standard_error:11.3g} {b.minimum:11.6g} {b.maximum:11.6g}")
        for k, e in sorted(self.errors.items())[:5]:
            lines.append(f"  member {k} failed: {e}")
        return "\n".join(lines)

    def __repr__(self) -> str:
        br = ", ".join(f"{b.mean:.4g} (p = {b.probability:.2f})" for b in self.branches)
        return (f"Ensemble({self.kind}, {self.size} members, {self.n_completed} completed; "
                f"{self.spec.describe_statistic()}: mean {self.mean:.4g} ± {self.standard_error:.2g}; "
                f"{len(self.branches)} branch{'es' if len(self.branches) != 1 else ''}: {br})")


@dataclass(frozen=True)
class LevelComparison:
    """Two ensembles of one scenario at two refinement levels, held against the ensemble criterion.

    The criterion of docs/foil-convergence.md: the levels agree when every branch has the same
    probability at both within twice the pooled binomial error, on each branch present at both
    the difference of the means widened by twice its standard error is within ``rel`` of the
    finer level's mean, and the ensemble-mean headings are within ``heading_tol``.

    Parameters
    ----------
    rows : tuple of dict
        One per branch (matched across the levels, see :func:`compare_levels`): ``p_coarse``,
        ``p_fine``, ``p_bound`` (twice the pooled binomial error), ``p_ok``; where the branch is at
        both levels ``mean_coarse``, ``mean_fine``, ``difference`` (relative to the finer mean),
        ``bound`` (the difference plus twice its standard error, relative) and ``mean_ok``.
    heading_gap : float
        max over the common samples of |mean heading of the coarse - of the fine ensemble| (rad);
        NaN without heading series.
    rel, heading_tol : float
        The tolerances used.

    Attributes
    ----------
    agree : bool
        Whether the two levels agree (branches, means and heading).
    """

    rows: tuple[dict, ...]
    heading_gap: float
    rel: float
    heading_tol: float

    @property
    def agree(self) -> bool:
        """Whether the two levels agree (branches, means and heading)."""
        return (all(r["p_ok"] and r.get("mean_ok", True) for r in self.rows)
                and not self.heading_gap > self.heading_tol)

    def summary(self) -> str:
        """A text table of the comparison."""
        lines = [f"levels {'agree' if self.agree else 'disagree'} (means within {100 * self.rel:g} %, headings within "
                 f"{self.heading_tol:g} rad): heading gap {self.heading_gap:.3g} rad",
                 "  p coarse  p fine   bound  ok   mean coarse   mean fine   difference  with 2 se  ok"]
        for r in self.rows:
            line = f"  {r['p_coarse']:8.3f} {r['p_fine']:7.3f} {r['p_bound']:7.3f}  {'yes' if r['p_ok'] else 'no ':3s}"
            if "mean_ok" in r:
                line += (f"  {r['mean_coarse']:12.6g} {r['mean_fine']:11.6g} {100 * r['difference']:10.3f} % "
                         f"{100 * r['bound']:8.3f} %  {'yes' if r['mean_ok'] else 'no'}")
            lines.append(line)
        return "\n".join(lines)


def compare_levels(coarse: Ensemble, fine: Ensemble, *, rel: float = 0.03, heading_tol: float = 0.05) -> LevelComparison:
    """Hold an ensemble at a refinement level against the one at the next finer level.

    Branches are matched by their means: a branch of ``coarse`` is the branch of ``fine`` with
    the nearest mean, if that is within ``fine.spec.gap`` of it (relative; each used once); a
    branch without a match has probability 0 at the other level. Per branch: probabilities
    ``p1, p2`` of ``n1, n2`` completed members agree when ``|p1 - p2| <= 2 sqrt(q (1 - q) (1/n1
    + 1/n2))``, ``q = (n1 p1 + n2 p2) / (n1 + n2)`` the pooled share (when that bound is 0: when
    they are equal); means agree when ``|m1 - m2| + 2 sqrt(se1^2 + se2^2) <= rel |m2|`` (a branch
    of one member has no standard error: its means never agree, more members are needed).

    Parameters
    ----------
    coarse, fine : Ensemble
        The two levels (the same variable and statistic).
    rel : float
        Relative tolerance of the means (default 3 %).
    heading_tol : float
        Tolerance of the ensemble-mean heading histories (rad; default 0.05).

    Returns
    -------
    LevelComparison
    """
    gap = fine.spec.gap
    used: set[int] = set()
    pairs = []
    for b in coarse.branches:
        near = [f for f in fine.branches if f.index not in used and abs(f.mean - b.mean) <= gap * abs(f.mean)]
        match = min(near, key=lambda f: abs(f.mean - b.mean), default=None)
        if match is not None:
            used.add(match.index)
        pairs.append((b, match))
    pairs += [(None, f) for f in fine.branches if f.index not in used]
    n1, n2 = coarse.n_completed, fine.n_completed
    rows = []
    for b1, b2 in pairs:
        p1 = b1.probability if b1 is not None else 0.0
        p2 = b2.probability if b2 is not None else 0.0
        q = (n1 * p1 + n2 * p2) / (n1 + n2)
        bound = 2.0 * math.sqrt(q * (1.0 - q) * (1.0 / n1 + 1.0 / n2))
        row = {"p_coarse": p1, "p_fine": p2, "p_bound": bound,
               "p_ok": bool(abs(p1 - p2) <= bound) if bound > 0 else math.isclose(p1, p2)}
        if b1 is not None and b2 is not None:
            se = math.hypot(b1.standard_error, b2.standard_error)
            diff = abs(b1.mean - b2.mean) / abs(b2.mean)
            widened = diff + 2.0 * se / abs(b2.mean)
            row.update(mean_coarse=b1.mean, mean_fine=b2.mean, difference=diff, bound=widened,
                       mean_ok=bool(widened <= rel))  # NaN (one member) compares false
        rows.append(row)
    gap_theta = math.nan
    if "theta" in coarse.series and "theta" in fine.series and coarse.t.size and fine.t.size:
        a, b = np.round(coarse.t, 9), np.round(fine.t, 9)
        common = np.intersect1d(a, b)
        if common.size:
            mean_a = np.nanmean(coarse.series["theta"][coarse.completed], axis=0)[np.searchsorted(a, common)]
            mean_b = np.nanmean(fine.series["theta"][fine.completed], axis=0)[np.searchsorted(b, common)]
            gap_theta = float(np.nanmax(np.abs(mean_a - mean_b)))
    return LevelComparison(tuple(rows), gap_theta, rel, heading_tol)


def _variables(kind: str) -> dict:
    try:
        return get_vehicle(kind).variables
    except KeyError:
        return {}


def _spec_of(scenario) -> EnsembleSpec:
    spec = getattr(scenario, "ensemble", None)
    if spec is None:
        raise ScenarioError("ensemble", None, "the scenario has no [ensemble] table (size, perturbation)")
    return spec


# -- running ----------------------------------------------------------------------------------

class EnsembleInterrupted(Interrupted):
    """An ensemble stopped by a signal: the members done are journaled, a new call resumes.

    Parameters
    ----------
    signum : int
        The signal.
    done, total : int
        Members finished (journaled) and in the ensemble.
    journal : Path or None
        Where they are kept (``None``: the call had no output, nothing is kept).
    """

    def __init__(self, signum: int, done: int, total: int, journal):
        super().__init__(signum)
        self.done, self.total, self.journal = done, total, journal


def member_sweep(scenario) -> SweepSpec:
    """The members of an ensemble scenario as a sweep: one point per member, over ``initial.theta``.

    Point ``k`` is the scenario without its ``[ensemble]`` table and with ``initial.theta =
    theta0 + k * perturbation``; each point keeps its time series (``keep_series``) and its
    ``status``. Every member is validated here.

    Parameters
    ----------
    scenario : Scenario
        An ensemble scenario parsed from a file or a table.

    Returns
    -------
    SweepSpec
    """
    spec = _spec_of(scenario)
    if not scenario.raw:
        raise ScenarioError("ensemble", spec, "needs a scenario parsed from a file or a table (parse_scenario, "
                                              "load_scenario): its members are made from the table")
    base = copy.deepcopy({k: v for k, v in scenario.raw.items() if k != "ensemble"})
    sweep = SweepSpec(base, {"initial.theta": spec.headings(scenario.initial.theta)}, ("status",),
                      keep_series=True, method="adaptive", source=scenario.source)
    for k in range(spec.size):
        try:
            sweep.scenario_for(k)
        except ScenarioError as exc:
            raise ScenarioError(exc.key, exc.value, f"{exc.allowed} (at ensemble member {k})") from None
    return sweep


def ensemble_fingerprint(scenario) -> str:
    """Hash of the members' runs and of the ``[ensemble]`` table: what a finished file was made of.

    Parameters
    ----------
    scenario : Scenario
        An ensemble scenario.

    Returns
    -------
    str
        16 hexadecimal digits.
    """
    payload = json.dumps({"members": member_sweep(scenario).fingerprint(),
                          "ensemble": dataclasses.asdict(_spec_of(scenario))}, sort_keys=True)
    return hashlib.sha256(payload.encode()).hexdigest()[:16]


def run_ensemble(
    scenario,
    output=None,
    *,
    scheduler: str | None = None,
    client=None,
    n_workers: int | None = None,
    chunk_size: int | None = None,
    progress: bool = False,
    force: bool = False,
    on_member: Callable[[list[int]], None] | None = None,
) -> Ensemble:
    """Run the members of an ensemble scenario on Dask and return the :class:`Ensemble`.

    Parameters
    ----------
    scenario : Scenario
        A scenario with an ``[ensemble]`` table (:func:`headway.load_scenario`).
    output : path, optional
        ``.nc`` file to write (atomically, when every member is done). The members are journaled
        in ``output + ".partial"`` as they finish, so a call stopped by a signal or a crash and
        made again computes only the missing ones. Without an output the journal lives in a
        temporary folder and nothing is written.
    scheduler : str, optional
        Address of a Dask scheduler; default a local cluster of single-threaded worker processes
        (:func:`headway.analysis.sweep.local_cluster`).
    client : distributed.Client, optional
        Use this client instead.
    n_workers : int, optional
        Workers of the local cluster (default: the number of cores).
    chunk_size : int, optional
        Members per task (default: about 8 tasks per worker).
    progress : bool
        Show a progress bar over the members (on stderr).
    force : bool
        Recompute every member (journal discarded, an existing output replaced). Without it an
        existing output is read back when it is this ensemble's finished file (same members, same
        ``[ensemble]`` table) and refused otherwise.
    on_member : callable, optional
        Called with the members of each task once they are journaled.

    Returns
    -------
    Ensemble

    Raises
    ------
    ScenarioError
        No ``[ensemble]`` table, an output that cannot be used, or Dask missing.
    EnsembleInterrupted
        When a signal asked to stop (inside :func:`headway.simulation.interrupt.catching_interrupts`):
        the finished members stay in the journal.
    """
    sweep = member_sweep(scenario)
    spec = _spec_of(scenario)
    if output is not None:
        output = Path(output)
        if output.suffix != ".nc":
            raise ScenarioError("<output>", str(output), "an ensemble is written to a .nc file")
        if output.exists() and not force:
            try:
                import xarray as xr

                with xr.open_dataset(output, engine="h5netcdf") as ds:
                    same = ds.attrs.get("fingerprint") == ensemble_fingerprint(scenario)
            except Exception:  # noqa: BLE001 - unreadable: not this ensemble's file
                same = False
            if not same:
                raise ScenarioError("<output>", str(output), "exists and is not the finished file of this ensemble; "
                                                             "pass force=True (--force) to overwrite it")
            ens = Ensemble.from_netcdf(output)
            ens.report = None
            return ens
    built: list[Ensemble] = []
    bar = None
    if progress:
        import sys

        from tqdm import tqdm

        bar = tqdm(total=spec.size, desc="ensemble", unit="run", file=sys.stderr, leave=False)

    def assembler(_sweep, results):
        built.append(Ensemble.from_members(scenario, results))
        return built[-1].to_xarray()

    def on_result(indices):
        if bar is not None:
            bar.update(len(indices))
        if on_member is not None:
            on_member(indices)

    tmp = None
    try:
        if output is None:
            tmp = tempfile.TemporaryDirectory(prefix="headway-ensemble-")
            target = Path(tmp.name) / "ensemble.nc"
        else:
            target = output
        report = run_sweep(sweep, target, scheduler=scheduler, client=client, n_workers=n_workers,
                           chunk_size=chunk_size, on_result=on_result, force=force, assembler=assembler)
        if bar is not None:
            bar.n = report.n_already_done + report.n_computed
            bar.refresh()
    finally:
        if bar is not None:
            bar.close()
        if tmp is not None:
            tmp.cleanup()
    if report.interrupted:
        raise EnsembleInterrupted(report.interrupted, report.n_already_done + report.n_computed, spec.size,
                                  journal_path(output) if output is not None else None)
    ens = built[-1]
    ens.report = report
    return ens

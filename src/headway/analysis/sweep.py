"""Parameter sweeps: a base scenario, axes over its keys, metrics per point, run on Dask.

A sweep file names a base scenario (a path relative to the sweep file, or ``"headway:NAME"`` for a
scenario bundled with headway) and axes over any scenario key::

    scenario = "cart-fig4.toml"
    method = "adaptive"                       # or "batch" (cart only: many runs per kernel call)
    [axes]
    "control.kp" = [0.25, 0.5, 1.0, 2.0]
    "initial.c" = { start = -3.0, stop = 0.0, num = 61 }
    "control.heading_step" = { start = -0.6, stop = 0.6, num = 25 }
    [metrics]
    names = ["status", "final_speed", "final_heading_error", "max_abs_c", "settling_time"]
    keep_series = false

Axis values are a list, ``{start, stop, num}`` (evenly spaced, both ends included) or
``{start, stop, num, log = true}`` (geometric). ``control.heading_step`` is derived: the desired
heading becomes a single step at t = 0 to ``initial.theta + step``.

The result is one labelled :class:`xarray.Dataset` with one dimension per axis, named by its key.
Execution (:func:`run_sweep`) goes through ``dask.distributed``; finished points are journaled
next to the output (``OUT.partial/``) as they arrive, so an interrupted sweep re-run with the
same output computes only the missing points, and a worker that dies loses no finished result.
A stop requested by a signal (:mod:`headway.simulation.interrupt`) ends :func:`run_sweep` within a
moment, the journal kept. Running a sweep again onto its finished output computes nothing
(``force=True`` recomputes every point).
"""
from __future__ import annotations

import copy
import hashlib
import json
import logging
import math
import os
import shutil
import signal
import threading
import time
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import numpy as np

from ..io.scenario import ScenarioError, parse_scenario, simulate
from ..registry import get as get_vehicle
from ..scenarios import path as bundled_path
from ..simulation.interrupt import check as check_interrupt
from ..simulation.interrupt import requested
from .metrics import METRICS, compute_metrics

__all__ = ["SweepSpec", "load_sweep", "parse_sweep", "run_point", "run_sweep", "SweepReport", "DERIVED_AXES",
           "local_cluster", "output_fingerprint", "journal_path", "load_partial"]

DERIVED_AXES = ("control.heading_step",)
_SECTIONS = ("vehicle", "initial", "control", "simulation", "shedding")
_STATUS_ERROR = 2


@dataclass(frozen=True)
class SweepSpec:
    """A validated sweep: the base scenario (as parsed TOML), axes, metrics and method.

    Parameters
    ----------
    base : dict
        The base scenario as parsed TOML.
    axes : dict of str -> numpy.ndarray
        ``"section.key"`` -> the values of that axis, in order (C order over the axes).
    metrics : tuple of str
        Names of :data:`~headway.analysis.metrics.METRICS` computed per point.
    keep_series : bool
        Keep each point's time series in its result (``_t``, ``_series``).
    method : {"adaptive", "batch"}
        One run per point, or many per call of the vehicle's batch kernel.
    source : str
        Where the sweep came from, for messages.
    options : dict
        Options of the metrics (``tail``, ``settle_tol``).

    Attributes
    ----------
    shape : tuple of int
        Points per axis.
    size : int
        Points in all.
    """

    base: dict
    axes: dict[str, np.ndarray]
    metrics: tuple[str, ...]
    keep_series: bool = False
    method: str = "adaptive"
    source: str = ""
    options: dict = field(default_factory=dict)

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(len(v) for v in self.axes.values())

    @property
    def size(self) -> int:
        return int(np.prod(self.shape)) if self.axes else 1

    def point(self, index: int) -> dict[str, float]:
        """Axis values of the point with flat (C-order) ``index``.

        Parameters
        ----------
        index : int
            Flat index, ``0 <= index < size``.

        Returns
        -------
        dict of str -> float
            Axis key -> value.
        """
        idx = np.unravel_index(index, self.shape) if self.axes else ()
        return {k: float(v[i]) for (k, v), i in zip(self.axes.items(), idx)}

    def raw_for(self, index: int) -> dict:
        """The scenario dict of one point.

        Parameters
        ----------
        index : int
            Flat index.

        Returns
        -------
        dict
            The base with the point's axis values set (a copy).
        """
        raw = copy.deepcopy(self.base)
        for key, value in self.point(index).items():
            _set_key(raw, key, value)
        return raw

    def scenario_for(self, index: int):
        """The validated scenario of sweep point ``index`` (flat index over the axes).

        Parameters
        ----------
        index : int
            Flat index.

        Returns
        -------
        Scenario
        """
        return parse_scenario(self.raw_for(index), f"{self.source}[{index}]")

    def fingerprint(self) -> str:
        """Hash of everything that determines the results (to refuse mixing sweeps on resume)."""
        payload = json.dumps(
            {"base": self.base, "axes": {k: list(map(float, v)) for k, v in self.axes.items()},
             "metrics": list(self.metrics), "keep_series": self.keep_series, "method": self.method,
             "options": self.options},
            sort_keys=True, default=str,
        )
        return hashlib.sha256(payload.encode()).hexdigest()[:16]


def _set_key(raw: dict, key: str, value: float):
    section, name = key.split(".", 1)
    if key == "control.heading_step":
        theta0 = float(raw.get("initial", {}).get("theta", 0.0))
        raw.setdefault("control", {})["heading"] = [[0.0, theta0 + value]]
        return
    raw.setdefault(section, {})[name] = value


def _axis_values(key: str, spec) -> np.ndarray:
    where = f"axes.{key}"
    if isinstance(spec, list):
        if not spec:
            raise ScenarioError(where, spec, "must be a non-empty list of numbers or {start, stop, num}")
        vals = []
        for i, v in enumerate(spec):
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise ScenarioError(f"{where}[{i}]", v, "must be a finite number")
            vals.append(float(v))
        arr = np.array(vals)
    elif isinstance(spec, dict):
        extra = set(spec) - {"start", "stop", "num", "log"}
        if extra:
            raise ScenarioError(f"{where}.{sorted(extra)[0]}", spec[sorted(extra)[0]], "unknown key; allowed: start, stop, num, log")
        for k in ("start", "stop", "num"):
            if k not in spec:
                raise ScenarioError(f"{where}.{k}", None, "required (axis = {start, stop, num})")
        start, stop, num = spec["start"], spec["stop"], spec["num"]
        for k, v in (("start", start), ("stop", stop)):
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise ScenarioError(f"{where}.{k}", v, "must be a finite number")
        if isinstance(num, bool) or not isinstance(num, int) or num < 1:
            raise ScenarioError(f"{where}.num", num, "must be an integer >= 1")
        if spec.get("log", False):
            if start <= 0 or stop <= 0:
                raise ScenarioError(where, spec, "log spacing needs start > 0 and stop > 0")
            arr = np.geomspace(start, stop, num)
        else:
            arr = np.linspace(start, stop, num)
    else:
        raise ScenarioError(where, spec, "must be a list of numbers or {start, stop, num}")
    if len(np.unique(arr)) != len(arr):
        raise ScenarioError(where, list(arr), "axis values must be distinct")
    return arr


def parse_sweep(raw: dict, base_dir: Path | str = ".", source: str = "") -> SweepSpec:
    """Validate a sweep given as a dict (the parsed TOML); the base scenario is read from disk.

    Parameters
    ----------
    raw : dict
        The sweep's tables (module docstring).
    base_dir : str or Path
        Folder the base scenario's path is relative to.
    source : str
        Where the sweep came from, for messages.

    Returns
    -------
    SweepSpec
        Every point validated (``ScenarioError`` naming the first bad one).
    """
    allowed = {"scenario", "axes", "metrics", "method"}
    for k in raw:
        if k == "options":  # was accepted and ignored: say where the metric options go
            raise ScenarioError("options", raw[k], "not a sweep table: the metrics' options are metrics.tail and "
                                "metrics.settle_tol")
        if k not in allowed:
            raise ScenarioError(k, raw[k], f"unknown key; allowed: {', '.join(sorted(allowed))}")
    if "scenario" not in raw or not isinstance(raw["scenario"], str):
        raise ScenarioError("scenario", raw.get("scenario"), "required: the base scenario file, relative to the sweep file")
    if raw["scenario"].startswith("headway:"):
        try:
            base_path = Path(str(bundled_path(raw["scenario"][len("headway:"):])))
        except FileNotFoundError as exc:
            raise ScenarioError("scenario", raw["scenario"], str(exc)) from None
    else:
        base_path = Path(base_dir) / raw["scenario"]
    try:
        base = tomllib.loads(base_path.read_text())
    except OSError:
        raise ScenarioError("scenario", raw["scenario"], f"cannot read {base_path}") from None
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError("scenario", raw["scenario"], f"is not valid TOML ({exc})") from None
    base_sc = parse_scenario(base, str(base_path))
    if base_sc.ensemble is not None:
        raise ScenarioError("scenario", raw["scenario"], "has an [ensemble] table: a sweep runs single scenarios; "
                                                         "remove the table (an ensemble runs with 'headway run')")

    axes_raw = raw.get("axes", {})
    if not isinstance(axes_raw, dict) or not axes_raw:
        raise ScenarioError("axes", axes_raw, "needs at least one axis: \"section.key\" = [values]")
    axes = {}
    for key, spec in axes_raw.items():
        parts = key.split(".")
        if len(parts) != 2 or parts[0] not in _SECTIONS:
            raise ScenarioError(f"axes.{key}", spec, f"axis keys are 'section.key' with section in {', '.join(_SECTIONS)}")
        if key == "vehicle.kind":
            raise ScenarioError(f"axes.{key}", spec, "the vehicle kind cannot be swept")
        axes[key] = _axis_values(key, spec)

    method = raw.get("method", "adaptive")
    if method not in ("adaptive", "batch"):
        raise ScenarioError("method", method, "must be 'adaptive' or 'batch'")
    vehicle = get_vehicle(base_sc.kind)
    if method == "batch" and vehicle.batch is None:
        raise ScenarioError("method", method, f"'batch' is not available for the {base_sc.kind}; use 'adaptive'")
    if method == "batch" and base_sc.control.name not in vehicle.batch_laws:
        raise ScenarioError("method", method, f"'batch' has no {base_sc.control.name!r} law; use 'adaptive'")

    met = raw.get("metrics", {})
    if not isinstance(met, dict):
        raise ScenarioError("metrics", met, "must be a table with names = [...] and keep_series")
    for k in met:
        if k not in ("names", "keep_series", "tail", "settle_tol"):
            raise ScenarioError(f"metrics.{k}", met[k], "unknown key; allowed: names, keep_series, tail, settle_tol")
    names = met.get("names", ["status", "final_speed", "final_heading_error"])
    if not isinstance(names, list) or not names:
        raise ScenarioError("metrics.names", names, "must be a non-empty list")
    for i, n in enumerate(names):
        if n not in METRICS:
            raise ScenarioError(f"metrics.names[{i}]", n, f"unknown metric; allowed: {', '.join(METRICS)}")
    keep = met.get("keep_series", False)
    if not isinstance(keep, bool):
        raise ScenarioError("metrics.keep_series", keep, "must be true or false")
    options = {}
    for k, default in (("tail", 0.05), ("settle_tol", 0.01)):
        v = met.get(k, default)
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not (0 < v <= (1 if k == "tail" else math.inf)):
            raise ScenarioError(f"metrics.{k}", v, "must be a number in (0, 1]" if k == "tail" else "must be > 0")
        options[k] = float(v)
    spec = SweepSpec(base, axes, tuple(names), keep, method, source, options)

    # every point must be a valid scenario: report the first bad one by its axis values
    for index in range(spec.size) if spec.size <= 200_000 else (0, spec.size - 1):
        if index % 1000 == 999:
            check_interrupt()  # a large sweep takes a while to check
        try:
            spec.scenario_for(index)
        except ScenarioError as exc:
            where = ", ".join(f"{k} = {v:g}" for k, v in spec.point(index).items())
            raise ScenarioError(exc.key, exc.value, f"{exc.allowed} (at sweep point {where})") from None
    return spec


def load_sweep(path) -> SweepSpec:
    """Read and validate a sweep TOML file.

    Parameters
    ----------
    path : str or os.PathLike
        The sweep file; its base scenario is relative to its folder.

    Returns
    -------
    SweepSpec
    """
    path = Path(path)
    try:
        raw = tomllib.loads(path.read_text())
    except OSError as exc:
        raise ScenarioError("<file>", str(path), f"cannot be read ({exc.strerror})") from None
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError("<file>", str(path), f"is not valid TOML ({exc})") from None
    return parse_sweep(raw, path.parent, str(path))


# -- running points ---------------------------------------------------------------------------

def run_point(spec: SweepSpec, index: int) -> dict[str, Any]:
    """Simulate one point and return its metrics (and series when kept).

    Parameters
    ----------
    spec : SweepSpec
    index : int
        Flat index of the point.

    Returns
    -------
    dict
        The metrics, ``_diverged`` and, with ``keep_series``, ``_t`` and ``_series``; a point that
        raised has NaN metrics, ``status = 2`` and the message in ``_error``.
    """
    try:
        res = simulate(spec.scenario_for(index))
    except Exception as exc:  # noqa: BLE001 - a failed point is recorded, never fatal to the sweep
        failed: dict[str, Any] = {n: math.nan for n in spec.metrics}
        if "status" in failed:
            failed["status"] = float(_STATUS_ERROR)
        failed["_error"] = f"{type(exc).__name__}: {exc}"
        return failed
    out: dict[str, Any] = compute_metrics(res, spec.metrics, **spec.options)
    if spec.keep_series:
        out["_t"] = np.asarray(res.t)
        out["_series"] = {k: np.asarray(v) for k, v in res.series.items()}
    out["_diverged"] = not res.completed
    return out


def _run_chunk(spec: SweepSpec, indices: list[int]) -> tuple[list[int], list[dict]]:
    if spec.method == "batch":
        batch = get_vehicle(spec.base["vehicle"]["kind"]).batch
        assert batch is not None  # parse_sweep refuses method = "batch" for a vehicle without one
        return indices, batch(spec, indices)
    return indices, [run_point(spec, i) for i in indices]


# -- the journal: one file per finished chunk -------------------------------------------------

def journal_path(output) -> Path:
    """The folder where the finished points of a sweep into ``output`` are journaled.

    Parameters
    ----------
    output : str or os.PathLike
        The sweep's output file.

    Returns
    -------
    pathlib.Path
        ``output + ".partial"``.
    """
    return Path(str(output) + ".partial")


class _Journal:
    def __init__(self, output: Path, spec: SweepSpec):
        self.dir = journal_path(output)
        self.spec = spec

    def open(self) -> set[int]:
        """Create or reopen the journal; return the indices already done."""
        manifest = self.dir / "manifest.json"
        fp = self.spec.fingerprint()
        if self.dir.exists():
            try:
                old = json.loads(manifest.read_text()).get("fingerprint")
            except (OSError, ValueError):
                old = None
            if old != fp:
                raise ScenarioError("<output>", str(self.dir),
                                    "holds partial results of a different sweep; remove it or choose another output")
        else:
            self.dir.mkdir(parents=True)
            tmp = manifest.with_suffix(".tmp")
            tmp.write_text(json.dumps({"fingerprint": fp, "shape": self.spec.shape}))
            os.replace(tmp, manifest)
        spec_file = self.dir / "spec.pkl"
        if not spec_file.exists():  # what a reader of the partial map needs (load_partial)
            import pickle

            tmp = spec_file.with_suffix(".tmp")
            with open(tmp, "wb") as fh:
                pickle.dump(self.spec, fh)
            os.replace(tmp, spec_file)
        done = set()
        for f in self.dir.glob("chunk-*.pkl"):
            done.update(self._read(f)[0])
        return done

    def write(self, indices: list[int], results: list[dict]):
        import pickle

        name = self.dir / f"chunk-{indices[0]:09d}-{len(indices)}.pkl"
        tmp = name.with_suffix(".tmp")
        with open(tmp, "wb") as fh:
            pickle.dump((list(indices), results), fh)
        os.replace(tmp, name)

    @staticmethod
    def _read(path):
        import pickle

        with open(path, "rb") as fh:
            return pickle.load(fh)

    def load_all(self) -> dict[int, dict]:
        out = {}
        for f in sorted(self.dir.glob("chunk-*.pkl")):
            idx, res = self._read(f)
            for i, r in zip(idx, res):
                out[i] = r
        return out

    def remove(self):
        shutil.rmtree(self.dir, ignore_errors=True)


@dataclass
class SweepReport:
    """What a call of :func:`run_sweep` did.

    Parameters
    ----------
    output : pathlib.Path
        The output file.
    n_points : int
        Points of the sweep.
    n_computed : int
        Points computed by this call (before the stop, if stopped).
    n_already_done : int
        Points found done (in the journal, or the finished output).
    n_diverged, n_failed : int
        Points that diverged, or raised.
    errors : list of str
        Messages of the failed points.
    up_to_date : bool
        The output was already this sweep's finished dataset (nothing computed).
    interrupted : int
        The number of the signal that stopped it (0: not stopped); the points done then are kept
        in the journal.
    """

    output: Path
    n_points: int
    n_computed: int
    n_already_done: int
    n_diverged: int
    n_failed: int
    errors: list[str] = field(default_factory=list)
    up_to_date: bool = False
    interrupted: int = 0


def output_fingerprint(output) -> str | None:
    """The fingerprint recorded in a finished sweep dataset (``None`` if it is not one).

    Parameters
    ----------
    output : str or os.PathLike
        A ``.nc`` or ``.zarr`` output.

    Returns
    -------
    str or None
    """
    ds = _open_output(output)
    if ds is None:
        return None
    with ds:
        fp = ds.attrs.get("fingerprint")
    return str(fp) if fp is not None else None


def _open_output(output):
    import xarray as xr

    output = Path(output)
    try:
        if output.suffix == ".zarr":
            return xr.open_zarr(output, consolidated=False)
        return xr.open_dataset(output, engine="h5netcdf")
    except Exception:  # noqa: BLE001 - anything unreadable is simply not a finished sweep
        return None


def _finished_report(spec: SweepSpec, output: Path) -> SweepReport:
    """The report of an output that is already complete (the counts read from its status)."""
    n_div = n_fail = 0
    ds = _open_output(output)
    if ds is not None:
        with ds:
            if "status" in ds:
                status = ds["status"].values
                n_div, n_fail = int((status == 1).sum()), int((status == _STATUS_ERROR).sum())
    return SweepReport(output, spec.size, 0, spec.size, n_div, n_fail, up_to_date=True)


def local_cluster(n_workers: int | None = None):
    """A local Dask cluster of single-threaded worker processes, each with one numba thread.

    Parallelism comes from the processes: a numba kernel running on every core in each of them
    would oversubscribe the machine.

    Parameters
    ----------
    n_workers : int, optional
        Worker processes (default: the number of cores).

    Returns
    -------
    distributed.LocalCluster
    """
    from dask.distributed import LocalCluster

    # the worker processes get the variable in their own environment, set before their first task
    # imports numba's thread pool; never in this process's (numba reloads its configuration from
    # os.environ at every compilation and refuses a thread count that changed after its launch)
    # silence_logs: the warnings of tasks cancelled by an interrupted sweep, and the heartbeat errors
    # of workers outliving a scheduler that is shutting down, are noise (task errors reach the sweep
    # itself, which retries and records them)
    return LocalCluster(n_workers=n_workers or os.cpu_count() or 1, threads_per_worker=1, processes=True,
                        dashboard_address=":0", env={"NUMBA_NUM_THREADS": "1"}, silence_logs=logging.CRITICAL)


def _ignore_sigint():
    """Run on a local worker: a Ctrl-C reaches the whole process group, and it is the sweep's own
    process that stops the sweep (closing the cluster ends the workers)."""
    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGINT, signal.SIG_IGN)


def _check_count(name: str, value: int | None):
    if value is not None and (isinstance(value, bool) or not isinstance(value, int) or value < 1):
        raise ScenarioError(f"<{name}>", value, "must be an integer >= 1")


def _chunks(indices: list[int], size: int) -> list[list[int]]:
    return [indices[i:i + size] for i in range(0, len(indices), size)]


def run_sweep(
    spec: SweepSpec,
    output,
    *,
    scheduler: str | None = None,
    client=None,
    n_workers: int | None = None,
    chunk_size: int | None = None,
    progress: bool = False,
    on_result: Callable[[list[int]], None] | None = None,
    force: bool = False,
    assembler: Callable[[SweepSpec, dict[int, dict]], Any] | None = None,
) -> SweepReport:
    """Run every missing point of a sweep on ``dask.distributed`` and write the dataset.

    Parameters
    ----------
    spec : SweepSpec
    output : path
        ``.nc`` (netCDF4 via h5netcdf) or ``.zarr``. Finished points are journaled in
        ``output + ".partial"`` as they arrive; the dataset is written (atomically) when every
        point is done, and the journal is then removed.
    scheduler : str, optional
        Address of an existing Dask scheduler (``tcp://host:8786``). Default: a local cluster with
        one single-threaded worker process per core.
    client : distributed.Client, optional
        Use this client instead (tests, notebooks).
    n_workers : int, optional
        Workers of the local cluster (default: the number of cores).
    chunk_size : int, optional
        Points per task (default: about 8 tasks per worker, at most 64 points per task; the
        batch method takes larger chunks).
    progress : bool
        Show a progress bar with the runs done and failed.
    on_result : callable, optional
        Called with the indices of each chunk once it is journaled.
    force : bool
        Recompute every point: the journal is discarded and an existing output replaced. Without
        it, an output that is already this sweep's finished dataset is left as it is (the report
        says ``up_to_date``), and any other existing output is refused.
    assembler : callable, optional
        ``assembler(spec, results) -> xarray.Dataset`` builds the dataset written from the
        points' results (``{index: metrics dict}``) instead of :func:`assemble`; an output it
        writes is "finished" for a later call only if its ``fingerprint`` attribute is
        ``spec.fingerprint()`` (ensembles, :mod:`headway.analysis.ensemble`).

    Returns
    -------
    SweepReport
        A stop requested by a signal (:func:`headway.simulation.interrupt.requested`) ends the run
        within a moment: the points finished so far stay in the journal, nothing is assembled,
        and the report's ``interrupted`` is the signal's number.
    """
    output = Path(output)
    if output.suffix not in (".nc", ".zarr"):
        raise ScenarioError("<output>", str(output), "must end in .nc or .zarr")
    _check_count("n_workers", n_workers)
    _check_count("chunk_size", chunk_size)
    if requested():  # stopped before any work: not even a journal
        return SweepReport(output, spec.size, 0, 0, 0, 0, interrupted=requested())
    journal = _Journal(output, spec)
    if force:
        journal.remove()
    elif output.exists():
        if output_fingerprint(output) == spec.fingerprint():
            return _finished_report(spec, output)
        raise ScenarioError("<output>", str(output), "exists and is not the finished output of this sweep; "
                                                     "pass --force to overwrite it")
    done = journal.open()
    pending = [i for i in range(spec.size) if i not in done]
    n_already = len(done)
    n_div = n_fail = 0
    n_new = 0
    errors: list[str] = []
    own_cluster = None
    stopped = requested()
    if pending and not stopped:
        try:
            from dask.distributed import Client, as_completed
        except ImportError:
            raise ScenarioError("<sweep>", spec.source, "needs dask.distributed: pip install 'headway[sweep]'") from None

        own_client = None
        futures = []
        bar = None
        try:
            if client is None:
                if scheduler:
                    client = Client(scheduler)
                else:
                    own_cluster = local_cluster(n_workers)
                    client = Client(own_cluster)
                    client.run(_ignore_sigint)
                own_client = client
            stopped = requested()
            if not stopped:
                n_w = max(1, len(client.scheduler_info().get("workers", {})) or (n_workers or 1))
                cap = 1024 if spec.method == "batch" else 64
                size = chunk_size or max(1, min(cap, math.ceil(len(pending) / (8 * n_w))))
                futures = [client.submit(_run_chunk, spec, c, pure=False, retries=3) for c in _chunks(pending, size)]
                if progress:
                    from tqdm import tqdm

                    bar = tqdm(total=spec.size, initial=n_already, desc="sweep", unit="run")
                finished = as_completed(futures)
                while not finished.is_empty():
                    # poll rather than block, so that a requested stop is seen within a moment
                    batch = finished.next_batch(block=False)
                    stopped = requested()
                    if not batch:
                        if stopped:
                            break
                        time.sleep(0.05)
                        continue
                    for fut in batch:
                        indices, results = fut.result()
                        journal.write(indices, results)
                        n_new += len(indices)
                        for r in results:
                            if r.get("_error"):
                                n_fail += 1
                                if len(errors) < 20:
                                    errors.append(r["_error"])
                            elif r.get("_diverged"):
                                n_div += 1
                        if bar is not None:
                            bar.update(len(indices))
                            bar.set_postfix(diverged=n_div, failed=n_fail)
                        if on_result is not None:
                            on_result(indices)
                    if stopped:
                        break
        finally:
            if bar is not None:
                bar.close()
            if stopped and futures and own_client is None:
                client.cancel(futures)  # someone else's cluster: leave it idle
            if own_client is not None:
                own_client.close()
            if own_cluster is not None:
                own_cluster.close()
    if stopped:
        return SweepReport(output, spec.size, n_new, n_already, n_div, n_fail, errors, interrupted=stopped)
    results = journal.load_all()
    missing = [i for i in range(spec.size) if i not in results]
    if missing:  # pragma: no cover - only if the journal was tampered with
        raise RuntimeError(f"{len(missing)} sweep points are missing from the journal")
    ds = (assembler or assemble)(spec, results)
    write_dataset(ds, output)
    journal.remove()
    return SweepReport(output, spec.size, len(pending), n_already, n_div, n_fail, errors)


def load_partial(output):
    """The map of a sweep still running (or interrupted) into ``output``, from its journal.

    The points finished so far hold their values; the others are NaN, ``status`` -1 there, and
    the boolean variable ``done`` marks the finished ones (global attributes ``partial = 1``,
    ``n_done``, ``n_points``). Each journal chunk is written atomically, so this can be read at
    any moment while the sweep runs. Raises ``FileNotFoundError`` when there is no journal.

    Parameters
    ----------
    output : str or os.PathLike
        The sweep's output file (its journal is ``output + ".partial"``).

    Returns
    -------
    xarray.Dataset
    """
    import pickle

    folder = journal_path(output)
    spec_file = folder / "spec.pkl"
    if not spec_file.exists():
        raise FileNotFoundError(f"no partial results of a sweep into {output} (no {folder})")
    with open(spec_file, "rb") as fh:
        spec = pickle.load(fh)
    results = _Journal(Path(output), spec).load_all()
    done = np.zeros(spec.size, dtype=bool)
    done[list(results)] = True
    full = {i: results.get(i, {}) for i in range(spec.size)}
    ds = assemble(spec, full)
    if "status" in ds:
        ds["status"] = ds["status"].where(done.reshape(spec.shape), -1).astype(np.int8)
        ds["status"].attrs.update(flag_values=np.array([-1, 0, 1, 2], dtype=np.int8),
                                  flag_meanings="not_done completed diverged failed")
    ds["done"] = (tuple(spec.axes), done.reshape(spec.shape))
    ds["done"].attrs.update(long_name="the point is finished", units="1")
    ds.attrs.update(partial=1, n_done=int(done.sum()), n_points=int(spec.size))
    return ds


def assemble(spec: SweepSpec, results: dict[int, dict]):
    """Build the labelled dataset (one dimension per axis) from per-point results."""
    import xarray as xr

    dims = tuple(spec.axes)
    coords = {k: (k, v) for k, v in spec.axes.items()}
    data_vars = {}
    for name in spec.metrics:
        arr = np.array([results[i].get(name, math.nan) for i in range(spec.size)], dtype=float).reshape(spec.shape)
        if name == "status":
            arr = np.where(np.isnan(arr), _STATUS_ERROR, arr).astype(np.int8)
        data_vars[name] = (dims, arr)
    if spec.keep_series:
        lengths = [len(results[i].get("_t", ())) for i in range(spec.size)]
        longest = int(np.argmax(lengths))
        t = results[longest].get("_t", np.array([]))
        names = sorted({k for i in range(spec.size) for k in results[i].get("_series", {})})
        for n in names:
            arr = np.full((spec.size, len(t)), np.nan)
            for i in range(spec.size):
                s = results[i].get("_series", {}).get(n)
                if s is not None:
                    arr[i, : len(s)] = s
            data_vars[f"series_{n}"] = (dims + ("t",), arr.reshape(spec.shape + (len(t),)))
        coords["t"] = ("t", t)
    ds = xr.Dataset(data_vars, coords=coords)
    if "status" in ds:
        ds["status"].attrs.update(flag_values=np.array([0, 1, 2], dtype=np.int8),
                                  flag_meanings="completed diverged failed")
    ds.attrs.update(
        sweep_source=spec.source,
        fingerprint=spec.fingerprint(),
        method=spec.method,
        vehicle=str(spec.base.get("vehicle", {}).get("kind", "")),
        base_scenario=json.dumps(spec.base, sort_keys=True),
        axes=json.dumps(list(spec.axes)),
        metric_tail=spec.options.get("tail", 0.05),
        metric_settle_tol=spec.options.get("settle_tol", 0.01),
    )
    return ds


def write_dataset(ds, output: Path):
    """Write ``ds`` to ``.nc`` or ``.zarr`` atomically."""
    from ..simulation.result import atomic_write

    output = Path(output)
    if output.suffix == ".zarr":
        tmp = output.with_name(f".{output.name}.part")
        shutil.rmtree(tmp, ignore_errors=True)
        ds.to_zarr(tmp, mode="w", consolidated=False)
        if output.exists():
            shutil.rmtree(output)
        os.replace(tmp, output)
    else:
        atomic_write(output, lambda p: ds.to_netcdf(p, engine="h5netcdf"))
    return output

"""The ``headway`` command line: it only translates files and options into library calls::

    headway run SCENARIO.toml -o OUT.nc        simulate one scenario, write netCDF
                                               (with an [ensemble] table: its members on Dask, one
                                               file, the branch statistics printed)
    headway run --resume OUT.nc                continue an interrupted run (--from OUT.nc: rerun it)
    headway reproduce fig1 fig4 --out DIR      the paper's figures (``all`` for every one)
    headway animate OUT.nc -o foil.gif         the foil and its wake over time (.gif or .mp4)
    headway sweep SWEEP.toml -o OUT.nc         a parameter sweep on Dask (.nc or .zarr; resumable)
    headway plot OUT.nc                        the map that fits a sweep's axes (an ensemble's
                                               file: its members by branch and their histogram)
    headway fit TRACK.csv --scenario S.toml    fit parameters to a motion-capture track (--params
                                               vehicle.J,vehicle.m -o FIT.toml --figure fit.png)

The exit status is a contract (:data:`EXIT_STATUS`): 0 completed, 1 a run diverged (its output
is still written), 2 bad input (nothing written), 3 an internal error, 130 / 143 interrupted by
SIGINT / SIGTERM. Outputs are checked before any work (their folder, their suffix, and ``--force``
to replace one). A first Ctrl-C (or SIGTERM) stops at the next safe point: a run writes the samples
so far with status ``"interrupted"``, a sweep keeps its journal (to resume), a figure or animation
cut short is not written. A second one aborts.
"""
from __future__ import annotations

import argparse
import os
import shutil
import signal
import sys
import tempfile
from pathlib import Path
from typing import Any

from .simulation.interrupt import Interrupted, aborted, catching_interrupts, check, exit_status, requested, signal_name

__all__ = ["main", "EXIT_STATUS"]

#: The exit statuses of ``headway``, shown by ``--help``.
EXIT_STATUS = """\
exit status:
  0    completed
  1    a run diverged (its output is still written, with status "diverged"), or a member of an
       ensemble diverged or failed (the ensemble's file is still written), or a fit stopped
       short of converging or left values undetermined (its files are still written)
  2    bad input: a scenario, sweep, option or output refused before any work (nothing written)
  3    internal error (a bug: the traceback is shown with --debug)
  130  interrupted by SIGINT (Ctrl-C), 143 by SIGTERM: a run writes the samples so far with
       status "interrupted", a sweep or an ensemble keeps its journal (run it again to
       resume), a figure or animation cut short is not written; a second Ctrl-C aborts at
       once, writing nothing more"""

_NOTICE = "\nheadway: stopping at the next safe point (Ctrl-C again to abort)\n"


class _Progress:
    """A tqdm bar over model time, shown on a terminal or when forced."""

    def __init__(self, total: float, desc: str, enabled: bool):
        self.bar = None
        if enabled:
            from tqdm import tqdm

            self.bar = tqdm(total=float(total), desc=desc, unit="t", leave=False, file=sys.stderr,
                            bar_format="{desc}: {percentage:3.0f}%|{bar}| t = {n:.0f}/{total:.0f} [{elapsed}<{remaining}]")
        self.last = 0.0

    def __call__(self, t: float, t_final: float | None = None):
        if self.bar is not None and t > self.last:
            self.bar.update(t - self.last)
            self.last = t

    def close(self):
        if self.bar is not None:
            self.bar.close()


def _progress_enabled(args) -> bool:
    if args.progress == "on":
        return True
    if args.progress == "off":
        return False
    return sys.stderr.isatty()


class _UsageError(Exception):
    pass


def _check_output(path, suffixes: tuple[str, ...], force: bool, *, folder: bool = False) -> Path:
    """The output path, refused (:class:`_UsageError`, exit 2) when it cannot or must not be written.

    Its folder must exist and be writable and its suffix be one of ``suffixes``; it must not be
    an existing folder (unless the output is one, ``folder``), nor an existing file unless
    ``force``.
    """
    p = Path(path)
    if p.suffix.lower() not in suffixes:
        raise _UsageError(f"{p}: the output must end in {' or '.join(suffixes)}")
    if p.is_dir() and not folder:
        raise _UsageError(f"{p} is a folder: name a {' or '.join(suffixes)} file")
    _check_folder(p.parent, p)
    if p.exists() and not force:
        raise _UsageError(f"{p} exists: pass --force to overwrite it")
    return p


def _check_folder(folder: Path, output: Path):
    if not folder.is_dir():
        raise _UsageError(f"{output}: the folder {folder} does not exist")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise _UsageError(f"{output}: the folder {folder} is not writable")


def _read_run_file(path: str):
    """A run's file, loaded (:class:`_UsageError` when it cannot be read)."""
    import xarray as xr

    p = Path(path)
    if not p.is_file():
        raise _UsageError(f"{p}: no such file")
    try:
        with xr.open_dataset(p, engine="h5netcdf") as ds:
            return ds.load()
    except Exception as exc:  # not netCDF/HDF5, or damaged
        raise _UsageError(f"cannot read {p}: {exc}") from None


def _cmd_run(args) -> int:
    from .io.scenario import load_scenario, resume, scenario_of_dataset, simulate

    if args.resume and args.rerun:
        raise _UsageError("--resume and --from exclude each other: --from reruns a file's scenario from the start, "
                          "--resume continues its run")
    source = args.resume or args.rerun
    if args.scenario is None and source is None:
        raise _UsageError("name a scenario (or --from FILE to rerun a file's scenario, --resume FILE to continue "
                          "its run)")
    if args.rerun and args.scenario is not None:
        raise _UsageError("--from FILE reruns the scenario the file holds: do not name another one")
    if args.output is None and not args.resume:
        raise _UsageError("name the output file: -o OUT.nc")
    if args.resume and args.output is None:  # the file is brought up to date in place
        out = Path(args.resume)
        if out.suffix.lower() != ".nc":
            raise _UsageError(f"{out}: the run to continue must be a .nc file")
        _check_folder(out.parent, out)
    else:
        out = _check_output(args.output, (".nc",), args.force)
    ds = _read_run_file(source) if source else None
    sc = load_scenario(args.scenario) if args.scenario is not None else scenario_of_dataset(ds, str(source))
    if sc.ensemble is not None:  # an [ensemble] table: its members, one file (docs/foil-convergence.md)
        if args.resume:
            raise _UsageError(f"{source} is an ensemble: run the same command again (without --resume) to "
                              "resume its members")
        return _run_ensemble(args, sc, out)
    name = Path(args.scenario).stem if args.scenario is not None else Path(source).stem
    check()  # a Ctrl-C while the numerical stack was imported: stop before any work, writing nothing
    bar = _Progress(sc.simulation.t_final, name, _progress_enabled(args))
    try:
        res = resume(sc, ds, progress=bar) if args.resume else simulate(sc, progress=bar)
    finally:
        bar.close()
    if aborted():  # a second signal whose KeyboardInterrupt was swallowed on the way
        raise KeyboardInterrupt
    res.to_netcdf(out)
    print(f"{out}: status {res.status}" + (f" ({res.reason})" if res.reason else ""))
    sig = requested()
    if sig:
        stop = res.stop
        t = stop.t if stop is not None and stop.code == "interrupted" else (res.t[-1] if len(res.t) else 0.0)
        print(f"headway: interrupted by {signal_name(sig)} at t = {t:g}: {out} holds the samples so far "
              f"(status {res.status})", file=sys.stderr)
        return exit_status(sig)
    return 0 if res.completed else 1


def _run_ensemble(args, sc, out: Path) -> int:
    """``headway run`` on a scenario with an ``[ensemble]`` table: its members on Dask, one file."""
    from .analysis.ensemble import EnsembleInterrupted, run_ensemble

    try:
        ens = run_ensemble(sc, out, scheduler=args.scheduler, n_workers=args.workers,
                           progress=_progress_enabled(args), force=args.force)
    except EnsembleInterrupted as exc:
        kept = f", kept in {exc.journal}" if exc.done and exc.journal else ""
        print(f"headway: interrupted by {signal_name(exc.signum)}: {exc.done} of {exc.total} members done{kept}; "
              "run the same command again to resume", file=sys.stderr)
        return exit_status(exc.signum)
    rep = ens.report
    done = f" ({rep.n_computed} computed, {rep.n_already_done} resumed)" if rep is not None and rep.n_already_done else ""
    print(f"{out}: status {'completed' if ens.n_completed == ens.size else 'diverged'}{done}")
    print(ens.summary())
    if requested():  # arrived while the file was being written: it is complete
        print(f"headway: interrupted by {signal_name(requested())}; {out} was complete", file=sys.stderr)
        return exit_status(requested())
    return 0 if ens.n_completed == ens.size else 1


def _figure_files(name: str) -> list[str]:
    """The file names a figure writes (``navigation`` writes one figure per group of missions)."""
    from .plotting.common import FORMATS
    from .plotting.figures import MISSIONS

    stems = list(MISSIONS) if name == "navigation" else [name]
    return [f"{stem}.{ext}" for stem in stems for ext in FORMATS]


def _cmd_reproduce(args) -> int:
    from .plotting.figures import FIGURES

    names = list(FIGURES) if "all" in args.figures else args.figures
    unknown = [n for n in names if n not in FIGURES]
    if unknown:
        raise _UsageError(f"unknown figure(s) {', '.join(unknown)}; available: {', '.join(FIGURES)}, all")
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise _UsageError(f"--out {out} is a file: name a folder")
    _check_folder(out if out.is_dir() else out.parent, out)
    existing = [out / f for n in names for f in _figure_files(n) if (out / f).exists()]
    if existing and not args.force:
        raise _UsageError(f"{existing[0]} exists: pass --force to overwrite the figures in {out}")
    import matplotlib

    matplotlib.use("Agg")
    out.mkdir(exist_ok=True)
    written: list[str] = []
    for name in names:
        bar = _FigureProgress(name) if _progress_enabled(args) else None

        def progress(t, t_final=None, bar=bar):
            # a figure of runs cut short would be wrong: stop it at the next sample instead
            if requested():
                raise Interrupted(requested())
            if bar is not None:
                bar(t)

        # drawn in a hidden folder, moved in only when complete: an interrupted figure writes nothing
        work = Path(tempfile.mkdtemp(prefix=f".{name}.", dir=out))
        try:
            if requested():  # between two figures
                raise Interrupted(requested())
            fo = FIGURES[name](work, progress=progress)
            if requested():
                raise Interrupted(requested())
            files = []
            for f in fo.files:
                os.replace(f, out / Path(f).name)
                files.append(out / Path(f).name)
        except Exception:
            if requested():
                print(f"headway: interrupted by {signal_name(requested())} during {name} (not written); "
                      f"{len(written)} figure(s) written before it", file=sys.stderr)
                return exit_status(requested())
            raise
        finally:
            if bar is not None:
                bar.close()
            shutil.rmtree(work, ignore_errors=True)
        written.append(name)
        print(fo.summary)
        for f in files:
            print(f"  wrote {f}")
    return exit_status(requested()) if requested() else 0


def _cmd_animate(args) -> int:
    import matplotlib

    matplotlib.use("Agg")
    import xarray as xr
    from matplotlib import animation

    from .plotting.foil import animate

    out = _check_output(args.output, (".gif", ".mp4"), args.force)
    if out.suffix.lower() == ".mp4" and not animation.writers.is_available("ffmpeg"):
        raise _UsageError("writing .mp4 needs ffmpeg on the PATH; write a .gif instead")
    try:
        ds = xr.open_dataset(args.dataset, engine="h5netcdf")
    except (OSError, ValueError) as exc:
        raise _UsageError(f"cannot read {args.dataset}: {exc}") from None
    with ds:
        if "wake_x" not in ds:
            raise _UsageError(f"{args.dataset} has no wake history (wake_x): animate needs a foil run")
        n = ds.sizes["t_wake"]
        bar = None
        if _progress_enabled(args):
            from tqdm import tqdm

            bar = tqdm(total=n, desc="frames", file=sys.stderr, leave=False)
        done = [0]

        def progress(i):
            # the animation is written atomically: stopping here leaves no partial file
            if requested():
                raise Interrupted(requested())
            done[0] = i
            if bar is not None:
                bar.update(1)

        try:
            animate(ds.load(), out, fps=args.fps, window=args.window, progress=progress)
        except Exception as exc:
            # stopped in the first frame, matplotlib's writer fails on its empty frame list instead
            if not requested():
                if isinstance(exc, ValueError):
                    raise _UsageError(str(exc)) from None
                raise
            print(f"headway: interrupted by {signal_name(requested())} after {done[0]} of {n} frames: "
                  f"{out} not written", file=sys.stderr)
            return exit_status(requested())
        finally:
            if bar is not None:
                bar.close()
    if requested():  # arrived while the file was being finished: it is complete
        print(f"headway: interrupted by {signal_name(requested())}; {out} was complete", file=sys.stderr)
        return exit_status(requested())
    print(f"wrote {out} ({n} frames)")
    return 0


def _cmd_sweep(args) -> int:
    from .analysis.sweep import journal_path, load_sweep, run_sweep

    path = Path(args.output)
    if path.suffix not in (".nc", ".zarr"):
        raise _UsageError(f"{path}: the output must end in .nc or .zarr")
    if path.suffix == ".zarr" and path.exists() and not path.is_dir():
        raise _UsageError(f"{path} is a file: a .zarr output is a folder")
    # an existing output is judged by run_sweep: this sweep's finished dataset, or --force
    out = _check_output(path, (".nc", ".zarr"), True, folder=path.suffix == ".zarr")
    spec = load_sweep(args.sweep)
    rep = run_sweep(spec, out, scheduler=args.scheduler, n_workers=args.workers,
                    chunk_size=args.chunk_size, progress=_progress_enabled(args), force=args.force)
    if rep.up_to_date:
        print(f"{out}: already complete, {rep.n_points} points ({rep.n_diverged} diverged, {rep.n_failed} failed): "
              "nothing computed (--force recomputes)")
        return 0
    if rep.interrupted:
        done = rep.n_already_done + rep.n_computed
        print(f"headway: interrupted by {signal_name(rep.interrupted)}: {done} of {rep.n_points} points done, "
              f"kept in {journal_path(out)}; run the same command again to resume", file=sys.stderr)
        return exit_status(rep.interrupted)
    print(f"{rep.output}: {rep.n_points} points ({rep.n_computed} computed, {rep.n_already_done} already done), "
          f"{rep.n_diverged} diverged, {rep.n_failed} failed")
    for e in rep.errors[:5]:
        print(f"  failed: {e}")
    if requested():  # arrived while the dataset was being written: it is complete
        print(f"headway: interrupted by {signal_name(requested())}; {out} was complete", file=sys.stderr)
        return exit_status(requested())
    return 0


def _cmd_plot(args) -> int:
    import matplotlib

    matplotlib.use("Agg")
    import xarray as xr

    from .analysis.sweep import journal_path, load_partial
    from .plotting.maps import plot_sweep

    path = Path(args.dataset)
    if not path.exists() and journal_path(path).is_dir():  # a sweep still running: its map so far
        try:
            ds = load_partial(path)
        except (OSError, ValueError) as exc:
            raise _UsageError(f"cannot read the partial results of {path}: {exc}") from None
        print(f"{path}: a partial map, {ds.attrs['n_done']} of {ds.attrs['n_points']} points done")
        ds = ds.drop_vars("done")  # the points not done are NaN (status -1) in the maps
    else:
        try:
            ds = (xr.open_zarr(path, consolidated=False) if path.suffix == ".zarr"
                  else xr.open_dataset(path, engine="h5netcdf"))
        except (OSError, ValueError, FileNotFoundError) as exc:
            raise _UsageError(f"cannot read {path}: {exc}") from None
    out = Path(args.output) if args.output else path.with_suffix(".png")
    if "ensemble_size" in ds.attrs and "member" in ds.dims:  # an ensemble: members by branch, histogram
        from .analysis.ensemble import Ensemble

        with ds:
            ens = Ensemble.from_xarray(ds.load())
        ens.plot(out_path=out)
        print(ens.summary())
        print(f"wrote {out}")
        return 0
    if "kind" in ds.attrs and "t" in ds.dims:  # a single run: its time series (and a foil's wake)
        from .plotting.timeseries import plot_run_dataset

        with ds:
            try:
                plot_run_dataset(ds.load(), out)
            except ValueError as exc:
                raise _UsageError(f"{path}: {exc}") from None
        print(f"wrote {out}")
        return 0
    bar = None
    if _progress_enabled(args):
        from tqdm import tqdm

        bar = tqdm(desc="judicious-offset curve", unit="point", file=sys.stderr, leave=False)
    with ds:
        try:
            _, summary = plot_sweep(ds.load(), out, progress=(lambda: bar.update(1)) if bar is not None else None)
        finally:
            if bar is not None:
                bar.close()
    print(summary)
    print(f"wrote {out}")
    return 0


def _cmd_fit(args) -> int:
    import math

    from .experiment.figure import FIGURE_SUFFIXES
    from .experiment.fitting import FitError, fit
    from .experiment.read import read_track
    from .experiment.track import TrackError
    from .io.scenario import load_scenario
    from .simulation.files import atomic_write

    out = _check_output(args.output, (".toml",), args.force)
    figure = _check_output(args.figure, FIGURE_SUFFIXES, args.force) if args.figure else None
    params = [k.strip() for k in args.params.split(",") if k.strip()]
    if not params:
        raise _UsageError("--params: name the keys to fit, comma-separated (--params vehicle.J,vehicle.m)")
    sc = load_scenario(args.scenario)
    try:
        track = read_track(args.track, body=args.body, up=args.up, forward=args.forward,
                           length_unit=args.length_unit, time_unit=args.time_unit)
    except TrackError as exc:
        raise _UsageError(str(exc)) from None
    check()

    def progress(n, cost):
        if requested():  # a fit cut short has no result: stop, writing nothing
            raise Interrupted(requested())

    sh = math.radians(args.sigma_heading) if args.sigma_heading is not None else None
    try:
        res = fit(track, sc, params, initial=args.initial, sigma_position=args.sigma_position, sigma_heading=sh,
                  window=args.window, max_evaluations=args.max_evaluations, progress=progress)
    except FitError as exc:
        raise _UsageError(str(exc)) from None
    check()
    print(res.table())
    atomic_write(out, lambda tmp: Path(tmp).write_text(res.toml, encoding="utf-8"))
    print(f"wrote {out}")
    if figure is not None:
        res.plot(figure)
        print(f"wrote {figure}")
    if not res.converged:
        print(f"headway: the fit stopped short of converging ({res.message}); more runs: --max-evaluations",
              file=sys.stderr)
    for u in res.undetermined:
        print(f"headway: {u}", file=sys.stderr)
    return 0 if res.converged and not res.undetermined else 1


def _positive_number(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a positive number, got {text!r}") from None
    if not (value > 0 and value < float("inf")):
        raise argparse.ArgumentTypeError(f"must be a positive number, got {text}")
    return value


def _odd_window(text: str) -> int:
    value = _positive_int(text)
    if value < 3 or value % 2 == 0:
        raise argparse.ArgumentTypeError(f"must be an odd number of samples >= 3, got {value}")
    return value


class _FigureProgress:
    """Progress over the runs of one figure (each run reports its own model time)."""

    def __init__(self, name: str):
        from tqdm import tqdm

        self.bar = tqdm(desc=name, unit="t", file=sys.stderr, leave=False,
                        bar_format="{desc}: t = {n:.0f} [{elapsed}]")
        self.last = 0.0

    def __call__(self, t: float, t_final: float | None = None):
        if t < self.last:
            self.last = 0.0
        self.bar.update(t - self.last)
        self.last = t

    def close(self):
        self.bar.close()


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be an integer >= 1, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be an integer >= 1, got {value}")
    return value


def _parser() -> argparse.ArgumentParser:
    common = argparse.ArgumentParser(add_help=False)
    # SUPPRESS: a subcommand's default must not undo a --debug given before it
    common.add_argument("--debug", action="store_true", default=argparse.SUPPRESS,
                        help="show the traceback of an internal error")
    kw: dict[str, Any] = dict(parents=[common], epilog=EXIT_STATUS, formatter_class=argparse.RawDescriptionHelpFormatter)
    p = argparse.ArgumentParser(
        prog="headway",
        description="Simulate and steer single-input planar vehicles: the cart with a moving mass and the\n"
                    "shedding hydrofoil. Bad input exits with status 2 and writes nothing.",
        epilog=EXIT_STATUS, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--version", action="store_true", help="print the version and exit")
    p.add_argument("--debug", action="store_true", help="show the traceback of an internal error")
    sub = p.add_subparsers(dest="command")

    r = sub.add_parser("run", help="simulate one scenario file and write netCDF", **kw)
    r.add_argument("scenario", nargs="?", default=None,
                   help="scenario TOML file (or headway:NAME, a bundled one); with --from or --resume: the "
                        "file's own scenario when left out")
    r.add_argument("-o", "--output", default=None,
                   help="output netCDF file (.nc); with --resume, default: the resumed file, updated in place")
    r.add_argument("--force", action="store_true", help="overwrite an existing output")
    r.add_argument("--from", dest="rerun", metavar="FILE", default=None,
                   help="rerun, from the start, exactly the scenario that made FILE (its scenario_toml)")
    r.add_argument("--resume", metavar="FILE", default=None,
                   help="continue the run FILE holds from its last sample (an interrupted run, or a completed "
                        "one to a later t_final) to the scenario's t_final; the result is the whole run")
    r.add_argument("--progress", choices=("auto", "on", "off"), default="auto")
    r.add_argument("--scheduler", default=None,
                   help="an [ensemble] scenario: address of a Dask scheduler for its members (default: a local cluster)")
    r.add_argument("--workers", type=_positive_int, default=None,
                   help="an [ensemble] scenario: workers of the local cluster (default: all cores)")
    r.set_defaults(func=_cmd_run)

    f = sub.add_parser("reproduce", help="reproduce the paper's figures", **kw)
    f.add_argument("figures", nargs="+", help="figure names (fig1, fig4, ...) or 'all'")
    f.add_argument("--out", default="figures", help="output folder (default: figures)")
    f.add_argument("--force", action="store_true", help="overwrite figures already in the folder")
    f.add_argument("--progress", choices=("auto", "on", "off"), default="auto")
    f.set_defaults(func=_cmd_reproduce)

    a = sub.add_parser("animate", help="animate a foil run (the wake history in its netCDF file)", **kw)
    a.add_argument("dataset", help="netCDF file written by 'headway run' for a foil scenario")
    a.add_argument("-o", "--output", required=True, help="output animation (.gif, or .mp4 with ffmpeg)")
    a.add_argument("--force", action="store_true", help="overwrite an existing output")
    a.add_argument("--fps", type=int, default=20)
    a.add_argument("--window", type=float, default=None, help="follow the foil with a window this wide")
    a.add_argument("--progress", choices=("auto", "on", "off"), default="auto")
    a.set_defaults(func=_cmd_animate)

    s = sub.add_parser("sweep", help="run a parameter sweep (Dask) into one labelled dataset", **kw)
    s.add_argument("sweep", help="sweep TOML file")
    s.add_argument("-o", "--output", required=True,
                   help="output dataset (.nc or .zarr); re-run to resume, or to find it complete")
    s.add_argument("--force", action="store_true", help="recompute every point (the journal and output replaced)")
    s.add_argument("--scheduler", default=None, help="address of an existing Dask scheduler (default: a local cluster)")
    s.add_argument("--workers", type=_positive_int, default=None,
                   help="workers of the local cluster (default: all cores)")
    s.add_argument("--chunk-size", type=_positive_int, default=None, help="points per task")
    s.add_argument("--progress", choices=("auto", "on", "off"), default="auto")
    s.set_defaults(func=_cmd_sweep)

    pl = sub.add_parser("plot", help="draw the map of a sweep dataset", **kw)
    pl.add_argument("dataset", help="a dataset written by 'headway sweep'")
    pl.add_argument("-o", "--output", default=None, help="image file (default: the dataset name with .png)")
    pl.add_argument("--progress", choices=("auto", "on", "off"), default="auto")
    pl.set_defaults(func=_cmd_plot)

    ft = sub.add_parser("fit", help="fit a scenario's parameters to a motion-capture track (docs/experiment.md)", **kw)
    ft.add_argument("track", help="the track: a rigid body's CSV export of OptiTrack Motive, or a CSV with the "
                                  "columns t,x,y,theta in the scenario's units")
    ft.add_argument("--scenario", required=True, help="the scenario to fit (TOML, or headway:NAME): the start, "
                                                      "and the values kept")
    ft.add_argument("--params", required=True, help="the dotted keys to fit, comma-separated (vehicle.J,vehicle.m)")
    ft.add_argument("--initial", action="store_true",
                    help="fit the initial state too (x, y, theta, u, omega), started from the track's first sample")
    ft.add_argument("-o", "--output", required=True, help="the fitted scenario (.toml)")
    ft.add_argument("--figure", default=None, help="the comparison figure (.png, .pdf or .svg)")
    ft.add_argument("--force", action="store_true", help="overwrite existing outputs")
    ft.add_argument("--body", default=None, help="Motive: the rigid body's name (when the file holds several)")
    ft.add_argument("--up", choices=("y", "z", "x"), default=None,
                    help="Motive: the up axis (default y, Motive's own: the plane is (X, -Z))")
    ft.add_argument("--forward", choices=("x", "-x", "y", "-y", "z", "-z"), default=None,
                    help="Motive: the rigid body's local axis pointing forward (default x)")
    ft.add_argument("--length-unit", type=_positive_number, default=None, metavar="METRES",
                    help="Motive: the scenario's length unit in metres (default 1)")
    ft.add_argument("--time-unit", type=_positive_number, default=None, metavar="SECONDS",
                    help="Motive: the scenario's time unit in seconds (default 1)")
    ft.add_argument("--sigma-position", type=_positive_number, default=None, metavar="L",
                    help="noise of the tracked position, per coordinate, in the scenario's length unit "
                         "(default: estimated from the track)")
    ft.add_argument("--sigma-heading", type=_positive_number, default=None, metavar="DEG",
                    help="noise of the tracked heading in degrees (default: estimated from the track)")
    ft.add_argument("--window", type=_odd_window, default=31, help="smoother window in samples (odd, default 31)")
    ft.add_argument("--max-evaluations", type=_positive_int, default=200, help="runs the fit may make (default 200)")
    ft.set_defaults(func=_cmd_fit)
    return p


def main(argv=None) -> int:
    """Run the ``headway`` command line on ``argv`` (default ``sys.argv[1:]``); return the exit status.

    SIGINT and SIGTERM are caught while a command runs (:mod:`headway.simulation.interrupt`).

    Parameters
    ----------
    argv : sequence of str, optional
        The arguments (without the program name); empty: the help, status 2.

    Returns
    -------
    int
        The exit status (0 on success; 128 + the signal's number when a signal stopped it).
    """
    parser = _parser()
    argv = sys.argv[1:] if argv is None else list(argv)
    if not argv:
        parser.print_help(sys.stderr)
        return 2
    args = parser.parse_args(argv)
    if args.version:
        from . import __version__

        print(__version__)
        return 0
    if not getattr(args, "func", None):
        parser.print_help(sys.stderr)
        return 2
    with catching_interrupts(notice=_NOTICE):
        return _dispatch(args)


def _dispatch(args) -> int:
    from .io.scenario import ScenarioError

    try:
        return args.func(args)
    except KeyboardInterrupt:
        sig = requested() or signal.SIGINT
        print(f"headway: aborted by {signal_name(sig)}", file=sys.stderr)
        return exit_status(sig)
    except Exception as exc:
        sig = requested()
        if sig:
            # whatever failed after a stop was asked for (a search cut short, a figure of a partial
            # run) failed because of it: report the interruption, not the consequence
            what = "aborted" if aborted() else "interrupted"
            print(f"headway: {what} by {signal_name(sig)} before a result was complete: nothing written",
                  file=sys.stderr)
            if args.debug:
                import traceback

                traceback.print_exc()
            return exit_status(sig)
        if isinstance(exc, (ScenarioError, _UsageError)):
            print(f"headway: error: {exc}", file=sys.stderr)
            return 2
        print(f"headway: internal error: {type(exc).__name__}: {exc}", file=sys.stderr)
        if args.debug:
            import traceback

            traceback.print_exc()
        else:
            print("headway: run again with --debug for the traceback, and please report it", file=sys.stderr)
        return 3


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())

"""Fit a scenario's parameters (and its initial state) to a tracked pose by least squares.

The residuals compare the run replayed at the track's times (:mod:`.replay`) with the track,
sample by sample, weighted by the track's noise levels::

    r = [(x_sim - x) / sigma_p,  (y_sim - y) / sigma_p,  wrap(theta_sim - theta) / sigma_h]

(``wrap`` to (-pi, pi]; ``n = 3 N`` residuals for ``N`` samples). ``sigma_p`` (L) and ``sigma_h``
(rad) are given, or estimated from the track by the smoother's residuals
(:func:`~headway.experiment.smoothing.noise_level`). :func:`scipy.optimize.least_squares`
(trust-region reflective, forward differences) minimises ``sum r^2``; a value the scenario refuses
(``vehicle.J <= 0``) or a run that stops early gets large residuals, so the step is refused.

At the estimate ``p`` the Jacobian ``G = dr/dp`` is computed again by central differences (step
``1e-5 max(|p_i|, 1)``), and

    s^2 = sum r^2 / (n - k),   cov = s^2 (G^T G)^-1,   p_i +- t_{n-k}(0.975) sqrt(cov_ii)

give the standard errors and 95 % intervals (``k`` fitted values). They are the linearised
intervals of independent noise; with the weights right ``s^2`` is near 1, and its value scales the
intervals when the noise is larger than the weights say (model error counts as noise here).

``initial=True`` fits the initial state too, from the track's first sample: ``initial.x``,
``initial.y``, ``initial.theta`` (the smoothed pose there) and, where the scenario's initial state
has them, ``initial.u`` (the forward speed) and ``initial.omega`` (the yaw rate), started from the
smoother's estimates. The mass offset ``c`` is not observed and stays as the scenario sets it.
"""
from __future__ import annotations

import dataclasses
import math
import numbers
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Sequence, TypeGuard

import numpy as np

from ..io.scenario import Scenario, ScenarioError, parse_scenario, scenario_from_text
from ..validation import ParameterError
from .replay import Replay, check_pose, replay, with_values
from .scenario_text import toml_text
from .smoothing import WINDOW, estimate_kinematics
from .track import Track

__all__ = ["Estimate", "FitResult", "FitError", "fit", "fit_keys", "INITIAL_KEYS", "FIT_SECTIONS", "LEVEL"]

#: The initial-state keys ``initial=True`` fits, where the scenario's initial state has them, and
#: the smoother's estimate each starts from.
INITIAL_KEYS = {"x": "x", "y": "y", "theta": "heading", "u": "forward_speed", "omega": "yaw_rate"}

#: The confidence level of the intervals.
LEVEL = 0.95

_PENALTY = 10.0  # residual of a refused value or unreached sample, in units of the start's largest
_JAC_STEP = 1e-5
_RCOND = 1e-7  # relative singular value of the scaled Jacobian below which a direction is open


class FitError(ValueError):
    """A fit that cannot be made with the inputs given (a noise-free track without noise levels, ...)."""


@dataclass(frozen=True)
class Estimate:
    """One fitted value.

    Parameters
    ----------
    key : str
        Its dotted key (``"vehicle.J"``).
    start : float
        Where the fit started.
    value : float
        The estimate, in the scenario's units.
    std_error : float
        Its standard error (same units; ``inf`` where the track does not determine it).
    low, high : float
        The interval at the fit's confidence level (:data:`LEVEL` by default), ``value -+ t
        std_error`` with ``t`` Student's quantile.
    """

    key: str
    start: float
    value: float
    std_error: float
    low: float
    high: float

    def contains(self, v: float) -> bool:
        """Whether ``v`` lies in the interval.

        Parameters
        ----------
        v : float
            A value, in the scenario's units.

        Returns
        -------
        bool
        """
        return self.low <= v <= self.high


@dataclass(frozen=True, eq=False)
class FitResult:
    """What :func:`fit` found.

    Parameters
    ----------
    estimates : tuple of Estimate
        One per fitted key, in the order asked.
    covariance, correlation : array
        The estimates' covariance ``s^2 (G^T G)^-1`` and correlation matrices.
    scenario : Scenario
        The fitted scenario (the input's file with the fitted values).
    toml : str
        Its TOML text, headed by comments stating the fit.
    track : Track
        The track fitted.
    fitted, start : Replay
        The runs at the estimate and at the start, on the track's times (``fitted``: None when the
        run at the estimate is refused; ``converged`` is then False).
    sigma_position, sigma_heading : float
        The weights' noise levels (L, rad).
    s2 : float
        ``sum r^2 / (n - k)``, the residual variance in units of the weights.
    rms_position, rms_heading : float
        Root-mean-square residual of each coordinate (L) and of the heading (rad) at the estimate.
    n_residuals, dof : int
        ``n = 3 N`` and ``n - k``.
    n_evaluations : int
        Runs the optimiser made.
    converged : bool
        Whether the optimiser met its tolerance (not its evaluation limit).
    message : str
        The optimiser's word on how it stopped.
    level : float
        Confidence level of the intervals.
    undetermined : tuple of str
        The directions of the fitted values along which the run does not change (the
        Jacobian's null space), described; the values they move have ``std_error = inf``.
    """

    estimates: tuple
    covariance: np.ndarray
    correlation: np.ndarray
    scenario: Scenario
    toml: str
    track: Track
    fitted: Replay | None
    start: Replay
    sigma_position: float
    sigma_heading: float
    s2: float
    rms_position: float
    rms_heading: float
    n_residuals: int
    dof: int
    n_evaluations: int
    converged: bool
    message: str
    level: float = LEVEL
    undetermined: tuple = ()

    def __getitem__(self, key: str) -> Estimate:
        for e in self.estimates:
            if e.key == key:
                return e
        raise KeyError(key)

    def table(self) -> str:
        """The estimates with their standard errors and intervals, and how well the run fits."""
        w = max(9, *(len(e.key) for e in self.estimates))
        pct = f"{100 * self.level:g} % interval"
        lines = [f"{'parameter':<{w}}  {'start':>12}  {'estimate':>12}  {'std error':>10}  {pct}"]
        for e in self.estimates:
            lines.append(f"{e.key:<{w}}  {e.start:>12.6g}  {e.value:>12.7g}  {e.std_error:>10.3g}  "
                         f"[{e.low:.7g}, {e.high:.7g}]")
        lines.append(f"{len(self.track)} samples over {self.track.duration:.4g} T; rms residual: position "
                     f"{self.rms_position:.3g} L (noise {self.sigma_position:.3g}), heading {self.rms_heading:.3g} rad "
                     f"(noise {self.sigma_heading:.3g}); s^2 = {self.s2:.3f}; {self.n_evaluations} runs; "
                     + ("converged" if self.converged else f"NOT converged: {self.message}"))
        lines += [f"undetermined: {u}" for u in self.undetermined]
        return "\n".join(lines)

    def plot(self, path=None):
        """The comparison figure (:func:`headway.experiment.figure.plot_fit`); written to ``path`` if given.

        Parameters
        ----------
        path : str or Path, optional
            Where to write it (``.png``, ``.pdf`` or ``.svg``).

        Returns
        -------
        matplotlib.figure.Figure
        """
        from .figure import plot_fit

        return plot_fit(self, path)


def _is_number(v) -> TypeGuard[numbers.Real]:
    return isinstance(v, numbers.Real) and not isinstance(v, bool)


#: The sections whose numbers may be fitted (``[simulation]`` holds numerics, set by the replay).
FIT_SECTIONS = ("vehicle", "initial", "control")


def _numbers_of(scenario: Scenario) -> dict[str, float]:
    """The numbers a scenario can have fitted, by dotted key: those of its file, and the defaults
    its parser fills in (fields of its objects) that the parser accepts as keys."""
    out = {}
    for section in FIT_SECTIONS:
        sec = scenario.raw.get(section, {})
        sec = sec if isinstance(sec, dict) else {}
        out.update({f"{section}.{k}": float(v) for k, v in sec.items() if _is_number(v)})
        obj = getattr(scenario, section, None)
        if not dataclasses.is_dataclass(obj):
            continue
        for f in dataclasses.fields(obj):
            v = getattr(obj, f.name, None)
            key = f"{section}.{f.name}"
            if key in out or f.name in sec or not _is_number(v) or not math.isfinite(v):
                continue
            try:  # a default is a key only if the parser takes it back
                parse_scenario(with_values(scenario.raw, {key: float(v)}), scenario.source)
            except ScenarioError:
                continue
            out[key] = float(v)
    return out


def fit_keys(scenario: Scenario, params: Sequence[str], initial: bool | Sequence[str] = False) -> dict[str, float]:
    """The dotted keys to fit and their values in ``scenario``, checked (:class:`ScenarioError`).

    A key must name a number of the scenario's ``[vehicle]``, ``[initial]`` or ``[control]`` (one
    given in the file, or a default its parser fills in and accepts back: ``vehicle.J``).

    Parameters
    ----------
    scenario : Scenario
    params : sequence of str
        Dotted keys of numbers to fit.
    initial : bool or sequence of str
        ``True`` adds the keys of :data:`INITIAL_KEYS` the scenario's initial state has; a list
        names initial fields itself.

    Returns
    -------
    dict of str -> float
        Dotted key -> its value in the scenario (the fit's start).
    """
    check_pose(scenario)
    keys = [str(k).strip() for k in params]
    if initial is True:
        names = {f.name for f in dataclasses.fields(scenario.initial)}
        keys += [f"initial.{k}" for k in INITIAL_KEYS if k in names]
    elif initial:
        keys += [f"initial.{k}" for k in initial]
    if not keys:
        raise ScenarioError("<params>", [], "name at least one key to fit (vehicle.J, ...)")
    known = _numbers_of(scenario)
    out = {}
    for key in keys:
        if key in out:
            raise ScenarioError(key, key, "named twice")
        if key not in known:
            section, _, name = key.partition(".")
            sec = scenario.raw.get(section)
            found = sec.get(name) if isinstance(sec, dict) and name else None
            what = (f"is {found!r}, not a number" if found is not None
                    else "holds numerics, which the fit sets" if section == "simulation"
                    else "not a number of this scenario")
            raise ScenarioError(key, found, f"{what}: the keys that can be fitted are {', '.join(known)}")
        out[key] = known[key]
    return out


def _lower_bound(scenario: Scenario, key: str, value: float) -> float:
    """0 for a positive value the scenario refuses to make negative (``vehicle.J``), else ``-inf``.

    The optimiser then keeps it positive (its iterates stay strictly inside the bounds).
    """
    if not value > 0:
        return -math.inf
    try:
        parse_scenario(with_values(scenario.raw, {key: -value}), scenario.source)
    except ScenarioError as exc:
        if exc.key == key:
            return 0.0
    return -math.inf


def _wrap(a: np.ndarray) -> np.ndarray:
    return (a + np.pi) % (2 * np.pi) - np.pi


def fit(track: Track, scenario: Scenario, params: Sequence[str], initial: bool | Sequence[str] = False, *,
        sigma_position: float | None = None, sigma_heading: float | None = None, window: int = WINDOW,
        level: float = LEVEL, max_evaluations: int = 200,
        progress: Callable[[int, float], None] | None = None) -> FitResult:
    """Fit the values of ``params`` (dotted keys) so that the scenario's run follows ``track``.

    Parameters
    ----------
    track : Track
        The tracked pose in the scenario's units and frame (its first sample is the run's t = 0).
    scenario : Scenario
        The starting point: its values of ``params`` are the fit's start, its other values are kept.
    params : sequence of str
        Dotted keys of numbers of the scenario (``["vehicle.J", "vehicle.m"]``).
    initial : bool or sequence of str
        Fit the initial state too (see the module), or the initial fields named.
    sigma_position, sigma_heading : float, optional
        Noise levels of the track's position (L, per coordinate) and heading (rad): the weights.
        Default: estimated from the track (:func:`~headway.experiment.smoothing.noise_level`).
    window : int
        Smoother window (samples) for those estimates and for the initial state's start.
    level : float
        Confidence level of the intervals (0.95).
    max_evaluations : int
        Runs the optimiser may make.
    progress : callable, optional
        ``progress(n_runs, cost)`` after each run (``cost = sum r^2 / 2``); it may raise to stop the fit.

    Returns
    -------
    FitResult

    Raises
    ------
    ScenarioError
        A key that is not a number of the scenario or that it refuses, a vehicle without a pose,
        or a scenario that does not run over the track at its start.
    FitError
        A level or window out of range, or noise levels that are not positive.
    """
    from scipy.optimize import least_squares
    from scipy.stats import t as student

    if not 0 < level < 1:
        raise FitError(f"level must lie in (0, 1), not {level!r}")
    if not (isinstance(window, int) and window >= 3 and window % 2):
        raise FitError(f"window must be an odd number of samples >= 3, not {window!r}")
    start = fit_keys(scenario, params, initial)
    kin = estimate_kinematics(track, window)
    keys = list(start)
    for key in keys:
        section, name = key.split(".")
        if section == "initial" and initial is not False and name in INITIAL_KEYS:
            v = float(getattr(kin, INITIAL_KEYS[name])[0])
            if math.isfinite(v):
                start[key] = v
    sp = float(sigma_position) if sigma_position is not None else kin.sigma_position
    sh = float(sigma_heading) if sigma_heading is not None else kin.sigma_heading
    if not (sp > 0 and sh > 0 and math.isfinite(sp) and math.isfinite(sh)):
        raise FitError(f"the noise levels must be positive (sigma_position = {sp!r} L, sigma_heading = {sh!r} rad): "
                         "give them when the track is noise-free")
    n = len(track)
    calls = [0]

    def run(p) -> Replay | None:
        try:
            return replay(scenario, track.t, values=dict(zip(keys, map(float, p))))
        except (ParameterError, RuntimeError):
            return None

    penalty = [math.inf]  # set from the start's residuals: larger than any of them

    def residuals_of(r: Replay | None) -> np.ndarray:
        if r is None:
            return np.full(3 * n, penalty[0])
        out = np.concatenate([(r.x - track.x) / sp, (r.y - track.y) / sp, _wrap(r.theta - track.theta) / sh])
        out[~np.isfinite(out)] = penalty[0]
        return out

    def residuals(p) -> np.ndarray:
        res = residuals_of(run(p))
        calls[0] += 1
        if progress is not None:
            progress(calls[0], 0.5 * float(res @ res))
        return res

    p0 = np.array([start[k] for k in keys])
    start_run = run(p0)
    if start_run is None or not start_run.covered.all():
        why = "is refused" if start_run is None else f"stops at t = {start_run.result.t[-1]:g} ({start_run.result.status})"
        raise ScenarioError("<scenario>", scenario.source, f"at the fit's start ({_values_text(start)}) its run {why} "
                            f"before the track's end, t = {track.duration:g}: start closer")
    penalty[0] = _PENALTY * max(1.0, float(np.abs(residuals_of(start_run)).max()))
    lower = np.array([_lower_bound(scenario, k, v) for k, v in start.items()])
    sol = least_squares(residuals, p0, method="trf", x_scale="jac", diff_step=1e-6, max_nfev=max_evaluations,
                        bounds=(lower, np.inf))
    p = sol.x
    # the Jacobian again, by central differences, for the covariance
    G = np.empty((3 * n, p.size))
    for i in range(p.size):
        h = _JAC_STEP * max(abs(p[i]), 1.0)
        up, down = p.copy(), p.copy()
        up[i] += h
        down[i] -= h
        G[:, i] = (residuals_of(run(up)) - residuals_of(run(down))) / (2 * h)
    best = run(p)
    r = residuals_of(best)
    dof = 3 * n - p.size
    s2 = float(r @ r) / dof
    cov, se, undetermined = _covariance(G, s2, keys)
    with np.errstate(invalid="ignore", divide="ignore"):
        corr = cov / np.outer(se, se)
    q = float(student.ppf(0.5 * (1 + level), dof))
    estimates = tuple(Estimate(k, float(start[k]), float(v), float(e), float(v - q * e), float(v + q * e))
                      for k, v, e in zip(keys, p, se))
    fitted = dict(zip(keys, map(float, p)))
    header = _header(track, estimates, level, s2, sol, undetermined)
    text = toml_text(with_values(scenario.raw, fitted), header)
    fitted_scenario = scenario_from_text(text, f"{scenario.source} (fitted to {track.source})")
    ok, rms_position, rms_heading = False, math.inf, math.inf
    if best is not None and best.covered.all():
        ok = True
        rms_position = float(np.sqrt(np.mean(np.concatenate([best.x - track.x, best.y - track.y]) ** 2)))
        rms_heading = float(np.sqrt(np.mean(_wrap(best.theta - track.theta) ** 2)))
    return FitResult(
        estimates=estimates, covariance=cov, correlation=corr, scenario=fitted_scenario, toml=text, track=track,
        fitted=best, start=start_run, sigma_position=sp, sigma_heading=sh, s2=s2,
        rms_position=rms_position, rms_heading=rms_heading,
        n_residuals=3 * n, dof=dof, n_evaluations=calls[0], converged=bool(sol.status > 0) and ok,
        message=str(sol.message), level=level, undetermined=undetermined)


def _covariance(G: np.ndarray, s2: float, keys: list[str]):
    """``s2 (G^T G)^-1`` by the SVD of the column-scaled Jacobian, and the directions it leaves open.

    A singular value below :data:`_RCOND` times the largest is a direction along which the run
    does not change (the cart's masses scaled together, say): the standard errors of the values
    it moves are ``inf``, and the direction is described (changes of the keys in proportion).
    """
    norms = np.linalg.norm(G, axis=0)
    safe = np.where(norms > 0, norms, 1.0)
    _, S, Vt = np.linalg.svd(G / safe, full_matrices=False)
    top = S.max() if S.size else 0.0
    open_ = S <= _RCOND * top if top > 0 else np.ones(S.size, dtype=bool)
    inv = np.where(open_, 0.0, 1.0 / np.where(open_, 1.0, S) ** 2)
    cov = s2 * ((Vt.T * inv) @ Vt) / np.outer(safe, safe)
    se = np.sqrt(np.clip(np.diag(cov), 0.0, None))
    undetermined = []
    for v in Vt[open_]:
        d = v / safe
        d = d / d[np.argmax(np.abs(d))]
        moved = np.abs(v) > 1e-3
        se[moved] = np.inf
        undetermined.append("changes in proportion " + ", ".join(f"{k} : {x:.4g}" for k, x in zip(keys, d) if abs(x) > 1e-3)
                            + " leave the run as it is: the track does not determine them")
    cov[~np.isfinite(se), :] = np.inf
    cov[:, ~np.isfinite(se)] = np.inf
    return cov, se, tuple(undetermined)


def _values_text(values: dict) -> str:
    return ", ".join(f"{k} = {v:.6g}" for k, v in values.items())


def _header(track: Track, estimates, level, s2, sol, undetermined) -> str:
    lines = [f"Fitted by headway fit to the track {Path(track.source).name or 'given'} ({len(track)} samples over "
             f"{track.duration:.6g} T), by least squares of the simulated against the tracked pose:"]
    for e in estimates:
        lines.append(f"  {e.key} = {e.value:.8g} +- {e.std_error:.3g} (standard error); {100 * level:g} % interval "
                     f"[{e.low:.8g}, {e.high:.8g}]; started at {e.start:.6g}")
    lines.append(f"  s^2 = {s2:.4g}; optimiser: {sol.message}")
    lines += [f"  undetermined: {u}" for u in undetermined]
    return "\n".join(lines)

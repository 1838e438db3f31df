"""A scenario replayed at a track's times: the simulated pose where the track has samples.

The scenario's time 0 is the track's first sample: a track whose times are ``t`` is compared
with the run at ``t - t[0]``. The run goes to ``t[-1] - t[0]`` with output at the track's
median sampling interval (its ``[simulation]`` section's ``t_final`` and ``output_dt`` are replaced;
its tolerances are kept), and its pose is interpolated onto the track's times by a cubic spline
(interpolation error of order ``dt^4`` times the pose's fourth derivative). The scenario must set
the pose of the vehicle in ``[initial]`` (``x``, ``y``, ``theta``), in the track's frame.
"""
from __future__ import annotations

import copy
import dataclasses
from dataclasses import dataclass

import numpy as np

from ..io.scenario import Scenario, ScenarioError, parse_scenario, simulate
from ..simulation.result import Result

__all__ = ["Replay", "replay", "with_values", "check_pose", "POSE"]

#: The pose a track holds and a replayed run must give (``x``, ``y`` in L, ``theta`` in rad).
POSE = ("x", "y", "theta")


@dataclass(frozen=True, eq=False)
class Replay:
    """The simulated pose at a track's times.

    Parameters
    ----------
    result : Result
        The run, on its own output grid (scenario time, from 0).
    t : array
        The track's times (T).
    x, y, theta : array
        The run's pose at ``t`` (L, L, rad); NaN after the run stopped.
    covered : array of bool
        Where the run reached (a run that diverged stops early).
    """

    result: Result
    t: np.ndarray
    x: np.ndarray
    y: np.ndarray
    theta: np.ndarray
    covered: np.ndarray


def check_pose(scenario: Scenario) -> None:
    """Refuse (:class:`ScenarioError`) a scenario whose initial state has no pose ``x, y, theta``.

    Parameters
    ----------
    scenario : Scenario
    """
    names = {f.name for f in dataclasses.fields(scenario.initial)} if dataclasses.is_dataclass(scenario.initial) else set()
    missing = [n for n in POSE if n not in names]
    if missing:
        raise ScenarioError("vehicle.kind", scenario.kind,
                            f"a track is compared with runs that start from a pose in its frame, and the "
                            f"[initial] of a {scenario.kind!r} scenario has no {', '.join(missing)}: replay and "
                            "fitting take vehicles whose [initial] sets x, y and theta (the cart)")


def with_values(raw: dict, values: dict) -> dict:
    """A copy of the parsed TOML ``raw`` with ``values`` set by dotted key (``{"vehicle.J": 4.0}``).

    Parameters
    ----------
    raw : dict
        A parsed scenario.
    values : dict of str -> float
        ``"section.key"`` -> value.

    Returns
    -------
    dict
    """
    out = copy.deepcopy(raw)
    for key, v in values.items():
        section, name = key.split(".", 1)
        sec = out.setdefault(section, {})
        if not isinstance(sec, dict):
            raise ScenarioError(section, sec, "must be a table")
        sec[name] = v
    return out


def replay(scenario: Scenario, times, *, values: dict | None = None) -> Replay:
    """Run ``scenario`` (with ``values`` set by dotted key) and sample its pose at ``times``.

    Parameters
    ----------
    scenario : Scenario
        A parsed scenario (its ``raw`` table is what is run); its initial pose in the track's frame.
    times : array of float
        The track's times (T); the run starts at ``times[0]``.
    values : dict, optional
        Dotted keys replaced before the run (``{"vehicle.J": 4.2}``).

    Returns
    -------
    Replay

    Raises
    ------
    ScenarioError
        A value the scenario refuses (by its dotted key), or a vehicle without a pose.
    """
    from scipy.interpolate import make_interp_spline

    check_pose(scenario)
    t = np.asarray(times, dtype=float)
    tau = t - t[0]
    dt = float(np.median(np.diff(tau)))
    sim = dict(scenario.raw.get("simulation", {}))
    sim.update(t_final=float(tau[-1]), output_dt=min(dt, float(tau[-1])))
    raw = with_values(scenario.raw, {**(values or {}), **{f"simulation.{k}": v for k, v in sim.items()}})
    raw.pop("ensemble", None)  # one run: the scenario's member 0
    sc = parse_scenario(raw, scenario.source)
    res = simulate(sc)
    rt, keep = np.unique(np.asarray(res.t, dtype=float), return_index=True)
    covered = tau <= (rt[-1] if rt.size else -1.0) + 1e-9 * max(1.0, tau[-1])
    pose = []
    for name in POSE:
        out = np.full(t.size, np.nan)
        if rt.size >= 4:
            out[covered] = make_interp_spline(rt, np.asarray(res[name], dtype=float)[keep], k=3)(tau[covered])
        elif rt.size:
            out[covered] = np.interp(tau[covered], rt, np.asarray(res[name], dtype=float)[keep])
        pose.append(out)
    x, y, theta = pose
    return Replay(res, t, x, y, theta, covered)

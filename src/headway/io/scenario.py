"""Scenario files: TOML -> the registered vehicle's validated parameter objects, and running them.

A scenario has the sections ``[vehicle]`` (with ``kind``, the name of a vehicle registered in
:mod:`headway.registry`: ``"cart"`` or ``"foil"``), ``[initial]``, ``[control]``, ``[simulation]``
and, for the foil, ``[shedding]``. The vehicle's own parser (:mod:`headway.io.cart_scenario`,
:mod:`headway.io.foil_scenario`) checks every key; errors raise :class:`ScenarioError` naming the
key by its dotted path, the value found and what is allowed. An ``[ensemble]`` table makes the
scenario an ensemble of runs with perturbed initial headings (:mod:`headway.io.ensemble`, run by
:func:`headway.analysis.ensemble.run_ensemble`).
"""
from __future__ import annotations

import dataclasses
import tomllib
from pathlib import Path

from ..navigation.speed import SpeedRequestError, simulate_at_speed
from ..registry import get as get_vehicle
from ..registry import kinds as vehicle_kinds
from ..scenarios import path as bundled_path
from .common import Scenario, ScenarioError
from .ensemble import parse_ensemble

__all__ = ["ScenarioError", "Scenario", "load_scenario", "parse_scenario", "scenario_from_text", "scenario_of_dataset",
           "simulate", "resume", "SECTIONS"]

#: The sections a scenario may have (each vehicle's parser says which of them it takes;
#: ``ensemble`` makes it an ensemble of runs, :mod:`headway.io.ensemble`).
SECTIONS = ("vehicle", "initial", "control", "simulation", "shedding", "ensemble")


def parse_scenario(raw: dict, source: str = "") -> Scenario:
    """Validate a scenario given as a dict (the parsed TOML).

    Parameters
    ----------
    raw : dict
        The sections (:data:`SECTIONS`) as tables; ``vehicle.kind`` names a registered vehicle.
    source : str
        Where it came from, for messages and ``Scenario.source``.

    Returns
    -------
    Scenario
        ``ScenarioError`` naming the dotted key of the first value not allowed.
    """
    if not isinstance(raw, dict):
        raise ScenarioError("<scenario>", raw, "must be a table of sections")
    for k in raw:
        if k not in SECTIONS:
            raise ScenarioError(k, raw[k], f"unknown section; allowed: {', '.join(sorted(SECTIONS))}")
    veh = raw.get("vehicle")
    kinds = " or ".join(map(repr, vehicle_kinds()))
    if not isinstance(veh, dict):
        raise ScenarioError("vehicle", veh, f"missing section [vehicle] with kind = {kinds}")
    kind = veh.get("kind")
    if not isinstance(kind, str) or kind not in vehicle_kinds():
        raise ScenarioError("vehicle.kind", kind, f"must be {kinds}")
    vehicle = get_vehicle(kind)
    if "ensemble" not in raw:
        return vehicle.parse(raw, source)
    # an ensemble: the rest of the table is its member 0, which the [ensemble] table perturbs
    sc = vehicle.parse({k: v for k, v in raw.items() if k != "ensemble"}, source)
    return dataclasses.replace(sc, ensemble=parse_ensemble(raw, sc))


def load_scenario(path) -> Scenario:
    """Read and validate a scenario TOML file (``"headway:NAME"``: a bundled scenario).

    Parameters
    ----------
    path : str or os.PathLike
        The file, or ``"headway:NAME"`` for a bundled scenario (:func:`headway.scenarios.names`).

    Returns
    -------
    Scenario
        With the file's text (``text``) and path (``source``); ``ScenarioError`` for a file that
        cannot be read, is not TOML or holds a value not allowed.

    Examples
    --------
    >>> from headway import load_scenario
    >>> scenario = load_scenario("headway:cart-fig4")       # the paper's Fig. 4
    >>> scenario.kind, scenario.control.kp(0.0), scenario.control.heading(0.0)
    ('cart', 0.25, 1.4)
    >>> scenario.initial.c, scenario.simulation.t_final
    ('auto', 3000.0)
    """
    if isinstance(path, str) and path.startswith("headway:"):
        try:
            path = bundled_path(path[len("headway:"):])
        except FileNotFoundError as exc:
            raise ScenarioError("<file>", path, str(exc)) from None
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise ScenarioError("<file>", str(path), f"cannot be read ({exc.strerror})") from None
    return scenario_from_text(text, str(path))


def scenario_from_text(text: str, source: str = "") -> Scenario:
    """Validate a scenario given as TOML text.

    Parameters
    ----------
    text : str
        The TOML.
    source : str
        Where it came from, for messages.

    Returns
    -------
    Scenario
        With ``text`` kept.
    """
    try:
        raw = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError("<file>", source, f"is not valid TOML ({exc})") from None
    return dataclasses.replace(parse_scenario(raw, source), text=text)


def scenario_of_dataset(ds, source: str = "") -> Scenario:
    """The scenario that made a run's file: its ``scenario_toml`` attribute, validated again.

    Raises :class:`ScenarioError` when the file carries no scenario text (a run made from Python
    objects rather than a scenario, or a file of an older headway).

    Parameters
    ----------
    ds : xarray.Dataset
        A run's dataset (its attributes are read).
    source : str
        The file's name, for messages.

    Returns
    -------
    Scenario
    """
    text = ds.attrs.get("scenario_toml")
    if not isinstance(text, str) or not text.strip():
        raise ScenarioError("<file>", source, "holds no scenario text (attribute scenario_toml): it was not "
                            "made from a scenario file; name the scenario to use")
    made_from = ds.attrs.get("scenario_source", "")
    return scenario_from_text(text, f"{source} (scenario of {made_from})" if made_from else source)


def resume(scenario: Scenario, ds, progress=None):
    """Continue the run a file holds (an :class:`xarray.Dataset`) to ``scenario``'s end time.

    The vehicle's :attr:`~headway.registry.Vehicle.resume` does the work; a vehicle without it,
    a speed request, or a scenario that does not fit the file raise :class:`ScenarioError`.

    Parameters
    ----------
    scenario : Scenario
        The scenario of the run, with the (later) end time to go on to.
    ds : xarray.Dataset
        The run's file, with its checkpoint.
    progress : callable, optional
        ``progress(t, t_final)``, called as the run advances.

    Returns
    -------
    Result
        The whole run, from its start.
    """
    vehicle = get_vehicle(scenario.kind)
    kind = ds.attrs.get("kind", ds.attrs.get("vehicle"))
    if kind != scenario.kind:
        raise ScenarioError("vehicle.kind", scenario.kind, f"the file holds a {kind!r} run")
    if vehicle.resume is None:
        raise ScenarioError("vehicle.kind", scenario.kind, "its runs cannot be continued from a file (only "
                            "rerun: headway run --from FILE)")
    try:
        res = vehicle.resume(scenario, ds, progress)
    except ValueError as exc:
        raise ScenarioError("<file>", scenario.source, str(exc)) from None
    res.attrs["scenario_source"] = scenario.source
    if scenario.text:
        res.attrs["scenario_toml"] = scenario.text
    return res


def simulate(scenario: Scenario, progress=None):
    """Run a validated scenario and return its :class:`~headway.simulation.result.Result`.

    ``progress(t, t_final)`` is called as the run advances. A scenario with ``control.speed``
    first gets its gain from the vehicle's gain-to-speed map
    (:func:`~headway.navigation.speed.simulate_at_speed`); the gain used is in the output
    attributes. A scenario with an ``[ensemble]`` table runs as its member 0 here (the
    ensemble itself: :func:`headway.analysis.ensemble.run_ensemble`).

    Parameters
    ----------
    scenario : Scenario
        A validated scenario (:func:`load_scenario`, :func:`parse_scenario`).
    progress : callable, optional
        ``progress(t, t_final)``, called with the model time reached.

    Returns
    -------
    Result
        The vehicle's run, with ``attrs["scenario_source"]`` and (from a file or text)
        ``attrs["scenario_toml"]``.

    Examples
    --------
    >>> from headway import parse_scenario, simulate
    >>> scenario = parse_scenario({"vehicle": {"kind": "cart"},
    ...                            "initial": {"theta": 1.5707963267948966, "u": 0.1},
    ...                            "control": {"law": "proportional", "kp": 0.25, "heading": 1.4},
    ...                            "simulation": {"t_final": 5.0, "output_dt": 1.0}})
    >>> result = simulate(scenario)
    >>> result.kind, result.status, round(result.final("theta"), 2)
    ('cart', 'completed', 1.52)
    """
    if scenario.speed is not None:
        try:
            res = simulate_at_speed(scenario, progress)
        except SpeedRequestError as exc:
            raise ScenarioError("control.speed", scenario.speed, str(exc)) from None
    else:
        res = get_vehicle(scenario.kind).run(scenario, progress)
    res.attrs["scenario_source"] = scenario.source
    if scenario.text:
        res.attrs["scenario_toml"] = scenario.text  # so that a file says exactly what made it
    return res

"""What every vehicle's scenario parser shares: the error type, the scenario record, the validators.

A scenario has the sections ``[vehicle]``, ``[initial]``, ``[control]``, ``[simulation]`` (and
vehicle-specific ones such as the foil's ``[shedding]``). Every key is checked: unknown keys,
non-finite numbers, values out of range and malformed schedules raise :class:`ScenarioError`,
whose message names the key by its dotted path (``vehicle.m``), the value found and what is
allowed. The parameter objects check their own fields with :mod:`headway.validation`; a parser
re-raises their errors under the section's dotted path (:func:`build`), so the Python API and
the files refuse a value with the same message.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any

from ..control.guidance import LineOfSight
from ..control.laws import PID, Gait, NoControl, Prescribed, Proportional, Waypoints
from ..control.schedules import Schedule
from ..control.steering import Steering
from ..validation import ParameterError, check_number

__all__ = ["ScenarioError", "Scenario", "number", "table", "schedule", "gain", "control_law", "speed_request",
           "check_unused", "build", "with_constant_gain", "LAW_KEYS", "LAWS", "VEHICLE_LAWS"]

LAW_KEYS = {"law", "kp", "speed", "heading", "kp_sign", "ki", "kd", "offset", "amplitude", "frequency", "phase",
            "waypoints", "acceptance_radius", "lookahead", "tick", "stop_when_done", "heading_error_max",
            "speed_gain", "window", "frequency_min", "frequency_max",
            "heading_tolerance", "speed_tolerance", "low_speed", "min_periods", "ticks_per_period"}
LAWS = ("proportional", "pid", "gait", "waypoints", "steering", "prescribed", "none")
#: Laws bound to one vehicle: accepted only where the vehicle's parser names them (``own_laws``).
VEHICLE_LAWS = ("steering",)


class ScenarioError(ParameterError):
    """A scenario value that is not allowed.

    Parameters
    ----------
    key : str
        Dotted path of the offending key (``"vehicle.m"``).
    value : object
        The value found.
    allowed : str
        What would have been accepted.
    """



@dataclass(frozen=True)
class Scenario:
    """A validated scenario, ready to simulate: the vehicle's parameter objects.

    Parameters
    ----------
    kind : str
        The registered vehicle (:mod:`headway.registry`).
    vehicle, initial, control, simulation : object
        The objects its simulator takes (for the cart: ``CartParameters``, ``CartInitial``, the law,
        ``CartNumerics``).
    shedding : object, optional
        The foil's :class:`~headway.simulation.foil.Shedding`.
    source : str
        Where the scenario came from (a file's path).
    raw : dict
        The parsed file (kept for provenance; without an ``[ensemble]`` table).
    speed : float or None
        A requested asymptotic speed (``control.speed``, L/T: the gain is chosen by
        :mod:`headway.navigation.speed`).
    speed_schedule : Schedule or None
        ``control.speed`` as a schedule (one value: changes mid-run are refused).
    text : str
        The file's TOML text (written into outputs).
    ensemble : EnsembleSpec or None
        The ``[ensemble]`` table (:class:`~headway.io.ensemble.EnsembleSpec`, run by
        :func:`headway.analysis.ensemble.run_ensemble`), ``None`` for a single run; the other
        fields then describe its member 0.
    """

    kind: str
    vehicle: Any
    initial: Any
    control: Any
    simulation: Any
    shedding: Any = None
    source: str = ""
    raw: dict = field(default_factory=dict, repr=False, compare=False)
    speed: float | None = None  # control.speed: a requested asymptotic speed (the gain is chosen)
    speed_schedule: Any = None  # control.speed as a Schedule (one value: changes mid-run are refused)
    text: str = field(default="", repr=False, compare=False)  # the file's TOML text (written into outputs)
    ensemble: Any = None  # [ensemble]: an EnsembleSpec (headway.io.ensemble); None for a single run


# -- small validators -------------------------------------------------------------------------

def number(key: str, v: Any, *, minimum: float | None = None, strict: bool = False,
           maximum: float | None = None) -> float:
    """A finite number from a scenario file, or :class:`ScenarioError` naming ``key``.

    Parameters
    ----------
    key : str
        Dotted key (``"vehicle.m"``).
    v : object
        The value found.
    minimum, maximum : float, optional
        Bounds, as for :func:`~headway.validation.check_number`.
    strict : bool
        The lower bound is strict.

    Returns
    -------
    float
    """
    try:
        return check_number(key, v, minimum=minimum, strict=strict, maximum=maximum)
    except ParameterError as exc:
        raise ScenarioError(exc.key, exc.value, exc.allowed) from None


def table(raw: dict, name: str, allowed: set[str], required: bool = True) -> dict:
    """The section ``[name]`` of a scenario, its keys checked against ``allowed``.

    Parameters
    ----------
    raw : dict
        The parsed scenario.
    name : str
        The section.
    allowed : set of str
        Its keys allowed.
    required : bool
        A missing section is an error (else ``{}``).

    Returns
    -------
    dict
        The section's table.
    """
    sec = raw.get(name)
    if sec is None:
        if required:
            raise ScenarioError(name, None, f"missing section [{name}]")
        return {}
    if not isinstance(sec, dict):
        raise ScenarioError(name, sec, "must be a table")
    for k in sec:
        if k not in allowed:
            raise ScenarioError(f"{name}.{k}", sec[k], f"unknown key; allowed keys: {', '.join(sorted(allowed))}")
    return sec


def schedule(key: str, v: Any, *, positive: bool = False) -> Schedule:
    """A number (constant) or ``[[t0, v0], [t1, v1], ...]`` with strictly increasing times.

    In a file the first breakpoint must be at time 0.

    Parameters
    ----------
    key : str
        Dotted key, for errors.
    v : number or list of [time, value]
        The value found.
    positive : bool
        Require values > 0.

    Returns
    -------
    Schedule
    """
    if isinstance(v, (int, float)) and not isinstance(v, bool):
        val = number(key, v, minimum=0.0 if positive else None, strict=positive)
        return Schedule.constant(val)
    if not isinstance(v, list) or not v:
        raise ScenarioError(key, v, "must be a number or a non-empty list [[time, value], ...]")
    times: list[float] = []
    values: list[float] = []
    for i, pair in enumerate(v):
        if not isinstance(pair, list) or len(pair) != 2:
            raise ScenarioError(f"{key}[{i}]", pair, "must be a pair [time, value]")
        t = number(f"{key}[{i}][0]", pair[0], minimum=0.0)
        val = number(f"{key}[{i}][1]", pair[1], minimum=0.0 if positive else None, strict=positive)
        if not times and t != 0.0:
            raise ScenarioError(f"{key}[0][0]", t, "the first breakpoint must be at time 0")
        if times and not t > times[-1]:
            raise ScenarioError(f"{key}[{i}][0]", t, f"schedule times must be strictly increasing (previous {times[-1]:g})")
        times.append(t)
        values.append(val)
    return Schedule(tuple(times), tuple(values))


def gain(sec: dict, key: str, law: str):
    """The gain schedule (or a placeholder when ``speed`` is requested) and ``kp_sign``.

    Parameters
    ----------
    sec : dict
        The ``[control]`` table.
    key : str
        Its dotted path (``"control"``).
    law : str
        The law's name, for errors.

    Returns
    -------
    kp : Schedule
        The gain (constant 1 when ``speed`` is requested: the run replaces it).
    sign : int
        ``kp_sign``, +1 or -1.
    """
    if "kp" in sec and "speed" in sec:
        raise ScenarioError(f"{key}.speed", sec["speed"], f"give either {key}.kp or {key}.speed, not both")
    if "speed" in sec:
        schedule(f"{key}.speed", sec["speed"], positive=True)
        kp = Schedule.constant(1.0)  # replaced by the calibrated gain when the run starts
    elif "kp" not in sec:
        raise ScenarioError(f"{key}.kp", None, f"required by law = {law!r} (a number or a schedule), or give {key}.speed")
    else:
        kp = schedule(f"{key}.kp", sec["kp"], positive=True)
    sign = sec.get("kp_sign", 1)
    if sign not in (1, -1):
        raise ScenarioError(f"{key}.kp_sign", sign, "must be 1 or -1")
    return kp, sign


def _gain_and_heading(sec: dict, key: str, law: str):
    """The required gain schedule, the heading schedule and ``kp_sign`` of a law without speed requests."""
    if "kp" not in sec:
        raise ScenarioError(f"{key}.kp", None, f"required by law = {law!r} (a number or a schedule)")
    kp = schedule(f"{key}.kp", sec["kp"], positive=True)
    heading = schedule(f"{key}.heading", sec.get("heading", 0.0))
    sign = sec.get("kp_sign", 1)
    if sign not in (1, -1):
        raise ScenarioError(f"{key}.kp_sign", sign, "must be 1 or -1")
    return kp, heading, sign


def _line_of_sight(sec: dict, key: str, law: str) -> LineOfSight:
    """The waypoints, acceptance radius and lookahead of a waypoint mission."""
    pts = sec.get("waypoints")
    if not isinstance(pts, list) or not pts:
        raise ScenarioError(f"{key}.waypoints", pts, f"required by law = {law!r}: a non-empty list [[x, y], ...] "
                            "(lab frame, length)")
    wps = []
    for i, pt in enumerate(pts):
        if not isinstance(pt, list) or len(pt) != 2:
            raise ScenarioError(f"{key}.waypoints[{i}]", pt, "must be a pair [x, y]")
        wps.append((number(f"{key}.waypoints[{i}][0]", pt[0]), number(f"{key}.waypoints[{i}][1]", pt[1])))
    radius = number(f"{key}.acceptance_radius", sec.get("acceptance_radius", 1.0), minimum=0.0, strict=True)
    look = number(f"{key}.lookahead", sec.get("lookahead", 4.0 * radius), minimum=0.0, strict=True)
    return LineOfSight(tuple(wps), radius, look)


def _steering(sec: dict, key: str):
    """The steering law (:mod:`headway.control.steering`) of a ``[control]`` section and its keys."""
    if "kp" in sec:
        raise ScenarioError(f"{key}.kp", sec["kp"], "the steering law has no gain: give control.speed (and "
                            "control.frequency, the gaits' frequency)")
    if "speed" not in sec:
        raise ScenarioError(f"{key}.speed", None, "required by law = 'steering': the cruising speed, a number or "
                            "[[time, speed], ...]")
    values: dict[str, Any] = {"speed": schedule(f"{key}.speed", sec["speed"], positive=True)}
    if "waypoints" in sec:
        values["guidance"] = _line_of_sight(sec, key, "steering")
        stop = sec.get("stop_when_done", True)
        if not isinstance(stop, bool):
            raise ScenarioError(f"{key}.stop_when_done", stop, "must be true or false")
        values["stop_when_done"] = stop
        if "heading" in sec:
            raise ScenarioError(f"{key}.heading", sec["heading"], "the waypoints give the heading; remove it")
    else:
        for name in ("acceptance_radius", "lookahead", "stop_when_done"):
            if name in sec:
                raise ScenarioError(f"{key}.{name}", sec[name], "only with control.waypoints")
        values["heading"] = schedule(f"{key}.heading", sec.get("heading", 0.0))
    for name in ("frequency", "heading_tolerance", "speed_tolerance", "low_speed", "min_periods"):
        if name in sec:
            values[name] = number(f"{key}.{name}", sec[name], minimum=0.0, strict=True)
    if "ticks_per_period" in sec:
        n = sec["ticks_per_period"]
        if isinstance(n, bool) or not isinstance(n, int) or n < 4:
            raise ScenarioError(f"{key}.ticks_per_period", n, "must be an integer >= 4")
        values["ticks_per_period"] = n
    used = {"law", "speed", "heading", "waypoints", "acceptance_radius", "lookahead", "stop_when_done", "frequency",
            "heading_tolerance", "speed_tolerance", "low_speed", "min_periods", "ticks_per_period"}
    return build(key, Steering, **values), used


def control_law(sec: dict, *, key: str = "control", own_laws: tuple[str, ...] = ()):
    """The control-law object of a ``[control]`` section and the set of keys it used.

    Parameters
    ----------
    sec : dict
        The ``[control]`` table.
    key : str
        Its dotted path.
    own_laws : tuple of str
        The laws of :data:`VEHICLE_LAWS` the caller's vehicle runs (refused otherwise).

    Returns
    -------
    law : object
        The law (:mod:`headway.control.laws`, :class:`~headway.control.steering.Steering`).
    used : set of str
        The keys of ``sec`` the law used (for :func:`check_unused`).
    """
    law = sec.get("law", "proportional")
    if law not in LAWS:
        raise ScenarioError(f"{key}.law", law, f"must be one of {', '.join(map(repr, LAWS))}")
    if law in VEHICLE_LAWS and law not in own_laws:
        raise ScenarioError(f"{key}.law", law, f"not available for this vehicle (laws: "
                            f"{', '.join(repr(n) for n in LAWS if n not in VEHICLE_LAWS or n in own_laws)})")
    if law == "steering":
        return _steering(sec, key)
    used = {"law"}
    hem = math.inf
    if law in ("proportional", "pid", "gait", "waypoints"):
        used.add("heading_error_max")
        if "heading_error_max" in sec:
            hem = number(f"{key}.heading_error_max", sec["heading_error_max"], minimum=0.0, strict=True)
    if law == "pid":
        kp, heading, sign = _gain_and_heading(sec, key, law)
        ki = number(f"{key}.ki", sec.get("ki", 0.0), minimum=0.0)
        kd = number(f"{key}.kd", sec.get("kd", 0.0), minimum=0.0)
        used |= {"kp", "heading", "kp_sign", "ki", "kd"}
        ctl = build(key, PID, kp=kp, heading=heading, sign=float(sign), ki=ki, kd=kd, heading_error_max=hem)
    elif law == "proportional":
        kp, sign = gain(sec, key, law)
        heading = schedule(f"{key}.heading", sec.get("heading", 0.0))
        used |= {"kp", "speed", "heading", "kp_sign"}
        ctl = build(key, Proportional, kp=kp, heading=heading, sign=float(sign), heading_error_max=hem)
    elif law == "gait":
        kp, heading, sign = _gain_and_heading(sec, key, law)
        amplitude = schedule(f"{key}.amplitude", sec.get("amplitude", 0.0))
        frequency = number(f"{key}.frequency", sec.get("frequency", 1.0), minimum=0.0, strict=True)
        phase = number(f"{key}.phase", sec.get("phase", 0.0))
        loop: dict[str, Any] = {}
        if "speed" in sec:  # the gait's speed loop: the wave's frequency adapted to the requested speed
            loop["speed"] = schedule(f"{key}.speed", sec["speed"], positive=True)
            for name in ("speed_gain", "tick", "window", "frequency_min", "frequency_max"):
                if name in sec:
                    loop[name] = number(f"{key}.{name}", sec[name], minimum=0.0, strict=True)
        else:
            for name in ("speed_gain", "window", "frequency_min", "frequency_max"):
                if name in sec:
                    raise ScenarioError(f"{key}.{name}", sec[name], "only with control.speed (the gait's speed loop)")
        used |= {"kp", "heading", "kp_sign", "amplitude", "frequency", "phase", "speed", "speed_gain", "window",
                 "frequency_min", "frequency_max"} | ({"tick"} if loop else set())
        ctl = build(key, Gait, kp=kp, heading=heading, sign=float(sign), amplitude=amplitude, frequency=frequency,
                    phase=phase, heading_error_max=hem, **loop)
    elif law == "waypoints":
        kp, sign = gain(sec, key, law)
        guidance = _line_of_sight(sec, key, law)
        tick = number(f"{key}.tick", sec["tick"], minimum=0.0, strict=True) if "tick" in sec else None
        ki = number(f"{key}.ki", sec.get("ki", 0.0), minimum=0.0)
        kd = number(f"{key}.kd", sec.get("kd", 0.0), minimum=0.0)
        stop = sec.get("stop_when_done", True)
        if not isinstance(stop, bool):
            raise ScenarioError(f"{key}.stop_when_done", stop, "must be true or false")
        used |= {"kp", "speed", "waypoints", "acceptance_radius", "lookahead", "tick", "kp_sign", "ki", "kd",
                 "stop_when_done"}
        ctl = build(key, Waypoints, guidance=guidance, kp=kp, sign=float(sign), ki=ki,
                    kd=kd, tick=tick, stop_when_done=stop, heading_error_max=hem)
    elif law == "prescribed":
        vals = {n: number(f"{key}.{n}", sec.get(n, d)) for n, d in
                (("offset", 0.0), ("amplitude", 0.0), ("frequency", 1.0), ("phase", 0.0))}
        used |= set(vals)
        ctl = build(key, Prescribed, **vals)
    else:
        ctl = NoControl()
    return ctl, used


def speed_request(con: dict):
    """``control.speed`` as (its first value, its Schedule), or (None, None).

    Parameters
    ----------
    con : dict
        The ``[control]`` table.

    Returns
    -------
    speed : float or None
        The first value (L/T).
    schedule : Schedule or None
    """
    if "speed" not in con:
        return None, None
    sched = schedule("control.speed", con["speed"], positive=True)
    return sched.values[0], sched


def check_unused(sec: dict, used: set[str], law: str, key: str = "control"):
    """Refuse the keys of ``sec`` that the law ``law`` does not use.

    Parameters
    ----------
    sec : dict
        The table.
    used : set of str
        The keys the law used.
    law : str
        The law's name, for the message.
    key : str
        The table's dotted path.
    """
    for k in sec:
        if k not in used:
            raise ScenarioError(f"{key}.{k}", sec[k], f"not used by law = {law!r}")


def with_constant_gain(scenario: Scenario, kp: float) -> Scenario:
    """The scenario with its feedback law's gain set to the constant ``kp`` (a speed request's).

    Parameters
    ----------
    scenario : Scenario
        A scenario whose law has a ``kp``.
    kp : float
        The gain.

    Returns
    -------
    Scenario
    """
    return dataclasses.replace(scenario, control=dataclasses.replace(scenario.control, kp=Schedule.constant(kp)))


def build(section: str, cls, **values):
    """``cls(**values)``, its :class:`~headway.validation.ParameterError` re-raised as a
    :class:`ScenarioError` under ``section`` (``"vehicle"`` -> ``vehicle.m``).

    Parameters
    ----------
    section : str
        Dotted path the errors are put under (``""``: none).
    cls : type
        The parameter class.
    **values
        Its keyword arguments.

    Returns
    -------
    object
        ``cls(**values)``.
    """
    try:
        return cls(**values)
    except ParameterError as exc:
        raise ScenarioError(f"{section}.{exc.key}" if section else exc.key, exc.value, exc.allowed) from None

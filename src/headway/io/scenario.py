"""Scenario files: TOML -> validated, frozen parameters, with errors by dotted key.

A scenario has the sections ``[vehicle]``, ``[initial]``, ``[control]``, ``[simulation]`` (and
``[shedding]`` for the foil). Every key is checked: unknown keys, non-finite numbers, values out
of range and malformed schedules raise :class:`ScenarioError`, whose message names the key by its
dotted path (``vehicle.m``), the value found and what is allowed.

The cart's keys (the public contract)::

    [vehicle]   kind = "cart", a, b, M, J, m, c_max (travel of the mass, |c| <= c_max; optional)
    [initial]   x, y, theta, u, omega, c (number or "auto"), c_dot      (all default 0)
    [control]   law = "proportional" | "pid" | "waypoints" | "prescribed" | "none"
                kp = number or [[t0, kp0], [t1, kp1], ...] (or speed = v: the gain is chosen),
                heading = [[t, value], ...], kp_sign; pid: ki, kd
                waypoints: waypoints = [[x, y], ...], acceptance_radius, lookahead, tick,
                           stop_when_done, kp or speed, kp_sign, ki, kd
                prescribed: offset, amplitude, frequency, phase
    [simulation] t_final, output_dt, rtol, atol, c_limit
"""
from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..control.guidance import LineOfSight
from ..control.laws import PID, NoControl, Prescribed, Proportional, Waypoints
from ..control.schedules import Schedule
from ..models.cart import CartParameters
from ..simulation.cart import CartInitial, CartNumerics

__all__ = ["ScenarioError", "Scenario", "load_scenario", "parse_scenario", "simulate"]

_CART_VEHICLE = {"kind", "a", "b", "M", "J", "m", "c_max"}
_CART_INITIAL = {"x", "y", "theta", "u", "omega", "c", "c_dot"}
_CONTROL_COMMON = {"law", "kp", "speed", "heading", "kp_sign", "ki", "kd", "offset", "amplitude", "frequency", "phase",
                   "waypoints", "acceptance_radius", "lookahead", "tick", "stop_when_done"}
_CART_SIMULATION = {"t_final", "output_dt", "rtol", "atol", "c_limit"}
_LAWS = ("proportional", "pid", "waypoints", "prescribed", "none")


class ScenarioError(ValueError):
    """A scenario value that is not allowed.

    Attributes
    ----------
    key : str
        Dotted path of the offending key (``"vehicle.m"``).
    value : object
        The value found.
    allowed : str
        What would have been accepted.
    """

    def __init__(self, key: str, value: Any, allowed: str):
        self.key, self.value, self.allowed = key, value, allowed
        super().__init__(f"{key} = {value!r}: {allowed}")


@dataclass(frozen=True)
class Scenario:
    """A validated scenario, ready to simulate."""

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


# -- small validators -------------------------------------------------------------------------

def _number(key: str, v: Any, *, minimum: float | None = None, strict: bool = False,
            maximum: float | None = None) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise ScenarioError(key, v, "must be a number")
    v = float(v)
    if not math.isfinite(v):
        raise ScenarioError(key, v, "must be a finite number")
    if minimum is not None:
        if strict and not v > minimum:
            raise ScenarioError(key, v, f"must be > {minimum:g}")
        if not strict and v < minimum:
            raise ScenarioError(key, v, f"must be >= {minimum:g}")
    if maximum is not None and v > maximum:
        raise ScenarioError(key, v, f"must be <= {maximum:g}")
    return v


def _table(raw: dict, name: str, allowed: set[str], required: bool = True) -> dict:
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


def _schedule(key: str, v: Any, *, positive: bool = False) -> Schedule:
    """A number (constant) or ``[[t0, v0], [t1, v1], ...]`` with strictly increasing times."""
    if isinstance(v, (int, float)) and not isinstance(v, bool):
        val = _number(key, v, minimum=0.0 if positive else None, strict=positive)
        return Schedule.constant(val)
    if not isinstance(v, list) or not v:
        raise ScenarioError(key, v, "must be a number or a non-empty list [[time, value], ...]")
    times, values = [], []
    for i, pair in enumerate(v):
        if not isinstance(pair, list) or len(pair) != 2:
            raise ScenarioError(f"{key}[{i}]", pair, "must be a pair [time, value]")
        t = _number(f"{key}[{i}][0]", pair[0], minimum=0.0)
        val = _number(f"{key}[{i}][1]", pair[1], minimum=0.0 if positive else None, strict=positive)
        if not times and t != 0.0:
            raise ScenarioError(f"{key}[0][0]", t, "the first breakpoint must be at time 0")
        if times and not t > times[-1]:
            raise ScenarioError(f"{key}[{i}][0]", t, f"schedule times must be strictly increasing (previous {times[-1]:g})")
        times.append(t)
        values.append(val)
    return Schedule(tuple(times), tuple(values))


def _gain(sec: dict, key: str, law: str):
    """The gain schedule (or a placeholder when ``speed`` is requested) and ``kp_sign``."""
    if "kp" in sec and "speed" in sec:
        raise ScenarioError(f"{key}.speed", sec["speed"], f"give either {key}.kp or {key}.speed, not both")
    if "speed" in sec:
        _schedule(f"{key}.speed", sec["speed"], positive=True)
        kp = Schedule.constant(1.0)  # replaced by the calibrated gain when the run starts
    elif "kp" not in sec:
        raise ScenarioError(f"{key}.kp", None, f"required by law = {law!r} (a number or a schedule), or give {key}.speed")
    else:
        kp = _schedule(f"{key}.kp", sec["kp"], positive=True)
    sign = sec.get("kp_sign", 1)
    if sign not in (1, -1):
        raise ScenarioError(f"{key}.kp_sign", sign, "must be 1 or -1")
    return kp, sign


def _control(sec: dict, *, key: str = "control"):
    law = sec.get("law", "proportional")
    if law not in _LAWS:
        raise ScenarioError(f"{key}.law", law, f"must be one of {', '.join(map(repr, _LAWS))}")
    used = {"law"}
    if law == "pid":
        if "kp" not in sec:
            raise ScenarioError(f"{key}.kp", None, "required by law = 'pid' (a number or a schedule)")
        kp = _schedule(f"{key}.kp", sec["kp"], positive=True)
        heading = _schedule(f"{key}.heading", sec.get("heading", 0.0))
        sign = sec.get("kp_sign", 1)
        if sign not in (1, -1):
            raise ScenarioError(f"{key}.kp_sign", sign, "must be 1 or -1")
        ki = _number(f"{key}.ki", sec.get("ki", 0.0), minimum=0.0)
        kd = _number(f"{key}.kd", sec.get("kd", 0.0), minimum=0.0)
        used |= {"kp", "heading", "kp_sign", "ki", "kd"}
        ctl = PID(kp, heading, float(sign), ki, kd)
    elif law == "proportional":
        kp, sign = _gain(sec, key, law)
        heading = _schedule(f"{key}.heading", sec.get("heading", 0.0))
        used |= {"kp", "speed", "heading", "kp_sign"}
        ctl = Proportional(kp, heading, float(sign))
    elif law == "waypoints":
        kp, sign = _gain(sec, key, law)
        pts = sec.get("waypoints")
        if not isinstance(pts, list) or not pts:
            raise ScenarioError(f"{key}.waypoints", pts, "required by law = 'waypoints': a non-empty list [[x, y], ...] (lab frame, length)")
        wps = []
        for i, pt in enumerate(pts):
            if not isinstance(pt, list) or len(pt) != 2:
                raise ScenarioError(f"{key}.waypoints[{i}]", pt, "must be a pair [x, y]")
            wps.append((_number(f"{key}.waypoints[{i}][0]", pt[0]), _number(f"{key}.waypoints[{i}][1]", pt[1])))
        radius = _number(f"{key}.acceptance_radius", sec.get("acceptance_radius", 1.0), minimum=0.0, strict=True)
        look = _number(f"{key}.lookahead", sec.get("lookahead", 4.0 * radius), minimum=0.0, strict=True)
        tick = _number(f"{key}.tick", sec["tick"], minimum=0.0, strict=True) if "tick" in sec else None
        ki = _number(f"{key}.ki", sec.get("ki", 0.0), minimum=0.0)
        kd = _number(f"{key}.kd", sec.get("kd", 0.0), minimum=0.0)
        stop = sec.get("stop_when_done", True)
        if not isinstance(stop, bool):
            raise ScenarioError(f"{key}.stop_when_done", stop, "must be true or false")
        used |= {"kp", "speed", "waypoints", "acceptance_radius", "lookahead", "tick", "kp_sign", "ki", "kd",
                 "stop_when_done"}
        ctl = Waypoints(LineOfSight(tuple(wps), radius, look), kp, float(sign), ki, kd, tick, stop)
    elif law == "prescribed":
        vals = {n: _number(f"{key}.{n}", sec.get(n, d)) for n, d in
                (("offset", 0.0), ("amplitude", 0.0), ("frequency", 1.0), ("phase", 0.0))}
        used |= set(vals)
        ctl = Prescribed(**vals)
    else:
        ctl = NoControl()
    return ctl, used


def _speed_request(con: dict):
    """``control.speed`` as (its first value, its Schedule), or (None, None)."""
    if "speed" not in con:
        return None, None
    sched = _schedule("control.speed", con["speed"], positive=True)
    return sched.values[0], sched


def _check_unused(sec: dict, used: set[str], law: str, key: str = "control"):
    for k in sec:
        if k not in used:
            raise ScenarioError(f"{key}.{k}", sec[k], f"not used by law = {law!r}")


# -- the cart ---------------------------------------------------------------------------------

def _cart(raw: dict, source: str) -> Scenario:
    veh = _table(raw, "vehicle", _CART_VEHICLE)
    ini = _table(raw, "initial", _CART_INITIAL, required=False)
    con = _table(raw, "control", _CONTROL_COMMON)
    sim = _table(raw, "simulation", _CART_SIMULATION, required=False)
    defaults = CartParameters()
    pars = {}
    for name in ("a", "b"):
        pars[name] = _number(f"vehicle.{name}", veh.get(name, getattr(defaults, name)))
    pars["M"] = _number("vehicle.M", veh.get("M", defaults.M), minimum=0.0, strict=True)
    pars["J"] = _number("vehicle.J", veh.get("J", defaults.J), minimum=0.0, strict=True)
    pars["m"] = _number("vehicle.m", veh.get("m", defaults.m), minimum=0.0)
    vehicle = CartParameters(**pars)

    control, used = _control(con)
    _check_unused(con, used, control.name)

    init = {}
    for name in ("x", "y", "theta", "u", "omega", "c_dot"):
        init[name] = _number(f"initial.{name}", ini.get(name, 0.0))
    c = ini.get("c", 0.0)
    if c == "auto":
        if control.name not in ("proportional", "waypoints"):
            raise ScenarioError("initial.c", c, f"'auto' needs control.law = 'proportional' or 'waypoints' (got {control.name!r}); give a number")
        init["c"] = "auto"
    elif isinstance(c, str):
        raise ScenarioError("initial.c", c, "must be a number or 'auto'")
    else:
        init["c"] = _number("initial.c", c)
    if control.name == "prescribed":
        for name in ("c", "c_dot"):
            if name in ini:
                raise ScenarioError(f"initial.{name}", ini[name], "set by the prescribed law (offset, amplitude, frequency, phase); remove it")
    initial = CartInitial(**init)

    d = CartNumerics()
    t_final = _number("simulation.t_final", sim.get("t_final", d.t_final), minimum=0.0, strict=True)
    output_dt = _number("simulation.output_dt", sim.get("output_dt", d.output_dt), minimum=0.0, strict=True)
    if output_dt > t_final:
        raise ScenarioError("simulation.output_dt", output_dt, f"must be <= simulation.t_final = {t_final:g}")
    rtol = _number("simulation.rtol", sim.get("rtol", d.rtol), minimum=0.0, strict=True, maximum=0.1)
    atol = _number("simulation.atol", sim.get("atol", d.atol), minimum=0.0, strict=True)
    c_limit = _number("simulation.c_limit", sim.get("c_limit", d.c_limit), minimum=0.0, strict=True)
    if "c_max" in veh:
        c_max = _number("vehicle.c_max", veh["c_max"], minimum=0.0, strict=True)
        c_limit = min(c_limit, c_max)  # the run stops when the mass reaches the end of its rail
        if isinstance(initial.c, float) and abs(initial.c) > c_max:
            raise ScenarioError("initial.c", initial.c, f"must satisfy |c| <= vehicle.c_max = {c_max:g}")
        if control.name == "waypoints":
            from ..navigation.cart import MissionInfeasible, check_mission

            try:
                check_mission(vehicle, (initial.x, initial.y), control.guidance.waypoints, c_max)
            except MissionInfeasible as exc:
                raise ScenarioError(f"control.waypoints[{exc.index}]", list(exc.waypoint), str(exc)) from None
    rail = "c_max" in veh and c_limit == float(veh["c_max"])
    numerics = CartNumerics(t_final=t_final, output_dt=output_dt, rtol=rtol, atol=atol, c_limit=c_limit, rail=rail)
    speed, speed_s = _speed_request(con)
    if speed_s is not None and not speed_s.is_constant():
        raise ScenarioError("control.speed", con["speed"],
                            "a change of speed mid-run is out of reach by the gain: the cart's speed is set during its "
                            "start from rest, and once it cruises a gain step changes nothing (docs/navigation.md); "
                            "give one speed")
    return Scenario("cart", vehicle, initial, control, numerics, None, source, raw, speed, speed_s)


# -- entry points -----------------------------------------------------------------------------

def parse_scenario(raw: dict, source: str = "") -> Scenario:
    """Validate a scenario given as a dict (the parsed TOML)."""
    if not isinstance(raw, dict):
        raise ScenarioError("<scenario>", raw, "must be a table of sections")
    allowed_sections = {"vehicle", "initial", "control", "simulation", "shedding"}
    for k in raw:
        if k not in allowed_sections:
            raise ScenarioError(k, raw[k], f"unknown section; allowed: {', '.join(sorted(allowed_sections))}")
    veh = raw.get("vehicle")
    if not isinstance(veh, dict):
        raise ScenarioError("vehicle", veh, "missing section [vehicle] with kind = 'cart' or 'foil'")
    kind = veh.get("kind")
    if kind == "cart":
        if "shedding" in raw:
            raise ScenarioError("shedding", raw["shedding"], "only for vehicle.kind = 'foil'")
        return _cart(raw, source)
    if kind == "foil":
        from .foil_scenario import parse_foil

        return parse_foil(raw, source)
    raise ScenarioError("vehicle.kind", kind, "must be 'cart' or 'foil'")


def load_scenario(path) -> Scenario:
    """Read and validate a scenario TOML file (``"headway:NAME"``: a bundled scenario)."""
    if isinstance(path, str) and path.startswith("headway:"):
        from .. import scenarios

        try:
            path = scenarios.path(path[len("headway:"):])
        except FileNotFoundError as exc:
            raise ScenarioError("<file>", path, str(exc)) from None
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise ScenarioError("<file>", str(path), f"cannot be read ({exc.strerror})") from None
    try:
        raw = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError("<file>", str(path), f"is not valid TOML ({exc})") from None
    return parse_scenario(raw, str(path))


def simulate(scenario: Scenario, progress=None):
    """Run a validated scenario and return its :class:`~headway.simulation.result.Result`.

    A scenario with ``control.speed`` first gets its gain from the vehicle's gain-to-speed map
    (:mod:`headway.navigation.speed`); the gain used is in the output attributes. For the foil,
    the scenario's numerics are those of the reference run at gain ``kp_ref``, and the result is
    that run mapped by the exact time-rescaling symmetry
    (:func:`~headway.simulation.foil.rescale_time`, factor ``kp_ref / kp`` in the attribute
    ``time_rescaled_by``): the run at gain ``kp`` with every time interval scaled by that factor.
    """
    if scenario.speed is not None:
        import copy

        from ..navigation.speed import SpeedRequestError, gain_for_speed

        if scenario.kind == "foil":
            # The foil's law has the single time scale 1/kp, but its fixed steps and releases do
            # not: a direct run at another gain with the same numerics is another discretisation,
            # and even with every interval rescaled it differs from the reference run by round-off,
            # which the chaotic wake amplifies (up to 50 % of a mission's speed after turns,
            # docs/navigation.md). The run at the requested speed is therefore the reference run
            # mapped by the exact symmetry (rescale_time): the request is met exactly.
            from ..navigation.speed import reference_run
            from ..simulation.foil import rescale_time

            try:
                ref, sm = reference_run(scenario.raw, progress=progress)
            except SpeedRequestError as exc:
                raise ScenarioError("control.speed", scenario.speed, str(exc)) from None
            kp = sm.gain(scenario.speed)
            res = rescale_time(ref, sm.kp_ref / kp)
            res.attrs["scenario_source"] = scenario.source
        else:
            try:
                kp, sm = gain_for_speed(scenario.raw, scenario.speed)
            except SpeedRequestError as exc:
                raise ScenarioError("control.speed", scenario.speed, str(exc)) from None
            raw = copy.deepcopy(scenario.raw)
            raw["control"].pop("speed")
            raw["control"]["kp"] = kp
            res = simulate(parse_scenario(raw, scenario.source), progress)
        res.attrs.update(requested_speed=scenario.speed, kp_from_speed=kp, speed_map_exponent=sm.exponent,
                         speed_map_coefficient=sm.coefficient, speed_map_kp_ref=sm.kp_ref)
        return res
    if scenario.kind == "cart":
        from ..simulation.cart import simulate_cart

        try:
            res = simulate_cart(scenario.vehicle, scenario.initial, scenario.control, scenario.simulation,
                                progress=progress)
        except RuntimeError as exc:  # no judicious offset exists for this step
            raise ScenarioError("initial.c", scenario.initial.c, str(exc)) from None
    else:
        from .foil_scenario import simulate_foil_scenario

        res = simulate_foil_scenario(scenario, progress=progress)
    res.attrs["scenario_source"] = scenario.source
    return res

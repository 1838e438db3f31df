"""Cart scenario files: TOML keys -> validated parameter objects of ``simulate_cart``.

The cart's keys (the public contract)::

    [vehicle]   kind = "cart", a, b, M, J, m, c_max (travel of the mass, |c| <= c_max; optional)
    [initial]   x, y, theta, u, omega, c (number or "auto"), c_dot      (all default 0)
    [control]   law = "proportional" | "pid" | "waypoints" | "steering" | "prescribed" | "none"
                kp = number or [[t0, kp0], [t1, kp1], ...] (or speed = v: the gain is chosen),
                heading = [[t, value], ...], kp_sign, heading_error_max; pid: ki, kd
                waypoints: waypoints = [[x, y], ...], acceptance_radius, lookahead, tick,
                           stop_when_done, kp or speed, kp_sign, ki, kd
                prescribed: offset, amplitude, frequency, phase
                steering (needs vehicle.c_max): speed = v or [[t, v], ...], heading or waypoints
                           (+ acceptance_radius, lookahead, stop_when_done), frequency,
                           heading_tolerance, speed_tolerance, low_speed, min_periods, ticks_per_period
    [simulation] t_final, output_dt, rtol, atol, c_limit

Errors raise :class:`~headway.io.common.ScenarioError` naming the dotted key.
"""
from __future__ import annotations

from typing import Any

from ..models.cart import CartParameters
from ..navigation.cart import MissionInfeasible, check_mission
from ..simulation.cart import CartInitial, CartNumerics
from .common import LAW_KEYS, Scenario, ScenarioError, build, check_unused, control_law, number, speed_request, table

__all__ = ["parse_cart"]

VEHICLE_KEYS = {"kind", "a", "b", "M", "J", "m", "c_max"}
INITIAL_KEYS = {"x", "y", "theta", "u", "omega", "c", "c_dot"}
SIMULATION_KEYS = {"t_final", "output_dt", "rtol", "atol", "c_limit"}


def parse_cart(raw: dict, source: str = "") -> Scenario:
    """Validate a cart scenario (the parsed TOML) into its parameter objects.

    Parameters
    ----------
    raw : dict
        The parsed TOML (sections of the module docstring).
    source : str
        Where it came from, for messages.

    Returns
    -------
    Scenario
        Of kind ``"cart"``; ``ScenarioError`` naming the dotted key of a value not allowed.
    """
    if "shedding" in raw:
        raise ScenarioError("shedding", raw["shedding"], "only for vehicle.kind = 'foil'")
    veh = table(raw, "vehicle", VEHICLE_KEYS)
    ini = table(raw, "initial", INITIAL_KEYS, required=False)
    con = table(raw, "control", LAW_KEYS)
    sim = table(raw, "simulation", SIMULATION_KEYS, required=False)
    defaults = CartParameters()
    pars = {}
    for name in ("a", "b"):
        pars[name] = number(f"vehicle.{name}", veh.get(name, getattr(defaults, name)))
    pars["M"] = number("vehicle.M", veh.get("M", defaults.M), minimum=0.0, strict=True)
    pars["J"] = number("vehicle.J", veh.get("J", defaults.J), minimum=0.0, strict=True)
    pars["m"] = number("vehicle.m", veh.get("m", defaults.m), minimum=0.0)
    vehicle = build("vehicle", CartParameters, **pars)

    control, used = control_law(con, own_laws=("steering",))
    check_unused(con, used, control.name)
    if control.name != "steering" and getattr(control, "speed", None) is not None:
        raise ScenarioError("control.speed", con["speed"], "the gait's speed loop is the foil's: the cart's speed is "
                            "set by its gain (law = 'proportional' with control.speed)")

    init: dict[str, Any] = {}
    for name in ("x", "y", "theta", "u", "omega", "c_dot"):
        init[name] = number(f"initial.{name}", ini.get(name, 0.0))
    c = ini.get("c", 0.0)
    if c == "auto":
        if control.name not in ("proportional", "waypoints"):
            raise ScenarioError("initial.c", c, f"'auto' needs control.law = 'proportional' or 'waypoints' (got {control.name!r}); give a number")
        init["c"] = "auto"
    elif isinstance(c, str):
        raise ScenarioError("initial.c", c, "must be a number or 'auto'")
    else:
        init["c"] = number("initial.c", c)
    if control.name == "prescribed":
        for name in ("c", "c_dot"):
            if name in ini:
                raise ScenarioError(f"initial.{name}", ini[name], "set by the prescribed law (offset, amplitude, frequency, phase); remove it")
    initial = build("initial", CartInitial, **init)

    d = CartNumerics()
    t_final = number("simulation.t_final", sim.get("t_final", d.t_final), minimum=0.0, strict=True)
    output_dt = number("simulation.output_dt", sim.get("output_dt", d.output_dt), minimum=0.0, strict=True)
    if output_dt > t_final:
        raise ScenarioError("simulation.output_dt", output_dt, f"must be <= simulation.t_final = {t_final:g}")
    rtol = number("simulation.rtol", sim.get("rtol", d.rtol), minimum=0.0, strict=True, maximum=0.1)
    atol = number("simulation.atol", sim.get("atol", d.atol), minimum=0.0, strict=True)
    c_limit = number("simulation.c_limit", sim.get("c_limit", d.c_limit), minimum=0.0, strict=True)
    if "c_max" in veh:
        c_max = number("vehicle.c_max", veh["c_max"], minimum=0.0, strict=True)
        c_limit = min(c_limit, c_max)  # the run stops when the mass reaches the end of its rail
        if isinstance(initial.c, float) and abs(initial.c) > c_max:
            raise ScenarioError("initial.c", initial.c, f"must satisfy |c| <= vehicle.c_max = {c_max:g}")
        if control.name == "waypoints":
            try:
                check_mission(vehicle, (initial.x, initial.y), control.guidance.waypoints, c_max)
            except MissionInfeasible as exc:
                raise ScenarioError(f"control.waypoints[{exc.index}]", list(exc.waypoint), str(exc)) from None
    if control.name == "steering":  # its brake gait needs the rail's length (headway.control.steering)
        try:
            control.bind(vehicle, float(veh["c_max"]) if "c_max" in veh else None)
        except ValueError as exc:
            raise ScenarioError("vehicle.c_max", veh.get("c_max"), str(exc)) from None
    rail = "c_max" in veh and c_limit == float(veh["c_max"])
    numerics = build("simulation", CartNumerics, t_final=t_final, output_dt=output_dt, rtol=rtol, atol=atol,
                     c_limit=c_limit, rail=rail)
    # the steering law takes its speed itself; control.speed is otherwise a request to the gain-to-speed map
    speed, speed_s = speed_request(con) if control.name != "steering" else (None, None)
    if speed_s is not None and not speed_s.is_constant():
        raise ScenarioError("control.speed", con["speed"],
                            "a change of speed mid-run is out of reach by the gain: the cart's speed is set during its "
                            "start from rest, and once it cruises a gain step changes nothing (docs/navigation.md); "
                            "give one speed")
    return Scenario("cart", vehicle, initial, control, numerics, None, source, raw, speed, speed_s)

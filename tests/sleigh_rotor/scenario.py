"""Sleigh scenario files: TOML keys -> the parameter objects of :func:`.simulation.simulate_sleigh`.

The keys::

    [vehicle]    kind = "sleigh", m, I, a, J_r                         (defaults: SleighParameters)
    [initial]    x, y, theta, u, omega, rotor_rate                      (all default 0)
    [control]    law = "proportional" | "pid" | "prescribed" | "none", with the keys of
                 headway.io.common.control_law (the input is the rotor acceleration, rad/T^2)
    [simulation] t_final, output_dt, rtol, atol, max_rotor_rate

Errors raise :class:`~headway.io.common.ScenarioError` naming the dotted key.
"""
from __future__ import annotations

from headway.io.common import (
    LAW_KEYS,
    Scenario,
    ScenarioError,
    build,
    check_unused,
    control_law,
    number,
    speed_request,
    table,
)

from .model import SleighParameters
from .simulation import SleighInitial, SleighNumerics, simulate_sleigh

__all__ = ["parse_sleigh", "run_sleigh"]

VEHICLE_KEYS = {"kind", "m", "I", "a", "J_r"}
INITIAL_KEYS = {"x", "y", "theta", "u", "omega", "rotor_rate"}
SIMULATION_KEYS = {"t_final", "output_dt", "rtol", "atol", "max_rotor_rate"}


def parse_sleigh(raw: dict, source: str = "") -> Scenario:
    """Validate a sleigh scenario (the parsed TOML)."""
    if "shedding" in raw:
        raise ScenarioError("shedding", raw["shedding"], "only for vehicle.kind = 'foil'")
    veh = table(raw, "vehicle", VEHICLE_KEYS)
    ini = table(raw, "initial", INITIAL_KEYS, required=False)
    con = table(raw, "control", LAW_KEYS)
    sim = table(raw, "simulation", SIMULATION_KEYS, required=False)

    d = SleighParameters()
    pars = {k: number(f"vehicle.{k}", veh.get(k, getattr(d, k))) for k in ("m", "I", "a", "J_r")}
    vehicle = build("vehicle", SleighParameters, **pars)

    if con.get("law") == "waypoints":
        raise ScenarioError("control.law", "waypoints", "not implemented for vehicle.kind = 'sleigh'")
    control, used = control_law(con)
    check_unused(con, used, control.name)
    initial = build("initial", SleighInitial, **{k: number(f"initial.{k}", ini.get(k, 0.0)) for k in INITIAL_KEYS})

    dn = SleighNumerics()
    num = {k: number(f"simulation.{k}", sim.get(k, getattr(dn, k))) for k in SIMULATION_KEYS}
    numerics = build("simulation", SleighNumerics, **num)
    speed, speed_s = speed_request(con)
    return Scenario("sleigh", vehicle, initial, control, numerics, None, source, raw, speed, speed_s)


def run_sleigh(scenario: Scenario, progress=None):
    """Simulate a validated sleigh scenario."""
    return simulate_sleigh(scenario.vehicle, scenario.initial, scenario.control, scenario.simulation,
                           progress=progress)

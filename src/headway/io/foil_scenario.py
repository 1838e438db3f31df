"""Foil scenario files: TOML keys -> validated parameter objects of ``simulate_foil``.

The foil's keys (the public contract)::

    [vehicle]    kind = "foil", family = "kelly" | "fixed-a", r_c, k      (fixed-a: a, eps0),
                 body_momentum, drag_coefficient, drag_moment_coefficient  (body drag; default 0)
    [initial]    theta, camber, u, v, omega                                (all default 0)
    [control]    law = "proportional" | "pid" | "waypoints" | "prescribed" | "none",
                 kp (number or schedule), heading (schedule), kp_sign, camber_max, heading_error_max,
                 pid: ki, kd; waypoints: waypoints, acceptance_radius, lookahead, tick
                 (default simulation.dt), stop_when_done, ki, kd,
                 prescribed: offset, amplitude, frequency, phase
    [shedding]   enabled, interval, placement, removal = "delete" | "merge",
                 amalgamation = true | {distance, ratio, interval}   (far-wake amalgamation),
                 viscosity, core_radius                              (viscous cores; default 0)
    [simulation] t_final, dt, output_dt, wake_output_dt, integrator, substeps, energy_budget (the
                 energy budget's outputs), max_speed, max_vortices

``control.camber_max`` is the foil's actuator limit (:class:`FoilParameters.camber_max`).
Errors raise :class:`~headway.io.common.ScenarioError` naming the dotted key.
"""
from __future__ import annotations

from ..models.foil.amalgamation import Amalgamation
from ..models.foil.parameters import FoilParameters
from ..models.foil.shedding import PLACEMENTS
from ..simulation.foil import FoilInitial, FoilNumerics, Shedding
from ..validation import ParameterError
from .common import LAW_KEYS, Scenario, ScenarioError, build, check_unused, control_law, number, speed_request, table

__all__ = ["parse_foil"]

VEHICLE_KEYS = {"kind", "family", "r_c", "k", "a", "eps0", "body_momentum", "drag_coefficient",
                "drag_moment_coefficient"}
INITIAL_KEYS = {"theta", "camber", "u", "v", "omega"}
CONTROL_KEYS = LAW_KEYS | {"camber_max"}
SHEDDING_KEYS = {"enabled", "interval", "placement", "removal", "amalgamation", "viscosity", "core_radius"}
AMALGAMATION_KEYS = {"distance", "ratio", "interval"}
SIMULATION_KEYS = {"t_final", "dt", "output_dt", "integrator", "energy_budget", "wake_output_dt", "max_speed",
                   "max_vortices", "substeps"}


def _multiple(key: str, value: float, dt: float):
    n = value / dt
    if abs(n - round(n)) > 1e-9 * max(1.0, n) or round(n) < 1:
        raise ScenarioError(key, value, f"must be a positive multiple of simulation.dt = {dt:g}")


def parse_foil(raw: dict, source: str = "") -> Scenario:
    """Validate a foil scenario (the parsed TOML) into its parameter objects.

    Parameters
    ----------
    raw : dict
        The parsed TOML (sections of the module docstring).
    source : str
        Where it came from, for messages.

    Returns
    -------
    Scenario
        Of kind ``"foil"``; ``ScenarioError`` naming the dotted key of a value not allowed.
    """
    F, N, S = FoilParameters(), FoilNumerics(), Shedding()
    veh = table(raw, "vehicle", VEHICLE_KEYS)
    ini = table(raw, "initial", INITIAL_KEYS, required=False)
    con = table(raw, "control", CONTROL_KEYS)
    shd = table(raw, "shedding", SHEDDING_KEYS, required=False)
    sim = table(raw, "simulation", SIMULATION_KEYS, required=False)

    foil: dict = {}
    family = veh.get("family", F.family)
    if family not in ("kelly", "fixed-a"):
        raise ScenarioError("vehicle.family", family, "must be 'kelly' or 'fixed-a'")
    foil["family"] = family
    if family == "kelly":
        for name in ("a", "eps0"):
            if name in veh:
                raise ScenarioError(f"vehicle.{name}", veh[name], "only for family = 'fixed-a'")
        foil["r_c"] = number("vehicle.r_c", veh.get("r_c", F.r_c), minimum=0.0, strict=True)
        foil["k"] = number("vehicle.k", veh.get("k", F.k), minimum=0.0, strict=True)
    else:
        for name in ("r_c", "k"):
            if name in veh:
                raise ScenarioError(f"vehicle.{name}", veh[name], "only for family = 'kelly'")
        foil["a"] = number("vehicle.a", veh.get("a", F.a), minimum=0.0, strict=True)
        foil["eps0"] = number("vehicle.eps0", veh.get("eps0", F.eps0), minimum=0.0, strict=True)
    foil["body_momentum"] = veh.get("body_momentum", F.body_momentum)
    for name in ("drag_coefficient", "drag_moment_coefficient"):
        foil[name] = number(f"vehicle.{name}", veh.get(name, 0.0), minimum=0.0)
    cmax = number("control.camber_max", con.get("camber_max", F.camber_max), minimum=0.0, strict=True)
    try:
        vehicle = FoilParameters(**foil, camber_max=cmax)
    except ParameterError as exc:  # the camber limit is written under [control]
        section = "control" if exc.key == "camber_max" else "vehicle"
        raise ScenarioError(f"{section}.{exc.key}", exc.value, exc.allowed) from None

    control, used = control_law({k: v for k, v in con.items() if k != "camber_max"})
    check_unused({k: v for k, v in con.items() if k != "camber_max"}, used, control.name)
    init = {name: number(f"initial.{name}", ini.get(name, 0.0)) for name in ("theta", "camber", "u", "v", "omega")}
    if control.name == "prescribed" and "camber" in ini:
        raise ScenarioError("initial.camber", ini["camber"], "set by the prescribed law (offset + amplitude sin(phase)); remove it")
    if abs(init["camber"]) > cmax:
        raise ScenarioError("initial.camber", init["camber"], f"must satisfy |camber| <= control.camber_max = {cmax:g}")
    initial = build("initial", FoilInitial, **init)

    dt = number("simulation.dt", sim.get("dt", N.dt), minimum=0.0, strict=True)
    t_final = number("simulation.t_final", sim.get("t_final", N.t_final), minimum=0.0, strict=True)
    output_dt = number("simulation.output_dt", sim.get("output_dt", N.output_dt), minimum=0.0, strict=True)
    _multiple("simulation.t_final", t_final, dt)
    _multiple("simulation.output_dt", output_dt, dt)
    if output_dt > t_final:
        raise ScenarioError("simulation.output_dt", output_dt, f"must be <= simulation.t_final = {t_final:g}")
    integ = sim.get("integrator", N.integrator)
    wake_dt = sim.get("wake_output_dt")
    if wake_dt is not None:
        _multiple("simulation.wake_output_dt", number("simulation.wake_output_dt", wake_dt, minimum=0.0, strict=True),
                  dt)
    numerics = build("simulation", FoilNumerics, t_final=t_final, dt=dt, output_dt=output_dt, integrator=integ,
                     energy_budget=sim.get("energy_budget", False), wake_output_dt=wake_dt,
                     max_speed=sim.get("max_speed", N.max_speed), max_vortices=sim.get("max_vortices", N.max_vortices),
                     substeps=sim.get("substeps", N.substeps))
    if numerics.energy_budget and (vehicle.drag_coefficient or vehicle.drag_moment_coefficient):
        raise ScenarioError("simulation.energy_budget", True, "needs the ideal model: not with vehicle.drag_coefficient "
                            "or vehicle.drag_moment_coefficient (the actuator power leaves the drag out)")
    if getattr(control, "tick", None) is not None:
        _multiple("control.tick", control.tick, dt)

    enabled = shd.get("enabled", True)
    if not isinstance(enabled, bool):
        raise ScenarioError("shedding.enabled", enabled, "must be true or false")
    interval = number("shedding.interval", shd.get("interval", dt), minimum=0.0, strict=True)
    _multiple("shedding.interval", interval, dt)
    placement = shd.get("placement", S.placement)
    if placement not in PLACEMENTS:
        raise ScenarioError("shedding.placement", placement, f"must be one of {', '.join(map(repr, sorted(PLACEMENTS)))}")
    removal = shd.get("removal", S.removal)
    if removal not in ("delete", "merge"):
        raise ScenarioError("shedding.removal", removal, "must be 'delete' or 'merge' (a vortex that reaches the body)")
    amal = shd.get("amalgamation", False)
    amalgamation = None
    if amal is not False:
        if amal is True:
            amal = {}
        if not isinstance(amal, dict):
            raise ScenarioError("shedding.amalgamation", amal, "must be true, false or a table {distance, ratio, interval}")
        for k in amal:
            if k not in AMALGAMATION_KEYS:
                raise ScenarioError(f"shedding.amalgamation.{k}", amal[k],
                                    f"unknown key; allowed keys: {', '.join(sorted(AMALGAMATION_KEYS))}")
        d = Amalgamation()
        vals = {k: number(f"shedding.amalgamation.{k}", amal.get(k, getattr(d, k)), minimum=0.0, strict=True)
                for k in sorted(AMALGAMATION_KEYS)}
        _multiple("shedding.amalgamation.interval", vals["interval"], dt)
        amalgamation = Amalgamation(**vals)
    nu = number("shedding.viscosity", shd.get("viscosity", 0.0), minimum=0.0)
    core = shd.get("core_radius")
    if core is not None:
        core = number("shedding.core_radius", core, minimum=0.0)
        if nu > 0 and core == 0:
            raise ScenarioError("shedding.core_radius", core, "must be > 0 with a viscosity (a point vortex that "
                                "diffuses dissipates an infinite energy); leave it out for sqrt(4 viscosity interval)")
    shedding = build("shedding", Shedding, enabled=enabled, interval=interval, placement=placement, removal=removal,
                     amalgamation=amalgamation, viscosity=nu, core_radius=core)
    if speed_request(con)[0] is not None and (nu or core):
        raise ScenarioError("control.speed", con.get("speed"), "a speed request uses the time-rescaling symmetry, "
                            "which the viscous cores break (the viscosity has a time scale of its own): give kp")
    speed, speed_s = speed_request(con) if control.name != "gait" else (None, None)  # the gait: its own loop
    if speed_s is not None and not speed_s.is_constant():
        raise ScenarioError("control.speed", con["speed"],
                            "a change of speed mid-run is out of reach by the gain: in an ideal fluid the foil's "
                            "cruising speed is set by its start, not by the gain it cruises with, and nothing "
                            "slows it down (no drag; measured in docs/navigation.md). Give one speed")
    return Scenario("foil", vehicle, initial, control, numerics, shedding, source, raw, speed, speed_s)

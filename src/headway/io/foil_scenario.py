"""Foil scenario files: TOML keys -> validated keyword arguments of ``simulate_foil``.

The foil's keys (the public contract)::

    [vehicle]    kind = "foil", family = "kelly" | "fixed-a", r_c, k      (fixed-a: a, eps0)
    [initial]    theta, camber, u, v, omega                                (all default 0)
    [control]    law = "proportional" | "pid" | "waypoints" | "prescribed" | "none",
                 kp (number or schedule), heading (schedule), kp_sign, camber_max, heading_error_max,
                 pid: ki, kd; waypoints: waypoints, acceptance_radius, lookahead, tick
                 (default simulation.dt), stop_when_done, ki, kd,
                 prescribed: offset, amplitude, frequency, phase
    [shedding]   enabled, interval, placement, removal = "delete" | "merge",
                 amalgamation = true | {distance, ratio, interval}   (far-wake amalgamation)
    [simulation] t_final, dt, output_dt

Errors raise :class:`~headway.io.scenario.ScenarioError` naming the dotted key.
"""
from __future__ import annotations

import math
from types import SimpleNamespace

from ..control.laws import PID, Prescribed, Proportional, Waypoints
from .scenario import Scenario, ScenarioError, _control, _number, _speed_request, _table

__all__ = ["parse_foil", "simulate_foil_scenario"]

_VEHICLE = {"kind", "family", "r_c", "k", "a", "eps0", "body_momentum"}
_INITIAL = {"theta", "camber", "u", "v", "omega"}
_CONTROL = {"law", "kp", "speed", "heading", "kp_sign", "camber_max", "heading_error_max", "offset", "amplitude",
            "frequency", "phase", "ki", "kd", "waypoints", "acceptance_radius", "lookahead", "tick", "stop_when_done"}
_SHEDDING = {"enabled", "interval", "placement", "removal", "amalgamation"}
_AMALGAMATION = {"distance", "ratio", "interval"}
_SIMULATION = {"t_final", "dt", "output_dt", "integrator"}


def _multiple(key: str, value: float, dt: float):
    n = value / dt
    if abs(n - round(n)) > 1e-9 * max(1.0, n) or round(n) < 1:
        raise ScenarioError(key, value, f"must be a positive multiple of simulation.dt = {dt:g}")


def parse_foil(raw: dict, source: str = "") -> Scenario:
    """Validate a foil scenario (the parsed TOML) into keyword arguments of ``simulate_foil``."""
    from ..models.foil.shedding import PLACEMENTS
    from ..simulation.foil import DEFAULTS as D

    veh = _table(raw, "vehicle", _VEHICLE)
    ini = _table(raw, "initial", _INITIAL, required=False)
    con = _table(raw, "control", _CONTROL)
    shd = _table(raw, "shedding", _SHEDDING, required=False)
    sim = _table(raw, "simulation", _SIMULATION, required=False)

    kw: dict = {}
    family = veh.get("family", D.family)
    if family not in ("kelly", "fixed-a"):
        raise ScenarioError("vehicle.family", family, "must be 'kelly' or 'fixed-a'")
    kw["family"] = family
    if family == "kelly":
        for name in ("a", "eps0"):
            if name in veh:
                raise ScenarioError(f"vehicle.{name}", veh[name], "only for family = 'fixed-a'")
        kw["r_c"] = _number("vehicle.r_c", veh.get("r_c", D.r_c), minimum=0.0, strict=True)
        k = _number("vehicle.k", veh.get("k", D.k), minimum=0.0, strict=True)
        if not k < 1.0:
            raise ScenarioError("vehicle.k", k, "must be in (0, 1): the area is pi r_c^2 (1 - k^2)")
        kw["k"] = k
    else:
        for name in ("r_c", "k"):
            if name in veh:
                raise ScenarioError(f"vehicle.{name}", veh[name], "only for family = 'kelly'")
        kw["a"] = _number("vehicle.a", veh.get("a", D.a), minimum=0.0, strict=True)
        kw["eps0"] = _number("vehicle.eps0", veh.get("eps0", D.eps0), minimum=0.0, strict=True)
    bm = veh.get("body_momentum", D.body_momentum)
    if bm not in ("exact", "kelly_lab"):
        raise ScenarioError("vehicle.body_momentum", bm, "must be 'exact' or 'kelly_lab'")
    kw["body_momentum"] = bm

    for name in ("theta", "camber", "u", "v", "omega"):
        kw[name] = _number(f"initial.{name}", ini.get(name, 0.0))

    # control: the shared validator, plus the foil's camber limit
    con_common = {k: v for k, v in con.items() if k not in ("camber_max", "heading_error_max")}
    control, used = _control(con_common)
    for k in con_common:
        if k not in used:
            raise ScenarioError(f"control.{k}", con[k], f"not used by law = {control.name!r}")
    kw["law"] = control.name
    if isinstance(control, PID):
        kw.update(kp=control.kp, heading=control.heading, sign=int(control.sign), ki=control.ki, kd=control.kd)
    elif isinstance(control, Waypoints):
        kw.update(kp=control.kp, sign=int(control.sign), ki=control.ki, kd=control.kd, waypoints=control.guidance,
                  stop_when_done=control.stop_when_done, tick=control.tick)
    elif isinstance(control, Proportional):
        kw.update(kp=control.kp, heading=control.heading, sign=int(control.sign))
    elif isinstance(control, Prescribed):
        kw.update(offset=control.offset, amplitude=control.amplitude, frequency=control.frequency, phase=control.phase)
        if "camber" in ini:
            raise ScenarioError("initial.camber", ini["camber"], "set by the prescribed law (offset + amplitude sin(phase)); remove it")
    cmax = _number("control.camber_max", con.get("camber_max", D.camber_max), minimum=0.0, strict=True)
    limit = kw.get("r_c", 1.0)
    if family == "kelly" and not cmax < limit:
        raise ScenarioError("control.camber_max", cmax, f"must be < vehicle.r_c = {limit:g} (the camber is Im of the circle centre)")
    if abs(kw["camber"]) > cmax:
        raise ScenarioError("initial.camber", kw["camber"], f"must satisfy |camber| <= control.camber_max = {cmax:g}")
    kw["camber_max"] = cmax
    if "heading_error_max" in con:
        kw["heading_error_max"] = _number("control.heading_error_max", con["heading_error_max"], minimum=0.0, strict=True)

    dt = _number("simulation.dt", sim.get("dt", D.dt), minimum=0.0, strict=True)
    t_final = _number("simulation.t_final", sim.get("t_final", D.t_final), minimum=0.0, strict=True)
    output_dt = _number("simulation.output_dt", sim.get("output_dt", D.output_dt), minimum=0.0, strict=True)
    _multiple("simulation.t_final", t_final, dt)
    _multiple("simulation.output_dt", output_dt, dt)
    if output_dt > t_final:
        raise ScenarioError("simulation.output_dt", output_dt, f"must be <= simulation.t_final = {t_final:g}")
    integ = sim.get("integrator", D.integrator)
    if integ not in ("rk4", "rk2"):
        raise ScenarioError("simulation.integrator", integ, "must be 'rk4' or 'rk2'")
    kw.update(dt=dt, t_final=t_final, output_dt=output_dt, integrator=integ)
    if kw.get("tick") is not None:
        _multiple("control.tick", kw["tick"], dt)

    enabled = shd.get("enabled", True)
    if not isinstance(enabled, bool):
        raise ScenarioError("shedding.enabled", enabled, "must be true or false")
    interval = _number("shedding.interval", shd.get("interval", dt), minimum=0.0, strict=True)
    _multiple("shedding.interval", interval, dt)
    placement = shd.get("placement", D.placement)
    if placement not in PLACEMENTS:
        raise ScenarioError("shedding.placement", placement, f"must be one of {', '.join(map(repr, sorted(PLACEMENTS)))}")
    removal = shd.get("removal", D.removal)
    if removal not in ("delete", "merge"):
        raise ScenarioError("shedding.removal", removal, "must be 'delete' or 'merge' (a vortex that reaches the body)")
    kw.update(shedding=enabled, shedding_interval=interval, placement=placement, removal=removal)
    amal = shd.get("amalgamation", False)
    if amal is not False:
        from ..models.foil.amalgamation import Amalgamation

        if amal is True:
            amal = {}
        if not isinstance(amal, dict):
            raise ScenarioError("shedding.amalgamation", amal, "must be true, false or a table {distance, ratio, interval}")
        for k in amal:
            if k not in _AMALGAMATION:
                raise ScenarioError(f"shedding.amalgamation.{k}", amal[k],
                                    f"unknown key; allowed keys: {', '.join(sorted(_AMALGAMATION))}")
        d = Amalgamation()
        vals = {k: _number(f"shedding.amalgamation.{k}", amal.get(k, getattr(d, k)), minimum=0.0, strict=True)
                for k in sorted(_AMALGAMATION)}
        _multiple("shedding.amalgamation.interval", vals["interval"], dt)
        kw["amalgamation"] = Amalgamation(**vals)
    if not all(math.isfinite(v) for v in kw.values() if isinstance(v, float)):
        raise ScenarioError("<scenario>", kw, "all numbers must be finite")  # pragma: no cover
    numerics = SimpleNamespace(t_final=t_final, dt=dt, output_dt=output_dt, integrator=integ)
    speed, speed_s = _speed_request(con)
    if speed_s is not None and not speed_s.is_constant():
        raise ScenarioError("control.speed", con["speed"],
                            "a change of speed mid-run is out of reach by the gain: the foil's cruising speed is set "
                            "by its start, not by the gain it cruises with. Measured (Fig. 2 foil, speed 0.49 at "
                            "kp = 12): a gain step to 24 at t = 10 raises it to 0.54 (not 1.0), a step to 6 leaves "
                            "it rising to 0.52 by t = 40, and nothing slows a foil in an ideal fluid (no drag). "
                            "Give one speed (docs/navigation.md)")
    return Scenario("foil", kw, None, control, numerics, None, source, raw, speed, speed_s)


def simulate_foil_scenario(scenario: Scenario, progress=None):
    """Run a validated foil scenario."""
    from ..simulation.foil import simulate_foil

    cb = None
    if progress is not None:
        def cb(t_done, t_final):
            progress(t_done)
    return simulate_foil(**scenario.vehicle, progress=cb)

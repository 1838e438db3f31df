"""Foil scenarios in prescribed motion: ``[control] law = "prescribed_motion"``.

The foil's sections ``[vehicle]``, ``[shedding]`` and ``[simulation]`` mean what they mean for the
free foil (:mod:`headway.io.foil_scenario`); ``[initial]`` is not used (the motion fixes the start)
and ``[control]`` holds the motion (:class:`~headway.simulation.prescribed_motion.FoilMotion`)::

    [control]
    law = "prescribed_motion"
    surge_rate = 1.0          # each of surge, heave (L), pitch (rad), camber (L) is
    heave_amplitude = 1.2     #   <name>_offset + <name>_rate t
    pitch_amplitude = 0.4     #   + <name>_amplitude sin(2 pi <name>_frequency t + <name>_phase)
    pitch_phase = 1.5707963   # (all default 0)
    frequency = 0.125         # default of every <name>_frequency (cycles per time unit)
    pivot = [0.6, 0.0]        # body-frame point that follows (surge, heave), default [0, 0]

    [simulation]
    integrate_loads = false   # also integrate both routes' loads in time (costly; default false)

Errors raise :class:`~headway.io.common.ScenarioError` naming the dotted key.
"""
from __future__ import annotations

import dataclasses

from ..simulation.prescribed_motion import LAW_NAME, FoilMotion, Sinusoid, simulate_prescribed_motion
from ..validation import ParameterError
from .common import Scenario, ScenarioError, number, table
from .foil_scenario import parse_foil

__all__ = ["parse_prescribed_motion", "parse_foil_or_motion", "is_prescribed_motion", "run_prescribed_motion",
           "MOTION_KEYS"]

_COMPONENTS = ("surge", "heave", "pitch", "camber")
_FIELDS = ("offset", "rate", "amplitude", "frequency", "phase")

#: The keys of ``[control]`` in prescribed motion.
MOTION_KEYS = {"law", "frequency", "pivot"} | {f"{c}_{f}" for c in _COMPONENTS for f in _FIELDS}


def is_prescribed_motion(raw: dict) -> bool:
    """Whether a parsed foil scenario asks for prescribed motion (``control.law``).

    Parameters
    ----------
    raw : dict
        The parsed TOML.

    Returns
    -------
    bool
    """
    con = raw.get("control") if isinstance(raw, dict) else None
    return isinstance(con, dict) and con.get("law") == LAW_NAME


def parse_prescribed_motion(raw: dict, source: str = "") -> Scenario:
    """Validate a foil scenario with ``control.law = "prescribed_motion"``.

    Parameters
    ----------
    raw : dict
        The parsed TOML.
    source : str
        Where it came from, for messages.

    Returns
    -------
    Scenario
        Of kind ``"foil"``, whose ``control`` is the
        :class:`~headway.simulation.prescribed_motion.FoilMotion`.
    """
    con = table(raw, "control", MOTION_KEYS)
    if "initial" in raw:
        raise ScenarioError("initial", raw["initial"], f"not used with control.law = {LAW_NAME!r} (the motion fixes "
                            "the start); remove the section")
    sim = raw.get("simulation", {})
    if not isinstance(sim, dict):
        raise ScenarioError("simulation", sim, "must be a table")
    sim = dict(sim)
    integrate = sim.pop("integrate_loads", False)
    if not isinstance(integrate, bool):
        raise ScenarioError("simulation.integrate_loads", integrate, "must be true or false")
    if sim.get("energy_budget", False):
        raise ScenarioError("simulation.energy_budget", sim["energy_budget"], f"not used with control.law = "
                            f"{LAW_NAME!r} (its outputs carry the fluid's energy and power)")
    base = parse_foil({k: v for k, v in raw.items() if k not in ("control", "simulation")}
                      | {"control": {"law": "none"}, "simulation": sim}, source)
    foil = base.vehicle
    for name in ("drag_coefficient", "drag_moment_coefficient"):
        if getattr(foil, name):
            raise ScenarioError(f"vehicle.{name}", getattr(foil, name), f"must be 0 with control.law = {LAW_NAME!r} "
                                "(the loads are those of the ideal fluid)")
    frequency = number("control.frequency", con.get("frequency", 0.0), minimum=0.0)
    parts = {}
    for c in _COMPONENTS:
        vals = {f: number(f"control.{c}_{f}", con.get(f"{c}_{f}", frequency if f == "frequency" else 0.0))
                for f in _FIELDS}
        try:
            parts[c] = Sinusoid(**vals)
        except ParameterError as exc:
            raise ScenarioError(f"control.{c}_{exc.key}", exc.value, exc.allowed) from None
    pivot = con.get("pivot", [0.0, 0.0])
    if not isinstance(pivot, list) or len(pivot) != 2:
        raise ScenarioError("control.pivot", pivot, "must be a pair [X, Y] (body axes, L)")
    pivot = complex(number("control.pivot[0]", pivot[0]), number("control.pivot[1]", pivot[1]))
    motion = FoilMotion(pivot=pivot, **parts)
    cam = motion.camber
    if foil.family == "kelly" and (cam.rate != 0.0 or abs(cam.offset) + abs(cam.amplitude) >= foil.r_c):
        raise ScenarioError("control.camber_amplitude" if cam.amplitude else "control.camber_offset",
                            cam.amplitude or cam.offset,
                            f"the camber must stay within |camber| < vehicle.r_c = {foil.r_c:g} (Kelly family; "
                            "no camber_rate)")
    return dataclasses.replace(base, control=motion, source=source, raw=raw)


def parse_foil_or_motion(raw: dict, source: str = "") -> Scenario:
    """A foil scenario: in prescribed motion (:func:`parse_prescribed_motion`) or free
    (:func:`~headway.io.foil_scenario.parse_foil`), by ``control.law``.

    Parameters
    ----------
    raw : dict
        The parsed TOML.
    source : str
        Where it came from, for messages.

    Returns
    -------
    Scenario
    """
    return parse_prescribed_motion(raw, source) if is_prescribed_motion(raw) else parse_foil(raw, source)


def run_prescribed_motion(scenario: Scenario, progress=None):
    """Simulate a validated prescribed-motion scenario (:func:`parse_prescribed_motion`).

    Parameters
    ----------
    scenario : Scenario
        From :func:`parse_prescribed_motion`; ``simulation.integrate_loads`` of its raw table is
        passed on.
    progress : callable, optional
        ``progress(t, t_final)``.

    Returns
    -------
    Result
        Of :func:`~headway.simulation.prescribed_motion.simulate_prescribed_motion`.
    """
    sim = scenario.raw.get("simulation", {}) if isinstance(scenario.raw, dict) else {}
    return simulate_prescribed_motion(scenario.vehicle, scenario.control, scenario.shedding, scenario.simulation,
                                      integrate_loads=bool(sim.get("integrate_loads", False)), progress=progress)

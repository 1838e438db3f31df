"""The cart's two laws side by side: which heading steps, initial offsets and speeds each one reaches.

Four maps on the sweep machinery (:class:`~headway.analysis.sweep.SweepSpec`, the points run by
:func:`~headway.analysis.sweep.run_point`, the datasets built by
:func:`~headway.analysis.sweep.assemble`, as ``headway sweep`` does), for the paper's cart
(``a = 3, b = 2, M = 1, J = 4, m = 1/2``) starting at rest on the heading ``pi/2``:

``p_step``, ``steering_step``
    Over (``control.heading_step``, ``initial.c``): the paper's law ``c'' = kp (theta -
    theta_d)`` (``headway:cart-fig4`` at ``kp = 1``) and the steering law of
    :mod:`headway.control.steering` (``headway:cart-turn-pi``).
``p_speed``
    The paper's law over ``control.kp`` for the Fig. 4 step from its judicious offset (the only
    way to ask it for a speed: its gain, from rest), compared with each requested speed.
``steering_speed``
    The steering law over (``control.frequency``, ``control.speed``), the cart cruising at 0.05
    when the request comes (a change of speed mid-run, up or down).

A point is **covered** (:func:`covered`) when the run completed, the heading error at the end is
below ``heading_tol`` (0.01 rad, whole turns not counted), the mass is at rest at the end (``|c'| < 1e-3``: its travel does
not grow any more) within the rail ``|c| <= c_max`` (4), and, on the speed maps, the final speed
is within ``speed_tol`` (5 %) of the request.
"""
from __future__ import annotations

import copy
import math
import tomllib
from typing import Callable

import numpy as np

from ..scenarios import path as bundled_path
from .sweep import SweepSpec, assemble, run_point

__all__ = ["RESOLUTIONS", "law_map_specs", "law_maps", "covered", "C_MAX"]

#: Points per axis of the maps: ``"ci"`` (the default, about a minute on one core) and ``"full"``.
RESOLUTIONS = {
    "ci": {"steps": 7, "offsets": 3, "p_steps": 13, "p_offsets": 9, "gains": 7, "frequencies": 3, "speeds": 4},
    "full": {"steps": 13, "offsets": 9, "p_steps": 41, "p_offsets": 33, "gains": 15, "frequencies": 5, "speeds": 9},
}
#: The rail both laws are held to on the maps (L).
C_MAX = 4.0
_METRICS = ("status", "final_speed", "final_heading_error", "final_c_dot", "max_abs_c")


def _bundled(name: str) -> dict:
    return tomllib.loads(bundled_path(name).read_text())


def law_map_specs(resolution: str = "ci") -> dict[str, SweepSpec]:
    """The four sweeps (module docstring) at ``resolution`` (a key of :data:`RESOLUTIONS`).

    The judicious offset of the ``p_speed`` map's start (the same for every gain, by the
    time-rescaling symmetry) is found once with :func:`headway.simulation.cart.judicious_offset`.

    Parameters
    ----------
    resolution : {"ci", "full"}
        Points per axis.

    Returns
    -------
    dict of str -> SweepSpec
        ``p_step``, ``steering_step``, ``p_speed``, ``steering_speed``.
    """
    from ..io.scenario import parse_scenario
    from ..simulation.cart import judicious_offset

    if resolution not in RESOLUTIONS:
        raise ValueError(f"resolution must be one of {', '.join(RESOLUTIONS)}, not {resolution!r}")
    n = RESOLUTIONS[resolution]
    opts = {"tail": 0.05, "settle_tol": 0.01}
    p_base = _bundled("cart-fig4")
    p_base["control"]["kp"] = 1.0
    p_base["initial"]["c"] = 0.0
    p_base["simulation"].update(t_final=6000.0, output_dt=5.0)
    s_base = _bundled("cart-turn-pi")
    s_base["simulation"].update(t_final=12000.0, output_dt=5.0)
    steps = np.linspace(-math.pi, math.pi, n["steps"])
    specs = {
        "p_step": SweepSpec(p_base, {"control.heading_step": np.linspace(-math.pi, math.pi, n["p_steps"]),
                                     "initial.c": np.linspace(-2.0, 2.0, n["p_offsets"])}, _METRICS,
                            source="headway:cart-fig4 (kp = 1)", options=opts),
        "steering_step": SweepSpec(s_base, {"control.heading_step": steps,
                                            "initial.c": np.linspace(-2.0, 2.0, n["offsets"])}, _METRICS,
                                   source="headway:cart-turn-pi", options=opts),
    }
    # the paper's law asked for a speed through its gain, from the judicious offset of Fig. 4's step
    sc = parse_scenario(p_base)
    c0 = judicious_offset(sc.vehicle, sc.initial, sc.control, sc.simulation).value
    ps = copy.deepcopy(p_base)
    ps["initial"]["c"] = c0
    specs["p_speed"] = SweepSpec(ps, {"control.kp": np.geomspace(0.01, 10.0, n["gains"])}, _METRICS,
                                 source="headway:cart-fig4 (judicious offset)", options=opts)
    # the steering law asked for a speed while it cruises at 0.05 on its heading
    ss = _bundled("cart-speed-steps")
    ss["initial"].update(u=0.05)
    ss["control"]["speed"] = 0.05
    ss["simulation"].update(t_final=20000.0, output_dt=5.0)
    specs["steering_speed"] = SweepSpec(ss, {"control.frequency": np.geomspace(0.25, 2.0, n["frequencies"]),
                                             "control.speed": np.geomspace(0.01, 0.3, n["speeds"])}, _METRICS,
                                        source="headway:cart-speed-steps (cruising at 0.05)", options=opts)
    return specs


def _run(spec: SweepSpec, progress: Callable[[], None] | None):
    results = {}
    for i in range(spec.size):
        results[i] = run_point(spec, i)
        if progress is not None:
            progress()
    return assemble(spec, results)


def law_maps(resolution: str = "ci", progress: Callable[[], None] | None = None) -> dict:
    """Run the four sweeps of :func:`law_map_specs`; return their datasets by name.

    Parameters
    ----------
    resolution : {"ci", "full"}
        Points per axis.
    progress : callable, optional
        ``progress()``, called after every point.

    Returns
    -------
    dict of str -> xarray.Dataset
        The four maps; the ``p_speed`` dataset gains the requested-speed axis
        ``requested_speed`` (L/T; the speeds of the ``steering_speed`` map) for :func:`covered`.
    """
    specs = law_map_specs(resolution)
    out = {name: _run(spec, progress) for name, spec in specs.items()}
    out["p_speed"] = out["p_speed"].assign_coords(requested_speed=("requested_speed",
                                                                   specs["steering_speed"].axes["control.speed"]))
    return out


def covered(ds, *, heading_tol: float = 0.01, speed_tol: float = 0.05, c_max: float = C_MAX):
    """Where a map's law does what was asked (module docstring): a boolean ``xarray.DataArray``.

    On a speed map the request is ``control.speed`` (the steering law) or ``requested_speed``
    (the paper's law, broadcast against its ``control.kp`` axis).

    Parameters
    ----------
    ds : xarray.Dataset
        A map of :func:`law_maps`.
    heading_tol : float
        Largest final heading error (rad, whole turns not counted).
    speed_tol : float
        Largest relative error of the final speed (speed maps).
    c_max : float
        The rail (L).

    Returns
    -------
    xarray.DataArray of bool
        On the map's axes.
    """
    # headings differing by whole turns are the same heading
    err = np.remainder(ds["final_heading_error"] + math.pi, 2.0 * math.pi) - math.pi
    ok = ((ds["status"] == 0) & (np.abs(err) < heading_tol)
          & (np.abs(ds["final_c_dot"]) < 1e-3) & (ds["max_abs_c"] <= c_max + 1e-9))
    if "control.speed" in ds.dims:
        ok = ok & (np.abs(ds["final_speed"] - ds["control.speed"]) <= speed_tol * ds["control.speed"])
    elif "requested_speed" in ds.coords:
        v = ds["requested_speed"]
        ok = ok & (np.abs(ds["final_speed"] - v) <= speed_tol * v)
    return ok

"""Continuing a cart run from its file: the samples hold the whole state (the law's memory too).

The property: a run interrupted at any moment and continued from its file is the run never
stopped, to the integrator's tolerance (the continuation's steps restart at the checkpoint).
"""
from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

from headway.io.scenario import load_scenario, resume, scenario_from_text
from headway.io.scenario import simulate as simulate_scenario

from scenario_texts import FIG4_START, FIG4_VEHICLE

PID_STEP = FIG4_VEHICLE + FIG4_START + """
[control]
law = "pid"
kp = [[0.0, 1.0], [30.0, 1.5]]
heading = [[0.0, 1.4], [50.0, 1.3]]
ki = 0.01
kd = 0.1
[simulation]
t_final = {t_final}
output_dt = 1.0
"""


def _file(result, path):
    result.to_netcdf(path)
    with xr.open_dataset(path, engine="h5netcdf") as ds:
        return ds.load()


def test_an_interrupted_pid_run_with_steps_continues_as_the_run_never_stopped(tmp_path, interrupted_at):
    sc = scenario_from_text(PID_STEP.format(t_final=100.0))
    full = simulate_scenario(sc)
    part = interrupted_at(sc, 40.0)
    assert part.status == "interrupted" and 40.0 <= part.stop.t < 100.0
    whole = resume(sc, _file(part, tmp_path / "part.nc"))
    assert whole.status == "completed" and np.array_equal(whole.t, full.t)
    for k in ("theta", "x", "y", "c", "c_dot", "heading_error_integral", "theta_desired", "kp"):
        np.testing.assert_allclose(whole[k], full[k], rtol=0, atol=1e-7, err_msg=k)
    assert whole.attrs["resumed_at"] == [part.stop.t]


def test_an_interrupted_mission_at_a_requested_speed_goes_on_to_complete_it(tmp_path, interrupted_at):
    sc = load_scenario("headway:mission-cart-s")
    full = simulate_scenario(sc)
    part = interrupted_at(sc, 1500.0)
    assert part.status == "interrupted"
    whole = resume(sc, _file(part, tmp_path / "part.nc"))
    assert whole.stop.code == full.stop.code == "mission_complete"
    assert whole.stop.t == pytest.approx(full.stop.t, abs=2 * whole.attrs["tick"])
    assert np.array_equal(np.unique(whole["waypoint_index"]), np.unique(full["waypoint_index"]))
    n = min(len(whole.t), len(full.t)) - 2
    np.testing.assert_allclose(whole["x"][:n], full["x"][:n], rtol=0, atol=1e-5)
    assert whole.attrs["kp_from_speed"] == full.attrs["kp_from_speed"]

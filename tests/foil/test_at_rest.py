"""A foil with nothing to do stays at rest and sheds nothing."""
import numpy as np

from headway.simulation.foil import simulate_foil


def test_cambered_foil_at_rest_with_zero_heading_error_stays_at_rest():
    # heading error 0 and no initial velocity: no shape change, no flow, so the Kutta condition
    # holds without any vortex; zero-strength releases used to pile into the cusp (NaN)
    r = simulate_foil(kp=12.0, heading=0.0, camber=0.05, t_final=0.5, dt=0.01, shedding_interval=0.01,
                      output_dt=0.05)
    assert r.status == "completed"
    assert int(r["n_vortices"][-1]) == 0
    assert np.max(np.abs(r["speed"])) == 0.0 and np.max(np.abs(r["theta"])) == 0.0


def test_motion_starts_shedding_once_the_error_appears():
    r = simulate_foil(kp=12.0, heading=[[0.0, 0.0], [0.2, 0.3]], camber=0.05, t_final=0.5, dt=0.01,
                      shedding_interval=0.01, output_dt=0.05)
    assert r.status == "completed"
    n = r["n_vortices"] + r["n_removed"]
    assert n[r.t <= 0.15].max() == 0 and n[-1] > 20

"""The foil simulation driver: invariants through many shedding events, order, symmetry, closed loop."""

import numpy as np
import pytest

from headway.control.schedules import Schedule
from headway.models.foil.geometry import kelly_family
from headway.simulation.foil import OUTPUT_VARIABLES, FoilNumerics, simulate_foil


@pytest.fixture(scope="module")
def fig2_short():
    """Fig.-2-like closed loop (Kelly family, from rest, theta_d = 0.3, kp = 12), CI-sized."""
    return simulate_foil(t_final=4.0, dt=0.02, output_dt=0.1, placement="mason")


def test_invariants_through_many_shedding_events(fig2_short):
    r = fig2_short
    assert r.completed
    assert r["n_vortices"][-1] + r["n_removed"][-1] == 200  # one release per step
    # Kelvin: circulation around body and wake, from the complex potential on a far contour
    assert np.max(np.abs(r["circulation_total"])) < 1e-12
    # total impulse from the far-field dipole and the Saffman/Kirchhoff integrals stays zero
    for name in ("impulse_x", "impulse_y", "angular_impulse"):
        assert np.max(np.abs(r[name])) < 1e-10, name
    # the Kutta condition holds after every release
    assert np.nanmax(r["kutta_residual"]) < 1e-10
    assert np.max(r["shed_residual"]) < 1e-10
    # bound circulation balances the free vortices of the final wake
    assert r["bound_circulation"][-1] == pytest.approx(-np.sum(r["vortex_gamma"]), abs=1e-14)


def test_closed_loop_heading_converges(fig2_short):
    r = fig2_short
    theta, t = r["theta"], r.t
    err = np.abs(theta - 0.3)
    assert err[0] == pytest.approx(0.3)
    assert np.max(err[t >= 3.0]) < 0.05  # near theta_d after a few time units
    assert np.all(np.abs(r["camber"]) <= 0.3 + 1e-12)
    assert r["camber"].min() == pytest.approx(-0.3)  # the start saturates the camber
    assert np.mean(r["speed"][t >= 2]) > 0.2  # it swims
    # the foil moves forward along its heading
    assert r["x"][-1] > 1.0


def test_output_contract(fig2_short):
    r = fig2_short
    assert r.kind == "foil"
    for name in OUTPUT_VARIABLES:
        assert r[name].shape == r.t.shape, name
    assert np.allclose(np.diff(r.t), 0.1)
    for key in ("dt", "shedding_interval", "placement", "nodes", "family", "r_c", "k", "sign", "camber_max",
                "kp", "heading", "status", "integrator", "removal_tol", "max_speed"):
        assert key in r.attrs, key
    n = r["vortex_x"].size
    assert r["vortex_y"].shape == r["vortex_gamma"].shape == (n,) and n == r["n_vortices"][-1]
    wx = r["wake_x"]
    assert wx.shape == (r["t_wake"].size, wx.shape[1]) and r.extra["wake_x"][0] == ("t_wake", "vortex_slot")
    # last wake snapshot is the final wake, padded with NaN
    last = wx[-1]
    assert np.array_equal(last[np.isfinite(last)], r["vortex_x"])
    assert np.isnan(wx[0]).all()  # no vortex at t = 0
    ds = r.to_xarray()
    assert ds["wake_gamma"].dims == ("t_wake", "vortex_slot")


def test_energy_free_foil_fourth_order():
    """Free foil, frozen shape, shedding off: energy conserved, error falling like dt^4."""
    errs = []
    for dt in (0.04, 0.02, 0.01):
        r = simulate_foil(law="none", shedding=False, u=0.4, v=0.2, omega=0.5, camber=0.1, t_final=4.0,
                          dt=dt, output_dt=0.2)
        e = r["energy"]
        errs.append(np.max(np.abs(e - e[0])))
        assert np.all(np.abs(r["impulse_x"] - r["impulse_x"][0]) < 1e-12)
    assert errs[-1] < 1e-10
    assert np.all(np.log2(np.array(errs[:-1]) / np.array(errs[1:])) > 3.5), errs
    # the energy is the rigid-body quadratic form at t = 0
    from headway.models.foil.impulse import inertia_matrix

    V = np.array([0.4, 0.2, 0.5])
    assert e[0] == pytest.approx(0.5 * V @ inertia_matrix(kelly_family(0.1)) @ V, rel=1e-12)


def test_time_rescaling_symmetry():
    """kp -> c kp with dt, interval, output_dt -> /c: the same path at c times the speed."""
    c = 3.0
    a = simulate_foil(t_final=0.6, dt=0.015, output_dt=0.06, kp=12.0, placement="mg")
    b = simulate_foil(t_final=0.2, dt=0.005, output_dt=0.02, kp=36.0, placement="mg")
    assert a.completed and b.completed and a.t.size == b.t.size
    for name in ("x", "y", "theta", "camber", "n_vortices"):
        assert np.allclose(b[name], a[name], atol=1e-9, rtol=0), name
    for name in ("speed", "u", "v", "omega", "camber_rate"):
        assert np.allclose(b[name], c * a[name], atol=1e-8, rtol=1e-9), name
    assert np.allclose(b["vortex_gamma"], c * a["vortex_gamma"], atol=1e-10)


def test_prescribed_camber_follows_the_law():
    r = simulate_foil(law="prescribed", offset=0.05, amplitude=0.2, frequency=4.0, phase=0.3, t_final=1.0,
                      dt=0.01, output_dt=0.05, placement="radial")
    assert r.completed
    s = 0.05 + 0.2 * np.sin(4.0 * r.t + 0.3)
    assert np.allclose(r["camber"], s, atol=1e-12)
    assert np.allclose(r["camber_rate"], 0.8 * np.cos(4.0 * r.t + 0.3), atol=1e-12)
    assert np.all(np.isnan(r["theta_desired"]))
    assert np.max(np.abs(r["impulse_x"])) < 1e-10


def test_schedule_breakpoint_inside_a_step_and_gain_step():
    kp = Schedule.from_pairs([[0.0, 12.0], [0.2033, 4.0]])  # not on the dt grid: the step is split
    r = simulate_foil(kp=kp, heading=[[0.0, 0.3]], t_final=0.4, dt=0.01, output_dt=0.01, shedding=False)
    assert r.completed
    assert np.all(r["kp"][r.t < 0.2033] == 12.0) and np.all(r["kp"][r.t > 0.2033] == 4.0)
    # with shedding off the body is a deforming Kirchhoff body: no vortices, impulse zero
    assert np.all(r["n_vortices"] == 0) and np.max(np.abs(r["impulse_y"])) < 1e-12
    # the camber rate is the control law
    expected = 1 * r["kp"] * (r["theta"] - 0.3)
    free = np.abs(r["camber"]) < 0.3
    assert np.allclose(r["camber_rate"][free], expected[free], atol=1e-14)


def test_divergence_stops_cleanly_and_keeps_data():
    r = simulate_foil(t_final=1.0, dt=0.02, output_dt=0.02, max_speed=0.3)
    assert r.status == "diverged" and "max_speed" in r.reason
    assert 1 < r.t.size < 51 and np.all(np.isfinite(r["x"]))
    assert r.attrs["status"] == "diverged"


def test_progress_callback_and_validation():
    calls = []
    simulate_foil(t_final=0.1, dt=0.01, output_dt=0.05, progress=lambda t, T: calls.append((t, T)))
    assert calls[-1] == (pytest.approx(0.1), 0.1) and len(calls) == 3
    with pytest.raises(ValueError, match="multiple of dt"):
        simulate_foil(t_final=0.1, dt=0.01, shedding_interval=0.015)
    with pytest.raises(ValueError, match="law"):
        simulate_foil(law="pd")
    # the objects refuse bad values at construction, naming the field
    with pytest.raises(ValueError, match="^t_final"):
        FoilNumerics(t_final=-1.0)
    with pytest.raises(ValueError, match="^output_dt"):
        FoilNumerics(output_dt=0.0)


def test_removed_vortices_are_counted_and_logged():
    """A coarse radial-offset run brings a young vortex within 0.02 of the body (near t = 1.6): removed
    and logged. (With the default ``removal_tol`` only an unstable step used to sweep one in; such
    steps are split now, tests/foil/test_step_split.py.)"""
    r = simulate_foil(t_final=3.0, dt=0.02, output_dt=0.1, placement="radial", removal_tol=0.02)
    n_rem = r["n_removed"][-1]
    assert n_rem >= 1 and n_rem == r["removed_t"].size == r["removed_gamma"].size
    assert r["n_vortices"][-1] + n_rem == 150
    assert np.all((r["removed_t"] > 1.0) & (r["removed_t"] <= 3.0)) and np.all(r["removed_gamma"] != 0)
    assert not np.isin(r["removed_id"], r["vortex_id"]).any()
    assert np.max(np.abs(r["impulse_x"])) < 1e-10  # removal keeps the total impulse
    assert np.max(np.abs(r["angular_impulse"])) < 1e-10


@pytest.mark.slow
def test_shedding_interval_refinement_mason():
    """Mason rule: the final speed at T = 3 changes by less than 5 % from interval 0.01 to 0.005."""
    a = simulate_foil(t_final=3.0, dt=0.01, output_dt=0.1)
    b = simulate_foil(t_final=3.0, dt=0.005, output_dt=0.1)
    assert abs(b.final("speed") - a.final("speed")) < 0.05 * b.final("speed")
    assert np.max(np.abs(a["theta"] - b["theta"])) < 0.05


def test_saturation_instants_are_integration_boundaries():
    """Entering (ds/dt jumps to 0) and leaving (a kink) the camber bound are located inside their
    steps, so RK4 keeps its fourth order through both (shedding off: a smooth reference exists)."""
    def run(dt):
        return simulate_foil(t_final=1.2, dt=dt, output_dt=0.2, shedding=False, camber_max=0.2, u=0.3, omega=0.5)

    ref = run(0.00125)
    c = ref["camber"]
    assert np.any(c == -0.2) and np.any(c == 0.2) and np.any(np.abs(c) < 0.2)  # in, out and in again
    for name in ("origin_x", "origin_y", "theta"):
        errs = [np.max(np.abs(run(dt)[name] - ref[name])) for dt in (0.04, 0.02, 0.01)]
        orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
        assert np.all(orders > 2.9), (name, errs, orders)


def test_split_run_equals_unsplit_run_with_a_gain_step():
    """A run continued from Result.final_state with another gain equals one run with a kp schedule."""
    kw = dict(dt=0.02, output_dt=0.1)
    whole = simulate_foil(t_final=1.4, kp=[[0.0, 12.0], [0.8, 4.0]], **kw)
    first = simulate_foil(t_final=0.8, kp=12.0, **kw)
    second = simulate_foil(t_final=1.4, kp=4.0, initial_state=first.final_state, **kw)
    assert first.final_state.t == pytest.approx(0.8) and second.attrs["t_start"] == pytest.approx(0.8)
    assert second.t[0] == pytest.approx(0.8) and second.t[-1] == pytest.approx(1.4)
    k = np.searchsorted(whole.t, 0.8 - 1e-9)
    assert np.allclose(whole.t[: k + 1], first.t) and np.allclose(whole.t[k:], second.t)
    for name in OUTPUT_VARIABLES:
        a, b = whole[name], np.concatenate([first[name], second[name][1:]])
        if name == "kutta_residual":  # NaN until the continued run's first release
            assert np.isnan(second[name][0]) and second[name][1] == pytest.approx(whole[name][k + 1], abs=1e-12)
            continue
        if name in ("kp",):
            continue
        np.testing.assert_allclose(b, a, rtol=1e-12, atol=1e-13, err_msg=name)
    assert np.array_equal(second["kp"], np.full(second.t.size, 4.0))
    for name in ("vortex_x", "vortex_y", "vortex_gamma", "vortex_id"):
        np.testing.assert_allclose(second[name], whole[name], rtol=1e-12, atol=1e-13, err_msg=name)
    assert second.final_state.n_shed == whole.final_state.n_shed == 70
    with pytest.raises(ValueError, match="initial_state"):
        simulate_foil(t_final=0.8, initial_state=first.final_state, **kw)
    with pytest.raises(ValueError, match="multiple"):
        simulate_foil(t_final=1.0, initial_state=first.final_state.with_(t=0.81), **kw)


def test_merge_removal_keeps_the_circulation_in_the_wake():
    """The radial run that brings a vortex within 0.02 of the body, with removal="merge": the absorbed
    circulation stays in the wake (delete: it returns to the body), invariants hold."""
    kw = dict(t_final=3.0, dt=0.02, output_dt=0.1, placement="radial", removal_tol=0.02)
    dele = simulate_foil(**kw)
    merge = simulate_foil(removal="merge", **kw)
    assert merge.attrs["removal"] == "merge" and dele.attrs["removal"] == "delete"
    n = merge["n_removed"][-1]
    assert n >= 1 and merge["n_vortices"][-1] + n == 150 and merge["removed_t"].size == n
    assert np.sum(merge["vortex_gamma"]) == pytest.approx(np.sum(merge["shed_gamma"]), abs=1e-12)
    assert np.sum(dele["vortex_gamma"]) == pytest.approx(
        np.sum(dele["shed_gamma"]) - np.sum(dele["removed_gamma"]), abs=1e-12)
    assert np.max(np.abs(merge["circulation_total"])) < 1e-12
    for name in ("impulse_x", "impulse_y", "angular_impulse"):
        assert np.max(np.abs(merge[name])) < 1e-10, name
    with pytest.raises(ValueError, match="removal"):
        simulate_foil(t_final=0.1, removal="keep")

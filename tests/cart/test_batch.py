"""The compiled batch integrator against simulate_cart, closed forms, invariants and symmetries."""
import math

import numpy as np
import pytest

from headway.control.laws import NoControl, Prescribed, Proportional
from headway.control.schedules import Schedule
from headway.models.cart import CartParameters
from headway.simulation.batch import (REASON_C_LIMIT, REASON_MAX_STEPS, REASON_NON_FINITE, BatchControls,
                                      simulate_cart_batch, simulate_cart_batch_reference)
from headway.simulation.cart import CartInitial, CartNumerics
from headway.simulation.integrate import output_times

PAPER = CartParameters(a=3.0, b=2.0, M=1.0, J=4.0, m=0.5)
C_JUDICIOUS = -1.76781  # the paper's step pi/2 -> 1.4 (docs/cart.md)


def _law(kp, heading=1.4):
    return Proportional(Schedule.constant(kp), Schedule.constant(heading))


@pytest.fixture(scope="module")
def paper_runs():
    """The paper's cart at four gains from near the judicious offset, plus c(0) = 0 (diverges)."""
    laws = [_law(kp) for kp in (0.25, 0.5, 1.0, 2.0)] + [_law(1.0)]
    initial = {"theta": math.pi / 2, "c": np.array([C_JUDICIOUS] * 4 + [0.0])}
    num = CartNumerics(t_final=3000.0, output_dt=1.0, c_limit=20.0)
    t_out = output_times(num.t_final, num.output_dt)
    fast = simulate_cart_batch(PAPER, initial, laws, num, t_out=t_out)
    ref = simulate_cart_batch_reference(PAPER, initial, laws, num, t_out=t_out)
    return fast, ref, laws, initial, num, t_out


def test_final_speed_matches_simulate_cart(paper_runs):
    fast, ref, *_ = paper_runs
    assert list(fast.status) == list(ref.status) == ["completed"] * 4 + ["diverged"]
    np.testing.assert_allclose(fast.final_speed[:4], ref.final_speed[:4], rtol=1e-6, atol=0)
    # the speeds themselves go as sqrt(kp) (the rescaling symmetry), so they are not trivial
    np.testing.assert_allclose(fast.final_speed[:4] / fast.final_speed[2], np.sqrt([0.25, 0.5, 1.0, 2.0]), rtol=1e-3)
    np.testing.assert_allclose(fast.final_heading_error[:4], ref.final_heading_error[:4], atol=1e-7)
    np.testing.assert_allclose(fast.max_abs_c[:4], ref.max_abs_c[:4], rtol=1e-9)


def test_samples_match_simulate_cart(paper_runs):
    fast, ref, *_ = paper_runs
    for name, atol in (("x", 1e-6), ("y", 1e-6), ("theta", 1e-8), ("c", 1e-8), ("c_dot", 1e-9), ("speed", 1e-9)):
        np.testing.assert_allclose(fast.sampled(name)[:4], ref.sampled(name)[:4], atol=atol, err_msg=name)


def test_divergence_detected_at_the_reference_time(paper_runs):
    fast, ref, laws, initial, num, t_out = paper_runs
    assert fast.reason[4] == ref.reason[4] == REASON_C_LIMIT
    # the reference sees it at the first output time beyond the limit; the crossing precedes it
    assert ref.t_end[4] - num.output_dt < fast.t_diverged[4] <= ref.t_end[4]
    assert fast.t_diverged[4] <= fast.t_end[4] < fast.t_diverged[4] + 1.0
    assert abs(fast.state[4, 5]) > num.c_limit and np.all(np.isfinite(fast.state[4]))
    # samples stop at t_end, and agree with the reference up to there
    live = t_out <= fast.t_end[4]
    assert np.all(np.isfinite(fast.samples[4, live])) and np.all(np.isnan(fast.samples[4, ~live]))
    upto = t_out < fast.t_diverged[4]
    np.testing.assert_allclose(fast.sampled("c")[4, upto], ref.sampled("c")[4, upto], atol=1e-6)


def test_a_diverging_run_does_not_affect_the_others(paper_runs):
    fast, _, laws, initial, num, t_out = paper_runs
    alone = simulate_cart_batch(PAPER, {"theta": math.pi / 2, "c": C_JUDICIOUS}, laws[1], num, t_out=t_out)
    assert alone.completed.all()
    np.testing.assert_array_equal(alone.samples[0], fast.samples[1])
    # a non-finite start in the same batch stops only that run
    mixed = simulate_cart_batch(PAPER, {"theta": math.pi / 2, "c": C_JUDICIOUS, "u": [0.0, np.nan]},
                                laws[1], num, t_out=t_out)
    assert list(mixed.reason) == [0, REASON_NON_FINITE] and mixed.t_diverged[1] == 0.0
    np.testing.assert_array_equal(mixed.samples[0], fast.samples[1])


def test_serial_and_parallel_kernels_agree(paper_runs):
    fast, _, laws, initial, num, t_out = paper_runs
    serial = simulate_cart_batch(PAPER, initial, laws, num, t_out=t_out, parallel=False)
    np.testing.assert_array_equal(serial.samples, fast.samples)
    np.testing.assert_array_equal(serial.t_diverged, fast.t_diverged)
    one = simulate_cart_batch(PAPER, initial, laws, num, threads=1)
    np.testing.assert_array_equal(one.state, fast.state)


def test_classical_sleigh_tanh_closed_form():
    # m = 0, frozen: u' = a w^2, w' = -(M a / B) u w; energy fixes V = sqrt(2E/M), u = V tanh(k t + phi)
    params = {"a": [1.5, 3.0, -1.0], "b": [0.7, 2.0, 0.5], "M": [2.0, 1.0, 1.5], "J": [3.0, 4.0, 0.8], "m": 0.0}
    u0, w0 = np.array([-0.2, 0.1, 0.3]), np.array([0.5, -0.05, 0.2])
    t = output_times(30.0, 0.5)
    res = simulate_cart_batch(params, {"u": u0, "omega": w0, "c": 0.3}, NoControl(), CartNumerics(t_final=30.0),
                              t_out=t)
    a, M, J = (np.asarray(params[k], float)[:, None] for k in ("a", "M", "J"))
    B = J + M * a**2
    E = 0.5 * (M * u0[:, None] ** 2 + B * w0[:, None] ** 2)
    V = np.sqrt(2 * E / M)
    k = a * M * V / B
    phi = np.arctanh(u0[:, None] / V)
    np.testing.assert_allclose(res.sampled("u"), V * np.tanh(k * t + phi), atol=1e-9, rtol=0)
    np.testing.assert_allclose(res.final_u, (V * np.tanh(k * 30.0 + phi))[:, 0], atol=1e-9, rtol=0)
    # wheel ahead (a < 0): k < 0, the sleigh ends up going backwards
    assert k[2, 0] < 0 and res.final_u[2] < -0.9 * V[2, 0]


def test_frozen_mass_conserves_energy():
    res = simulate_cart_batch(PAPER, {"u": [0.3, -0.1], "omega": [-0.2, 0.4], "c": [0.8, -1.5]}, NoControl(),
                              CartNumerics(t_final=500.0), t_out=output_times(500.0, 1.0))
    e = res.sampled("energy")
    assert np.max(np.abs(e - e[:, :1]) / e[:, :1]) < 1e-9
    assert np.all(res.sampled("c_dot") == 0.0) and np.all(res.sampled("c") == res.sampled("c")[:, :1])


def test_gain_rescaling_symmetry():
    # c'(0) = 0 from rest: kp -> 4 kp traverses the same path in half the time, twice as fast
    t = np.arange(0.0, 401.0)
    res = simulate_cart_batch(PAPER, {"theta": math.pi / 2, "c": -1.5}, [_law(0.25), _law(1.0)],
                              CartNumerics(t_final=400.0), t_out=t)
    half = t <= 200.0
    for name in ("x", "y", "theta", "c"):
        slow = res.sampled(name)[0, ::2]  # at 2 t
        np.testing.assert_allclose(res.sampled(name)[1, half], slow, atol=1e-8, err_msg=name)
    np.testing.assert_allclose(res.sampled("speed")[1, half], 2 * res.sampled("speed")[0, ::2], atol=1e-9)
    np.testing.assert_allclose(res.sampled("c_dot")[1, half], 2 * res.sampled("c_dot")[0, ::2], atol=1e-9)


def test_schedules_prescribed_and_padded_arrays_match_simulate_cart():
    laws = [
        Proportional(Schedule.from_pairs([[0.0, 1.0], [30.5, 2.0], [70.0, 0.5]]),
                     Schedule.from_pairs([[0.0, 1.4], [60.0, 1.5], [90.0, 1.5]])),
        Proportional(Schedule.constant(-0.7), Schedule.from_pairs([[0.0, 1.2], [45.25, 1.6]]), sign=-1.0),
        Prescribed(offset=0.1, amplitude=0.8, frequency=0.9, phase=0.3),
        NoControl(),
    ]
    initial = [CartInitial(theta=math.pi / 2, c=-1.7), CartInitial(theta=1.0, u=0.05, c=0.2, c_dot=0.01),
               CartInitial(theta=0.4, u=0.05, omega=0.02), CartInitial(u=0.2, omega=0.1, c=0.5, c_dot=3.0)]
    num = CartNumerics(t_final=120.0, output_dt=1.0)
    t = output_times(num.t_final, num.output_dt)
    fast = simulate_cart_batch(PAPER, initial, laws, num, t_out=t)
    ref = simulate_cart_batch_reference(PAPER, initial, laws, num, t_out=t)
    assert fast.completed.all() and ref.completed.all()
    for name in ("x", "y", "theta", "c", "c_dot", "speed", "heading_error"):
        np.testing.assert_allclose(fast.sampled(name), ref.sampled(name), atol=1e-8, err_msg=name)
    np.testing.assert_allclose(fast.state, ref.state, atol=1e-8)
    # the same gains and setpoints as padded arrays (+inf pads the shorter schedule)
    packed = BatchControls.proportional([[0.0, 30.5, 70.0], [0.0, np.inf, np.inf]], [[1.0, 2.0, 0.5], [-0.7, 0, 0]],
                                        [[0.0, 60.0, 90.0], [0.0, 45.25, np.inf]], [[1.4, 1.5, 1.5], [1.2, 1.6, 0]],
                                        sign=[1.0, -1.0])
    again = simulate_cart_batch(PAPER, initial[:2], packed, num, t_out=t)
    np.testing.assert_array_equal(again.samples, fast.samples[:2])


def test_inputs_are_checked_and_max_steps_stops_a_run():
    with pytest.raises(ValueError, match="auto"):
        simulate_cart_batch(PAPER, CartInitial(c="auto"), _law(1.0))
    with pytest.raises(ValueError, match="different numbers"):
        simulate_cart_batch([PAPER, PAPER], {"c": [0.0, 1.0, 2.0]}, _law(1.0))
    with pytest.raises(ValueError):
        simulate_cart_batch({"M": [1.0, -1.0]}, CartInitial(), NoControl())
    res = simulate_cart_batch(PAPER, CartInitial(theta=1.0, c=-1.0), _law(1.0), CartNumerics(t_final=100.0),
                              max_steps=5)
    assert res.reason[0] == REASON_MAX_STEPS and res.t_end[0] < 100.0 and "max_steps" in res.reason_text(0)

"""The compiled batch integrator against simulate_cart, closed forms, invariants and symmetries."""
import math
from types import SimpleNamespace

import numpy as np
import pytest
from scipy.integrate import DOP853, solve_ivp

from headway.control.laws import LAW_FEEDBACK, PID, NoControl, Prescribed, Proportional
from headway.control.schedules import Schedule
from headway.models import cart as model
from headway.models.cart import CartParameters
from headway.simulation import batch
from headway.simulation.batch import (
    LAW_NONE,
    LAW_PRESCRIBED,
    LAW_PROPORTIONAL,
    REASON_C_LIMIT,
    REASON_MAX_STEPS,
    REASON_NON_FINITE,
    REASON_NONE,
    REASON_STEP_SIZE,
    BatchControls,
    simulate_cart_batch,
    simulate_cart_batch_reference,
)
from headway.simulation.cart import CartInitial, CartNumerics
from headway.simulation.integrate import output_times
from headway.simulation.result import Stop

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


def test_dop853_tableau_from_scipys_public_attributes():
    A, C, B = batch._A, batch._C, batch._B
    assert A.shape == (16, 16) and C.shape == (16,) and batch._D.shape == (4, 16)
    # every stage is consistent (row sums are the nodes), the dense-output rows included
    np.testing.assert_allclose(A.sum(axis=1), C, rtol=0, atol=1e-13)
    assert np.all(np.triu(A) == 0.0)  # explicit
    np.testing.assert_array_equal(A[12, :12], B)  # first-same-as-last: f(t + h, y_new)
    assert C[12] == 1.0
    # quadrature order conditions of the 8th-order weights: B . C^(k-1) = 1/k
    for k in range(1, 9):
        assert B @ C[:12] ** (k - 1) == pytest.approx(1.0 / k, rel=1e-13), k
    # the error estimates are differences of consistent weights
    assert abs(batch._E5.sum()) < 1e-13 and abs(batch._E3.sum()) < 1e-13
    np.testing.assert_array_equal(A[13:], DOP853.A_EXTRA)


def test_a_run_takes_scipys_dop853_steps():
    # a smooth, time-dependent problem: the same tableau and step control give the same steps
    p = CartParameters(a=1.5, b=0.7, M=2.0, J=3.0, m=0.4)
    law = Prescribed(offset=0.1, amplitude=0.8, frequency=0.9, phase=0.3)
    init = CartInitial(theta=0.3, u=0.2, omega=-0.1)
    res = simulate_cart_batch(p, init, law, CartNumerics(t_final=20.0, rtol=1e-9, atol=1e-11))

    def f(t, y):
        return model.state_derivative(p, (*y[:5], law.value(t), law.rate(t)), law.acceleration(t))

    y0 = model.state_from_velocities(p, 0.0, 0.0, 0.3, 0.2, -0.1, law.value(0.0), law.rate(0.0))
    sol = solve_ivp(f, (0.0, 20.0), y0, method="DOP853", rtol=1e-9, atol=1e-11)
    assert res.completed[0] and res.n_rejected[0] > 0
    assert res.n_steps[0] == len(sol.t) - 1 and res.n_rhs[0] == sol.nfev
    np.testing.assert_allclose(res.state[0, :5], sol.y[:5, -1], rtol=0, atol=1e-12)


def test_kernel_right_hand_side_is_the_models():
    # one definition: the kernel's derivative is state_derivative's, bit for bit (this also catches
    # a numba cache of the batch kernels that predates an edit of the model's equations)
    rng = np.random.default_rng(7)
    f = np.empty(7)
    for i in range(60):
        a, b = rng.uniform(-4, 4, 2)
        M, J = rng.uniform(0.2, 3, 2)
        m = rng.uniform(0, 2)
        p = CartParameters(a, b, M, J, m)
        y = rng.normal(size=7)
        t, kp, thd = rng.uniform(0, 10), rng.normal(), rng.normal()
        off, amp, frq, ph = rng.normal(size=4)
        law = i % 3
        batch._rhs(t, y, f, a, b, M, J, m, law, kp, thd, off, amp, frq, ph)
        if law == LAW_PRESCRIBED:
            s = math.sin(frq * t + ph)
            yy, cdd = (*y[:5], off + amp * s, amp * frq * math.cos(frq * t + ph)), -amp * frq * frq * s
        elif law == LAW_PROPORTIONAL:
            yy, cdd = y, kp * (y[2] - thd)
        else:
            yy, cdd = (*y[:6], 0.0), 0.0
        assert tuple(f) == model.state_derivative(p, yy, cdd), (
            f"law {law}: the kernel's derivative is not the model's (a numba cache of simulation/batch.py "
            "older than an edit of models/cart.py? touch batch.py)")


def test_laws_pack_themselves():
    assert LAW_PROPORTIONAL == LAW_FEEDBACK
    laws = [Proportional(Schedule.from_pairs([[0.0, 1.0], [30.5, 2.0], [70.0, 0.5]]), 1.4, sign=-1.0),
            Prescribed(offset=0.1, amplitude=0.8, frequency=0.9, phase=0.3), NoControl()]
    ctl = BatchControls.from_laws(laws, t_final=50.0)
    assert list(ctl.law) == [LAW_PROPORTIONAL, LAW_PRESCRIBED, LAW_NONE] and list(ctl.n_seg) == [2, 1, 1]
    np.testing.assert_array_equal(ctl.seg_t[0], [0.0, 30.5])  # the step at 70 lies beyond t_final
    np.testing.assert_array_equal(ctl.seg_kp[0], [-1.0, -2.0])  # the sign folded in
    np.testing.assert_array_equal(ctl.prescribed[1], [0.1, 0.8, 0.9, 0.3])
    for law in laws:
        packed = law.pack(50.0)
        row = BatchControls.from_laws([law], 50.0)
        assert row.law[0] == packed.code and tuple(row.prescribed[0]) == packed.prescribed
        k = row.n_seg[0]
        assert tuple(row.seg_t[0, :k]) == packed.seg_t and tuple(row.seg_kp[0, :k]) == packed.seg_kp
        assert tuple(row.seg_heading[0, :k]) == packed.seg_theta_d
    # what the kernel cannot run is refused, not run as something else
    for bad in (PID(1.0, 1.4, ki=0.1), Proportional(1.0, 1.4, heading_error_max=0.5), "proportional"):
        with pytest.raises(TypeError):
            simulate_cart_batch(PAPER, CartInitial(), bad)


def test_reference_reasons_come_from_the_structured_stop():
    codes = {"end": REASON_NONE, "c_limit": REASON_C_LIMIT, "rail": REASON_C_LIMIT,
             "non_finite": REASON_NON_FINITE, "integrator": REASON_STEP_SIZE}
    for code, want in codes.items():
        # no text to read: only the code may decide
        res = SimpleNamespace(stop=Stop(code, t=1.0), status="diverged", reason="")
        assert batch._reference_reason(res) == want, code
    for stop in (Stop("max_speed", t=1.0), None):
        with pytest.raises(ValueError, match="no code"):
            batch._reference_reason(SimpleNamespace(stop=stop))


def test_rail_stop_is_a_c_limit_in_both():
    # c_limit as the end of the mass's travel: the same stop, only worded differently
    num = CartNumerics(t_final=2000.0, output_dt=1.0, c_limit=20.0, rail=True)
    t = output_times(num.t_final, num.output_dt)
    init = CartInitial(theta=math.pi / 2, c=0.0)
    fast = simulate_cart_batch(PAPER, init, _law(1.0), num, t_out=t)
    ref = simulate_cart_batch_reference(PAPER, init, _law(1.0), num, t_out=t)
    assert fast.reason[0] == ref.reason[0] == REASON_C_LIMIT
    assert ref.t_end[0] - num.output_dt < fast.t_diverged[0] <= ref.t_end[0]

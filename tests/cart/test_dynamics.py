"""Closed forms, invariants and a second derivation for the cart simulation."""
import math

import numpy as np
import pytest

from headway.control.laws import NoControl, Prescribed, Proportional
from headway.control.schedules import Schedule
from headway.models import cart as model
from headway.models.cart import CartParameters
from headway.simulation.cart import CartInitial, CartNumerics, judicious_offset, simulate_cart, simulate_cart_unreduced

PAPER = CartParameters(a=3.0, b=2.0, M=1.0, J=4.0, m=0.5)


def test_classical_sleigh_tanh_closed_form():
    # m = 0: u' = a w^2, w' = -(M a / B) u w; energy E fixes V = sqrt(2E/M), u = V tanh(k t + phi)
    p = CartParameters(a=1.5, b=0.7, M=2.0, J=3.0, m=0.0)
    u0, w0 = -0.2, 0.5
    res = simulate_cart(p, CartInitial(u=u0, omega=w0), NoControl(), CartNumerics(t_final=30.0, output_dt=0.5))
    B = p.J + p.M * p.a**2
    E = 0.5 * (p.M * u0**2 + B * w0**2)
    V = math.sqrt(2 * E / p.M)
    k = p.a * p.M * V / B
    phi = math.atanh(u0 / V)
    np.testing.assert_allclose(res["u"], V * np.tanh(k * res.t + phi), atol=1e-8, rtol=0)
    # and the heading rate follows from energy: B w^2 = 2E - M u^2 = M V^2 sech^2, sign fixed by w0 > 0
    # (from the exact u: through the computed one, 2E - M u^2 -> 0 amplifies its error ~3000-fold)
    np.testing.assert_allclose(res["omega"], V * math.sqrt(p.M / B) / np.cosh(k * res.t + phi), atol=1e-8)


def test_frozen_mass_on_axis_is_a_combined_sleigh():
    # c = 0 frozen: one rigid body of mass M+m whose centre of mass is a + m b/(M+m) ahead of the wheel
    p = CartParameters(a=3.0, b=2.0, M=1.0, J=4.0, m=0.5)
    u0, w0 = 0.1, 0.05
    res = simulate_cart(p, CartInitial(u=u0, omega=w0, c=0.0), NoControl(), CartNumerics(t_final=200.0, output_dt=1.0))
    mt = p.M + p.m
    at = p.a + p.m * p.b / mt
    Bw = p.B  # inertia about the wheel contact
    E = 0.5 * (mt * u0**2 + Bw * w0**2)
    V = math.sqrt(2 * E / mt)
    k = at * mt * V / Bw
    phi = math.atanh(u0 / V)
    np.testing.assert_allclose(res["u"], V * np.tanh(k * res.t + phi), atol=1e-8, rtol=0)


def test_frozen_offset_conserves_energy():
    res = simulate_cart(PAPER, CartInitial(u=0.3, omega=-0.2, c=0.8), NoControl(), CartNumerics(t_final=500.0))
    e = res["energy"]
    assert np.max(np.abs(e - e[0])) < 1e-9 * e[0]
    assert np.max(np.abs(res["constraint_residual"])) < 1e-12


def test_mass_on_wheel_line_cannot_propel_from_rest():
    p = CartParameters(a=2.0, b=-2.0, M=1.0, J=1.5, m=0.7)
    ctl = Prescribed(offset=0.2, amplitude=0.9, frequency=1.3, phase=0.4)
    res = simulate_cart(p, CartInitial(), ctl, CartNumerics(t_final=100.0, output_dt=0.5))
    for name in ("x", "y", "theta", "u", "omega"):
        assert np.max(np.abs(res[name])) < 1e-10, name


def test_unreduced_lagrange_dalembert_agrees_with_momentum_form():
    ctl = Prescribed(offset=0.1, amplitude=0.8, frequency=0.9, phase=0.3)
    init = CartInitial(theta=0.4, u=0.05, omega=0.02)
    res = simulate_cart(PAPER, init, ctl, CartNumerics(t_final=150.0, output_dt=1.0, rtol=1e-11))
    ref = simulate_cart_unreduced(PAPER, init, ctl, res.t)
    for name in ("x", "y", "theta", "u", "omega"):
        np.testing.assert_allclose(res[name], ref[name], atol=2e-7, err_msg=name)
    # the unreduced form keeps the constraint only through its derivative: drift stays tiny
    assert np.max(np.abs(ref["constraint_residual"])) < 1e-8
    # and the cart did move, so the comparison is not trivial
    assert np.hypot(res["x"][-1], res["y"][-1]) > 0.1


def test_closed_loop_unreduced_agrees_too():
    ctl = Proportional(Schedule.constant(1.0), Schedule.from_pairs([[0.0, 1.4], [60.0, 1.5]]))
    init = CartInitial(theta=math.pi / 2, c=-1.7)
    res = simulate_cart(PAPER, init, ctl, CartNumerics(t_final=120.0, output_dt=1.0, rtol=1e-11))
    ref = simulate_cart_unreduced(PAPER, init, ctl, res.t)
    for name in ("x", "y", "theta", "c"):
        np.testing.assert_allclose(res[name], ref[name], atol=1e-6, err_msg=name)


def test_gain_rescaling_symmetry():
    # c'(0) = 0 and rest: kp -> 4 kp traverses the same path twice as fast
    init = CartInitial(theta=math.pi / 2, c=-1.5)
    slow = simulate_cart(PAPER, init, Proportional(Schedule.constant(0.25), Schedule.constant(1.4)),
                         CartNumerics(t_final=400.0, output_dt=2.0))
    fast = simulate_cart(PAPER, init, Proportional(Schedule.constant(1.0), Schedule.constant(1.4)),
                         CartNumerics(t_final=200.0, output_dt=1.0))
    for name in ("x", "y", "theta", "c"):
        np.testing.assert_allclose(fast[name], slow[name], atol=1e-7, err_msg=name)
    np.testing.assert_allclose(fast["speed"], 2 * slow["speed"], atol=1e-8)


def test_output_times_include_t_final():
    res = simulate_cart(PAPER, CartInitial(u=0.1), NoControl(), CartNumerics(t_final=10.5, output_dt=1.0))
    np.testing.assert_allclose(res.t, [*range(11), 10.5])


def test_judicious_offset_independent_of_gain_and_settles():
    init = CartInitial(theta=math.pi / 2)
    j1 = judicious_offset(PAPER, init, Proportional(Schedule.constant(1.0), Schedule.constant(1.4)))
    j4 = judicious_offset(PAPER, init, Proportional(Schedule.constant(4.0), Schedule.constant(1.4)))
    assert j1.converged and j4.converged
    assert j1.value == pytest.approx(j4.value, abs=1e-4)
    # near the linearised estimate B (theta_d - theta0) / (m (a+b))
    assert j1.value == pytest.approx(PAPER.B * (1.4 - math.pi / 2) / (PAPER.m * 5), rel=0.05)
    ctl = Proportional(Schedule.constant(4.0), Schedule.constant(1.4))
    res = simulate_cart(PAPER, CartInitial(theta=math.pi / 2, c="auto"), ctl, CartNumerics(t_final=3000.0))
    assert res.completed and res.attrs["c0"] == pytest.approx(j4.value, abs=1e-12)
    late = res.t > 2500
    assert np.max(np.abs(res["c"][late])) < 1e-3 * abs(j4.value)
    assert np.max(np.abs(res["c_dot"][late])) < 1e-4
    # zero mean heading error, and the speed settles at a positive constant
    assert abs(np.mean(res["theta"][late] - 1.4)) < 1e-5
    assert res["speed"][-1] > 0.05 and np.ptp(res["speed"][late]) < 1e-4 * res["speed"][-1]


def test_bad_offset_diverges_cleanly_and_keeps_data():
    ctl = Proportional(Schedule.constant(1.0), Schedule.constant(1.4))
    res = simulate_cart(PAPER, CartInitial(theta=math.pi / 2, c=0.0), ctl,
                        CartNumerics(t_final=20000.0, c_limit=20.0))
    assert res.status == "diverged" and "c_limit" in res.reason
    assert len(res.t) > 10 and np.all(np.isfinite(res["x"]))
    assert abs(res["c"][-1]) > 20.0 and np.all(np.abs(res["c"][:-1]) <= 20.0)


def test_compiled_and_python_evaluations_of_the_equations_agree():
    # the integrators run the compiled reduced_rates, the output series the same formulas in numpy
    rng = np.random.default_rng(11)
    for _ in range(40):
        a, b = rng.uniform(-4, 4, 2)
        M, J = rng.uniform(0.2, 3, 2)
        p = CartParameters(a, b, M, J, rng.uniform(0, 2))
        y = rng.normal(size=(7, 50))
        w, u = model.velocities(p, *y[3:])
        p1d, p2d = model.momentum_rates(p, *y[3:])
        xd, yd = model.centre_of_mass_velocity(p, y[2], u, w)
        for j in range(y.shape[1]):
            d = model.state_derivative(p, y[:, j], 0.5)
            assert d[:5] == model.reduced_rates.py_func(p.a, p.b, p.M, p.J, p.m, *y[2:, j])
            assert d[5:] == (y[6, j], 0.5)
            assert (d[2], d[3], d[4]) == (w[j], p1d[j], p2d[j])
            # numpy's vectorised cos and sin may differ from the scalar ones in the last bit
            np.testing.assert_allclose(d[:2], (xd[j], yd[j]), rtol=1e-14, atol=1e-15)
        assert model.lateral_momentum(p, w, y[6]) == pytest.approx(-p1d / u, rel=1e-9)


def test_integer_parameters_give_the_float_equations():
    y = (0.1, 0.2, 1.3, 0.4, 0.5, -1.7, 0.01)
    exact = model.state_derivative(CartParameters(3, 2, 1, 4, 1), y, 0.0)
    assert exact == model.state_derivative(CartParameters(3.0, 2.0, 1.0, 4.0, 1.0), y, 0.0)
    assert CartParameters(3, 2, 1, 4, 1).B == 4 + 25 + 9 and CartParameters(3, 2, 1, 4, 1).A == 8

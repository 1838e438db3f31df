"""headway.interop.control: the python-control systems against the project's own drivers and closed forms.

* the cart closed through ``control.interconnect`` with headway's P and PID laws reproduces
  ``simulate_cart`` (the reference path) to 1e-6 at rtol 1e-10;
* the exact linearisation about straight cruising equals a sympy Jacobian of the equations
  derived in :mod:`headway.models.cart_symbolic` (a second derivation), its characteristic
  polynomials (open loop, P, PID) are those docs/interfaces.md derives, and ``control.linearize``
  of the nonlinear system agrees with it to the finite differences' accuracy;
* the foil sampled at its shedding interval reproduces ``simulate_foil`` under a prescribed camber
  to round-off, sample by sample, and the sampled P law converges to the paper's continuous one at
  first order in the interval;
* the example design (examples/control_pid_design.py) runs and its claims hold.
"""
from __future__ import annotations

import math
import re
import runpy
import warnings
from pathlib import Path

import numpy as np
import pytest

import headway
from headway.control.laws import Prescribed
from headway.interop.control import FoilSampler, cart_system, cruise_linearization, cruise_state, heading_controller
from headway.models import cart as cart_model
from headway.simulation.foil import FoilInitial, FoilNumerics, Shedding, simulate_foil

ct = pytest.importorskip("control", reason="python-control is not installed (pip install 'headway[control]')")

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "control_pid_design.py"
TIGHT = {"solve_ivp_method": "DOP853", "solve_ivp_kwargs": {"rtol": 1e-10, "atol": 1e-12}}


@pytest.fixture(autouse=True)
def _quiet():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # python-control: outputs left unconnected
        yield


# --------------------------------------------------------------------------------------------
# the cart: the closed loop against simulate_cart
# --------------------------------------------------------------------------------------------

@pytest.mark.parametrize("law", [headway.Proportional(kp=1.0, heading=1.4),
                                 headway.Proportional(kp=0.5, heading=1.4, heading_error_max=0.05)],
                         ids=["paper", "clipped"])
def test_proportional_law_through_interconnect_matches_simulate_cart(law):
    cart = headway.CartParameters()
    initial = headway.CartInitial(theta=math.pi / 2, c=-1.76781)  # the paper's step with its offset
    num = headway.CartNumerics(t_final=400.0, output_dt=1.0, rtol=1e-10, atol=1e-12)
    ref = headway.simulate_cart(cart, initial, law, num)
    loop = ct.interconnect([cart_system(cart), heading_controller(law)], inputs=[], outputs=["theta", "speed", "c"])
    assert loop.state_labels == [f"cart_{n}" for n in cart_model.STATE_NAMES]
    x0 = cart_model.state_from_velocities(cart, 0.0, 0.0, initial.theta, 0.0, 0.0, initial.c, 0.0)
    res = ct.input_output_response(loop, ref.t, 0.0, x0, **TIGHT)
    for i, name in enumerate(("theta", "speed", "c")):
        assert np.abs(res.outputs[i] - ref[name]).max() < 1e-6, name
    assert ref["speed"][-1] > 0.02  # the run went somewhere: the cart swims


def test_pid_law_with_the_setpoint_as_an_input_matches_simulate_cart():
    cart = headway.CartParameters()
    law = headway.PID(kp=1.0, heading=1.4, ki=0.05, kd=2.0)
    ref = headway.simulate_cart(cart, headway.CartInitial(theta=math.pi / 2), law,
                                headway.CartNumerics(t_final=200.0, output_dt=0.5))
    ctl = heading_controller(law, reference="input")
    assert ctl.input_labels == ["theta", "omega", "theta_ref"] and ctl.state_labels == ["heading_error_integral"]
    loop = ct.interconnect([cart_system(cart, outputs=("theta", "omega", "speed", "c")), ctl],
                           inputs=["theta_ref"], outputs=["theta", "speed", "c"])
    x0 = np.append(cart_model.state_from_velocities(cart, 0.0, 0.0, math.pi / 2, 0.0, 0.0, 0.0, 0.0), 0.0)
    res = ct.input_output_response(loop, ref.t, 1.4, x0, **TIGHT)
    for i, name in enumerate(("theta", "speed", "c")):
        assert np.abs(res.outputs[i] - ref[name]).max() < 1e-6, name
    assert np.abs(res.states[-1] - ref["heading_error_integral"]).max() < 1e-6


def test_heading_controller_refuses_what_python_control_cannot_run():
    with pytest.raises(ValueError, match="constant"):
        heading_controller(headway.Proportional(kp=[[0.0, 1.0], [10.0, 2.0]], heading=0.3))
    with pytest.raises(ValueError, match="heading"):
        heading_controller(headway.Proportional(kp=1.0, heading=[[0.0, 0.0], [5.0, 0.3]]))
    with pytest.raises(ValueError, match="Proportional or PID"):
        heading_controller(headway.Prescribed(amplitude=0.1))
    with pytest.raises(ValueError, match="discrete"):
        heading_controller(headway.PID(kp=1.0, kd=1.0), dt=0.01)
    with pytest.raises(ValueError, match="dt"):
        heading_controller(headway.Proportional(kp=1.0), dt=-0.01)
    # a heading step fed as the reference input is fine
    assert heading_controller(headway.Proportional(kp=1.0, heading=[[0.0, 0.0], [5.0, 0.3]]),
                              reference="input").input_labels == ["theta", "theta_ref"]


# --------------------------------------------------------------------------------------------
# the cart: the linearisation about straight cruising
# --------------------------------------------------------------------------------------------

def _documented_matrices(sp, a, b, M, J, m, u0, th0):
    """The linear model as docs/interfaces.md writes it (state x, y, theta, p1, p2, c, c_dot)."""
    A, B = (a + b) * m + a * M, J + m * (a + b) ** 2 + a**2 * M
    mab = m * (a + b)
    w = sp.Matrix([[0, 0, 0, 1 / B, 0, m * u0 / B, -mab / B]])  # theta'
    du = sp.Matrix([[0, 0, 0, 0, 1 / (m + M), 0, 0]])  # u
    e = sp.eye(7)
    rows = [sp.cos(th0) * du - u0 * sp.sin(th0) * e[2, :] - a * sp.sin(th0) * w,
            sp.sin(th0) * du + u0 * sp.cos(th0) * e[2, :] + a * sp.cos(th0) * w,
            w, -u0 * (A * w + m * e[6, :]), sp.zeros(1, 7), e[6, :], sp.zeros(1, 7)]
    return sp.Matrix.vstack(*rows), A, B, mab


def _is_zero(sp, expr) -> bool:
    """Whether a rational expression vanishes identically (numerator expanded over one denominator)."""
    return sp.expand(sp.numer(sp.together(sp.expand(expr)))) == 0


def test_cruise_linearization_is_the_jacobian_of_the_derived_equations_with_the_documented_polynomials():
    sp = pytest.importorskip("sympy")
    from headway.models import cart_symbolic as cs

    s = cs.symbols()
    thd, u = cs.velocities_from_momentum()
    p1d, p2d = cs.momentum_equations()
    u0, th0, kp, ki, kd = sp.symbols("u0 theta0 k_p k_i k_d", real=True)
    lam = sp.Symbol("s")
    flow = sp.Matrix([u * sp.cos(s.th) - s.a * thd * sp.sin(s.th), u * sp.sin(s.th) + s.a * thd * sp.cos(s.th),
                      thd, p1d, p2d, s.cd, 0])
    state = [s.x, s.y, s.th, s.p1, s.p2, s.c, s.cd]
    cruise = {s.p1: 0, s.p2: (s.m + s.M) * u0, s.c: 0, s.cd: 0, s.th: th0}
    jac = flow.jacobian(state).subs(cruise)
    doc, A, B, mab = _documented_matrices(sp, s.a, s.b, s.M, s.J, s.m, u0, th0)
    assert all(_is_zero(sp, e) for e in jac - doc)

    # open loop: s^6 (s + A u0 / B)
    assert _is_zero(sp, doc.charpoly(lam).as_expr(lam) - lam**6 * (lam + A * u0 / B))
    # the P law c'' = kp theta: s^5 (B s^2 + A u0 s + m (a+b) kp) / B (docs/cart.md's linearised law)
    p_loop = doc.copy()
    p_loop[6, 2] = kp
    assert _is_zero(sp, p_loop.charpoly(lam).as_expr(lam) - lam**5 * (B * lam**2 + A * u0 * lam + mab * kp) / B)
    # the PID law c'' = kp theta + ki xi + kd theta', xi' = theta
    pid = sp.zeros(8, 8)
    pid[:7, :7] = doc
    pid[6, :7] = kp * sp.eye(7)[2, :] + kd * doc[2, :]
    pid[6, 7], pid[7, 2] = ki, 1
    target = lam**5 * (B * lam**3 + (A * u0 + mab * kd) * lam**2 + mab * kp * lam + mab * ki) / B
    assert _is_zero(sp, pid.charpoly(lam).as_expr(lam) - target)

    # the numeric matrices are the documented ones, at parameters away from the paper's
    values = {s.a: -1.3, s.b: 2.1, s.M: 1.7, s.J: 0.9, s.m: 0.6, u0: 0.8, th0: 2.2}
    cart = headway.CartParameters(a=-1.3, b=2.1, M=1.7, J=0.9, m=0.6)
    lin = cruise_linearization(cart, 0.8, 2.2, outputs=("theta", "speed", "c", "omega"))
    np.testing.assert_allclose(lin.A, np.array(doc.subs(values), dtype=float), rtol=1e-14, atol=1e-15)
    np.testing.assert_allclose(lin.B[:, 0], np.eye(7)[6])
    np.testing.assert_allclose(lin.C, np.array(sp.Matrix.vstack(sp.eye(7)[2, :], doc[0, :] * 0 + sp.Matrix(
        [[0, 0, 0, 0, 1 / (s.m + s.M), 0, 0]]), sp.eye(7)[5, :], doc[2, :]).subs(values), dtype=float), rtol=1e-14)


def test_control_linearize_of_the_nonlinear_cart_agrees_with_the_exact_model():
    cart = headway.CartParameters()
    u0, th0 = 0.5, 0.3
    names = ("theta", "speed", "c", "omega")
    exact = cruise_linearization(cart, u0, th0, outputs=names)
    fd = ct.linearize(cart_system(cart, outputs=names), cruise_state(cart, u0, th0), [0.0])
    np.testing.assert_allclose(fd.A, exact.A, atol=1e-6)  # forward differences of step 1e-6
    np.testing.assert_allclose(fd.B, exact.B, atol=1e-12)
    np.testing.assert_allclose(fd.C, exact.C, atol=1e-6)
    # heading over c'' is -m (a+b) / (s (B s + A u0)) (paper's cart: A = 5.5, B = 25.5, m (a+b) = 2.5)
    assert (cart.A, cart.B, cart.m * (cart.a + cart.b)) == (5.5, 25.5, 2.5)
    for w in (0.01, 0.3, 4.0):
        s = 1j * w
        assert complex(exact[0, 0](s)) == pytest.approx(-2.5 / (s * (25.5 * s + 5.5 * u0)), rel=1e-12)
    # the closed loop of the nonlinear cart and headway's P law, linearised by python-control: its
    # nonzero poles are the roots of B s^2 + A u0 s + m (a+b) kp
    kp = 0.7
    loop = ct.interconnect([cart_system(cart), heading_controller(headway.Proportional(kp=kp), reference="input")],
                           inputs=["theta_ref"], outputs=["theta"])
    poles = np.linalg.eigvals(ct.linearize(loop, cruise_state(cart, u0, th0), [th0]).A)
    moving = np.sort_complex(poles[np.abs(poles) > 1e-3])
    np.testing.assert_allclose(moving, np.sort_complex(np.roots([25.5, 5.5 * u0, 2.5 * kp])), atol=1e-6)
    assert np.sum(np.abs(poles) <= 1e-3) == 5  # x, y, p2, c and the invariant p1 + u0 (A theta + m c)


def test_cruise_linearization_refuses_a_cart_at_rest():
    with pytest.raises(ValueError, match="positive"):
        cruise_linearization(None, 0.0)
    with pytest.raises(ValueError, match="outputs"):
        cart_system(outputs=("heading",))


def test_the_pid_design_example_runs_and_its_claims_hold():
    r = runpy.run_path(str(EXAMPLE))["main"]()
    assert r["phase_margin"] == pytest.approx(60.0, abs=1e-6)
    # the nonlinear cart settles within 1.5 times the linear model's 2% settling time, with zero
    # steady error, and its mass drifts at the linear prediction -A u0 dtheta / (m (a+b))
    assert r["settling_time"] < 1.5 * r["linear_settling_time"]
    assert abs(r["final_error"]) < 1e-4 * r["step"]
    assert r["final_c_dot"] == pytest.approx(-5.5 * 0.5 * 0.05 / 2.5, rel=0.01)


# --------------------------------------------------------------------------------------------
# the foil, sampled at its shedding interval
# --------------------------------------------------------------------------------------------

FOIL_OUT = ("theta", "speed", "camber", "x", "y", "omega", "n_vortices")


def _ramp(camber: float, rate: float, t0: float, w: float = 1e-8) -> Prescribed:
    """The stock prescribed law as a ramp ``camber + rate (t - t0)``: a sinusoid of tiny frequency
    (its rate is constant to a relative 1e-16 over a sample)."""
    return Prescribed(offset=camber, amplitude=rate / w, frequency=w, phase=-w * t0)


@pytest.mark.parametrize("interval,substeps,integrator", [(None, 1, "rk4"), (0.01, 2, "rk2")],
                         ids=["every-step", "interval-2dt"])
def test_foil_sampler_reproduces_simulate_foil_sample_by_sample(interval, substeps, integrator):
    dt, n = 0.005, 10
    shedding = Shedding(interval=interval)
    num = FoilNumerics(t_final=0.1, dt=dt, output_dt=dt, substeps=substeps, integrator=integrator)
    sampler = FoilSampler(None, shedding, num, outputs=FOIL_OUT)
    h = sampler.interval
    t = np.arange(n + 1) * h
    rates = 0.3 + 0.8 * np.sin(40.0 * t)  # camber rate, held over each sample (L/T)
    res = ct.input_output_response(sampler.system(), t, rates, sampler.initial_state())
    # the reference: simulate_foil, one prescribed ramp per sample, each run going on from the last
    state, ref = FoilInitial(), []
    for k in range(n):
        camber = 0.0 if k == 0 else state.camber
        run = simulate_foil(None, state, _ramp(camber, rates[k], k * h), shedding,
                            FoilNumerics(t_final=(k + 1) * h, dt=dt, output_dt=h, substeps=substeps,
                                         integrator=integrator))
        assert run.completed
        ref.append([run[v][0] for v in FOIL_OUT])
        state = run.final_state
    ref = np.array(ref).T
    scale = np.abs(ref).max(axis=1, keepdims=True) + 1e-300
    assert (np.abs(res.outputs[:, :n] - ref) / scale).max() < 1e-12
    last = sampler.state(res.states[:, n], n * h)
    assert last.n_vortices == state.n_vortices == state.n_shed > 5
    np.testing.assert_allclose(last.sigma, state.sigma, rtol=0, atol=1e-12)  # |sigma| ~ 1.2: a few hundred ulp
    np.testing.assert_allclose(last.gamma, state.gamma, rtol=1e-12, atol=1e-16)
    np.testing.assert_array_equal(last.ids, state.ids)
    assert abs(last.impulse - state.impulse) < 1e-14 and abs(last.theta - state.theta) < 1e-14


def test_foil_sampler_with_a_constant_rate_is_one_prescribed_run():
    dt, n, rate = 0.005, 16, -0.9
    num = FoilNumerics(t_final=n * dt, dt=dt, output_dt=dt)
    sampler = FoilSampler(numerics=num, outputs=FOIL_OUT)
    t = np.arange(n + 1) * dt
    res = ct.input_output_response(sampler.system(), t, rate, sampler.initial_state(FoilInitial(theta=0.2)))
    ref = simulate_foil(None, FoilInitial(theta=0.2), _ramp(0.0, rate, 0.0), Shedding(), num)
    for i, v in enumerate(FOIL_OUT):
        assert np.abs(res.outputs[i] - ref[v]).max() <= 1e-12 * max(1.0, np.abs(ref[v]).max()), v
    assert ref["camber"][-1] == pytest.approx(rate * n * dt, rel=1e-12)


def test_foil_system_is_a_pure_function_of_its_state():
    dt, n = 0.005, 8
    sampler = FoilSampler(numerics=FoilNumerics(t_final=n * dt, dt=dt, output_dt=dt))
    sys = sampler.system()
    assert sys.isdtime(strict=True) and sys.dt == dt and sys.nstates == sampler.n_states == 11 + 5 * (n + 1)
    t = np.arange(n + 1) * dt
    u = np.linspace(-1.0, 1.0, n + 1)
    whole = ct.input_output_response(sys, t, u, sampler.initial_state())
    # going on from the state at sample 3 reproduces the rest exactly: no memory outside the vector
    tail = ct.input_output_response(sys, t[3:], u[3:], whole.states[:, 3])
    np.testing.assert_array_equal(tail.states, whole.states[:, 3:])
    x = whole.states[:, n]
    np.testing.assert_array_equal(sampler.vector(sampler.state(x, n * dt)), x)
    small = FoilSampler(numerics=FoilNumerics(t_final=n * dt, dt=dt, output_dt=dt), capacity=3)
    with pytest.raises(ValueError, match="capacity"):
        ct.input_output_response(small.system(), t, u, small.initial_state())
    with pytest.raises(ValueError, match="multiple"):
        sampler.update(0.5 * dt, sampler.initial_state(), [0.0])


def test_sampled_proportional_law_converges_to_the_continuous_one_at_first_order():
    law = headway.Proportional(kp=12.0, heading=0.1)  # the paper's gain, a step the limit never binds
    errors = []
    for dt in (0.01, 0.005):
        num = FoilNumerics(t_final=0.1, dt=dt, output_dt=dt)
        sampler = FoilSampler(numerics=num, outputs=("theta", "camber", "speed"))
        loop = ct.interconnect([sampler.system(), heading_controller(law, output="camber_rate", dt=sampler.interval)],
                               inputs=[], outputs=["theta", "camber", "speed"])
        res = ct.input_output_response(loop, np.arange(round(0.1 / dt) + 1) * dt, 0.0, sampler.initial_state())
        ref = simulate_foil(control=law, numerics=num)  # the law acting within the step
        errors.append(np.abs(res.outputs - np.array([ref["theta"], ref["camber"], ref["speed"]])).max(axis=1))
    ratio = errors[0] / errors[1]
    assert np.all((ratio > 1.8) & (ratio < 2.3)), ratio  # the zero-order hold's O(dt) error
    assert errors[1][1] < 0.01 * 12.0 * 0.1 * 0.1  # camber within 1 % of its travel at dt = 0.005


def test_the_python_control_section_of_the_interfaces_document_runs():
    text = (Path(__file__).resolve().parents[2] / "docs" / "interfaces.md").read_text(encoding="utf-8")
    section = re.search(r"^## python-control\n(.*?)(?=^## |\Z)", text, re.S | re.M)
    assert section, "no section '## python-control' in docs/interfaces.md"
    blocks = re.findall(r"```python\n(.*?)```", section.group(1), re.S)
    assert blocks and all("assert " in b for b in blocks)
    for i, block in enumerate(blocks):
        exec(compile(block, f"interfaces.md, python-control, block {i + 1}", "exec"), {})

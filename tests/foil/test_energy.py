"""Energy budget of the ideal foil: E(t) - E(0) = int P dt + event jumps (models/foil/energy.py)."""

import math

import numpy as np
import pytest

from headway.control.laws import Prescribed
from headway.models.foil import energy as en
from headway.models.foil.dynamics import (
    FoilModel,
    evaluate,
    hamiltonian,
    kinetic_energy,
    rest_state,
    state_derivative,
)
from headway.models.foil.potential import laurent_eval, rigid_potentials
from headway.models.foil.shedding import remove_absorbed, shed
from headway.simulation.foil import foil_setup, simulate_foil
from headway.simulation.foil_step import FoilStepper

MODELS = [FoilModel(), FoilModel(family="fixed-a")]
IDS = ["kelly", "fixed-a"]


def wake_state(model, camber=0.1, n=3, seed=0, u=0.2, v=0.1, omega=-0.2):
    rng = np.random.default_rng(seed)
    st = rest_state(model, camber=camber, theta=-0.3, x0=1.0 + 0.5j, u=u, v=v, omega=omega)
    sigma = (1.3 + 1.5 * rng.random(n)) * np.exp(2j * np.pi * rng.random(n))
    return st.with_(sigma=sigma, gamma=rng.normal(scale=0.2, size=n), ids=np.arange(n), n_shed=n)


# ------------------------------------------------------------------------------ the energy itself
@pytest.mark.parametrize("model", MODELS, ids=IDS)
@pytest.mark.parametrize("sdot", [0.0, 0.8, -1.7])
def test_energy_without_vortices_is_kinetic_energy(model, sdot):
    """Quadratic form (M, B, C) against the boundary integral of dynamics.kinetic_energy."""
    st = rest_state(model, camber=0.12, theta=0.4, u=0.3, v=-0.2, omega=0.5)
    r = evaluate(model, st, sdot)
    E = en.energy(model, st, sdot)
    assert E == pytest.approx(kinetic_energy(model, st.camber, r.U, r.Omega, sdot), rel=1e-12, abs=1e-14)
    parts = en.energy_parts(model, st, sdot)
    assert parts.vortex == 0.0 and parts.total == pytest.approx(parts.body + parts.fluid_potential, rel=1e-15)


def test_shape_inertia_is_the_energy_of_pure_shape_change():
    model = MODELS[0]
    for s in (-0.25, 0.0, 0.2):
        assert 0.5 * en.shape_inertia(model, s) == pytest.approx(kinetic_energy(model, s, 0j, 0.0, 1.0), rel=1e-12)


@pytest.mark.parametrize("model", MODELS, ids=IDS)
def test_frozen_shape_energy_is_hamiltonian(model):
    st = wake_state(model, n=5, seed=3)
    assert en.energy(model, st, 0.0) == pytest.approx(hamiltonian(model, st), rel=1e-13)


def _cross_term(dw, sk, gamma, n=80):
    """int_{|sigma| > 1} Re(dw(sigma) conj(dw_v(sigma))) dA (the circle plane, conformally invariant)
    for the flow dw of a body mode and a vortex sk with its image: the image part on a log-polar grid,
    the vortex part in polar coordinates about the vortex (rays to the body and beyond, split at the
    tangent rays, cosine-clustered Gauss-Legendre in the angle)."""
    img = 1.0 / np.conj(sk)
    c = -0.5j * gamma / np.pi
    x, wx = np.polynomial.legendre.leggauss(n)
    X = 14.0
    x, wx = (x + 1) / 2 * X, wx * X / 2
    phi = 2 * np.pi * np.arange(2 * n) / (2 * n)
    S = np.exp(x[:, None] + 1j * phi[None, :])
    image = float(np.sum(wx[:, None] * np.real(dw(S) * np.conj(-c / (S - img))) * np.exp(2 * x)[:, None])
                  * np.pi / n)
    t, wt = np.polynomial.legendre.leggauss(n)
    t, wt = (t + 1) / 2, wt / 2
    R, a0 = abs(sk), float(np.angle(-sk))
    half = math.asin(1 / R)
    u, wu = np.polynomial.legendre.leggauss(n)
    th, wth = (u + 1) / 2 * np.pi, wu * np.pi / 2
    vortex = 0.0
    for lo, hi, hits in ((a0 - half, a0 + half, True), (a0 + half, a0 - half + 2 * np.pi, False)):
        al = lo + (hi - lo) * (1 - np.cos(th)) / 2
        wal = wth * (hi - lo) * np.sin(th) / 2
        for a, wa in zip(al, wal):
            e = np.exp(1j * a)
            b = float(np.real(np.conj(e) * sk))
            root = math.sqrt(max(b * b - (R * R - 1), 0.0))
            segs = [(t * (-b - root), wt * (-b - root)), (-b + root + t / (1 - t), wt / (1 - t) ** 2)] if hits \
                else [(t / (1 - t), wt / (1 - t) ** 2)]
            for rho, w in segs:
                vortex += wa * np.sum(w * np.real(dw(sk + rho * e) * np.conj(c) * e))
    return image, vortex


@pytest.mark.parametrize("mode", ["shape", "u", "omega"])
def test_vortex_flow_is_orthogonal_to_body_flows(mode):
    """No cross term in the fluid energy: the shape-change (and rigid) flows against a vortex + image."""
    model = MODELS[0]
    d = model.data(0.15)
    if mode == "shape":
        dw = lambda s: laurent_eval(d.ws_coeffs, s, True)  # noqa: E731
    else:
        j = 0 if mode == "u" else 2
        dw = lambda s: rigid_potentials(d.shape, s, derivative=True)[j]  # noqa: E731
    for sk in (1.6 * np.exp(2.2j), 1.15 * np.exp(-0.4j)):
        image, vortex = _cross_term(dw, sk, 0.7)
        assert abs(image) > 0.01  # each half is finite ...
        assert abs(image + vortex) < 1e-10 * abs(image)  # ... and they cancel


# ------------------------------------------------------------------------------ the power at an instant
def _rk4(model, st, t, h, rate):
    y = np.concatenate([[st.x0, st.theta, st.camber], st.sigma]).astype(complex)

    def f(tt, yy):
        return state_derivative(model, tt, yy, st.gamma, st.impulse, st.angular_impulse, lambda *_: rate(tt))[0]

    k1 = f(t, y)
    k2 = f(t + h / 2, y + h / 2 * k1)
    k3 = f(t + h / 2, y + h / 2 * k2)
    k4 = f(t + h, y + h * k3)
    y = y + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return st.with_(t=t + h, x0=complex(y[0]), theta=float(y[1].real), camber=float(y[2].real), sigma=y[3:].copy())


@pytest.mark.parametrize("model", MODELS, ids=IDS)
@pytest.mark.parametrize("n_vortices", [0, 4])
def test_power_is_the_rate_of_energy(model, n_vortices):
    """dE/dt by a 4th-order difference of finely integrated states equals P (pressure + suction +
    body), the error falling like h^4; without the edge suction it would not close."""
    A, w, s0, t = 0.15, 5.0, 0.1, 0.3
    rate = lambda tt: A * w * math.cos(w * tt)  # noqa: E731
    st = wake_state(model, camber=s0 + A * math.sin(w * t), n=n_vortices, seed=4) if n_vortices \
        else rest_state(model, camber=s0 + A * math.sin(w * t), theta=0.2, u=0.3, v=-0.1, omega=0.4)
    P = en.shape_power_parts(model, st, rate(t), -A * w * w * math.sin(w * t))

    def E_at(h):
        x, m = st, 20
        for i in range(m):
            x = _rk4(model, x, t + i * h / m, h / m, rate)
        return en.energy(model, x, rate(t + h))

    errs = []
    for h in (8e-3, 4e-3):
        dE = (8 * (E_at(h) - E_at(-h)) - (E_at(2 * h) - E_at(-2 * h))) / (12 * h)
        errs.append(abs(dE - P.power))
    assert errs[1] < 1e-9 * max(1.0, abs(P.power)) * 30
    assert errs[0] / errs[1] > 12  # h^4
    if model.family == "kelly":  # its trailing edge moves with the camber: the suction matters
        assert abs(P.suction * rate(t)) > 1e3 * errs[1]
    else:  # the fixed-a family keeps its trailing point: no suction work on the camber
        assert abs(P.suction) < 1e-12
    assert P.power == pytest.approx(rate(t) * (P.body + P.pressure + P.suction), rel=1e-15)


def test_power_vanishes_for_a_frozen_shape_and_pressure_is_finite_off_the_cusp():
    model = MODELS[0]
    st = wake_state(model, n=3)
    assert en.shape_power(model, st, 0.0, 0.0) == 0.0
    sig = np.exp(1j * np.array([0.3, 1.5, 2.8]))
    assert np.all(np.isfinite(en.boundary_pressure(model, st, 0.5, 0.1, sig)))


def test_edge_suction_vanishes_under_the_kutta_condition():
    model = MODELS[0]
    st = wake_state(model, n=3)
    ctx_rule = foil_setup()[3].rule()
    new, ev = shed(model, st, 0.6, ctx_rule, 0.01)
    assert ev.residual < 1e-10
    assert abs(en.edge_suction_force(model, st, 0.6)) > 1e-4
    assert abs(en.edge_suction_force(model, new, 0.6)) < 1e-18


def test_body_acceleration_is_the_derivative_of_the_velocity_law():
    model = MODELS[0]
    A, w = 0.15, 5.0
    rate = lambda tt: A * w * math.cos(w * tt)  # noqa: E731
    st = wake_state(model, camber=0.1, n=3, seed=5)
    dU, dOm = en.body_acceleration(model, st, rate(0.0), 0.0)

    def V(h):
        x = _rk4(model, st, 0.0, h, rate) if h else st
        r = evaluate(model, x, rate(h))
        return np.array([r.U.real, r.U.imag, r.Omega])

    h = 1e-3
    fd = (8 * (V(h) - V(-h)) - (V(2 * h) - V(-2 * h))) / (12 * h)
    assert np.allclose(fd, [dU.real, dU.imag, dOm], rtol=0, atol=1e-8 * np.max(np.abs(fd)))


@pytest.mark.parametrize("gains", [dict(kp=12.0), dict(kp=12.0, ki=3.0, kd=0.4)], ids=["P", "PID"])
def test_feedback_camber_acceleration_is_the_rate_of_the_law(gains):
    from headway.control.laws import PID

    model = MODELS[0]
    law = PID(gains["kp"], 0.3, 1, gains.get("ki", 0.0), gains.get("kd", 0.0))
    stp = FoilStepper(model, law, 0.9)
    g = law.controller().gains(0.0)
    st = wake_state(model, camber=0.05, n=3, seed=8)
    xi = np.array([0.1])

    def rate(h):
        x, xx = stp.advance(st, xi, g, 0.0, h) if h else (st, xi)
        return stp.state_rate(x, g, h, xx)

    h = 2.5e-4
    fd = (8 * (rate(h) - rate(-h)) - (rate(2 * h) - rate(-2 * h))) / (12 * h)
    acc = en.feedback_camber_acceleration(model, st, rate(0.0), g.kp, ki=g.ki, kd=g.kd,
                                          heading_error=st.theta - 0.3)
    assert acc == pytest.approx(fd, rel=1e-9)


# ------------------------------------------------------------------------------ events
def test_rate_jump_energy_is_the_impulsive_work():
    model = MODELS[0]
    st = wake_state(model, camber=0.1, n=4, seed=6)
    for a, b in ((-3.6, 0.0), (0.0, 2.0), (1.0, -0.5)):
        assert en.rate_jump_energy_change(model, st, a, b) == pytest.approx(
            en.impulsive_shape_work(model, st, a, b), rel=1e-11)


def test_release_energy_change_contains_the_finite_self_energy():
    """The jump is finite; the new vortex's own share is (rho G^2/4 pi) log((|s|^2 - 1)|F'(s)|)."""
    model = MODELS[0]
    st = wake_state(model, n=3)
    new, ev = shed(model, st, 0.6, foil_setup()[3].rule(), 0.01)
    dE = en.release_energy_change(model, st, new, 0.6)
    assert math.isfinite(dE)
    alone = st.with_(sigma=new.sigma[-1:], gamma=new.gamma[-1:], impulse=0j, angular_impulse=0.0)
    s = new.sigma[-1]
    F1 = abs(model.data(st.camber).shape.dmap(s))
    assert en.vortex_energy(model, alone) == pytest.approx(
        ev.gamma**2 / (4 * math.pi) * math.log((abs(s) ** 2 - 1) * F1), rel=1e-13)
    # removing the vortex again (the impulse is kept, so the body velocity returns) undoes the jump
    back, gone = remove_absorbed(new.with_(sigma=np.append(new.sigma[:-1], new.sigma[-1] / abs(new.sigma[-1]))))
    assert len(gone) == 1
    assert en.release_energy_change(model, new, back, 0.6) == pytest.approx(-dE, rel=1e-12)


# ------------------------------------------------------------------------------ budgets along runs
A_OSC, W_OSC = 0.2, 2 * math.pi


def _prescribed_budget(dt, T, vortices):
    """Prescribed camber s = 0.2 sin(2 pi t), no shedding: RK4 with the power integrated on the same stages."""
    model = MODELS[0]
    law = Prescribed(0.0, A_OSC, W_OSC)
    st = wake_state(model, camber=law.value(0.0), n=3, seed=7, u=0.3, v=0.0, omega=0.4) if vortices \
        else rest_state(model, camber=law.value(0.0))
    E0 = en.energy(model, st, law.rate(0.0))
    W, worst, scale = 0.0, 0.0, abs(E0)
    for i in range(int(round(T / dt))):
        t = i * dt
        y = np.concatenate([[st.x0, st.theta, st.camber], st.sigma]).astype(complex)

        def f(tt, yy):  # the stages of this step's st
            x = st.with_(x0=complex(yy[0]), theta=float(yy[1].real), camber=float(yy[2].real), sigma=yy[3:])  # noqa: B023
            dy = state_derivative(model, tt, yy, st.gamma, st.impulse, st.angular_impulse,  # noqa: B023
                                  lambda *_: law.rate(tt))[0]
            return dy, en.shape_power(model, x, law.rate(tt), law.acceleration(tt))

        k1, p1 = f(t, y)
        k2, p2 = f(t + dt / 2, y + dt / 2 * k1)
        k3, p3 = f(t + dt / 2, y + dt / 2 * k2)
        k4, p4 = f(t + dt, y + dt * k3)
        y = y + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        W += dt / 6 * (p1 + 2 * p2 + 2 * p3 + p4)
        st = st.with_(t=t + dt, x0=complex(y[0]), theta=float(y[1].real), camber=law.value(t + dt),
                      sigma=y[3:].copy())
        E = en.energy(model, st, law.rate(t + dt))
        scale = max(scale, abs(E))
        worst = max(worst, abs(E - E0 - W))
    return worst / scale, W


@pytest.mark.parametrize("vortices", [False, True], ids=["from-rest", "moving-with-3-vortices"])
def test_pure_shape_change_budget_closes_fourth_order(vortices):
    """(a) E(t) - E(0) = int P dt along a prescribed camber oscillation, no shedding."""
    errs = [_prescribed_budget(dt, 0.5, vortices)[0] for dt in (0.02, 0.01, 0.005)]
    assert errs[-1] < 2e-8, errs
    assert np.all(np.log2(np.array(errs[:-1]) / np.array(errs[1:])) > 3.7), errs


_GL_X, _GL_W = np.polynomial.legendre.leggauss(3)


class _Budget:
    """An instrumented copy of the foil loop (simulation/foil.py): releases, the library stepper,
    removals; the power integrated over each smooth piece by 3-point Gauss-Legendre on states
    re-run from the start of the step (one stepper call each), the camber limit's entry located
    and its impulsive work booked as an event.  ``fine``: also re-run every step from its start in
    ``fine`` sub-steps, doubled until the step's own budget closes to ``fine_tol`` (relative to
    E(0); at most 1024), and keep that closure and the library step's energy defect against it."""

    def __init__(self, fine=None, fine_tol=1e-9, **kw):
        foil, initial, law, sh, num = foil_setup(**kw)
        self.kw = kw
        self.model = model = foil.model(nodes=num.nodes, shape_method=num.shape_method, blob=sh.blob)
        self.law, self.sh, self.cmax = law, sh, foil.camber_max
        self.stp = FoilStepper(model, law, foil.camber_max, num.integrator)
        self.pres = isinstance(law, Prescribed)
        self.ctl = law.controller() if law.feedback else None
        self.xi = np.zeros(law.n_states)
        assert not law.n_states and not getattr(law, "kd", 0.0)  # camber acceleration below: kp Omega
        camber = law.value(0.0) if self.pres else initial.camber
        st = rest_state(model, theta=initial.theta, camber=camber)
        dt = num.dt
        interval = dt if sh.interval is None else sh.interval
        m_shed, rule = int(round(interval / dt)), sh.rule()
        self.E0 = E0 = en.energy(model, st, self.rate(st, 0.0))
        self.W = self.J_release = self.J_removal = self.J_rate = 0.0
        self.local_closure, self.local_defect, self.substeps = [], [], []
        self.residual, self.E = [], []
        for n in range(int(round(num.t_final / dt))):
            tn, tb = n * dt, (n + 1) * dt
            if sh.enabled and n % m_shed == 0:
                r = self.rate(st, tn)
                new, _ = shed(model, st, r, rule, interval)
                self.J_release += en.release_energy_change(model, st, new, r)
                st = new
            end, W, J = self.piece(st, tn, tb)
            self.W += W
            self.J_rate += J
            if fine:
                E_start = en.energy(model, st, self.rate(st, tn))
                m = fine
                while True:  # re-run the step in m sub-steps, doubling m until it closes
                    x, Wf, Jf = st, 0.0, 0.0
                    for i in range(m):
                        x, w_, j_ = self.piece(x, tn + i * dt / m, tn + (i + 1) * dt / m)
                        Wf, Jf = Wf + w_, Jf + j_
                    Ef = en.energy(model, x, self.rate(x, tb))
                    closure = Ef - E_start - Wf - Jf
                    if abs(closure) < fine_tol * abs(E0) or m >= 1024:
                        break
                    m *= 2
                self.local_closure.append(closure)
                self.substeps.append(m)
                self.local_defect.append(en.energy(model, end, self.rate(end, tb)) - Ef)
            st = end.with_(t=tb)
            after, gone = remove_absorbed(st, sh.removal_tol)
            if gone:
                self.J_removal += en.release_energy_change(model, st, after, self.rate(st, tb))
                st = after
            E = en.energy(model, st, self.rate(st, tb))
            self.E.append(E)
            self.residual.append(E - E0 - self.W - self.J_release - self.J_removal - self.J_rate)
        self.state = st

    def gains(self, t):
        return self.ctl.gains(t) if self.ctl is not None else None

    def rate(self, x, t):
        return self.stp.state_rate(x, self.gains(t), t, self.xi)

    def power(self, x, t):
        r = self.rate(x, t)
        if r == 0.0:
            return 0.0
        acc = self.law.acceleration(t) if self.pres else self.gains(t).kp * evaluate(self.model, x, r).Omega
        return en.shape_power(self.model, x, r, acc)

    def piece(self, st, ta, tb):
        """(state at tb, int P dt, impulsive work at the camber limit) of one stepper call."""
        g, cmax = self.gains(ta), self.cmax
        end, _ = self.stp.advance(st, self.xi, g, ta, tb)
        smooth, J = tb, 0.0
        if not self.pres and g is not None and abs(st.camber) < cmax <= abs(end.camber):
            lo, hi = ta, tb  # where the free step reaches the bound (the stepper's own t_sat)
            for _ in range(60):
                mid = 0.5 * (lo + hi)
                if abs(self.stp.advance(st, self.xi, g, ta, mid)[0].camber) < cmax:
                    lo = mid
                else:
                    hi = mid
            smooth = lo
            x = self.stp.advance(st, self.xi, g, ta, smooth)[0]
            J = en.rate_jump_energy_change(self.model, x, self.rate(x, smooth), 0.0)
        h = smooth - ta
        W = 0.0
        if h > 0 and (self.rate(st, ta) != 0.0 or self.rate(end, tb) != 0.0):
            for c, w in zip((_GL_X + 1) / 2, _GL_W / 2):
                W += h * w * self.power(self.stp.advance(st, self.xi, g, ta, ta + c * h)[0], ta + c * h)
        return end, W, J


RUN_B = dict(kp=12.0, heading=0.3, t_final=0.5, dt=0.01, output_dt=0.01)


def test_closed_loop_budget_with_shedding():
    """(b) The Fig. 2 start (kp = 12, heading 0.3, dt = interval = 0.01, T = 0.5): camber limit at
    t = 0.087, 50 releases, 1 impulsive stop.  Every step, re-run finely from its start, closes to
    1e-9 of E(0); the run's own residual (per mille of E) is the energy error of its RK4 steps,
    most of it made in the step after the strong release (Gamma = -1.49) that follows the stop."""
    b = _Budget(fine=16, **RUN_B)
    ref = simulate_foil(**RUN_B).final_state
    assert abs(b.state.x0 - ref.x0) < 1e-12 and np.max(np.abs(b.state.sigma - ref.sigma)) < 1e-9
    assert b.J_rate < -3.0  # the impulsive stop at the camber limit takes 3.27 out
    assert np.max(np.abs(b.local_closure)) < 1e-9 * abs(b.E0)
    assert max(b.substeps) < 1024  # converged before the cap
    worst = int(np.argmax(np.abs(b.local_defect)))
    assert worst == 9 and b.substeps[worst] == max(b.substeps)
    scale = max(np.max(np.abs(b.E)), abs(b.E0))
    assert 1e-4 < abs(b.residual[-1]) / scale < 1e-2
    assert abs(b.local_defect[worst]) > 0.5 * np.max(np.abs(b.residual))


def test_flapping_budget_with_shedding_converges():
    """(c) Prescribed flapping with shedding every 0.01: the residual falls with the time step at a
    fixed release schedule (integrator error, approaching 4th order)."""
    res = []
    for dt in (0.005, 0.0025):
        b = _Budget(law="prescribed", amplitude=0.2, frequency=2 * math.pi, t_final=0.3, dt=dt,
                    shedding_interval=0.01, output_dt=0.01)
        res.append(np.max(np.abs(b.residual)) / max(np.max(np.abs(b.E)), abs(b.E0)))
    assert res[-1] < 5e-5, res
    assert res[0] / res[1] > 12, res


# ------------------------------------------------------------------------------ the run's opt-in budget
def _run_budget(**kw):
    """A run with ``energy_budget`` and its residual relative to the energy scale max |E|."""
    r = simulate_foil(energy_budget=True, **kw)
    assert r.status == "completed", r.reason
    s = r.series
    scale = np.max(np.abs(s["energy"]))
    return r, float(np.max(np.abs(s["energy_residual"])) / scale)


def test_energy_budget_is_off_by_default_and_refused_outside_the_ideal_model():
    from headway.simulation.foil import ENERGY_VARIABLES, FoilNumerics
    from headway.validation import ParameterError

    r = simulate_foil(kp=12.0, heading=0.3, t_final=0.05, dt=0.01, output_dt=0.01)
    assert not set(ENERGY_VARIABLES) & set(r.series) and np.all(np.isnan(r.series["energy"][1:]))
    assert FoilNumerics().energy_budget is False
    with pytest.raises(ParameterError, match="energy_budget"):
        FoilNumerics(energy_budget=1)
    with pytest.raises(ParameterError, match="numerics.energy_budget"):
        simulate_foil(kp=12.0, t_final=0.05, dt=0.01, output_dt=0.01, energy_budget=True, drag_coefficient=0.5)
    with pytest.raises(ParameterError, match="numerics.energy_budget"):
        simulate_foil(kp=12.0, t_final=0.05, dt=0.01, output_dt=0.01, energy_budget=True, blob=0.05)
    on = simulate_foil(kp=12.0, heading=0.3, t_final=0.05, dt=0.01, output_dt=0.01, energy_budget=True)
    assert np.all(np.isfinite(on.series["energy"])) and set(ENERGY_VARIABLES) <= set(on.series)
    for key in r.series:  # the option only adds outputs: the motion is the same
        if key != "energy":
            assert np.array_equal(r.series[key], on.series[key], equal_nan=True), key


def test_run_budget_prescribed_camber_without_shedding():
    """(a) dE/dt = P along a prescribed oscillation from rest, no wake: RK4 error only."""
    r, res = _run_budget(law="prescribed", amplitude=0.2, frequency=6.0, t_final=0.5, dt=0.01, output_dt=0.01,
                         shedding=False)
    s = r.series
    assert res < 1e-6, res  # 8.4e-8 measured
    assert np.all(s["release_energy"] == 0.0) and np.all(s["impulsive_work"] == 0.0)
    assert abs(s["shape_work"][-1]) > 1e-3  # the actuator did work (and took it back)


def test_run_budget_closed_loop_before_the_limit_converges():
    """(b) Fig. 2 start with a release every 0.01 up to t = 0.08 (before the camber limit):
    residual 2.5e-3 at dt = 0.01, 1.3e-4 at 0.005, 5.0e-6 at 0.0025 (of max E)."""
    _, res = _run_budget(kp=12.0, heading=0.3, t_final=0.08, dt=0.0025, shedding_interval=0.01, output_dt=0.01)
    assert res < 1e-4, res


def test_run_budget_matches_the_instrumented_loop():
    """(b) The whole Fig. 2 start at dt = interval = 0.01 (T = 0.5): the run's own sums agree with the
    instrumented copy of the loop above (Gauss-Legendre power on re-run states, its own t_sat), and
    the residual is the per-mille RK4 error made just after the strong release that follows the stop."""
    b = _Budget(**RUN_B)
    r = simulate_foil(energy_budget=True, **RUN_B)
    s = r.series
    assert s["release_energy"][-1] == pytest.approx(b.J_release + b.J_removal, rel=1e-9)
    assert s["impulsive_work"][-1] == pytest.approx(b.J_rate, rel=1e-9) and b.J_rate < -3.0
    assert s["energy"][-1] == pytest.approx(b.E[-1], rel=1e-12)
    # two 4th-order quadratures of the power along slightly different discrete paths (0.98383 with the
    # RK stages, 0.98219 by Gauss-Legendre on re-run states; 0.98594 in the dt -> 0 limit): the
    # stage-integrated work closes the budget better (residual 2.4e-3 against 4.1e-3)
    assert s["shape_work"][-1] == pytest.approx(b.W, rel=5e-3)
    assert abs(s["energy_residual"][-1]) < abs(b.residual[-1])
    scale = np.max(np.abs(s["energy"]))
    assert 1e-4 < abs(s["energy_residual"][-1]) / scale < 1e-2


def test_run_budget_through_the_impulsive_stop_converges():
    """(b) The Fig. 2 start through the camber limit (t_sat = 0.087, impulsive work -3.27) and the
    strong release after it, releases every 0.01: residual 4.5e-3 (dt = 0.0025), 7.1e-4 (0.01/16),
    7.2e-5 (0.01/32), 1.8e-6 (0.01/64)."""
    r, res = _run_budget(kp=12.0, heading=0.3, t_final=0.1, dt=0.01 / 32, shedding_interval=0.01, output_dt=0.01)
    assert r.series["impulsive_work"][-1] < -3.0
    assert res < 1e-4, res


def test_run_budget_heading_step():
    """(c) A turn: heading 0.3 -> -0.3 at t = 0.05 (kp = 12; the rate jump at the schedule step is
    booked as impulsive work, +0.748), releases every 0.01: residual 1.6e-2 (dt = 0.005), 4.8e-3
    (0.0025), 5.7e-4 (0.00125), 2.0e-5 (0.000625), 7.7e-7 (0.0003125)."""
    r, res = _run_budget(kp=12.0, heading=[[0.0, 0.3], [0.05, -0.3]], t_final=0.07, dt=0.000625,
                         shedding_interval=0.01, output_dt=0.01)
    assert r.series["impulsive_work"][-1] == pytest.approx(0.748, abs=2e-3)
    assert res < 1e-4, res


def test_run_budget_gait():
    """(c) The Gait law (the reference's own rate enters s''): residual 4.7e-5 at dt = 0.005, 1.6e-6
    at 0.0025."""
    r, res = _run_budget(law="gait", kp=8.0, heading=0.0, amplitude=0.2, frequency=12.0, t_final=0.2, dt=0.005,
                         shedding_interval=0.01, output_dt=0.01)
    assert res < 1e-4, res
    assert r.series["shape_work"][-1] > 0.4


def test_substeps_are_a_finer_integration_on_the_same_release_grid():
    # dt with two sub-steps and dt/2 with releases every dt are the same integration (up to the
    # camber limit, t = 0.09, after which a vortex reaches the body: removals are on the dt grid)
    from headway.simulation.foil import simulate_foil

    a = simulate_foil(t_final=0.08, dt=0.01, shedding_interval=0.01, output_dt=0.01, substeps=2)
    b = simulate_foil(t_final=0.08, dt=0.005, shedding_interval=0.01, output_dt=0.01)
    assert a.attrs["substeps"] == 2 and len(a.t) == len(b.t)
    for k in ("theta", "camber", "speed", "x", "bound_circulation"):
        assert np.allclose(a[k], b[k], rtol=1e-9, atol=1e-11), k


def test_substeps_close_the_budget_after_the_strong_release_at_the_limit():
    # the Fig. 2 start through the camber limit (t = 0.09): the step after the strong release
    # needs sub-steps (docs/foil.md); 16 of them cut the residual several-fold
    from headway.simulation.foil import simulate_foil

    kw = dict(t_final=0.1, dt=0.01, shedding_interval=0.01, output_dt=0.01, energy_budget=True)
    rel = [np.abs(r["energy_residual"]).max() / np.abs(r["energy"]).max()
           for r in (simulate_foil(**kw), simulate_foil(**kw, substeps=16))]
    assert rel[1] < rel[0] / 4, rel


@pytest.mark.slow
def test_fig2_budget_closes_to_1e_4_of_the_energy_scale_with_substeps():
    # The default Fig. 2 run (dt = release interval = 0.005, convective placement) through its turn
    # to theta_d = 0.3 and beyond it, the camber limit and 400 releases. A new vortex moves on the time scale of
    # a fraction of the release interval (the placement puts it where vorticity convects in half an
    # interval), so one RK4 step per interval leaves a residual of about 1 % of E(0+) whatever dt is;
    # eight sub-steps close the budget to 1e-4 of it (docs/foil.md, "Energy budget").
    from headway.simulation.foil import simulate_foil

    coarse = simulate_foil(t_final=2.0, energy_budget=True)
    fine = simulate_foil(t_final=2.0, energy_budget=True, substeps=8)
    E0 = fine["energy"][0]
    assert np.isclose(coarse["energy"][0], E0, rtol=1e-12)  # the same energy scale, E(0+)
    assert fine["theta"].max() > 0.3  # the turn is in the run
    worst = np.abs(fine["energy_residual"]).max() / E0
    assert worst < 1e-4, worst
    assert np.abs(coarse["energy_residual"]).max() / E0 > 30 * worst  # the sub-steps did it

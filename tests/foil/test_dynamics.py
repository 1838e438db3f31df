"""Dynamics between events: velocity law, vortex velocities, invariants, the circle limit."""

import math

import numpy as np
import pytest

from headway.models.foil.dynamics import (
    FoilModel,
    body_velocity_of,
    evaluate,
    hamiltonian,
    independent_impulse,
    kinetic_energy,
    lab_vortex_positions,
    rest_state,
    state_derivative,
)
from headway.models.foil.impulse import impulse_to_lab, inertia_matrix, kelvin_impulse, sheet_impulse
from headway.models.foil.potential import vortex_circle_rates, vortex_velocities

MODELS = [FoilModel(), FoilModel(family="fixed-a")]


def wake_state(model, camber=0.1, n=3, seed=0):
    rng = np.random.default_rng(seed)
    st = rest_state(model, camber=camber, theta=-0.3, x0=1.0 + 0.5j, u=0.2, v=0.1, omega=-0.2)
    sigma = (1.3 + 1.5 * rng.random(n)) * np.exp(2j * np.pi * rng.random(n))
    return st.with_(sigma=sigma, gamma=rng.normal(scale=0.2, size=n), ids=np.arange(n), n_shed=n)


def test_rest_state_reproduces_initial_velocity():
    model = MODELS[0]
    st = rest_state(model, camber=0.1, theta=0.4, x0=2 - 1j, u=0.3, v=-0.2, omega=0.5)
    r = evaluate(model, st, 0.0)
    assert abs(r.U - (0.3 - 0.2j)) < 1e-14 and abs(r.Omega - 0.5) < 1e-14
    assert rest_state(model).impulse == 0 and rest_state(model).angular_impulse == 0


@pytest.mark.parametrize("model", MODELS, ids=["kelly", "fixed-a"])
def test_vortex_velocities_match_building_blocks(model):
    """Compiled-kernel path against the numpy building blocks (vortex_velocities, vortex_circle_rates)."""
    st = wake_state(model, n=7)
    sdot = 0.6
    r = evaluate(model, st, sdot)
    shape = model.data(st.camber).shape
    q = vortex_velocities(shape, r.U, r.Omega, sdot, st.sigma, st.gamma)
    rates = vortex_circle_rates(shape, st.sigma, q, r.U, r.Omega, sdot)
    assert np.max(np.abs(r.q - q)) < 1e-12
    assert np.max(np.abs(r.dsigma - rates)) < 1e-12


@pytest.mark.parametrize("model", MODELS, ids=["kelly", "fixed-a"])
@pytest.mark.parametrize("sdot", [0.0, 0.9])
def test_independent_impulse_matches_velocity_law(model, sdot):
    """Dipole + Saffman/Kirchhoff recomputation equals the impulse the velocity law conserves."""
    st = wake_state(model, n=4, seed=1)
    r = evaluate(model, st, sdot)
    P, L = independent_impulse(model, st, r.U, r.Omega, sdot)
    assert abs(P - st.impulse) < 1e-10
    assert abs(L - st.angular_impulse) < 1e-10
    # and the assembled Kelvin impulse agrees too (body axes -> lab)
    Pk, Lk = kelvin_impulse(model.data(st.camber).shape, r.U, r.Omega, sdot, st.sigma, st.gamma)
    Pl, Ll = impulse_to_lab(Pk, Lk, st.x0, st.theta)
    assert abs(Pl - st.impulse) < 1e-12 and abs(Ll - st.angular_impulse) < 1e-12


def test_angular_impulse_check_agrees_with_sheet_impulse_for_rigid_motion():
    model = MODELS[0]
    st = wake_state(model, n=3, seed=2)
    r = evaluate(model, st, 0.0)
    Pb, Lb = sheet_impulse(model.data(st.camber).shape, r.U, r.Omega, st.sigma, st.gamma)
    P, L = impulse_to_lab(Pb, Lb, st.x0, st.theta)
    Pi, Li = independent_impulse(model, st, r.U, r.Omega, 0.0)
    assert abs(P - Pi) < 1e-8 and abs(L - Li) < 1e-8


def test_kinetic_energy_of_rigid_motion_is_quadratic_form():
    model = MODELS[0]
    V = np.array([0.3, -0.4, 0.7])
    M = inertia_matrix(model.data(0.2).shape)
    E = kinetic_energy(model, 0.2, complex(V[0], V[1]), V[2], 0.0)
    assert E == pytest.approx(0.5 * V @ M @ V, rel=1e-12)
    # with shape change the fluid part is positive and adds to the rigid part
    assert kinetic_energy(model, 0.2, 0j, 0.0, 1.0) > 0


def rk4(model, st, dt, n_steps):
    """Plain RK4 on the packed state, frozen shape (reference integrator for the invariants)."""
    y = np.concatenate([[st.x0, st.theta, st.camber], st.sigma]).astype(complex)

    def f(yy):
        return state_derivative(model, 0.0, yy, st.gamma, st.impulse, st.angular_impulse,
                                lambda t, th, s: 0.0)[0]

    for _ in range(n_steps):
        k1 = f(y)
        k2 = f(y + dt / 2 * k1)
        k3 = f(y + dt / 2 * k2)
        k4 = f(y + dt * k3)
        y = y + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return st.with_(x0=complex(y[0]), theta=float(y[1].real), sigma=y[3:].copy())


def test_energy_and_impulse_conserved_free_foil_with_vortices_fourth_order():
    """Frozen shape, no shedding, three free vortices: H conserved, error ~ dt^4."""
    model = MODELS[0]
    st = rest_state(model, camber=0.15, u=0.3, v=0.1, omega=0.2)
    sT = model.data(0.15).sigma_T
    st = st.with_(sigma=np.array([-2.0 * sT * np.exp(0.3j), 2.2j, 1.8 * sT * np.exp(-0.8j)]),
                  gamma=np.array([0.3, -0.25, 0.2]), ids=np.arange(3))
    H0 = hamiltonian(model, st)
    T = 1.0
    errors = []
    for n in (10, 20, 40):
        end = rk4(model, st, T / n, n)
        errors.append(abs(hamiltonian(model, end) - H0))
        r = evaluate(model, end, 0.0)
        P, L = independent_impulse(model, end, r.U, r.Omega, 0.0)
        assert abs(P - st.impulse) < 1e-10 and abs(L - st.angular_impulse) < 1e-10
    assert errors[-1] < 1e-6 * abs(H0)
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(orders > 3.5), (errors, orders)
    # the flow really moved
    assert abs(end.x0 - st.x0) > 0.1


def test_circle_limit_free_cylinder_and_vortex():
    """Free equal-density cylinder + one vortex, zero impulse (Shashikanth et al. 2002 setting).

    The vortex keeps its distance R from the centre and turns about it at the rate
    omega = -[Gamma/(2 pi (R - r^2/R)) + v_b (1 + r^2/R^2)]/R with body speed
    v_b = Gamma (R - r^2/R)/(2 pi r^2), from the image and the translating-cylinder dipole.
    """
    r_c, R, G = 1.0, 1.7, 0.8
    model = FoilModel(family="circle", r_c=r_c)
    st = rest_state(model).with_(sigma=np.array([R / r_c + 0j]), gamma=np.array([G]), ids=np.array([0]))
    vb = G * (R - r_c**2 / R) / (2 * np.pi * r_c**2)
    rate = -(G / (2 * np.pi * (R - r_c**2 / R)) + vb * (1 + r_c**2 / R**2)) / R
    T, n = 2.0, 200
    end = rk4(model, st, T / n, n)
    z = lab_vortex_positions(model, end)[0] - end.x0  # centre of the circle is Z = 0
    assert abs(abs(z) - R) < 1e-9
    assert np.angle(z) == pytest.approx(rate * T, abs=1e-9)
    # body velocity: perpendicular to the vortex direction, of size v_b
    r = evaluate(model, st, 0.0)
    assert abs(r.U - 1j * vb) < 1e-12
    # total linear impulse stays zero: 2 pi r^2 V_lab + Gamma p_lab
    P, _ = independent_impulse(model, end, *body_velocity_of(model, end.x0, end.theta, end.camber, end.sigma,
                                                             end.gamma, 0j, 0.0, 0.0), 0.0)
    assert abs(P) < 1e-10


def test_rigid_body_without_vortices_is_kirchhoff():
    """No vortices, frozen shape: the impulse is constant in the lab and the energy is constant."""
    model = MODELS[1]
    st = rest_state(model, camber=0.1, u=0.5, v=0.2, omega=0.4)
    E0 = kinetic_energy(model, 0.1, *body_velocity_of(model, st.x0, st.theta, 0.1, st.sigma, st.gamma,
                                                       st.impulse, st.angular_impulse, 0.0))
    end = rk4(model, st, 0.01, 300)
    U, Om = body_velocity_of(model, end.x0, end.theta, 0.1, end.sigma, end.gamma, end.impulse,
                             end.angular_impulse, 0.0)
    assert kinetic_energy(model, 0.1, U, Om) == pytest.approx(E0, rel=1e-9)
    assert not math.isclose(end.theta, st.theta)

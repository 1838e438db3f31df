"""Complex potentials: boundary conditions, closed forms vs FFT, vortices, Kutta."""

import numpy as np
import pytest

from headway.models.foil.geometry import JoukowskiShape, fixed_a_family, kelly_family
from headway.models.foil.potential import (
    complex_potential,
    kelly_shape_coefficients,
    kutta_circulation,
    kutta_joukowski_force,
    laurent_eval,
    potential_coefficients,
    potential_derivative,
    rigid_potentials,
    shape_potential,
    steady_potential_derivative,
    velocity_field,
    vortex_circle_rates,
    vortex_sum,
    vortex_velocities,
)

SHAPES = {
    "kelly0": lambda: kelly_family(0.0),
    "kelly02": lambda: kelly_family(0.2),
    "kelly_neg03": lambda: kelly_family(-0.3),
    "fixed_a025": lambda: fixed_a_family(0.25),
}


@pytest.fixture(params=sorted(SHAPES))
def shape(request):
    return SHAPES[request.param]()


def off_grid_boundary(m=37, seed=3):
    rng = np.random.default_rng(seed)
    return np.exp(2j * np.pi * rng.random(m))


def test_rigid_closed_forms_match_fft_route(shape):
    c = potential_coefficients(shape, 256)
    sigma = np.array([1.0, 1.1j, -1.05 - 0.2j, 2.0 * np.exp(0.7j)])
    for deriv in (False, True):
        np.testing.assert_allclose(
            rigid_potentials(shape, sigma, deriv), laurent_eval(c[:3], sigma, deriv), atol=1e-13
        )


def test_no_penetration_off_grid(shape):
    """d psi/d phi = Im(i sigma W') equals the body's normal velocity times |dZ/dphi|."""
    sigma = off_grid_boundary()
    Z = shape.map(sigma)
    Zphi = 1j * sigma * shape.dmap(sigma)
    flux = lambda dw: np.imag(1j * sigma * dw)  # noqa: E731
    body = {0: 1.0 + 0j, 1: 1j + 0 * Z, 2: 1j * Z}
    dw = rigid_potentials(shape, sigma, derivative=True)
    for j, Vb in body.items():
        np.testing.assert_allclose(flux(dw[j]), np.imag(np.conj(Vb) * Zphi), atol=1e-12)
    expected = np.imag(np.conj(shape.dmap_ds(sigma)) * Zphi)
    np.testing.assert_allclose(flux(shape_potential(shape, sigma, True)), expected, atol=1e-11)


def test_kelly_closed_form_shape_potential_matches_fft():
    for c in (0.0, 0.1, -0.25, 0.35):
        s = kelly_family(c, r_c=1.3, k=0.6)
        sigma = np.concatenate([off_grid_boundary(), 1.7 * np.exp(1j * np.linspace(0, 6, 9))])
        for deriv in (False, True):
            closed = shape_potential(s, sigma, deriv, method="closed")
            fft = shape_potential(s, sigma, deriv, method="fft")
            np.testing.assert_allclose(closed, fft, atol=1e-12)
        assert np.isfinite(kelly_shape_coefficients(s)).all()


def test_closed_form_shape_potential_refuses_other_families():
    with pytest.raises(ValueError, match="dr_c"):
        shape_potential(fixed_a_family(0.2), 1.5, method="closed")
    bad = JoukowskiShape(1.0, 0.15, -0.85, dzeta_c=1.0, da=0.0)  # moves the cusp off the circle
    with pytest.raises(ValueError, match="cusp"):
        kelly_shape_coefficients(bad)
    with pytest.raises(ValueError, match="area"):
        shape_potential(bad, 1.5)


def test_vortex_image_gives_no_normal_flux_and_bound_circulation():
    s = kelly_family(0.15)
    vs = np.array([1.4 + 0.3j, -0.5 - 1.6j, 2.5j])
    g = np.array([0.7, -1.3, 0.4])
    sigma = off_grid_boundary()
    dw = vortex_sum(sigma, vs, g)
    np.testing.assert_allclose(np.imag(1j * sigma * dw), 0.0, atol=1e-13)

    def circulation(radius, **kw):
        t = radius * np.exp(2j * np.pi * np.arange(512) / 512)
        dW = potential_derivative(s, t, vortex_sigma=vs, gammas=g, **kw)
        return np.real(2 * np.pi * np.mean(dW * 1j * t))

    assert circulation(1.05) == pytest.approx(-g.sum(), abs=1e-10)
    assert circulation(1.05, U=0.3 - 1j, Omega=0.7, camber_rate=2.0) == pytest.approx(-g.sum(), abs=1e-10)
    assert circulation(4.0) == pytest.approx(0.0, abs=1e-10)


def test_vortex_sum_matches_explicit_loop():
    rng = np.random.default_rng(5)
    src = (1.2 + rng.random(7)) * np.exp(2j * np.pi * rng.random(7))
    g = rng.normal(size=7)
    tgt = np.concatenate([src, [3.0 + 1j]])
    out = vortex_sum(tgt, src, g)
    for i, t in enumerate(tgt):
        ref = 0
        for sj, gj in zip(src, g):
            if t != sj:
                ref += -1j * gj / (2 * np.pi) / (t - sj)
            ref -= -1j * gj / (2 * np.pi) / (t - 1 / np.conj(sj))
        assert out[i] == pytest.approx(ref, abs=1e-14)


@pytest.mark.parametrize("R", [1.2, 2.0, 3.5])
def test_vortex_orbits_fixed_cylinder_at_known_angular_speed(R):
    """Circle r_c, vortex Gamma at distance R, image -Gamma at r_c^2/R, bound circulation -Gamma.

    Only the image acts: speed Gamma/(2 pi (R - r_c^2/R)), clockwise for Gamma > 0,
    so d(alpha)/dt = -Gamma / (2 pi (R^2 - r_c^2)).
    """
    r_c, gam = 1.3, 0.8
    cyl = JoukowskiShape(r_c, 0.0, 0.0)
    alpha = 0.9
    sig = (R / r_c) * np.exp(1j * alpha)
    q = vortex_velocities(cyl, 0.0, 0.0, 0.0, [sig], [gam])[0]
    Zk = cyl.map(sig)
    omega = np.imag(np.conj(Zk) * q) / abs(Zk) ** 2
    assert omega == pytest.approx(-gam / (2 * np.pi * (R**2 - r_c**2)), rel=1e-13)
    assert np.real(np.conj(Zk) * q) == pytest.approx(0.0, abs=1e-14)  # no radial motion


def test_routh_corrected_velocity_is_the_regular_part_in_the_physical_plane():
    """Mean of dW/dZ - Gamma/(2 pi i (Z - Z_k)) over a small physical circle = q_k (mean value)."""
    s = kelly_family(0.2)
    vs = np.array([1.15 * np.exp(2.6j), 1.8 - 0.9j])  # the first near the trailing edge
    g = np.array([0.9, -0.4])
    U, Om, sd = 0.4 + 0.2j, -0.6, 1.1
    q = vortex_velocities(s, U, Om, sd, vs, g)
    for k in range(2):
        Zk = s.map(vs[k])
        eps = 1e-3
        Zr = Zk + eps * np.exp(2j * np.pi * np.arange(64) / 64)
        sig = s.inverse(Zr)
        dWdZ = potential_derivative(s, sig, U, Om, sd, vs, g) / s.dmap(sig)
        regular = dWdZ - g[k] / (2j * np.pi * (Zr - Zk))
        assert np.conj(np.mean(regular)) == pytest.approx(q[k], abs=1e-9)


def test_velocity_field_is_the_derivative_of_the_potential_in_the_lab():
    s = fixed_a_family(-0.2)
    vs, g = np.array([1.6 + 0.6j]), np.array([0.5])
    U, Om, sd = -0.3 + 0.8j, 0.4, -0.7
    x0, th = 2.0 - 1.0j, 0.6
    z = np.array([x0 + 3.0, x0 - 2.5 + 1.5j, x0 + 0.5 - 2.0j])
    v_lab = velocity_field(s, z, U, Om, sd, vs, g, x0=x0, theta=th)
    h = 1e-5
    rot = np.exp(1j * th)

    def W_lab(zz):
        return complex_potential(s, s.inverse((zz - x0) / rot), U, Om, sd, vs, g)

    dWdz = (W_lab(z + h) - W_lab(z - h)) / (2 * h)  # W is unchanged by the rotation; d/dz = d/dZ / rot
    np.testing.assert_allclose(v_lab, np.conj(dWdz), atol=1e-7)
    v_body = velocity_field(s, (z - x0) / rot, U, Om, sd, vs, g, frame="body")
    np.testing.assert_allclose(v_lab, rot * v_body, atol=1e-13)
    thick = kelly_family(0.1)
    inside = x0 + rot * thick.centroid()
    assert np.isnan(velocity_field(thick, [inside], U, Om, x0=x0, theta=th)[0])  # NaN in the body
    assert abs(velocity_field(s, [1e4], U, Om, sd, vs, g, frame="body")[0]) < 1e-6


def test_circle_plane_rates_reproduce_the_body_relative_velocity():
    c, sd, dt = 0.1, 0.8, 1e-6
    s = kelly_family(c)
    vs = np.array([1.5 + 0.5j, -0.4 + 1.4j])
    q = np.array([0.3 - 0.1j, -0.2 + 0.5j])
    U, Om = 0.5 + 0.1j, 0.3
    rate = vortex_circle_rates(s, vs, q, U, Om, sd)
    Z_new = kelly_family(c + sd * dt).map(vs + rate * dt)
    Z_old = kelly_family(c - sd * dt).map(vs - rate * dt)
    rel = q - (U + 1j * Om * s.map(vs))
    np.testing.assert_allclose((Z_new - Z_old) / (2 * dt), rel, atol=1e-7)


@pytest.mark.parametrize("camber,alpha", [(0.0, 0.1), (0.2, 0.0), (-0.15, 0.25), (0.3, -0.2)])
def test_kutta_circulation_and_lift_of_a_joukowski_foil(camber, alpha):
    s = kelly_family(camber)
    speed = 1.7
    stream = -speed * np.exp(-1j * alpha)  # from leading to trailing edge, angle of attack alpha
    gam = kutta_circulation(s, stream)
    beta = np.angle(-s.sigma_T)
    assert gam == pytest.approx(4 * np.pi * speed * s.r_c * np.sin(alpha + beta), rel=1e-12, abs=1e-13)
    assert abs(steady_potential_derivative(s, s.sigma_T, stream, gam)) < 1e-12  # finite velocity at the TE
    # Blasius: F_x - i F_y = (i rho/2) oint (dW/dZ)^2 dZ, on a circle around the body
    rho = 1.3
    t = 1.4 * np.exp(2j * np.pi * np.arange(512) / 512)
    dW = steady_potential_derivative(s, t, stream, gam)
    blasius = 0.5j * rho * 2 * np.pi * np.mean(dW**2 / s.dmap(t) * 1j * t)
    force = kutta_joukowski_force(stream, gam, rho=rho)
    assert np.conj(blasius) == pytest.approx(force, abs=1e-10)
    if camber + alpha > 0:
        assert force.imag > 0  # lift upward for positive camber / incidence


def test_kutta_circulation_of_a_flat_plate():
    plate = JoukowskiShape(1.0, 0.0, -1.0)  # plate of half-length 2 on the real axis
    gam = kutta_circulation(plate, -np.exp(-0.2j))
    assert gam == pytest.approx(np.pi * 4.0 * np.sin(0.2), rel=1e-12)  # pi U chord sin(alpha)

"""Added mass, inertia, shape and vortex impulses, the velocity law (star) and its checks."""

import numpy as np
import pytest

from headway.models.foil.geometry import JoukowskiShape, circle_nodes, fixed_a_family, kelly_family
from headway.models.foil.impulse import (
    added_mass,
    body_inertia,
    body_shape_momentum,
    body_velocity,
    boundary_impulse,
    dipole_impulse,
    fluid_shape_impulse,
    harmonic_extension,
    impulse_to_body,
    impulse_to_lab,
    inertia_matrix,
    kelly_inertia_matrix,
    kelvin_impulse,
    shape_impulse,
    sheet_impulse,
    vortex_unit_impulses,
)
from headway.models.foil.potential import kelly_shape_coefficients, potential_derivative, rigid_potentials

FAMILIES = {"kelly": kelly_family, "fixed_a": fixed_a_family}


@pytest.mark.parametrize("r_c,a,rho", [(1.0, 0.6, 1.0), (2.0, -1.1, 0.7), (1.0, 0.0, 1.0)])
def test_ellipse_added_masses(r_c, a, rho):
    e = JoukowskiShape(r_c, 0.0, a)
    A, B = r_c + a * a / r_c, r_c - a * a / r_c
    Ma = added_mass(e, rho=rho)
    expected = np.diag([np.pi * rho * B**2, np.pi * rho * A**2, np.pi * rho * (A**2 - B**2) ** 2 / 8])
    np.testing.assert_allclose(Ma, expected, atol=1e-12)


def test_flat_plate_limit():
    c = 2.0  # half-length: r_c = |a| = c/2, zeta_c = 0
    plate = JoukowskiShape(c / 2, 0.0, -c / 2)
    Ma = added_mass(plate)
    np.testing.assert_allclose(Ma, np.diag([0.0, np.pi * c**2, np.pi * c**4 / 8]), atol=1e-12)
    assert plate.area == pytest.approx(0.0, abs=1e-14)
    np.testing.assert_allclose(body_inertia(plate), 0.0, atol=1e-12)


@pytest.mark.parametrize("camber", [0.0, 0.1, -0.25, 0.4])
def test_total_inertia_equals_kelly_closed_form(camber):
    s = kelly_family(camber)
    M = inertia_matrix(s, rho=1.7)
    np.testing.assert_allclose(M, kelly_inertia_matrix(s, rho=1.7), atol=1e-12)
    np.testing.assert_allclose(M, M.T, atol=0)
    assert np.all(np.linalg.eigvalsh(M) > 0)


@pytest.mark.parametrize("family", sorted(FAMILIES))
def test_raw_kirchhoff_matrix_is_symmetric(family):
    s = FAMILIES[family](0.23)
    nodes = circle_nodes(256)
    raw = boundary_impulse(s, np.real(rigid_potentials(s, nodes))).T
    np.testing.assert_allclose(raw, raw.T, atol=1e-12)
    M = inertia_matrix(s)
    assert np.all(np.linalg.eigvalsh(M) > 0)


def test_body_inertia_about_centroid_is_diagonal():
    s = fixed_a_family(0.3)
    Zc = s.centroid()
    Mc = body_inertia(s, rho=2.0, about=Zc)
    m = s.mass(2.0)
    Jc = s.polar_moment(2.0) - m * abs(Zc) ** 2  # parallel-axis theorem
    np.testing.assert_allclose(Mc, np.diag([m, m, Jc]), atol=1e-12)


def test_shift_inertia_matches_impulse_about_another_point():
    s = kelly_family(0.2)
    Zp = 0.7 - 0.3j
    rng = np.random.default_rng(2)
    U, Om = complex(*rng.normal(size=2)), rng.normal()
    P, L = kelvin_impulse(s, U, Om)
    Up = U + 1j * Om * Zp  # velocity of the point Z_p
    Vp = np.array([Up.real, Up.imag, Om])
    Ip = inertia_matrix(s, about=Zp) @ Vp
    assert complex(Ip[0], Ip[1]) == pytest.approx(P, abs=1e-12)
    assert Ip[2] == pytest.approx(L - np.imag(np.conj(Zp) * P), abs=1e-12)


def kl_fluid_shape_impulse(s):
    """Kelly-lab closed form of the fluid shape-change impulse (thesis eq. 8.13 as cited; r_c = 1)."""
    A1, A2, A3 = kelly_shape_coefficients(s)
    zc, zb, a, k, r2 = s.zeta_c, np.conj(s.zeta_c), s.a, s.k, s.r_c**2
    lin = -np.pi * (A1 - a**2 / r2 * np.conj(A1) + A2 - r2 * k**2 / a**2 * np.conj(A2))
    lin += -np.pi * (A3 * zc - np.conj(A3) * k * zb)
    ang = np.real(
        2j * np.pi * (1 + k**2) * zb * A1
        + 2j * np.pi * (k**3 * r2 * zb / a**2 + zb - k * zc) * A2
        + 2j * np.pi / r2 * (k**2 * zc * (2 * r2 - zc * zb) - a**2 * zb) * np.conj(A1)
        + 4j * np.pi * r2 * zc * k**3 / a**2 * np.conj(A2)
    ) / 2
    ang += np.real(2j * np.pi * zc * zb * A3 + 2j * np.pi * zc * zb * k**2 * np.conj(A3)) / 2
    return np.array([lin.real, lin.imag, ang])


@pytest.mark.parametrize("camber", [0.0, 0.1, 0.25, -0.3])
def test_fluid_shape_impulse_equals_kelly_closed_form(camber):
    s = kelly_family(camber)
    np.testing.assert_allclose(fluid_shape_impulse(s), kl_fluid_shape_impulse(s), atol=1e-11)


@pytest.mark.parametrize("family", sorted(FAMILIES))
def test_body_shape_momentum_linear_part_is_rho_A_dZc(family):
    c, h, rho = 0.15, 1e-5, 1.3
    f = FAMILIES[family]
    fd = rho * (f(c + h).area * f(c + h).centroid() - f(c - h).area * f(c - h).centroid()) / (2 * h)
    Bb = body_shape_momentum(f(c), rho=rho)
    assert complex(Bb[0], Bb[1]) == pytest.approx(fd, abs=1e-8)
    assert body_shape_momentum(f(c), h_int=0.5)[2] == pytest.approx(body_shape_momentum(f(c))[2] + 0.5)


def test_kelly_lab_body_momentum_reproduces_the_spec_table():
    """Spec section 5.4 table (reference foil, d zeta_y/dt = 1)."""
    b0 = body_shape_momentum(kelly_family(0.0), model="kelly_lab")
    b1 = body_shape_momentum(kelly_family(0.1), model="kelly_lab")
    assert complex(b0[0], b0[1]) == pytest.approx(-0.262j, abs=1e-3)
    assert b0[2] == pytest.approx(0.705, abs=1e-3)
    assert complex(b1[0], b1[1]) == pytest.approx(-0.013 - 0.170j, abs=1e-3)
    assert b1[2] == pytest.approx(0.701, abs=1e-3)
    e0 = body_shape_momentum(kelly_family(0.0))
    assert complex(e0[0], e0[1]) == pytest.approx(1.873j, abs=1e-3)
    with pytest.raises(ValueError, match="model"):
        body_shape_momentum(kelly_family(0.0), model="other")


@pytest.mark.parametrize("family", sorted(FAMILIES))
def test_harmonic_extension_closed_form_series_and_boundary_values(family):
    s = FAMILIES[family](-0.2)
    sigma = np.array([1.3 + 0.2j, -2.0j, 3.0 * np.exp(2.2j)])
    np.testing.assert_allclose(harmonic_extension(s, sigma), harmonic_extension(s, sigma, method="series"),
                               atol=1e-12)
    bnd = np.exp(2j * np.pi * np.random.default_rng(4).random(17))
    np.testing.assert_allclose(harmonic_extension(s, bnd), np.abs(s.map(bnd)) ** 2, atol=1e-12)


@pytest.mark.parametrize("family", sorted(FAMILIES))
def test_vortex_unit_impulses_against_sheet_quadrature(family):
    """Body at rest: vortex + bound sheet gamma = u_t(out); Saffman impulse by direct quadrature."""
    s = FAMILIES[family](0.2)
    vs = np.array([1.6 * np.exp(0.4j), 1.3 * np.exp(2.9j), 2.4 * np.exp(-1.7j)])
    rho = 0.9
    p, l = vortex_unit_impulses(s, vs, rho=rho)
    n = 1024
    sigma = circle_nodes(n)
    Z = s.map(sigma)
    for k, sk in enumerate(vs):
        dW = potential_derivative(s, sigma, vortex_sigma=[sk], gammas=[1.0])
        gamma_dl = np.real(1j * sigma * dW)  # tangential velocity times |dZ/dphi|
        Zk = s.map(sk)
        P = -1j * rho * (2 * np.pi * np.mean(Z * gamma_dl) + Zk)
        L = -0.5 * rho * (2 * np.pi * np.mean(np.abs(Z) ** 2 * gamma_dl) + abs(Zk) ** 2)
        assert p[k] == pytest.approx(P, abs=1e-10)
        assert l[k] == pytest.approx(L, abs=1e-10)


def random_configuration(seed, nv=3):
    rng = np.random.default_rng(seed)
    U = complex(*rng.normal(size=2))
    Om, sd = rng.normal(size=2)
    vs = (1.2 + 1.5 * rng.random(nv)) * np.exp(2j * np.pi * rng.random(nv))
    g = rng.normal(size=nv)
    return U, Om, sd, vs, g


@pytest.mark.parametrize("family,seed", [("kelly", 0), ("kelly", 1), ("fixed_a", 2), ("fixed_a", 3)])
def test_total_linear_impulse_equals_far_field_dipole(family, seed):
    s = FAMILIES[family](0.3 * np.sin(seed + 1.0))
    U, Om, sd, vs, g = random_configuration(seed)
    P, _ = kelvin_impulse(s, U, Om, sd, vs, g, rho=1.4)
    assert dipole_impulse(s, U, Om, sd, vs, g, rho=1.4) == pytest.approx(P, abs=1e-10)


@pytest.mark.parametrize("family,seed", [("kelly", 5), ("fixed_a", 6)])
def test_rigid_and_vortex_impulse_equals_extended_field_impulse(family, seed):
    s = FAMILIES[family](-0.2)
    U, Om, _, vs, g = random_configuration(seed)
    P, L = kelvin_impulse(s, U, Om, 0.0, vs, g, rho=0.8)
    Ps, Ls = sheet_impulse(s, U, Om, vs, g, rho=0.8)
    assert Ps == pytest.approx(P, abs=1e-10)
    assert Ls == pytest.approx(L, abs=1e-10)


@pytest.mark.parametrize("family", sorted(FAMILIES))
def test_body_velocity_law_conserves_impulse(family):
    s = FAMILIES[family](0.12)
    _, _, sd, vs, g = random_configuration(7, nv=4)
    # from rest: the dipole of the resulting flow must vanish (independent of (star))
    U, Om = body_velocity(s, sd, vs, g)
    assert abs(dipole_impulse(s, U, Om, sd, vs, g)) < 1e-10
    # prescribed total impulse is reproduced
    P0, L0 = 0.3 - 1.2j, 0.45
    U, Om = body_velocity(s, sd, vs, g, impulse=P0, angular_impulse=L0, rho=2.0)
    P, L = kelvin_impulse(s, U, Om, sd, vs, g, rho=2.0)
    assert P == pytest.approx(P0, abs=1e-12)
    assert L == pytest.approx(L0, abs=1e-12)
    assert dipole_impulse(s, U, Om, sd, vs, g, rho=2.0) == pytest.approx(P0, abs=1e-10)
    # the Kelly-lab option is another model for B_b: (star) is self-consistent with it too
    if family == "kelly":
        Uk, Omk = body_velocity(s, sd, vs, g, model="kelly_lab")
        Pk, Lk = kelvin_impulse(s, Uk, Omk, sd, vs, g, model="kelly_lab")
        assert abs(Pk) < 1e-12 and abs(Lk) < 1e-12


def test_shape_impulse_is_the_sum_of_its_parts():
    s = kelly_family(0.05)
    np.testing.assert_allclose(shape_impulse(s), fluid_shape_impulse(s) + body_shape_momentum(s), atol=0)


def test_lab_body_impulse_conversion_round_trip_and_moment_shift():
    P_lab, L_lab, x0, th = 1.0 + 2.0j, 0.5, 3.0 - 1.0j, 0.8
    Pb, Lb = impulse_to_body(P_lab, L_lab, x0, th)
    assert abs(Pb) == pytest.approx(abs(P_lab))
    # angular impulse about x0 = about the lab origin minus x0 x P
    assert Lb == pytest.approx(L_lab - (x0.real * P_lab.imag - x0.imag * P_lab.real))
    back = impulse_to_lab(Pb, Lb, x0, th)
    assert back[0] == pytest.approx(P_lab)
    assert back[1] == pytest.approx(L_lab)

"""Geometry of the Joukowski foil against closed forms and independent quadratures."""

import numpy as np
import pytest

from headway.models.foil.geometry import (
    JoukowskiShape,
    circle_nodes,
    fixed_a_family,
    joukowski_shape,
    kelly_family,
)

SHAPES = {
    "kelly0": lambda: kelly_family(0.0),
    "kelly01": lambda: kelly_family(0.1),
    "kelly_neg025": lambda: kelly_family(-0.25),
    "fixed_a02": lambda: fixed_a_family(0.2),
    "fixed_a_neg03": lambda: fixed_a_family(-0.3, a=1.3, eps0=0.15),
}


def polygon_moments(Z):
    """Area, centroid and polar moment about 0 of a closed polygon (exact polygon formulas)."""
    x, y = Z.real, Z.imag
    x1, y1 = np.roll(x, -1), np.roll(y, -1)
    cross = x * y1 - x1 * y
    A = 0.5 * cross.sum()
    cx = ((x + x1) * cross).sum() / (6 * A)
    cy = ((y + y1) * cross).sum() / (6 * A)
    J = (cross * (x * x + x * x1 + x1 * x1 + y * y + y * y1 + y1 * y1)).sum() / 12
    return A, complex(cx, cy), J


@pytest.fixture(params=sorted(SHAPES))
def shape(request):
    return SHAPES[request.param]()


def test_laurent_coefficients_match_fft_of_map(shape):
    n = 128
    sigma = circle_nodes(n)
    X = np.fft.fft(shape.map(sigma)) / n
    assert X[1] == pytest.approx(shape.r_c, abs=1e-13)
    assert X[0] == pytest.approx(shape.zeta_c, abs=1e-13)
    b = shape.laurent_coefficients(20)
    np.testing.assert_allclose(X[n - np.arange(1, 21)], b, atol=1e-13)


def test_area_closed_form_quadrature_and_polygon_agree(shape):
    A_poly, _, _ = polygon_moments(shape.boundary(40000))
    assert shape.area == pytest.approx(np.pi * shape.r_c**2 * (1 - shape.k**2), rel=1e-14)
    assert shape.area_quadrature() == pytest.approx(shape.area, rel=1e-12)
    assert A_poly == pytest.approx(shape.area, rel=1e-7)


@pytest.mark.parametrize("family", [kelly_family, fixed_a_family])
def test_area_is_constant_along_the_family(family):
    cambers = np.linspace(-0.4, 0.4, 9)
    areas = [family(c).area_quadrature() for c in cambers]
    np.testing.assert_allclose(areas, areas[4], rtol=1e-12)
    for c in cambers:
        assert abs(family(c).area_rate()) < 1e-12


def test_kelly_family_reference_values():
    s = kelly_family(0.0)
    assert s.zeta_c == pytest.approx(0.15, abs=1e-14)
    assert s.a == pytest.approx(-0.85, abs=1e-14)
    assert s.area == pytest.approx(np.pi * (1 - (0.85**2 / 0.9775) ** 2), rel=1e-14)
    # spec section 2.4: centroid of the reference foil at camber 0.1
    assert kelly_family(0.1).centroid() == pytest.approx(0.4618 + 0.1314j, abs=1e-4)


def test_fixed_a_family_keeps_trailing_edge_and_area():
    for c in (-0.3, 0.0, 0.15, 0.35):
        s = fixed_a_family(c, a=1.0, eps0=0.1)
        assert s.Z_T == pytest.approx(-2.0, abs=1e-13)
        assert s.has_cusp
        # spec section 2.3: A = pi (a+eps)^2 4 eps (a+eps)/(a+2eps)^2 with eps0 = 0.1
        assert s.area == pytest.approx(np.pi * 1.1**2 * 0.44 / 1.44, rel=1e-12)


def test_cusp_properties(shape):
    sT = shape.sigma_T
    assert abs(sT) == pytest.approx(1.0, abs=1e-13)
    assert abs(shape.dmap(sT)) < 1e-13
    assert abs(shape.d2map(sT)) > 0.1
    assert shape.Z_T == pytest.approx(2 * shape.a, abs=1e-13)
    assert shape.Z_T.real < 0
    # leading edge on the right
    assert shape.boundary(512).real.max() > 0


def test_derivatives_against_finite_differences(shape):
    rng = np.random.default_rng(0)
    sigma = (1 + rng.random(6)) * np.exp(2j * np.pi * rng.random(6))
    h = 1e-6
    fd1 = (shape.map(sigma + h) - shape.map(sigma - h)) / (2 * h)
    fd2 = (shape.dmap(sigma + h) - shape.dmap(sigma - h)) / (2 * h)
    np.testing.assert_allclose(shape.dmap(sigma), fd1, atol=1e-8)
    np.testing.assert_allclose(shape.d2map(sigma), fd2, atol=1e-8)


@pytest.mark.parametrize("family", [kelly_family, fixed_a_family])
def test_shape_rate_of_map_matches_family_finite_difference(family):
    c, h = 0.17, 1e-6
    sigma = np.array([1.0, 1j, -1.0, 1.3 - 0.4j, 2.0 * np.exp(2.0j)])
    fd = (family(c + h).map(sigma) - family(c - h).map(sigma)) / (2 * h)
    np.testing.assert_allclose(family(c).dmap_ds(sigma), fd, atol=1e-8)


def test_inverse_map_round_trip_on_exterior_branch(shape):
    rng = np.random.default_rng(1)
    sigma = (1 + 3 * rng.random(50)) * np.exp(2j * np.pi * rng.random(50))
    back = shape.inverse(shape.map(sigma))
    np.testing.assert_allclose(back, sigma, atol=1e-11)
    Z = 6 * (rng.random(50) - 0.5) + 6j * (rng.random(50) - 0.5)
    sig = shape.inverse(Z)
    np.testing.assert_allclose(shape.map(sig), Z, atol=1e-11)
    assert np.all(np.abs(sig[np.abs(Z) > 3 * shape.r_c]) > 1)


def test_inverse_flags_interior_points():
    s = kelly_family(0.1)
    inside = np.array([s.centroid(), 0.0, 0.5 + 0.1j])  # points of the body
    assert np.all(np.abs(s.inverse(inside)) < 1)


def test_centroid_and_polar_moment_against_polygon(shape):
    A, Zc, J = polygon_moments(shape.boundary(40000))
    assert shape.centroid() == pytest.approx(Zc, abs=1e-7)
    assert shape.polar_moment(rho=2.0) == pytest.approx(2.0 * J, rel=1e-7)
    assert shape.mass(rho=2.0) == pytest.approx(2.0 * A, rel=1e-7)


@pytest.mark.parametrize("family", [kelly_family, fixed_a_family])
def test_centroid_rate_matches_finite_difference(family):
    c, h = -0.12, 1e-5
    fd = (family(c + h).centroid() - family(c - h).centroid()) / (2 * h)
    assert family(c).centroid_rate() == pytest.approx(fd, abs=1e-8)


def test_ellipse_geometry():
    r, a = 1.0, 0.6
    e = JoukowskiShape(r, 0.0, a)
    A, B = r + a * a / r, r - a * a / r
    Z = e.boundary(64)
    np.testing.assert_allclose((Z.real / A) ** 2 + (Z.imag / B) ** 2, 1.0, atol=1e-13)
    assert e.area == pytest.approx(np.pi * A * B, rel=1e-14)
    assert e.polar_moment() == pytest.approx(np.pi * A * B * (A * A + B * B) / 4, rel=1e-13)


def test_joukowski_shape_validates_cusp():
    s = joukowski_shape(0.1 + 0.2j, abs(-0.9 - 0.1 - 0.2j), -0.9)
    assert s.has_cusp
    with pytest.raises(ValueError, match=r"radius must equal \|a - centre\|.*got radius = 1\.0"):
        joukowski_shape(0.1 + 0.2j, 1.0, -0.9)
    with pytest.raises(ValueError, match=r"a must be < 0.*got 0\.5"):
        joukowski_shape(-0.1, 0.6, 0.5)
    with pytest.raises(ValueError, match=r"Re\(centre\) >= 0"):
        joukowski_shape(-0.1 + 0j, 0.8, -0.9)
    with pytest.raises(ValueError, match="camber"):
        kelly_family(1.2)
    with pytest.raises(ValueError, match="r_c must be > 0"):
        JoukowskiShape(-1.0, 0.0, -1.0)

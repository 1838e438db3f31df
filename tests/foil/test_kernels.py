"""Point-vortex sums: numba kernels against their numpy twins and closed forms."""

import numba
import numpy as np
import pytest

from headway.models.foil import kernels as K

TWO_PI = 2.0 * np.pi
NUMBA = ["numba-serial", "numba-parallel"]


def _annulus(rng, n, r_min=1.05, r_max=4.0):
    r = r_min + (r_max - r_min) * rng.random(n)
    return r * np.exp(1j * TWO_PI * rng.random(n))


def _assert_close(a, b, rtol=1e-12):
    """Relative to the largest entry, so that near-cancelling entries do not mislead."""
    a = np.asarray(a)
    b = np.asarray(b)
    assert a.shape == b.shape
    scale = np.max(np.abs(b)) if b.size else 1.0
    np.testing.assert_allclose(a, b, rtol=rtol, atol=rtol * scale)


# --------------------------------------------------------------------------
# kernels against numpy twins
# --------------------------------------------------------------------------


@pytest.mark.parametrize("delta", [0.0, 0.3])
@pytest.mark.parametrize("parallel", [False, True])
@pytest.mark.parametrize("tile", [7, K.TILE])
def test_induced_dw_matches_numpy(delta, parallel, tile):
    rng = np.random.default_rng(1)
    sources = _annulus(rng, 301)
    targets = _annulus(rng, 257)
    gammas = rng.normal(size=301)
    fast = K.induced_dw_numba(targets, sources, gammas, delta, tile=tile, parallel=parallel)
    _assert_close(fast, K.induced_dw_numpy(targets, sources, gammas, delta))


@pytest.mark.parametrize("delta", [0.0, 0.3])
@pytest.mark.parametrize("parallel", [False, True])
@pytest.mark.parametrize("tile", [7, K.TILE])
@pytest.mark.parametrize("symmetric", [None, True, False])
def test_self_induced_dw_matches_numpy(delta, parallel, tile, symmetric):
    rng = np.random.default_rng(2)
    sources = _annulus(rng, 301)
    gammas = rng.normal(size=301)
    fast = K.self_induced_dw_numba(sources, gammas, delta, tile=tile, parallel=parallel, symmetric=symmetric)
    _assert_close(fast, K.self_induced_dw_numpy(sources, gammas, delta))


@pytest.mark.parametrize("delta", [0.0, 0.3])
@pytest.mark.parametrize("parallel", [False, True])
@pytest.mark.parametrize("tile", [7, K.TILE])
def test_biot_savart_matches_numpy(delta, parallel, tile):
    rng = np.random.default_rng(3)
    z = rng.normal(size=301) + 1j * rng.normal(size=301)
    gammas = rng.normal(size=301)
    fast = K.biot_savart_numba(z, gammas, delta, tile=tile, parallel=parallel)
    _assert_close(fast, K.biot_savart_numpy(z, gammas, delta))


def test_numpy_twin_blocks_agree_with_one_block(monkeypatch):
    rng = np.random.default_rng(4)
    s = _annulus(rng, 90)
    g = rng.normal(size=90)
    whole = K.self_induced_dw_numpy(s, g)
    monkeypatch.setattr(K, "_NUMPY_BLOCK", 200)  # several row blocks
    _assert_close(K.self_induced_dw_numpy(s, g), whole, rtol=1e-14)


def test_result_independent_of_thread_count():
    rng = np.random.default_rng(5)
    s = _annulus(rng, 600)
    g = rng.normal(size=600)
    before = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        one = K.self_induced_dw_numba(s, g, parallel=True)
        numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
        many = K.self_induced_dw_numba(s, g, parallel=True)
    finally:
        numba.set_num_threads(before)
    serial = K.self_induced_dw_numba(s, g, parallel=False)
    assert np.array_equal(one, many)  # fixed summation order per target
    assert np.array_equal(one, serial)


# --------------------------------------------------------------------------
# dispatch and input handling
# --------------------------------------------------------------------------


@pytest.mark.parametrize("backend", ["auto", "numpy", "numba", *NUMBA])
def test_backends_agree(backend):
    rng = np.random.default_rng(6)
    s = _annulus(rng, 40)
    g = rng.normal(size=40)
    t = _annulus(rng, 30)
    _assert_close(K.induced_dw(t, s, g, backend=backend), K.induced_dw_numpy(t, s, g))
    _assert_close(K.self_induced_dw(s, g, backend=backend), K.self_induced_dw_numpy(s, g))
    _assert_close(K.biot_savart(s, g, backend=backend), K.biot_savart_numpy(s, g))


def test_backend_choice_by_size():
    assert K._backend("auto", 0) == "numpy"
    assert K._backend("auto", K.NUMBA_MIN_PAIRS) == "serial"
    assert K._backend("auto", K.NUMBA_PARALLEL_MIN_PAIRS - 1) in ("serial", "numpy")
    assert K._backend("auto", K.NUMBA_PARALLEL_MIN_PAIRS) == "parallel"
    assert K._backend("numpy", 10**9) == "numpy"
    assert K._backend("numba-serial", 10**9) == "serial"
    assert K._backend("numba-parallel", 1) == "parallel"


def test_bad_arguments():
    s = np.array([2.0 + 0j, -3.0 + 0j])
    with pytest.raises(ValueError, match="backend"):
        K.self_induced_dw(s, 1.0, backend="cuda")
    with pytest.raises(ValueError, match="delta"):
        K.biot_savart(s, 1.0, delta=-0.1)
    with pytest.raises(ValueError, match="gammas"):
        K.induced_dw(1j, s, [1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match="tile"):
        K.biot_savart_numba(s, 1.0, tile=0)


@pytest.mark.parametrize("backend", ["numpy", *NUMBA])
def test_shapes_and_empty_input(backend):
    s = np.array([2.0 + 0j, -3.0 + 1j])
    grid = 2.5 * np.exp(1j * np.linspace(0, 1, 12)).reshape(3, 4)
    out = K.induced_dw(grid, s, [1.0, -0.5], backend=backend)
    assert out.shape == (3, 4)
    _assert_close(out.ravel(), K.induced_dw_numpy(grid.ravel(), s, [1.0, -0.5]))
    assert K.induced_dw(3j, s, 1.0, backend=backend).shape == ()
    assert np.all(K.induced_dw(grid, [], [], backend=backend) == 0)
    assert K.self_induced_dw([], [], backend=backend).shape == (0,)
    assert K.biot_savart([], [], backend=backend).shape == (0,)
    assert K.biot_savart([1j], 1.0, backend=backend) == 0


# --------------------------------------------------------------------------
# closed forms, circle plane
# --------------------------------------------------------------------------


@pytest.mark.parametrize("backend", ["numpy", *NUMBA])
def test_two_vortices_self_exclusion_by_hand(backend):
    # sigma_1 = 2 and sigma_2 = -3 on the real axis; images at 1/2 and -1/3.
    # At sigma_1: vortex 2 at distance 5, own image at distance 3/2 and the image
    # of vortex 2 at distance 7/3, all on the real axis, so dW/dsigma is imaginary.
    g1, g2 = 0.7, -1.3
    out = K.self_induced_dw([2.0, -3.0], [g1, g2], backend=backend)
    dw1 = 1j / TWO_PI * (-g2 / 5.0 + g1 / 1.5 + g2 / (7.0 / 3.0))
    # At sigma_2 = -3: vortex 1 at distance -5, own image at -8/3, image of 1 at -7/2.
    dw2 = 1j / TWO_PI * (-g1 / -5.0 + g2 / (-8.0 / 3.0) + g1 / -3.5)
    _assert_close(out, np.array([dw1, dw2]), rtol=1e-14)


@pytest.mark.parametrize("backend", ["numpy", *NUMBA])
@pytest.mark.parametrize("r, alpha", [(1.2, 0.3), (3.0, -2.0), (1.01, 1.0)])
def test_single_vortex_moves_with_its_image(backend, r, alpha):
    gamma = 1.7
    sigma = r * np.exp(1j * alpha)
    dw = K.self_induced_dw([sigma], [gamma], backend=backend)[0]
    closed = 1j * gamma * r * np.exp(-1j * alpha) / (TWO_PI * (r * r - 1.0))
    assert abs(dw - closed) <= 1e-13 * abs(closed)
    # velocity: tangential, clockwise for gamma > 0, speed gamma / (2 pi (r - 1/r))
    vel = np.conj(dw)
    assert abs(vel / (1j * sigma / r) + gamma / (TWO_PI * (r - 1.0 / r))) < 1e-12 * abs(vel)


@pytest.mark.parametrize("backend", ["numpy", *NUMBA])
def test_unit_circle_is_a_streamline(backend):
    rng = np.random.default_rng(7)
    s = _annulus(rng, 50)
    g = rng.normal(size=50)
    on_body = np.exp(1j * np.linspace(0.0, TWO_PI, 64, endpoint=False))
    dw = K.induced_dw(on_body, s, g, backend=backend)
    radial = np.real(on_body * dw)  # = radial velocity, since velocity = conj(dW/dsigma)
    assert np.max(np.abs(radial)) < 1e-12 * np.max(np.abs(dw))


@pytest.mark.parametrize("backend", ["numpy", *NUMBA])
def test_self_induced_equals_induced_minus_own_log_term(backend):
    rng = np.random.default_rng(8)
    s = _annulus(rng, 20)
    g = rng.normal(size=20)
    self_dw = K.self_induced_dw(s, g, backend=backend)
    k = 5
    others = np.delete(np.arange(20), k)
    # all other vortices with their images, plus vortex k's image alone
    expected = K.induced_dw(s[k], s[others], g[others], backend=backend) + (
        1j * g[k] / TWO_PI / (s[k] - 1.0 / np.conj(s[k]))
    )
    assert abs(self_dw[k] - expected) < 1e-13 * abs(expected)


# --------------------------------------------------------------------------
# closed forms, lab plane
# --------------------------------------------------------------------------


@pytest.mark.parametrize("backend", ["numpy", *NUMBA])
def test_biot_savart_sign_convention(backend):
    # counter-clockwise vortex at the origin, zero-strength tracer at (x, y)
    x, y, gamma = 0.6, -1.1, 2.5
    w = K.biot_savart([0.0, x + 1j * y], [gamma, 0.0], backend=backend)
    u, v = w[1].real, -w[1].imag
    r2 = x * x + y * y
    assert np.allclose([u, v], [-y * gamma / (TWO_PI * r2), x * gamma / (TWO_PI * r2)], rtol=1e-14)
    assert w[0] == 0


@pytest.mark.parametrize("backend", ["numpy", *NUMBA])
@pytest.mark.parametrize("g1, g2", [(1.0, 1.0), (2.0, 0.5), (1.5, -0.4)])
def test_vortex_pair_corotates(backend, g1, g2):
    z = np.array([0.3 + 0.2j, -0.5 + 0.9j])
    d = abs(z[0] - z[1])
    omega = (g1 + g2) / (TWO_PI * d * d)
    centre = (g1 * z[0] + g2 * z[1]) / (g1 + g2)
    vel = np.conj(K.biot_savart(z, [g1, g2], backend=backend))
    _assert_close(vel, 1j * omega * (z - centre), rtol=1e-13)


@pytest.mark.parametrize("backend", ["numpy", *NUMBA])
def test_counter_rotating_pair_translates(backend):
    gamma, d = 1.3, 0.4
    z = np.array([-d / 2, d / 2]) * np.exp(0.7j) + (1.0 - 2.0j)
    vel = np.conj(K.biot_savart(z, [gamma, -gamma], backend=backend))
    # both move alike, at gamma / (2 pi d), perpendicular to the separation:
    # with +gamma on the left and -gamma on the right they move "up" (+90 degrees)
    expected = gamma / (TWO_PI * d) * 1j * np.exp(0.7j)
    _assert_close(vel, np.array([expected, expected]), rtol=1e-13)


# --------------------------------------------------------------------------
# blob core
# --------------------------------------------------------------------------


@pytest.mark.parametrize("backend", ["numpy", *NUMBA])
def test_blob_core(backend):
    rng = np.random.default_rng(9)
    z = rng.normal(size=30) + 1j * rng.normal(size=30)
    g = rng.normal(size=30)
    point = K.biot_savart(z, g, backend=backend)
    assert np.array_equal(K.biot_savart(z, g, 0.0, backend=backend), point)
    # converges to the point vortex as delta^2
    e1 = np.max(np.abs(K.biot_savart(z, g, 1e-3, backend=backend) - point))
    e2 = np.max(np.abs(K.biot_savart(z, g, 5e-4, backend=backend) - point))
    assert e2 < e1 and 3.0 < e1 / e2 < 5.0
    # closed form at distance r: speed gamma r / (2 pi (r^2 + delta^2))
    r, delta, gamma = 0.2, 0.1, 1.0
    w = K.biot_savart([0.0, r], [gamma, 0.0], delta, backend=backend)[1]
    assert abs(w - (-1j * gamma * r / (TWO_PI * (r * r + delta * delta)))) < 1e-15
    # finite at zero separation: two coincident blobs do not move each other
    w = K.biot_savart([0.5j, 0.5j, 2.0], [1.0, 1.0, 0.0], 0.1, backend=backend)
    assert np.all(np.isfinite(w)) and w[0] == 0 and w[1] == 0
    s = K.self_induced_dw([1.5j, 1.5j], [1.0, -2.0], 0.1, backend=backend)
    images_only = K.self_induced_dw([1.5j], [-1.0], backend=backend)  # net image strength
    assert np.all(np.isfinite(s))
    _assert_close(s, np.array([images_only[0], images_only[0]]), rtol=1e-13)


@pytest.mark.parametrize("backend", ["numpy", *NUMBA])
def test_blob_in_circle_plane_reduces_to_point(backend):
    rng = np.random.default_rng(10)
    s = _annulus(rng, 25)
    g = rng.normal(size=25)
    t = _annulus(rng, 10)
    _assert_close(K.induced_dw(t, s, g, 0.0, backend=backend), K.induced_dw(t, s, g, backend=backend), 0)
    near = K.induced_dw(t, s, g, 1e-7, backend=backend)
    _assert_close(near, K.induced_dw(t, s, g, backend=backend), rtol=1e-9)


# --------------------------------------------------------------------------
# complex potential of vortices and images (far-field diagnostics)
# --------------------------------------------------------------------------


def test_induced_w_matches_numpy():
    rng = np.random.default_rng(11)
    s, g = _annulus(rng, 150), rng.normal(size=150)
    t = 6.5 * np.exp(1j * TWO_PI * np.arange(64) / 64)
    _assert_close(K.induced_w_numba(t, s, g), K.induced_w_numpy(t, s, g), rtol=1e-12)
    _assert_close(K.induced_w(t, s, g, backend="numpy"), K.induced_w_numpy(t, s, g), rtol=0)


@pytest.mark.parametrize("backend", ["numpy", "numba"])
def test_induced_w_is_the_potential_of_induced_dw(backend):
    """Central differences of W along x and along y both give dW/dsigma of the dW kernel."""
    rng = np.random.default_rng(12)
    s, g = _annulus(rng, 40), rng.normal(size=40)
    t = 5.0 * np.exp(1j * TWO_PI * rng.random(16))
    h = 1e-5
    dx = (K.induced_w(t + h, s, g, backend=backend) - K.induced_w(t - h, s, g, backend=backend)) / (2 * h)
    dy = (K.induced_w(t + 1j * h, s, g, backend=backend) - K.induced_w(t - 1j * h, s, g, backend=backend)) / (2j * h)
    ref = K.induced_dw_numpy(t, s, g)
    _assert_close(dx, ref, rtol=1e-8)
    _assert_close(dy, ref, rtol=1e-8)


@pytest.mark.parametrize("backend", ["numpy", "numba"])
def test_induced_w_unit_circle_is_a_streamline(backend):
    """On |sigma| = 1, |sigma - s|/|sigma - 1/conj(s)| = |s|: Im W = -sum Gamma log|s| / (2 pi)."""
    rng = np.random.default_rng(13)
    s, g = _annulus(rng, 25), rng.normal(size=25)
    w = K.induced_w(np.exp(1j * TWO_PI * rng.random(30)), s, g, backend=backend)
    assert np.allclose(w.imag, -(g @ np.log(np.abs(s))) / TWO_PI, rtol=0, atol=1e-13)


def test_default_backend_switches_auto_and_restores():
    rng = np.random.default_rng(14)
    s, g = _annulus(rng, 300), rng.normal(size=300)
    with K.default_backend("numpy"):
        inside = K.self_induced_dw(s, g)
        forced = K.self_induced_dw(s, g, backend="numba-serial")
    assert np.array_equal(inside, K.self_induced_dw_numpy(s, g))
    assert np.array_equal(forced, K.self_induced_dw_numba(s, g, parallel=False))  # explicit choice wins
    assert np.array_equal(K.self_induced_dw(s, g), K.self_induced_dw_numba(s, g))
    with pytest.raises(RuntimeError):
        with K.default_backend("numpy"):
            raise RuntimeError
    assert K._AUTO[0] == "auto"
    with pytest.raises(ValueError, match="backend"):
        with K.default_backend("fortran"):
            pass

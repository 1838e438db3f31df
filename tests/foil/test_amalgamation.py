"""Far-wake amalgamation: exact free-space moments, untouched near wake, conserved totals in a run."""

import math

import numpy as np
import pytest

from headway.models.foil.amalgamation import (
    Amalgamation,
    amalgamation_jump,
    far_cells,
    merge_cluster,
    vortex_impulse,
)
from headway.models.foil.dynamics import FoilModel, body_velocity_of, lab_vortex_positions, rest_state
from headway.models.foil.geometry import circle_nodes
from headway.models.foil.impulse import impulse_to_body, vortex_unit_impulses
from headway.simulation.foil import simulate_foil


def moments(z, g, about=0j):
    """Circulation, linear moment and second moment about ``about`` (free space)."""
    return g.sum(), g @ z, g @ np.abs(z - about) ** 2


def complex_second_moment(z, g):
    zc = (g @ z) / g.sum()
    return g @ (z - zc) ** 2, g @ np.abs(z - zc) ** 2


# ------------------------------------------------------------------ merge_cluster
@pytest.mark.parametrize("seed", range(8))
def test_merge_cluster_keeps_circulation_and_moments(seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(3, 40))
    sign = 1.0 if seed % 2 else -1.0
    centre = complex(*rng.normal(scale=30.0, size=2))
    z = centre + rng.normal(scale=2.0, size=n) + 1j * rng.normal(scale=0.7, size=n)
    g = sign * rng.uniform(0.01, 0.3, size=n)
    z2, g2 = merge_cluster(z, g)
    assert z2.shape == g2.shape == (2,)
    assert np.all(g2 == g2[0]) and np.all(np.sign(g2) == sign)
    G, Z1, _ = moments(z, g)
    scale = abs(G) * (abs(centre) + 10.0)
    for about in (0j, centre, 7.0 - 3.0j, -100.0j):
        a, b = moments(z, g, about), moments(z2, g2, about)
        assert b[0] == pytest.approx(a[0], rel=1e-14)
        assert abs(b[1] - a[1]) < 1e-13 * scale
        assert b[2] == pytest.approx(a[2], rel=1e-12)
    # the pair lies on the major principal axis: the complex second moment keeps its direction,
    # and its magnitude becomes I (two vortices are collinear), never less than |J|
    J, I = complex_second_moment(z, g)
    J2, I2 = complex_second_moment(z2, g2)
    assert I2 == pytest.approx(I, rel=1e-12)
    assert abs(J2) == pytest.approx(abs(I2), rel=1e-12) and abs(J) <= abs(I) * (1 + 1e-12)
    assert abs(np.angle(J2 / J)) < 1e-10


def test_merge_cluster_principal_axis_and_collinear_cluster():
    alpha = 0.6
    t = np.linspace(-3.0, 3.0, 9)
    z = 5.0 + 2.0j + t * np.exp(1j * alpha)  # on a line: J is kept exactly as well
    g = np.linspace(0.1, 0.5, t.size)
    z2, g2 = merge_cluster(z, g)
    J, _ = complex_second_moment(z, g)
    J2, _ = complex_second_moment(z2, g2)
    assert abs(J2 - J) < 1e-12 * abs(J)
    direction = (z2[0] - z2[1]) / abs(z2[0] - z2[1])
    assert abs(np.imag(direction * np.exp(-1j * alpha))) < 1e-12  # along the line
    # a cluster with no extent becomes one vortex at its centre
    z1, g1 = merge_cluster(np.full(4, 3.0 - 1.0j), np.array([-0.1, -0.2, -0.3, -0.4]))
    assert z1.tolist() == [3.0 - 1.0j] and g1 == pytest.approx([-1.0])


def test_merge_cluster_leaves_one_and_two_vortices_alone_and_refuses_mixed_signs():
    for z, g in (([1.0 + 2.0j], [0.3]), ([1.0 + 2.0j, -4.0 + 0.5j], [0.3, 0.1])):
        z2, g2 = merge_cluster(z, g)
        assert np.array_equal(z2, np.asarray(z, complex)) and np.array_equal(g2, np.asarray(g, float))
    with pytest.raises(ValueError, match="one sign"):
        merge_cluster([0j, 1.0, 2.0j], [0.1, -0.1, 0.2])
    with pytest.raises(ValueError, match="one sign"):
        merge_cluster([0j, 1.0, 2.0j], [0.1, 0.0, 0.2])
    with pytest.raises(ValueError, match="same shape"):
        merge_cluster([0j, 1.0, 2.0j], [0.1, 0.2])


# ---------------------------------------------------------------------- cells
def test_far_cells_grow_with_distance():
    distance, ratio = 4.0, 0.25
    centre = 1.0 - 2.0j
    assert np.all(far_cells(centre + np.array([0.0, 3.9, 4.0j]), centre, distance, ratio) == -1)
    # points along a ray over three decades: the number of cells is the number of rings, log-spaced
    r = distance * np.geomspace(1.0 + 1e-9, 1000.0, 20000)
    cells = far_cells(centre + r * np.exp(0.3j), centre, distance, ratio)
    assert np.all(cells >= 0)
    assert np.unique(cells).size == math.ceil(math.log(1000.0) / math.log1p(ratio))
    # around a circle: ceil(2 pi / ratio) sectors
    ring = far_cells(centre + 10.0 * circle_nodes(5000), centre, distance, ratio)
    assert np.unique(ring).size == math.ceil(2 * math.pi / ratio)


# ---------------------------------------------------------- Amalgamation.apply
def wake_state(model, rng):
    """A moving, cambered foil with a near wake and far clusters of both signs (lab positions known)."""
    st = rest_state(model, theta=0.4, camber=0.15, x0=3.0 - 1.0j, u=0.5, v=-0.1, omega=0.2)
    d = model.data(st.camber)
    rot = np.exp(1j * st.theta)
    zf = st.x0 + rot * d.centroid
    near = zf + rng.uniform(2.2, 5.5, 30) * np.exp(1j * rng.uniform(-np.pi, np.pi, 30))
    blobs = [zf + 12.0 * np.exp(2.5j), zf + 20.0 * np.exp(-2.8j), zf + 40.0 * np.exp(3.0j)]
    far = np.concatenate([b + rng.normal(scale=0.3, size=12) + 1j * rng.normal(scale=0.3, size=12) for b in blobs])
    z = np.concatenate([far, near])  # old (far) vortices first, in order of birth
    rng.shuffle(z[: far.size])
    g = rng.uniform(0.02, 0.1, z.size) * np.where(rng.uniform(size=z.size) < 0.5, 1.0, -1.0)
    sigma = d.shape.inverse((z - st.x0) / rot)
    assert np.all(np.abs(sigma) > 1.0)
    n = z.size
    return st.with_(sigma=sigma, gamma=g, ids=np.arange(n) * 2 + 5, n_shed=2 * n + 5), z, zf


@pytest.mark.parametrize("model", [FoilModel(), FoilModel(family="fixed-a")], ids=["kelly", "fixed-a"])
def test_apply_merges_far_cells_and_leaves_the_near_wake_alone(model):
    rng = np.random.default_rng(3)
    st, z, zf = wake_state(model, rng)
    amal = Amalgamation(distance=8.0, ratio=0.25)
    new, rep = amal.apply(model, st)
    assert rep.n_before == st.n_vortices and rep.n_after == new.n_vortices and rep.n_gone > 20
    assert rep.n_skipped == 0
    # the driver's hook: same state, the count of vortices fewer
    hooked, n_gone = amal(model, st)
    assert n_gone == rep.n_gone and np.array_equal(hooked.sigma, new.sigma)
    # near-wake vortices are untouched (same slot contents, bit for bit)
    near = np.abs(z - zf) <= amal.distance
    pos = {int(i): k for k, i in enumerate(new.ids)}
    for k in np.flatnonzero(near):
        j = pos[int(st.ids[k])]
        assert new.sigma[j] == st.sigma[k] and new.gamma[j] == st.gamma[k]
    # ids are reused, in order of birth; the newest vortex keeps its place at the end
    assert set(new.ids.tolist()) <= set(st.ids.tolist())
    assert np.all(np.diff(new.ids) > 0) and new.ids[-1] == st.ids[-1]
    assert new.n_shed == st.n_shed and new.n_removed == st.n_removed
    assert new.impulse == st.impulse and new.angular_impulse == st.angular_impulse
    # circulation of each sign and the free-space moments of the far vortices are kept
    z_new = lab_vortex_positions(model, new)
    far_new = np.isin(new.ids, st.ids[~near])
    for sgn in (1.0, -1.0):
        a = (~near) & (np.sign(st.gamma) == sgn)
        b = far_new & (np.sign(new.gamma) == sgn)
        m0, m1 = moments(z[a], st.gamma[a], zf), moments(z_new[b], new.gamma[b], zf)
        assert m1[0] == pytest.approx(m0[0], rel=1e-13)
        assert abs(m1[1] - m0[1]) < 1e-11 * abs(m0[0]) * 50
        assert m1[2] == pytest.approx(m0[2], rel=1e-10)
    # at most two vortices of each sign per far cell afterwards; the new ones are in the fluid
    cells = far_cells(z_new[far_new], zf, amal.distance, amal.ratio)
    signs = np.sign(new.gamma[far_new])
    for c in np.unique(cells[cells >= 0]):
        for sgn in (1.0, -1.0):
            assert np.sum((cells == c) & (signs == sgn)) <= 2
    assert np.all(np.abs(new.sigma) > 1.0)
    # a second application finds little left to do, and a distance beyond the wake nothing at all
    _, rep2 = amal.apply(model, new)
    assert rep2.n_gone < rep.n_gone / 4
    same, rep3 = Amalgamation(distance=100.0).apply(model, st)
    assert same is st and rep3.n_gone == 0


def test_amalgamation_parameters_are_checked():
    for bad in (dict(distance=0.0), dict(ratio=-1.0), dict(interval=float("nan"))):
        with pytest.raises(ValueError):
            Amalgamation(**bad)
    with pytest.raises(ValueError, match="multiple of dt"):
        simulate_foil(t_final=0.1, dt=0.01, amalgamation=Amalgamation(interval=0.015))


# ------------------------------------------------- image terms: the closed form
def test_vortex_impulse_change_falls_like_the_cube_of_the_distance():
    """A fixed cluster moved out along a ray: the change of the vortex impulse (with images) by its
    amalgamation follows the second-moment closed form of the module docstring,

        dP ~ -i rho [-a^2 dJ / Z^3 - r_c^2 conj(dJ) / conj(Z - zeta_c)^3],  dL ~ rho Re(d_1 r_c dJ / (Z - zeta_c)^3),

    with relative corrections O(1/R) (third moments), so it falls like R^-3."""
    model = FoilModel(rho=1.3)
    rng = np.random.default_rng(11)
    dz = rng.normal(size=9) + 0.4j * rng.normal(size=9)
    g = rng.uniform(0.05, 0.2, size=9)
    z2, g2 = merge_cluster(dz, g)
    dJ = complex_second_moment(z2, g2)[0] - complex_second_moment(dz, g)[0]
    st = rest_state(model, camber=0.1, theta=0.0)  # body axes = lab axes, x0 = 0
    shape = model.data(st.camber).shape
    nodes = circle_nodes(2048)
    d1 = np.mean(np.abs(shape.map(nodes)) ** 2 * nodes)  # |Z|^2 = d0 + 2 Re sum d_j exp(-i j phi)
    rho, a2, rc, zc = model.rho, shape.a**2, shape.r_c, shape.zeta_c
    errs, scaled = [], []
    radii = (40.0, 80.0, 160.0, 320.0)
    for R in radii:
        Zc = R * np.exp(0.9j)
        before = st.with_(sigma=shape.inverse(Zc + dz), gamma=g, ids=np.arange(9))
        after = before.with_(sigma=shape.inverse(Zc + z2), gamma=g2, ids=np.arange(2))
        jump = amalgamation_jump(model, before, after)
        dP = -1j * rho * (-a2 * dJ / Zc**3 - rc**2 * np.conj(dJ) / np.conj(Zc - zc) ** 3)
        dL = rho * np.real(d1 * rc * dJ / (Zc - zc) ** 3)
        errs.append((abs(jump.dP - dP) / abs(dP), abs(jump.dL - dL) / abs(dL)))
        scaled.append(abs(jump.dP) * R**3)
        # the jump is -M^-1 times the change of the vortex impulse (body axes)
        p0, l0 = vortex_unit_impulses(shape, before.sigma, rho=rho)
        p1, l1 = vortex_unit_impulses(shape, after.sigma, rho=rho)
        dv = np.array([(g2 @ p1 - g @ p0).real, (g2 @ p1 - g @ p0).imag, g2 @ l1 - g @ l0])
        dV = -np.linalg.solve(model.data(st.camber).inertia, dv)
        # (both are differences of sums of size ~ Gamma R: round-off ~ 1e-16 Gamma R)
        assert abs(jump.dU - complex(dV[0], dV[1])) < 1e-15 * R * 10 + 1e-6 * abs(jump.dU)
        assert abs(jump.dOmega - dV[2]) < 1e-15 * R**2 * 10 + 1e-6 * abs(jump.dOmega)
    errs = np.array(errs)
    assert np.all(errs[-1] < 0.06), errs
    # the relative error halves with each doubling of R (O(1/R)): the closed form is the limit
    assert np.all(errs[1:] / errs[:-1] < 0.62), errs
    assert np.all(errs[1:] / errs[:-1] > 0.4), errs
    assert scaled[-1] / scaled[-2] == pytest.approx(1.0, abs=0.03)


def test_vortex_impulse_is_the_star_term_in_lab_axes():
    model = FoilModel()
    rng = np.random.default_rng(5)
    st, _, _ = wake_state(model, rng)
    P, L = vortex_impulse(model, st)
    shape = model.data(st.camber).shape
    p, l = vortex_unit_impulses(shape, st.sigma)
    Pb, Lb = impulse_to_body(P, L, st.x0, st.theta)
    assert Pb == pytest.approx(complex(st.gamma @ p), rel=1e-12)
    assert Lb == pytest.approx(float(st.gamma @ l), rel=1e-12)
    # the velocity jump of a real amalgamation is small against the body velocity
    new, _ = Amalgamation(distance=8.0).apply(model, st)
    jump = amalgamation_jump(model, st, new)
    U, _ = body_velocity_of(model, st.x0, st.theta, st.camber, st.sigma, st.gamma, st.impulse,
                            st.angular_impulse, 0.0)
    assert 0 < abs(jump.dU) < 1e-2 * abs(U)


# ------------------------------------------------------------------ in a run
@pytest.fixture(scope="module")
def runs():
    common = dict(t_final=4.0, dt=0.01, shedding_interval=0.01, output_dt=0.1)
    plain = simulate_foil(**common)
    amal = simulate_foil(**common, amalgamation=Amalgamation(distance=3.0, ratio=0.5, interval=0.1))
    return plain, amal


def test_run_with_amalgamation_conserves_the_totals(runs):
    _, r = runs
    assert r.completed
    assert r["n_amalgamated"][-1] > 100
    # Kelvin: circulation around body and wake stays zero; the bound circulation balances the wake
    assert np.max(np.abs(r["circulation_total"])) < 1e-12
    assert r["bound_circulation"][-1] == pytest.approx(-np.sum(r["vortex_gamma"]), abs=1e-14)
    # circulation bookkeeping: shed = present + removed
    assert np.sum(r["vortex_gamma"]) == pytest.approx(np.sum(r["shed_gamma"]) - np.sum(r["removed_gamma"]),
                                                      abs=1e-12)
    # total impulse recomputed from the far-field dipole and Saffman/Kirchhoff integrals stays zero
    for name in ("impulse_x", "impulse_y", "angular_impulse"):
        assert np.max(np.abs(r[name])) < 1e-10, name
    assert np.nanmax(r["kutta_residual"]) < 1e-10
    # every vortex shed is present, removed or merged away
    st = r.final_state
    assert r["n_vortices"][-1] + r["n_removed"][-1] + r["n_amalgamated"][-1] == st.n_shed
    assert np.all(np.diff(st.ids) > 0) and st.ids[-1] == st.n_shed - 1


def test_run_with_amalgamation_holds_fewer_vortices_and_swims_alike(runs):
    plain, r = runs
    assert plain["n_amalgamated"][-1] == 0 and plain.attrs["amalgamation"] == ""
    assert "Amalgamation(" in r.attrs["amalgamation"]
    assert r["n_vortices"][-1] < 0.6 * plain["n_vortices"][-1]
    assert np.all(r["n_vortices"] <= plain["n_vortices"])
    # the body hardly notices the far wake over this short run
    assert np.max(np.abs(r["theta"] - plain["theta"])) < 1e-2
    assert r.final("speed") == pytest.approx(plain.final("speed"), rel=0.05)

"""Shedding event: Kutta condition with the impulse-preserving jump, placement rules, removal."""

import math

import numpy as np
import pytest

from headway.models.foil.dynamics import FoilModel, body_velocity_of, rest_state
from headway.models.foil.impulse import (
    body_velocity,
    dipole_impulse,
    impulse_to_body,
    kelvin_impulse,
    vortex_unit_impulses,
)
from headway.models.foil.potential import potential_derivative
from headway.models.foil.shedding import (
    PLACEMENTS,
    ConvectivePlacement,
    GPlacement,
    MasonPlacement,
    PlacementContext,
    RadialPlacement,
    kutta_functional,
    kutta_residual,
    kutta_strength,
    make_placement,
    merge_absorbed,
    remove_absorbed,
    shed,
)

MODELS = [FoilModel(), FoilModel(family="fixed-a")]


def busy_state(model, camber=0.12):
    """A state with a wake, a nonzero conserved impulse and a camber that is changing."""
    st = rest_state(model, camber=camber, theta=0.2, x0=0.3 - 0.1j, u=0.4, v=-0.1, omega=0.3)
    shape = model.data(camber).shape
    sT = shape.sigma_T
    sigma = np.array([sT * 1.3 * np.exp(0.2j), sT * 2.0 * np.exp(-0.4j), 1.8j])
    return st.with_(sigma=sigma, gamma=np.array([0.2, -0.15, 0.05]), ids=np.array([0, 1, 2]), n_shed=3)


def independent_dW_T(model, state, camber_rate):
    """dW/dsigma at the trailing point from the building blocks alone (numpy sums)."""
    shape = model.data(state.camber).shape
    Pb, Lb = impulse_to_body(state.impulse, state.angular_impulse, state.x0, state.theta)
    U, Om = body_velocity(shape, camber_rate, state.sigma, state.gamma, impulse=Pb, angular_impulse=Lb)
    return complex(potential_derivative(shape, np.array([shape.sigma_T]), U, Om, camber_rate, state.sigma,
                                        state.gamma)[0])


@pytest.mark.parametrize("model", MODELS, ids=["kelly", "fixed-a"])
@pytest.mark.parametrize("name", sorted(PLACEMENTS))
def test_kutta_holds_after_the_jump(model, name):
    st = busy_state(model)
    sdot = 0.8
    new, ev = shed(model, st, sdot, make_placement(name), 0.01)
    # recomputed with the building blocks: velocity solve (star) and numpy potentials
    assert abs(independent_dW_T(model, new, sdot)) < 1e-10
    assert ev.residual < 1e-10
    assert abs(kutta_functional(model, new, sdot)) < 1e-10
    assert abs(ev.gamma) > 1e-3  # a real release, not a trivial zero


@pytest.mark.parametrize("model", MODELS, ids=["kelly", "fixed-a"])
def test_classic_mistake_violates_kutta(model):
    """Solving with the pre-jump velocity and then letting (star) jump leaves a residual O(Gamma M^-1 p)."""
    st = busy_state(model)
    sdot = 0.8
    sigma_new = model.data(st.camber).sigma_T * 1.1
    right = kutta_strength(model, st, sdot, sigma_new)
    wrong = kutta_strength(model, st, sdot, sigma_new, include_jump=False)
    add = lambda g: st.with_(sigma=np.append(st.sigma, sigma_new), gamma=np.append(st.gamma, g))  # noqa: E731
    assert kutta_residual(model, add(right.gamma), sdot) < 1e-10
    assert kutta_residual(model, add(wrong.gamma), sdot) > 1e-4
    assert abs(wrong.gamma - right.gamma) > 1e-4 * abs(right.gamma)


def test_jump_matches_velocity_solve_and_impulse_is_preserved():
    model = MODELS[0]
    st = busy_state(model)
    sdot = -0.5
    U0, Om0 = body_velocity_of(model, st.x0, st.theta, st.camber, st.sigma, st.gamma, st.impulse,
                               st.angular_impulse, sdot)
    new, ev = shed(model, st, sdot, MasonPlacement(), 0.01)
    U1, Om1 = body_velocity_of(model, new.x0, new.theta, new.camber, new.sigma, new.gamma, new.impulse,
                               new.angular_impulse, sdot)
    assert abs((U1 - U0) - ev.dU) < 1e-13 and abs((Om1 - Om0) - ev.dOmega) < 1e-13
    assert abs(ev.dU) > 0
    shape = model.data(st.camber).shape
    P0, L0 = kelvin_impulse(shape, U0, Om0, sdot, st.sigma, st.gamma)
    P1, L1 = kelvin_impulse(shape, U1, Om1, sdot, new.sigma, new.gamma)
    assert abs(P1 - P0) < 1e-12 and abs(L1 - L0) < 1e-12
    # the far-field dipole sees the same linear impulse before and after
    D0 = dipole_impulse(shape, U0, Om0, sdot, st.sigma, st.gamma, n=1024)
    D1 = dipole_impulse(shape, U1, Om1, sdot, new.sigma, new.gamma, n=1024)
    assert abs(D1 - D0) < 1e-10


def test_shape_change_alone_forces_shedding():
    model = MODELS[0]
    st = rest_state(model, camber=0.1)
    assert kutta_functional(model, st, 0.0) == pytest.approx(0.0, abs=1e-14)
    assert abs(kutta_functional(model, st, 1.0)) > 1e-2
    new, ev = shed(model, st, 1.0, RadialPlacement(0.05), 0.01)
    assert abs(ev.gamma) > 1e-3 and ev.residual < 1e-10


def context(model, st, previous=None, interval=0.01, sdot=0.7):
    return PlacementContext(model, st, sdot, interval, previous)


def test_bisector_is_kelly_lab_direction():
    """e = F''(sigma_T) sigma_T^2/|.| equals exp(i(pi + 2 beta)), beta = arg(zeta_c - a) (notes 6.3)."""
    for s in (-0.25, 0.0, 0.1, 0.3):
        model = MODELS[0]
        ctx = context(model, rest_state(model, camber=s))
        shape = ctx.shape
        beta = np.angle(shape.zeta_c - shape.a)
        assert abs(ctx.bisector - np.exp(1j * (np.pi + 2 * beta))) < 1e-12
        # points on it are in the fluid and at the requested distance
        for d in (1e-4, 1e-2, 0.3):
            sig = ctx.on_bisector(d)
            assert abs(sig) > 1
            assert abs(shape.map(sig) - ctx.Z_T - d * ctx.bisector) < 1e-10


def test_mason_closed_form_matches_cube_root_formula():
    """Branch-free form against KL's Z_T + d/(1 + m^1/3 + m^2/3) with principal roots (|psi| < pi/2)."""
    model = MODELS[0]
    st = rest_state(model, camber=0.15)
    shape = model.data(st.camber).shape
    beta = np.angle(shape.zeta_c - shape.a)
    for psi in (-1.4, -0.6, 0.0, 0.3, 1.2):
        ctx = context(model, st)
        prev = ctx.Z_T + 0.4 * np.exp(1j * psi) * ctx.bisector
        sig = MasonPlacement()(context(model, st, previous=prev))
        d = prev - ctx.Z_T
        m = (d / abs(d)) ** 2 * np.exp(-4j * beta)
        c = m ** (1 / 3)
        expected = ctx.Z_T + d / (1 + c + c * c)
        assert abs(shape.map(sig) - expected) < 1e-12
    # on the bisector: the one-third rule
    prev = ctx.Z_T + 0.3 * ctx.bisector
    sig = MasonPlacement()(context(model, st, previous=prev))
    assert abs(shape.map(sig) - (ctx.Z_T + 0.1 * ctx.bisector)) < 1e-12


def test_mason_first_vortex_uses_seed():
    model = MODELS[0]
    st = rest_state(model, camber=0.0)
    ctx = context(model, st)
    seed = ctx.shape.map(1.2 * ctx.sigma_T)
    sig = MasonPlacement(seed=1.2)(ctx)
    # zero camber: the seed lies on the bisector, so the vortex is at one third of it
    assert abs(ctx.shape.map(sig) - (ctx.Z_T + (seed - ctx.Z_T) / 3)) < 1e-12


def test_radial_rule():
    model = MODELS[0]
    ctx = context(model, rest_state(model, camber=0.2))
    sig = RadialPlacement(0.05)(ctx)
    assert sig == pytest.approx(ctx.sigma_T * 1.05, abs=1e-15)
    # lands near the bisector at about |F''| delta^2 / 2
    dist = abs(ctx.shape.map(sig) - ctx.Z_T)
    assert dist == pytest.approx(abs(ctx.shape.d2map(ctx.sigma_T)) * 0.05**2 / 2, rel=0.1)


@pytest.mark.parametrize("interval", [0.02, 0.005])
def test_g_rule_is_a_fixed_point_and_shrinks_with_interval(interval):
    model = MODELS[0]
    st = rest_state(model, camber=0.0)
    ctx = context(model, st, interval=interval, sdot=3.6)
    rule = GPlacement()
    d = rule.offset(ctx)
    g = abs(ctx.strength(ctx.on_bisector(d)))
    assert d == pytest.approx(0.5 * math.sqrt(g * interval), rel=1e-7)
    if interval == 0.005:
        d_coarse = rule.offset(context(model, st, interval=0.02, sdot=3.6))
        assert d < d_coarse


def test_convective_rule_fixed_point():
    model = MODELS[0]
    st = busy_state(model)
    ctx = context(model, st, interval=0.01, sdot=0.7)
    sig = ConvectivePlacement(c=0.5)(ctx)
    d = abs(ctx.shape.map(sig) - ctx.Z_T)
    g = abs(ctx.strength(sig))
    assert d == pytest.approx(0.5 * 0.01 * (abs(ctx.edge_velocity()) + g / (2 * math.pi * d)), rel=1e-6)


def test_unknown_placement():
    with pytest.raises(ValueError, match="placement"):
        make_placement("nearby")


def test_removal_rule_logs_and_resolves_velocity():
    model = MODELS[0]
    st = busy_state(model).with_(t=1.25)
    touching = st.sigma[0] / abs(st.sigma[0]) * (1 + 1e-6)
    st = st.with_(sigma=np.array([touching, st.sigma[1], st.sigma[2]]))
    out, log = remove_absorbed(st, tol=1e-5)
    assert out.n_vortices == 2 and out.n_removed == 1
    assert len(log) == 1 and log[0].t == 1.25 and log[0].gamma == st.gamma[0] and log[0].id == 0
    assert np.array_equal(out.ids, [1, 2])
    # the impulse is kept: the velocity re-solved without the vortex matches (star) from the blocks
    shape = model.data(out.camber).shape
    Pb, Lb = impulse_to_body(out.impulse, out.angular_impulse, out.x0, out.theta)
    U_ref, Om_ref = body_velocity(shape, 0.0, out.sigma, out.gamma, impulse=Pb, angular_impulse=Lb)
    U, Om = body_velocity_of(model, out.x0, out.theta, out.camber, out.sigma, out.gamma, out.impulse,
                             out.angular_impulse, 0.0)
    assert abs(U - U_ref) < 1e-13 and abs(Om - Om_ref) < 1e-13
    # nothing to remove: same object back
    same, none = remove_absorbed(out, tol=1e-5)
    assert same is out and none == []


@pytest.mark.parametrize("model", MODELS, ids=["kelly", "fixed-a"])
def test_merge_keeps_circulation_and_linear_impulse(model):
    """A vortex at the body is merged into the newest one: circulation and the linear vortex impulse
    (from the unit impulses p_k of the impulse module) are kept, so the body-velocity jump is
    M^{-1} [0, 0, dL] with dL the (small) change of the vortex angular impulse, nothing else."""
    st = busy_state(model).with_(t=0.5)
    touching = st.sigma[0] / abs(st.sigma[0]) * (1 + 1e-6)
    st = st.with_(sigma=np.array([touching, st.sigma[1], st.sigma[2]]))
    out, log = merge_absorbed(model, st, tol=1e-5)
    assert out.n_vortices == 2 and out.n_removed == 1 and np.array_equal(out.ids, [1, 2])
    assert len(log) == 1 and log[0].id == 0 and log[0].into == 2 and log[0].gamma == st.gamma[0]
    assert out.gamma.sum() == pytest.approx(st.gamma.sum(), abs=1e-15)
    assert out.gamma[-1] == pytest.approx(st.gamma[0] + st.gamma[2], abs=1e-15)
    assert abs(out.sigma[-1]) > 1.0
    shape = model.data(st.camber).shape
    p0, l0 = vortex_unit_impulses(shape, st.sigma)
    p1, l1 = vortex_unit_impulses(shape, out.sigma)
    assert abs(out.gamma @ p1 - st.gamma @ p0) < 1e-14
    assert out.impulse == st.impulse and out.angular_impulse == st.angular_impulse
    U0, Om0 = body_velocity_of(model, st.x0, st.theta, st.camber, st.sigma, st.gamma, st.impulse,
                               st.angular_impulse, 0.0)
    U1, Om1 = body_velocity_of(model, out.x0, out.theta, out.camber, out.sigma, out.gamma, out.impulse,
                               out.angular_impulse, 0.0)
    dL = float(st.gamma @ l0 - out.gamma @ l1)
    V = np.linalg.solve(model.data(st.camber).inertia, [0.0, 0.0, dL])
    np.testing.assert_allclose([(U1 - U0).real, (U1 - U0).imag, Om1 - Om0], V, rtol=1e-9, atol=1e-14)
    # nothing to merge: same object back; every vortex absorbed: deleted instead
    same, none = merge_absorbed(model, out, tol=1e-5)
    assert same is out and none == []
    lone = st.with_(sigma=st.sigma[:1], gamma=st.gamma[:1], ids=st.ids[:1])
    gone, log = merge_absorbed(model, lone, tol=1e-5)
    assert gone.n_vortices == 0 and log[0].into == -1


@pytest.mark.parametrize("model", MODELS, ids=["kelly", "fixed-a"])
def test_placement_strength_is_the_kutta_strength(model):
    # the placement's candidate strengths reuse the state's part of the Kutta solve: same numbers
    st = busy_state(model)
    ctx = PlacementContext(model, st, 0.8, 0.01, None)
    for d in (1e-3, 0.02, 0.3):
        sigma = ctx.on_bisector(d)
        assert ctx.strength(sigma) == kutta_strength(model, st, 0.8, sigma).gamma
    U, Om = body_velocity_of(model, st.x0, st.theta, st.camber, st.sigma, st.gamma, st.impulse, st.angular_impulse,
                             0.8)
    assert ctx.body_velocity == (U, Om)
    assert ctx.edge_velocity() == complex(U + 1j * Om * ctx.Z_T + 0.8 * ctx.shape.dmap_ds(ctx.sigma_T))

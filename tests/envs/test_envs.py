"""The Gymnasium environments: API, determinism, physics, and the paper's laws through them.

The references are independent of the environments' own stepping: scipy's adaptive DOP853 for
the cart's held-input kernel, the cart's energy (conserved with the mass frozen), ``simulate_cart``
for Fig. 4, Gymnasium's ``SyncVectorEnv`` for the vector env, ``simulate_foil`` for the foil (its
driver loop with a frozen shape, and the continuous Fig. 2 law), and the foil's circulation and
impulse recomputed from the flow.
"""
from __future__ import annotations

import math
import re
import runpy
import warnings
from pathlib import Path

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")

from gymnasium.utils.env_checker import check_env  # noqa: E402

import headway  # noqa: E402
import headway.envs  # noqa: E402,F401
from headway.envs.cart import CartHeadingEnv  # noqa: E402
from headway.envs.cart_kernel import advance_held  # noqa: E402
from headway.envs.cart_vector import CartHeadingVectorEnv  # noqa: E402
from headway.envs.foil import FoilSwimEnv  # noqa: E402
from headway.models import cart as model  # noqa: E402
from headway.models.foil.diagnostics import diagnostics  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "examples" / "cart_p_law_env.py"
CART, FOIL = "headway/CartHeading-v0", "headway/FoilSwim-v0"

#: check_env's advice that is not a failure: unbounded velocities, and a rate bound other than 1.
ADVISORY = ("infinity", "symmetric and normalized")


def _check(env):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env.unwrapped)
    other = [str(w.message) for w in caught if not any(a in str(w.message) for a in ADVISORY)]
    assert not other, other


# -------------------------------------------------------------------------------------------------
# registration and the Gymnasium API
# -------------------------------------------------------------------------------------------------


def test_both_ids_are_registered_with_float32_box_spaces():
    for env_id, n_obs in ((CART, 5), (FOIL, 6)):
        env = gym.make(env_id)
        assert env.spec.id == env_id
        assert env.action_space.shape == (1,) and env.action_space.dtype == np.float32
        assert env.observation_space.shape == (n_obs,) and env.observation_space.dtype == np.float32
        assert env.observation_space.low[0] == np.float32(-math.pi)  # the wrapped heading error
        env.close()
    assert gym.make(CART).action_space.high[0] == 1.0  # c'' bound, L/T^2
    assert gym.make(FOIL).action_space.high[0] == 4.0  # camber-rate bound, L/T


def test_check_env_passes_on_the_cart():
    _check(gym.make(CART))


def test_check_env_passes_on_the_foil():
    _check(gym.make(FOIL, t_final=0.05))


@pytest.mark.parametrize("env_id", [CART, FOIL])
def test_reset_is_deterministic_in_the_seed_alone(env_id):
    env = gym.make(env_id).unwrapped
    obs1, info1 = env.reset(seed=7)
    for _ in range(3):
        env.step(env.action_space.high)
    obs2, info2 = env.reset(seed=7)  # whatever happened before
    fresh_obs, fresh_info = gym.make(env_id).unwrapped.reset(seed=7)
    np.testing.assert_array_equal(obs1, obs2)
    np.testing.assert_array_equal(obs1, fresh_obs)
    assert info1 == info2 == fresh_info
    # the two draws: the requested direction in [-pi, pi), the heading within the perturbation of it
    assert -math.pi <= info1["theta_desired"] < math.pi
    assert abs(info1["theta"] - info1["theta_desired"]) <= env.task.heading_perturbation
    assert obs1[0] == np.float32(info1["theta"] - info1["theta_desired"])
    assert np.all(obs1[1:] == 0)  # from rest, mass centred, shape at rest
    other = {gym.make(env_id).unwrapped.reset(seed=s)[1]["theta_desired"] for s in range(5)}
    assert len(other) == 5


def test_a_cart_episode_repeats_exactly_under_the_same_seed_and_actions():
    actions = np.random.default_rng(3).uniform(-0.2, 0.2, (50, 1)).astype(np.float32)

    def rollout():
        env = gym.make(CART).unwrapped
        out = [env.reset(seed=11)[0]]
        out += [np.append(env.step(a)[0], env.fleet.states[0]) for a in actions]
        return np.concatenate(out)

    np.testing.assert_array_equal(rollout(), rollout())


# -------------------------------------------------------------------------------------------------
# the cart
# -------------------------------------------------------------------------------------------------


def test_the_held_input_kernel_matches_scipys_adaptive_dop853():
    from scipy.integrate import solve_ivp

    p = model.CartParameters()
    par = np.array([[p.a, p.b, p.M, p.J, p.m]])
    y0 = model.state_from_velocities(p, 0.3, -0.2, 1.2, 0.05, 0.02, -1.0, 0.1)
    ours, ref = y0.reshape(1, 7).copy(), y0.copy()
    for a in np.random.default_rng(1).uniform(-0.5, 0.5, 60):
        advance_held(par, ours, np.array([a]), 1.0, parallel=False)
        ref = solve_ivp(lambda t, y: model.state_derivative(p, y, a), (0.0, 1.0), ref, method="DOP853",  # noqa: B023
                        rtol=1e-13, atol=1e-13).y[:, -1]
    scale = np.maximum(np.abs(ref), 1.0)
    assert np.max(np.abs(ours[0] - ref) / scale) < 1e-12  # round-off: 1e-14 measured


def test_with_the_mass_frozen_the_cart_keeps_its_energy():
    env = gym.make(CART).unwrapped
    p = env.params
    env.reset(seed=0, options={"u": 0.2, "omega": 0.05, "c": 0.7})
    e0 = model.energy(p, 0.2, 0.05, 0.7, 0.0)
    for _ in range(500):  # c'' = 0 with c' = 0: the mass is frozen; nothing works on the cart
        obs, *_ = env.step(np.zeros(1, np.float32))
    s = env.fleet.states[0]
    omega, u = model.velocities(p, s[3], s[4], s[5], s[6])
    assert s[5] == 0.7 and s[6] == 0.0
    assert abs(model.energy(p, u, omega, s[5], s[6]) / e0 - 1) < 1e-10
    assert np.hypot(s[0], s[1]) > 10  # it went somewhere


def test_the_reward_is_the_documented_sum_of_progress_heading_and_effort():
    env = gym.make(CART, progress_weight=2.0, heading_weight=0.5, effort_weight=3.0, control_interval=0.5).unwrapped
    _, info = env.reset(seed=4, options={"u": 0.3, "omega": 0.02})
    for a in (0.1, -0.4, 5.0):  # the last one clipped to accel_max = 1
        obs, r, *_, new = env.step(np.array([a], np.float32))
        d = (math.cos(info["theta_desired"]), math.sin(info["theta_desired"]))
        progress = (new["x"] - info["x"]) * d[0] + (new["y"] - info["y"]) * d[1]
        e = math.remainder(new["theta"] - new["theta_desired"], 2 * math.pi)
        held = min(float(np.float32(a)), 1.0)
        assert new["c_ddot"] == pytest.approx(held)
        assert r == pytest.approx(2.0 * progress - 0.5 * (1 - math.cos(e)) * 0.5 - 3.0 * held**2 * 0.5, rel=1e-12)
        info = new


def test_an_episode_ends_at_the_rail_or_after_t_final():
    env = gym.make(CART, c_max=1.9, t_final=30.0).unwrapped
    env.reset(seed=0)
    c = []
    terminated = truncated = False
    while not (terminated or truncated):
        obs, _, terminated, truncated, info = env.step(env.action_space.high)
        c.append(float(obs[3]))
    # c'' = 1 from rest: c = t^2 / 2 passes 1.9 in the second interval
    assert terminated and not truncated and info["t"] == 2.0
    assert c == pytest.approx([0.5, 2.0], rel=1e-6)
    env.reset(seed=0)
    steps = 0
    while True:
        steps += 1
        *_, terminated, truncated, _ = env.step(np.zeros(1, np.float32))
        if terminated or truncated:
            break
    assert truncated and not terminated and steps == 30


def test_the_p_law_example_reproduces_fig4_final_speeds():
    ns = runpy.run_path(str(EXAMPLE), run_name="example")
    out = ns["main"]()  # its asserts: each final speed within 1e-3 of simulate_cart's, ratio 2
    tol = ns["TOLERANCE"]
    for kp in (0.25, 1.0):
        env_speed, ref_speed = out[kp]
        assert env_speed == pytest.approx(ref_speed, rel=tol)
    assert out[0.25][1] == pytest.approx(0.029127, abs=1e-6)  # Fig. 4 at kp = 0.25 (docs/cart.md: half of 0.0583)
    assert out["ratio"] == pytest.approx(2.0, rel=2 * tol)  # sqrt of the gain ratio, exact for the continuous law
    assert out["sampled"][1]  # the law sampled at the interval's start drives the mass off its rail


# -------------------------------------------------------------------------------------------------
# the vector cart env
# -------------------------------------------------------------------------------------------------


def test_the_vector_env_is_gymnasiums_sync_vector_env_of_single_carts():
    n, kw = 5, dict(t_final=6.0, c_max=3.0)
    ours = gym.make_vec(CART, num_envs=n, vectorization_mode="vector_entry_point", **kw)
    assert isinstance(ours.unwrapped, CartHeadingVectorEnv)
    ref = gym.vector.SyncVectorEnv([lambda: CartHeadingEnv(**kw) for _ in range(n)])
    o1, _ = ours.reset(seed=21)
    o2, _ = ref.reset(seed=21)
    np.testing.assert_array_equal(o1, o2)
    rng = np.random.default_rng(5)
    ends = 0
    for _ in range(20):  # several episodes each: rail terminations, truncations, next-step resets
        a = rng.uniform(-1.0, 1.0, (n, 1)).astype(np.float32)
        got, want = ours.step(a), ref.step(a)
        for x, y in zip(got[:4], want[:4]):
            np.testing.assert_array_equal(x, y)
        ends += int(np.sum(got[2] | got[3]))
    assert ends >= n and np.any(got[2])


def test_the_vector_env_parallel_and_serial_agree_exactly():
    a = np.random.default_rng(2).uniform(-0.3, 0.3, (10, 64)).astype(np.float32)
    runs = []
    for parallel in (True, False):
        env = CartHeadingVectorEnv(64, parallel=parallel, t_final=4.0)
        obs = [env.reset(seed=1)[0]]
        obs += [env.step(x)[0] for x in a]
        runs.append(np.stack(obs))
    np.testing.assert_array_equal(*runs)


# -------------------------------------------------------------------------------------------------
# the foil
# -------------------------------------------------------------------------------------------------


def test_the_foil_with_a_frozen_shape_is_simulate_foils_run():
    u, v, omega, dt = 0.5, 0.1, 0.3, 0.01
    res = headway.simulate_foil(control=headway.NoControl(), initial=headway.FoilInitial(u=u, v=v, omega=omega),
                                shedding=headway.Shedding(interval=2 * dt),
                                numerics=headway.FoilNumerics(t_final=0.3, dt=dt, output_dt=2 * dt))
    env = FoilSwimEnv(interval=2 * dt, substeps=2, t_final=0.3)
    obs, info = env.reset(seed=0, options={"theta": 0.0, "u": u, "v": v, "omega": omega})
    rows = [(info["x"], info["y"], info["theta"], *obs[1:4])]
    for _ in range(len(res.t) - 1):
        obs, _, _, _, info = env.step(np.zeros(1, np.float32))
        rows.append((info["x"], info["y"], info["theta"], *obs[1:4]))
    rows = np.array(rows)
    for j, name in enumerate(("x", "y", "theta")):
        np.testing.assert_allclose(rows[:, j], res[name], rtol=0, atol=1e-12)
    for j, name in enumerate(("u", "v", "omega")):
        np.testing.assert_allclose(rows[:, 3 + j], res[name], rtol=0, atol=1e-6)  # observed in float32
    assert info["n_vortices"] == res.final("n_vortices") > 5  # it shed


def test_the_foil_keeps_its_camber_limit_circulation_and_impulse():
    env = FoilSwimEnv(t_final=1.0)
    env.reset(seed=0, options={"theta": 0.0, "heading": 0.0})
    cmax, dt = env.foil.camber_max, env.task.interval
    camber = []
    for k in range(40):  # full rate up for 0.2, then down: the limit is reached on the way each time
        a = 4.0 if k < 20 else -4.0
        obs, *_ = env.step(np.array([a], np.float32))
        camber.append(float(env.swimmer.state.camber))
        assert abs(camber[-1]) <= cmax + 1e-12
        if abs(camber[-1]) >= cmax - 1e-12 and np.sign(camber[-1]) == np.sign(a):
            assert obs[5] == 0  # held at the bound: the rate in force is 0
    assert camber[5] == pytest.approx(6 * 4.0 * dt, abs=1e-12)  # s = s' t before the bound (exactly)
    assert max(camber) == pytest.approx(cmax) and min(camber) == pytest.approx(-cmax)
    st = env.swimmer.state
    d = diagnostics(env.swimmer.model, st, float(obs[5]))
    # from rest: total impulse 0 and Kelvin's total circulation 0, both recomputed from the flow
    assert st.n_vortices > 20
    assert abs(d["circulation_total"]) < 1e-8 * np.sum(np.abs(st.gamma))
    assert abs(complex(d["impulse_x"], d["impulse_y"])) < 1e-8 and abs(d["angular_impulse"]) < 1e-8


def test_the_fig2_law_through_the_foil_env_follows_simulate_foil():
    dt, t_final = 0.01, 2.0
    ref = headway.simulate_foil(kp=12.0, heading=0.3, t_final=t_final, dt=dt, output_dt=0.1, shedding_interval=dt)
    env = gym.make(FOIL, interval=dt, t_final=t_final)
    obs, _ = env.reset(seed=0, options={"heading": 0.3, "theta": 0.0})
    truncated = False
    while not truncated:
        obs, _, terminated, truncated, info = env.step(np.array([12.0 * obs[0]], np.float32))
        assert not terminated
    # the rate held over each release interval against the continuous law: an O(dt) difference
    # (measured 0.3 % of the speed at dt = 0.01, 0.02 % at 0.005)
    assert info["t"] == pytest.approx(t_final)
    assert info["speed"] == pytest.approx(ref.final("speed"), rel=0.01)
    assert info["theta"] == pytest.approx(ref.final("theta"), abs=5e-3)
    assert np.hypot(info["x"] - ref.final("x"), info["y"] - ref.final("y")) < 0.01
    assert ref.final("speed") > 0.3  # it swims


# -------------------------------------------------------------------------------------------------
# frames
# -------------------------------------------------------------------------------------------------


def test_rgb_array_frames_draw_the_vehicles():
    frames = []
    for env_id, kw in ((CART, {}), (FOIL, {"t_final": 0.1})):
        env = gym.make(env_id, render_mode="rgb_array", **kw)
        env.reset(seed=0)
        for _ in range(5):
            env.step(env.action_space.high)
        frames.append(env.render())
    vec = CartHeadingVectorEnv(2, render_mode="rgb_array")
    vec.reset(seed=0)
    vec.step(np.full((2, 1), 0.5, np.float32))
    frames += list(vec.render())
    for f in frames:
        assert f.dtype == np.uint8 and f.ndim == 3 and f.shape[2] == 3
        assert np.mean(np.any(f < 200, axis=2)) > 1e-3  # something dark is drawn on the white frame
    assert CartHeadingEnv().render() is None


# -------------------------------------------------------------------------------------------------
# the documentation's example
# -------------------------------------------------------------------------------------------------


def test_the_gymnasium_section_of_the_interfaces_document_runs():
    text = (ROOT / "docs" / "interfaces.md").read_text(encoding="utf-8")
    section = re.search(r"^## Gymnasium environments\n(.*?)(?=^## |\Z)", text, re.S | re.M)
    assert section, "no section '## Gymnasium environments' in docs/interfaces.md"
    blocks = re.findall(r"```python\n(.*?)```", section.group(1), re.S)
    assert blocks and all("assert " in b for b in blocks)
    for i, block in enumerate(blocks):
        exec(compile(block, f"interfaces.md, Gymnasium environments, block {i + 1}", "exec"), {})

"""Hardware in the loop without hardware: the loop against offline references, replay, watchdog, UDP.

The references are computed here, independently of the code under test: the sampled-data cart
by scipy's ``solve_ivp`` (DOP853, one solve per control interval, the command frozen from the
state at the interval's start) on the right-hand side of :mod:`headway.models.cart`; the
three-segment foil against a circular-arc camber line in closed form and against a camber line
built from the foil's densely sampled boundary.
"""
from __future__ import annotations

import json
import math
import re
import time
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import minimize_scalar

from headway.control.laws import PID, Prescribed, Proportional
from headway.hil.foil_joints import MeanCamberLine, camber_to_joint_angles, joint_angles_to_camber, three_segment_fit
from headway.hil.log import LoopLog
from headway.hil.loop import ControlLoop
from headway.hil.protocol import ActuatorSink, Command, PoseSource, SimulatedClock, WallClock
from headway.hil.sinks import RecordingSink, Tee, UdpJsonReceiver, UdpJsonSink, decode_command
from headway.hil.sources import ReplaySource, SimulatedCart, write_pose_csv
from headway.models.cart import CartParameters, state_derivative, state_from_velocities
from headway.models.foil.geometry import JoukowskiShape, fixed_a_family, kelly_family
from headway.simulation.cart import CartInitial, CartNumerics, simulate_cart

CART = CartParameters()  # a = 3, b = 2, M = 1, J = 4, m = 0.5
MOVING = CartInitial(x=0.5, y=-0.2, theta=0.1, u=0.4, omega=0.05, c=0.3, c_dot=-0.02)
P_LAW = Proportional(kp=1.0, heading=0.4)


def offline_zero_order_hold(params, initial, kp, heading, rate_hz, n_ticks):
    """States at the ticks and the commands of the sampled P law, one solve_ivp per interval."""
    y = state_from_velocities(params, initial.x, initial.y, initial.theta, initial.u, initial.omega,
                              initial.c, initial.c_dot)
    states, commands = [y], []
    for k in range(n_ticks):
        u = kp * (y[2] - heading)  # frozen from the state sampled at the tick
        sol = solve_ivp(lambda t, s: state_derivative(params, s, u), (k / rate_hz, (k + 1) / rate_hz), y,  # noqa: B023
                        method="DOP853", rtol=1e-12, atol=1e-13)
        assert sol.success
        y = sol.y[:, -1]
        states.append(y)
        commands.append(u)
    return np.array(states), np.array(commands)


# --------------------------------------------------------------------------------------------
# (1) loopback with the simulated plant = the offline sampled-data simulation
# --------------------------------------------------------------------------------------------

def test_loopback_with_the_simulated_cart_equals_the_offline_zero_order_hold_simulation():
    rate, duration = 20.0, 10.0
    n = int(rate * duration)
    plant = SimulatedCart(CART, MOVING)
    log = ControlLoop(plant, plant, P_LAW, rate, watchdog_s=0.2).run(duration)
    states, commands = offline_zero_order_hold(CART, MOVING, 1.0, 0.4, rate, n)
    assert log.reason == "duration" and len(log.ticks) == n
    assert [c.seq for c in log.commands] == list(range(n + 1))
    np.testing.assert_allclose([r.command for r in log.ticks], commands, rtol=0, atol=1e-8)
    poses = np.array([[p.t, p.x, p.y, p.theta] for _, p in log.poses])
    np.testing.assert_allclose(poses[:, 0], np.arange(n) / rate, rtol=0, atol=1e-12)
    np.testing.assert_allclose(poses[:, 1:], states[:n, :3], rtol=0, atol=1e-8)
    # the plant ran to the end of the last interval under the last command, then got the stop
    assert plant.t == pytest.approx(duration, abs=1e-12)
    np.testing.assert_allclose(plant.state, states[n], rtol=0, atol=1e-8)
    assert plant.received[-1].stop and plant.command == 0.0
    # no latency: every command answers the pose of its own tick
    assert np.all(log.latencies == 0.0)


def test_the_sampled_loop_tends_to_the_continuous_law_of_simulate_cart_at_first_order():
    # simulate_cart applies the P law continuously; the loop holds it over each period: the
    # difference is O(1/rate), so halving the period halves it
    duration = 5.0
    cont = simulate_cart(CART, MOVING, P_LAW, CartNumerics(t_final=duration, output_dt=0.1))
    errors = []
    for rate in (10.0, 20.0, 40.0):
        plant = SimulatedCart(CART, MOVING)
        log = ControlLoop(plant, plant, P_LAW, rate, watchdog_s=1.0).run(duration)
        theta = np.array([p.theta for _, p in log.poses])[:: int(rate / 10)]  # at t = 0, 0.1, ...
        errors.append(np.abs(theta - cont["theta"][: len(theta)]).max())
    assert errors[0] > 1e-4  # the sampled law is not the continuous one
    for coarse, fine in zip(errors, errors[1:]):
        assert 1.7 < coarse / fine < 2.3


# --------------------------------------------------------------------------------------------
# (2) replay reproduces the commands exactly
# --------------------------------------------------------------------------------------------

def test_replaying_a_recorded_run_reproduces_its_commands_exactly(tmp_path):
    law = PID(kp=1.0, heading=0.4, ki=0.05, kd=0.5)  # uses the rate estimate and the integral
    plant = SimulatedCart(CART, MOVING, position_noise=0.01, heading_noise=0.01, seed=3, latency=2)
    log = ControlLoop(plant, plant, law, 25.0, watchdog_s=0.3).run(6.0)
    path = log.to_jsonl(tmp_path / "run.jsonl")
    assert LoopLog.from_jsonl(path) == log  # the file holds the run exactly
    sink = RecordingSink()
    replay = ControlLoop(ReplaySource.from_log(path), sink, law, 25.0, watchdog_s=0.3).run(6.0)
    assert replay.commands == log.commands and sink.commands == log.commands  # bit for bit
    assert replay.ticks == log.ticks and replay.reason == log.reason == "duration"
    assert len({c.command for c in log.commands}) > 100  # a real run, not a constant


def test_replaying_a_pose_csv_of_a_run_without_latency_reproduces_it_exactly(tmp_path):
    law = PID(kp=1.0, heading=0.4, kd=0.3)
    plant = SimulatedCart(CART, MOVING, position_noise=0.005, seed=11)
    log = ControlLoop(plant, plant, law, 20.0, watchdog_s=0.2).run(4.0)
    csv_path = write_pose_csv(tmp_path / "poses.csv", [p for _, p in log.poses])
    assert csv_path.read_text().splitlines()[0] == "t,x,y,theta"
    replay = ControlLoop(ReplaySource.from_csv(csv_path), RecordingSink(), law, 20.0, watchdog_s=0.2).run(4.0)
    assert replay.commands == log.commands


# --------------------------------------------------------------------------------------------
# (3) the watchdog
# --------------------------------------------------------------------------------------------

class Dropout:
    """A pose source that goes silent from ``t_cut`` on (a camera losing the marker)."""

    def __init__(self, inner, t_cut):
        self.inner, self.t_cut, self.clock = inner, t_cut, inner.clock

    def read(self):
        return None if self.clock.now() >= self.t_cut else self.inner.read()


@pytest.mark.parametrize("rate, watchdog", [(20.0, 0.25), (30.0, 0.1), (7.0, 0.5)])
def test_the_watchdog_stops_the_actuator_within_one_period_after_the_poses_stop(rate, watchdog):
    plant = SimulatedCart(CART, MOVING)
    source = Dropout(plant, t_cut=2.0)
    assert isinstance(source, PoseSource) and isinstance(plant, ActuatorSink)
    log = ControlLoop(source, plant, P_LAW, rate, watchdog_s=watchdog).run(10.0)
    last_arrival = log.poses[-1][0]
    assert last_arrival < 2.0 <= last_arrival + 1.0 / rate + 1e-12
    assert log.reason == "watchdog"
    late = log.t_end - (last_arrival + watchdog)
    assert 0.0 < late <= 1.0 / rate + 1e-9
    assert log.commands[-1] == Command(log.t_end, 0.0, len(log.commands) - 1, True)
    assert not any(c.stop for c in log.commands[:-1])
    # the plant holds the stop: c'' = 0, so the mass's rate c' stays what it was
    c_dot = plant.state[6]
    plant.clock.sleep_until(log.t_end + 3.0)
    plant.read()
    assert plant.command == 0.0 and plant.state[6] == c_dot


def test_the_watchdog_fires_when_no_pose_ever_comes():
    class Silent:
        def read(self):
            return None

    sink = RecordingSink()
    log = ControlLoop(Silent(), sink, P_LAW, 10.0, watchdog_s=0.35).run(5.0)
    assert log.reason == "watchdog" and log.t_end == pytest.approx(0.4)
    assert sink.commands == [Command(log.t_end, 0.0, 0, True)]


# --------------------------------------------------------------------------------------------
# the simulated plant: noise, latency, wrapped headings
# --------------------------------------------------------------------------------------------

def test_latency_of_k_samples_delays_every_pose_by_k_periods_and_the_loop_measures_it():
    rate, k = 20.0, 3
    plant = SimulatedCart(CART, MOVING, latency=k)
    log = ControlLoop(plant, plant, P_LAW, rate, watchdog_s=0.5).run(3.0)
    np.testing.assert_allclose(log.latencies, k / rate, rtol=0, atol=1e-12)
    assert log.ticks[0].tick == pytest.approx(k / rate)  # nothing to answer before
    for arrival, pose in log.poses:  # each pose is the true one measured k ticks before it came
        j = round(arrival * rate) - k
        assert pose == plant.samples[j]


def test_pose_noise_has_the_requested_spread_and_repeats_with_its_seed():
    def run(seed):
        plant = SimulatedCart(CART, MOVING, position_noise=0.02, heading_noise=0.005, seed=seed)
        return plant, ControlLoop(plant, plant, P_LAW, 50.0, watchdog_s=0.5).run(16.0)

    plant, log = run(5)
    measured = np.array([p[1:] for _, p in log.poses])
    true = np.array([p[1:] for p in plant.samples])
    noise = measured - true
    assert noise.shape == (800, 3)
    np.testing.assert_allclose(noise.std(axis=0), [0.02, 0.02, 0.005], rtol=0.1)
    assert np.all(np.abs(noise.mean(axis=0)) < 4 * np.array([0.02, 0.02, 0.005]) / math.sqrt(800))  # 4 sigma
    assert run(5)[1] == log and run(6)[1].commands != log.commands


def test_wrapped_headings_are_unwrapped_by_the_loop():
    start = CartInitial(theta=3.0, c=0.0)
    law = Proportional(kp=1.0, heading=3.4)  # the turn crosses theta = pi
    plain = SimulatedCart(CART, start)
    wrapped = SimulatedCart(CART, start, wrap_heading=True)
    a = ControlLoop(plain, plain, law, 20.0, 0.2).run(20.0)
    b = ControlLoop(wrapped, wrapped, law, 20.0, 0.2).run(20.0)
    assert max(p.theta for _, p in a.poses) > math.pi + 0.2 and min(p.theta for _, p in b.poses) < -math.pi + 0.2
    np.testing.assert_allclose([c.command for c in b.commands], [c.command for c in a.commands], rtol=0, atol=1e-10)


def test_a_short_wall_clock_run_takes_its_time_and_measures_its_latency():
    clock = WallClock()
    plant = SimulatedCart(CART, MOVING, clock=clock, sample_dt=0.005)  # poses at 200 Hz
    start = time.monotonic()
    log = ControlLoop(plant, plant, P_LAW, 50.0, watchdog_s=0.5).run(0.2)
    assert 0.2 <= time.monotonic() - start < 5.0  # paced by the clock (and bounded)
    assert log.t_end >= 0.2
    assert log.reason == "duration" and len(log.ticks) == 10 and log.commands[-1].stop
    t_cmd = np.array([r.t_command for r in log.ticks])
    assert np.all(t_cmd >= np.array([r.tick for r in log.ticks]))
    assert np.all(log.latencies >= 0) and np.all(log.latencies < 0.5)


def test_what_the_loop_and_the_plant_refuse():
    plant = SimulatedCart(CART, MOVING)
    with pytest.raises(ValueError, match="heading law"):
        ControlLoop(plant, plant, Prescribed(amplitude=0.1), 20.0, 0.2)
    with pytest.raises(ValueError, match="another clock"):
        ControlLoop(plant, plant, P_LAW, 20.0, 0.2, clock=SimulatedClock())
    with pytest.raises(ValueError, match="sample_dt"):
        SimulatedCart(CART, MOVING, clock=WallClock())
    with pytest.raises(ValueError, match="auto"):
        SimulatedCart(CART, CartInitial(c="auto"))
    with pytest.raises(ValueError, match="rate_hz"):
        ControlLoop(plant, plant, P_LAW, 0.0, 0.2)


# --------------------------------------------------------------------------------------------
# (4) UDP JSON lines on the loopback
# --------------------------------------------------------------------------------------------

def test_udp_json_lines_on_the_loopback_arrive_in_order_and_parse():
    sent = [Command(k * 0.01, math.sin(0.1 * k) / 3.0, k, k == 299) for k in range(300)]
    with UdpJsonReceiver(max_messages=400) as rx, UdpJsonSink(rx.port) as link:
        for c in sent:
            link.send(c)
        got = rx.wait_for(len(sent), timeout=2.0)
    assert got == sent and not rx.errors
    for raw, c in zip(rx.lines, sent):
        assert raw.endswith(b"\n")
        assert json.loads(raw) == {"t": c.t, "command": c.command, "seq": c.seq, "stop": c.stop}
    with pytest.raises(ValueError, match="not a command"):
        decode_command(b'{"t": 1}')


def test_a_loop_drives_the_plant_and_a_udp_link_at_once():
    plant = SimulatedCart(CART, MOVING)
    with UdpJsonReceiver(max_messages=200) as rx, UdpJsonSink(rx.port) as link:
        log = ControlLoop(plant, Tee(plant, link), P_LAW, 20.0, watchdog_s=0.2).run(5.0)
        got = rx.wait_for(len(log.commands), timeout=2.0)
    assert got == log.commands == plant.received and len(got) == 101


# --------------------------------------------------------------------------------------------
# the three-segment foil
# --------------------------------------------------------------------------------------------

def arc_family(s, a=1.0):
    """Zero-thickness Joukowski foils: the circle through both critical points maps to a circular
    arc from -2a to 2a whose height is 2 s (the camber line in closed form)."""
    return JoukowskiShape(r_c=math.hypot(a, s), zeta_c=1j * s, a=-a)


def test_zero_camber_gives_straight_joints_and_mirror_camber_mirror_angles():
    assert max(abs(b) for b in camber_to_joint_angles(0.0)) < 1e-12
    for s in (0.05, 0.2, 0.3, 0.5):
        pos, neg = camber_to_joint_angles(s), camber_to_joint_angles(-s)
        assert pos[0] < 0 and pos[1] < 0  # bowed towards +Y: the chain turns clockwise
        np.testing.assert_allclose(neg, [-pos[0], -pos[1]], rtol=0, atol=1e-12)
    fit = three_segment_fit(0.0)
    np.testing.assert_allclose(fit.segment_lengths, fit.chord / 3, rtol=1e-12)


def test_a_circular_arc_camber_line_gives_the_closed_form_joint_angles():
    for s in (0.1, 0.3, -0.4):
        h = 2 * s
        R = (4 + h * h) / (2 * h)  # arc through (-2, 0), (0, h), (2, 0)
        y1 = (h - R) + math.copysign(math.sqrt(R * R - 4 / 9), R)  # the arc above x = -2/3 and 2/3
        beta = -math.atan2(y1, 4 / 3)  # rear segment up by atan(y1 / (4/3)), front down as much
        fit = three_segment_fit(s, arc_family, n_check=400)
        np.testing.assert_allclose(fit.joint_angles, [beta, beta], rtol=0, atol=1e-12)
        np.testing.assert_allclose(fit.joints, [-2, -2 / 3 + 1j * y1, 2 / 3 + 1j * y1, 2], rtol=0, atol=1e-12)
        # the largest offset: the middle segment's sagitta, or where an outer segment runs parallel
        m = y1 / (4 / 3)
        x_star = -m * R / math.sqrt(1 + m * m)  # where the arc's slope is the segment's
        outer = abs((h - R) + math.copysign(math.sqrt(R * R - x_star ** 2), R) - m * (x_star + 2))
        assert fit.max_deviation == pytest.approx(max(abs(h - y1), outer), rel=1e-4)


def independent_camber_line(shape, n=60_000):
    """The mean camber line from the sampled boundary: chord to the farthest point, midpoints of the
    two surfaces interpolated at equal chordwise stations (body-frame points)."""
    zt = complex(shape.Z_T)
    phi0 = np.angle(shape.sigma_T)
    far = minimize_scalar(lambda p: -abs(shape.map(np.exp(1j * p)) - zt), bounds=(phi0 + 0.5, phi0 + 2 * np.pi - 0.5),
                          method="bounded", options={"xatol": 1e-12})
    le = complex(shape.map(np.exp(1j * far.x)))
    e = (le - zt) / abs(le - zt)
    phi = phi0 + np.linspace(0.0, 2 * np.pi, n + 1)
    w = (shape.map(np.exp(1j * phi)) - zt) * np.conj(e)
    side = phi <= far.x
    xi = np.linspace(0.0, abs(le - zt), 20_001)
    up = np.interp(xi, w.real[side], w.imag[side])
    down = np.interp(xi, w.real[~side][::-1], w.imag[~side][::-1])
    curve = zt + e * (xi + 0.5j * (up + down))
    curve[-1] = le  # the nose itself (beyond the last sample of each surface)
    return curve


@pytest.mark.parametrize("family, s", [(kelly_family, 0.1), (kelly_family, 0.3), (kelly_family, -0.25),
                                       (fixed_a_family, 0.15)])
def test_the_segments_lie_within_the_stated_distance_of_the_camber_line(family, s):
    fit = three_segment_fit(s, family)
    curve = independent_camber_line(family(s))

    def distance(z):  # to the polyline through the curve's points: its two pieces at the nearest point
        z = np.atleast_1d(z)
        i = np.clip(np.abs(curve[None, :] - z[:, None]).argmin(axis=1), 1, len(curve) - 2)
        best = np.full(z.shape, np.inf)
        for a, b in ((curve[i - 1], curve[i]), (curve[i], curve[i + 1])):
            f = np.clip(np.real((z - a) * np.conj(b - a)) / np.abs(b - a) ** 2, 0.0, 1.0)
            best = np.minimum(best, np.abs(z - (a + f * (b - a))))
        return best

    assert distance(fit.joints).max() < 1e-6  # the joints and the ends sit on the camber line
    chain = np.concatenate([a + np.linspace(0, 1, 200) * (b - a) for a, b in zip(fit.joints[:-1], fit.joints[1:])])
    d = distance(chain)
    assert d.max() <= fit.max_deviation + 1e-6 and d.max() > 0.9 * fit.max_deviation  # a bound, and tight
    if family is kelly_family:  # the distance stated in the module's docstring
        assert fit.max_deviation <= 0.021 * fit.chord * abs(s) / 0.3


def test_joint_angles_to_camber_inverts_the_map():
    for s in (-0.45, -0.1, 0.0, 0.02, 0.3, 0.5):
        assert joint_angles_to_camber(*camber_to_joint_angles(s)) == pytest.approx(s, abs=1e-12)
    bends = [sum(camber_to_joint_angles(s)) for s in np.linspace(-0.5, 0.5, 11)]
    assert np.all(np.diff(bends) < 0)  # one camber per total bend
    with pytest.raises(ValueError, match="outside"):
        joint_angles_to_camber(-2.0, -2.0)
    assert MeanCamberLine(kelly_family(0.2)).offset([0.0, 1.0, 2.0]).max() > 0  # bowed towards +Y


# --------------------------------------------------------------------------------------------
# the documentation's example runs
# --------------------------------------------------------------------------------------------

def test_the_hardware_in_the_loop_section_of_the_interfaces_document_runs(tmp_path, monkeypatch):
    text = (Path(__file__).resolve().parents[2] / "docs" / "interfaces.md").read_text(encoding="utf-8")
    section = re.search(r"^## Hardware in the loop\n(.*?)(?=^## |\Z)", text, re.S | re.M)
    assert section, "no section '## Hardware in the loop' in docs/interfaces.md"
    blocks = re.findall(r"```python\n(.*?)```", section.group(1), re.S)
    assert blocks and all("assert " in b for b in blocks)
    monkeypatch.chdir(tmp_path)
    namespace = {}
    for i, block in enumerate(blocks):
        exec(compile(block, f"interfaces.md, Hardware in the loop, block {i + 1}", "exec"), namespace)

"""A third vehicle through the front door: one package (tests/sleigh_rotor) plus one register().

The Chaplygin sleigh steered by an internal rotor (equations and conventions in
``sleigh_rotor.model``) is parsed by ``headway.parse_scenario``, run by ``headway.simulate`` and
plotted by ``Result.plot`` without any of them naming it, and driven by headway's own law objects
through the control-law protocol. The physics is checked against the closed form of the free
sleigh, the no-slip constraint, a conservation law and the linearised closed loop.
"""
import copy
import math
import tomllib

import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")

import headway  # noqa: E402
from headway.io.common import ScenarioError  # noqa: E402
from headway.registry import Vehicle, get, kinds, register, unregister  # noqa: E402

from sleigh_rotor import (  # noqa: E402
    SleighInitial,
    SleighNumerics,
    SleighParameters,
    free_motion,
    model,  # noqa: E402
    parse_sleigh,
    run_sleigh,
    simulate_sleigh,
)

PANELS = (("theta", "heading θ (rad)"), ("speed", "speed of centre of mass"), ("rotor_rate", "rotor rate φ' (rad/T)"))

SCENARIO = tomllib.loads("""
[vehicle]
kind = "sleigh"
m = 1.0
I = 1.0       # locked inertia about the centre of mass, rotor included
a = 0.5       # knife edge behind the centre of mass
J_r = 0.2

[initial]
u = 1.0       # moving: the knife edge damps the heading only while the sleigh moves

[control]
law = "proportional"   # rotor acceleration = kp (theta - heading)
kp = 1.0
heading = 0.5

[simulation]
t_final = 80.0
output_dt = 0.05
""")


@pytest.fixture
def sleigh():
    """The sleigh registered for one test, and removed again."""
    vehicle = register(Vehicle(kind="sleigh", parse=parse_sleigh, run=run_sleigh, panels=PANELS,
                               internal_variable="rotor_rate", rest_velocities=("u", "omega", "rotor_rate")))
    yield vehicle
    unregister("sleigh")


def _with(raw, section, key, value):
    raw = copy.deepcopy(raw)
    raw[section][key] = value
    return raw


# -- the physics -------------------------------------------------------------------------------

def test_free_sleigh_follows_the_closed_form_whatever_the_rotor_spins_at():
    """Zero rotor acceleration (NoControl holds the rotor rate): the classical sleigh."""
    p = SleighParameters()
    u0, om0 = 0.3, 0.8
    res = simulate_sleigh(p, SleighInitial(u=u0, omega=om0, rotor_rate=2.0), headway.NoControl(),
                          SleighNumerics(t_final=30.0, output_dt=0.05))
    assert res.completed and res.kind == "sleigh"
    u, om, th = free_motion(p, res.t, u0, om0)
    np.testing.assert_allclose(res["u"], u, atol=1e-9)
    np.testing.assert_allclose(res["omega"], om, atol=1e-9)
    np.testing.assert_allclose(res["theta"], th, atol=1e-9)
    assert np.ptp(res["sleigh_energy"]) < 1e-12 and np.all(res["rotor_rate"] == 2.0)
    # u tends to sqrt(u0^2 + (I + m a^2)/m omega0^2), the heading rate to 0
    U = math.sqrt(u0**2 + (p.I + p.m * p.a**2) / p.m * om0**2)
    assert abs(res.final("u") - U) < 1e-6 and abs(res.final("omega")) < 1e-4
    # the motor holding the rotor rate does work: the total energy is not conserved
    assert np.ptp(res["energy"]) > 0.1


def test_the_knife_edge_does_not_slip_sideways():
    """Finite differences of the sampled knife-edge path: no lateral velocity; C does slip."""
    p = SleighParameters()
    res = simulate_sleigh(p, SleighInitial(u=1.0), headway.Proportional(kp=1.0, heading=0.5),
                          SleighNumerics(t_final=10.0, output_dt=0.005))
    th = res["theta"]
    px, py = model.knife_edge(p, res["x"], res["y"], th)

    def lateral(x, y):
        return (-np.sin(th) * np.gradient(x, res.t) + np.cos(th) * np.gradient(y, res.t))[1:-1]

    assert np.abs(lateral(px, py)).max() < 1e-4 * res["speed"].max()
    np.testing.assert_allclose(lateral(res["x"], res["y"]), p.a * res["omega"][1:-1], atol=1e-4)
    assert np.abs(p.a * res["omega"]).max() > 0.05


def test_knife_edge_at_the_centre_of_mass_conserves_angular_momentum():
    """a = 0: the reaction has no moment about C, so I omega + J_r phi' is conserved and u is constant."""
    p = SleighParameters(a=0.0)
    law = headway.Prescribed(offset=0.5, amplitude=3.0, frequency=2.0)  # the rotor rate (rad/T)
    res = simulate_sleigh(p, SleighInitial(u=0.7, omega=0.1), law, SleighNumerics(t_final=10.0, output_dt=0.05))
    h = res["angular_momentum"]
    assert np.ptp(h) < 1e-10 and abs(h[0] - (p.I * 0.1 + p.J_r * 0.5)) < 1e-12
    assert np.ptp(res["u"]) < 1e-12 and np.ptp(res["omega"]) > 0.5  # the rotor does turn the body


# -- through headway's front door ---------------------------------------------------------------

def test_the_registered_sleigh_is_parsed_and_simulated(sleigh):
    assert "sleigh" in kinds() and get("sleigh") is sleigh
    sc = headway.parse_scenario(SCENARIO, "sleigh.toml")
    assert sc.kind == "sleigh" and isinstance(sc.control, headway.Proportional)
    assert sc.vehicle == SleighParameters(m=1.0, I=1.0, a=0.5, J_r=0.2) and sc.initial.u == 1.0
    seen = []
    res = headway.simulate(sc, progress=lambda t, T: seen.append(t))
    assert res.completed and res.kind == "sleigh" and res.attrs["scenario_source"] == "sleigh.toml"
    assert seen[-1] == 80.0


def test_result_plot_draws_the_registered_panels(sleigh):
    res = headway.simulate(headway.parse_scenario(_with(SCENARIO, "simulation", "t_final", 5.0)))
    fig = res.plot()
    assert [a.get_ylabel() for a in fig.axes] == [label for _, label in PANELS]
    assert len(fig.axes[0].lines) == 2  # heading and its setpoint
    np.testing.assert_array_equal(fig.axes[2].lines[0].get_ydata(), res["rotor_rate"])
    matplotlib.pyplot.close(fig)


def test_proportional_rotor_law_brings_the_heading_to_the_setpoint(sleigh):
    """alpha = kp e: linearised about the straight run at speed U,

        (I + m a^2) e'' + m a U e' + J_r kp e = 0,

    a damped oscillator (the knife edge supplies the damping, a U > 0), so the P law alone
    converges with zero steady error; decay rate and period are those of this equation."""
    res = headway.simulate(headway.parse_scenario(SCENARIO))
    p, t, e = res.attrs, res.t, res["theta"] - 0.5
    np.testing.assert_allclose(res["rotor_acceleration"], 1.0 * e, rtol=1e-12)  # the law's input was applied
    late = t >= 60.0
    assert abs(e[late].mean()) < 1e-6 and np.abs(e[late]).max() < 1e-5 and abs(res.final("omega")) < 1e-6
    # the peaks of |e| decay at the linearised rate, half a period apart
    K, U = p["I"] + p["m"] * p["a"] ** 2, res.final("u")
    zeta_wn, wn2 = p["m"] * p["a"] * U / (2 * K), p["J_r"] * 1.0 / K
    a = np.abs(e)
    peaks = [i for i in range(1, len(a) - 1) if a[i - 1] <= a[i] > a[i + 1] and t[i] > 20.0]
    rate = np.polyfit(t[peaks], np.log(a[peaks]), 1)[0]
    assert rate == pytest.approx(-zeta_wn, rel=0.01)
    assert 2 * np.diff(t[peaks]).mean() == pytest.approx(2 * math.pi / math.sqrt(wn2 - zeta_wn**2), rel=0.01)
    # the knife edge only speeds the sleigh up (m u' = m a omega^2), and the rotor ends spinning at
    # the rate the angular impulse of the reaction sets: J_r dphi' + K domega = -m a int u omega dt
    assert np.all(np.diff(res["u"]) >= -1e-12) and res.final("u") > 1.02
    om, rr = res["omega"], res["rotor_rate"]
    impulse = -p["m"] * p["a"] * np.trapezoid(res["u"] * om, t)
    assert p["J_r"] * (rr[-1] - rr[0]) + K * (om[-1] - om[0]) == pytest.approx(impulse, rel=1e-4)


def test_pid_law_runs_in_the_same_protocol_and_damps_faster(sleigh):
    """The derivative term (on the heading rate, a state here) adds J_r kd / K to the damping."""
    pid = copy.deepcopy(SCENARIO)
    pid["control"].update(law="pid", kd=2.0)
    res, p_res = (headway.simulate(headway.parse_scenario(raw)) for raw in (pid, SCENARIO))
    window = (res.t > 30.0) & (res.t < 40.0)
    assert np.abs(res["theta"][window] - 0.5).max() < 0.1 * np.abs(p_res["theta"][window] - 0.5).max()
    assert abs(res["theta"][-1] - 0.5) < 1e-9
    # the integral is the law's own state, integrated with the sleigh's
    pid["control"]["ki"] = 0.05
    pid["simulation"]["t_final"] = 10.0
    res = headway.simulate(headway.parse_scenario(pid))
    e, xi = res["theta"] - 0.5, res["heading_error_integral"]
    np.testing.assert_allclose(xi, [np.trapezoid(e[: i + 1], res.t[: i + 1]) for i in range(len(e))], atol=1e-4)
    np.testing.assert_allclose(res["rotor_acceleration"], e + 0.05 * xi + 2.0 * res["omega"], rtol=1e-12)


@pytest.mark.parametrize("section, key, value, dotted", [
    ("vehicle", "J_r", 2.0, "vehicle.J_r"),        # more than the locked inertia
    ("vehicle", "m", -1.0, "vehicle.m"),
    ("vehicle", "b", 1.0, "vehicle.b"),            # the cart's key, unknown here
    ("vehicle", "kind", "sled", "vehicle.kind"),
    ("initial", "u", "fast", "initial.u"),
    ("control", "kp", [[1.0, 2.0]], "control.kp[0][0]"),
    ("control", "law", "waypoints", "control.law"),
    ("simulation", "output_dt", 100.0, "simulation.output_dt"),
])
def test_bad_values_are_refused_by_dotted_key(sleigh, section, key, value, dotted):
    with pytest.raises(ScenarioError) as exc:
        headway.parse_scenario(_with(SCENARIO, section, key, value))
    assert exc.value.key == dotted and str(exc.value).startswith(dotted)


def test_speed_request_is_refused_for_a_vehicle_without_the_symmetry(sleigh):
    raw = copy.deepcopy(SCENARIO)
    del raw["control"]["kp"]
    raw["control"]["speed"] = 1.5
    sc = headway.parse_scenario(raw)
    with pytest.raises(ScenarioError, match="no gain-to-speed symmetry") as exc:
        headway.simulate(sc)
    assert exc.value.key == "control.speed"


def test_unregistered_the_kind_is_unknown_again():
    register(Vehicle(kind="sleigh", parse=parse_sleigh, run=run_sleigh))
    with pytest.raises(ValueError, match="already registered"):
        register(Vehicle(kind="sleigh", parse=parse_sleigh, run=run_sleigh))
    unregister("sleigh")
    assert "sleigh" not in kinds() and set(kinds()) >= {"cart", "foil"}
    with pytest.raises(ScenarioError) as exc:
        headway.parse_scenario(SCENARIO)
    assert exc.value.key == "vehicle.kind"

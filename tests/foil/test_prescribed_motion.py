"""The foil in prescribed motion: the loads by the impulse rate and by the pressure integral.

Checks against independently known values: the added mass of the circle (closed form) and of the
Kelly-lab foil (its closed-form total inertia less the body's), the Kutta-Joukowski lift with the
steady Kutta circulation of a Joukowski foil, finite differences of the fluid impulse and energy
along the motion, the momentum of the release cut, and the energy balance of a run.
"""
import math

import numpy as np
import pytest

from headway.io.common import ScenarioError
from headway.io.scenario import parse_scenario
from headway.models.foil import loads as ld
from headway.models.foil.dynamics import FoilModel, FoilState, body_velocity_of
from headway.models.foil.energy import vortex_energy
from headway.models.foil.impulse import body_inertia, kelly_inertia_matrix, vortex_unit_impulses
from headway.models.foil.shedding import kutta_strength, make_placement
from headway.simulation.foil import FoilNumerics, Shedding
from headway.simulation.prescribed_motion import FoilMotion, Sinusoid, mean_loads, simulate_prescribed_motion

KELLY, FIXED_A, CIRCLE = FoilModel(), FoilModel(family="fixed-a"), FoilModel(family="circle")


def wake(model, n=4, seed=0, camber=0.1):
    """A state with ``n`` random vortices at ``|sigma|`` in 1.2..2.7."""
    rng = np.random.default_rng(seed)
    sigma = (1.2 + 1.5 * rng.random(n)) * np.exp(2j * np.pi * rng.random(n))
    return FoilState(t=0.0, x0=0j, theta=0.0, camber=camber, sigma=sigma, gamma=rng.normal(scale=0.3, size=n),
                     ids=np.arange(n), n_shed=n)


GENERAL = ld.Kinematics(t=0.0, x0=0.3 + 0.2j, theta=0.4, camber=0.1, U=0.8 - 0.3j, Omega=0.5, camber_rate=0.7,
                        dU=0.2 + 0.9j, dOmega=-0.7, camber_acceleration=-1.3)

MOTION = FoilMotion(surge=Sinusoid(rate=1.0, amplitude=0.2, frequency=0.3),
                    heave=Sinusoid(amplitude=0.5, frequency=0.2, phase=0.3),
                    pitch=Sinusoid(offset=0.1, amplitude=0.3, frequency=0.2, phase=1.2),
                    camber=Sinusoid(offset=0.05, amplitude=0.1, frequency=0.25), pivot=0.6 + 0.1j)


# ----------------------------------------------------------------------------- kinematics
def test_kinematics_of_a_pivot_are_the_derivatives_of_the_motion():
    """``U``, ``dU`` of the body origin against central differences of the motion's ``x0(t)``."""
    t, h = 1.3, 1e-4
    k = MOTION.kinematics(t)
    x = [MOTION.kinematics(t + j * h).x0 for j in (-1, 0, 1)]
    th = [MOTION.kinematics(t + j * h).theta for j in (-1, 0, 1)]
    vel = (x[2] - x[0]) / (2 * h)
    acc = (x[2] - 2 * x[1] + x[0]) / h**2
    assert k.velocity == pytest.approx(vel, abs=1e-7)
    assert np.exp(1j * k.theta) * (k.dU + 1j * k.Omega * k.U) == pytest.approx(acc, abs=1e-5)
    assert k.Omega == pytest.approx((th[2] - th[0]) / (2 * h), abs=1e-8)
    zp = k.x0 + np.exp(1j * k.theta) * MOTION.pivot  # the pivot follows (surge, heave)
    assert zp == pytest.approx(complex(MOTION.surge.value(t), MOTION.heave.value(t)), abs=1e-14)


# ----------------------------------------------------------------------------- added mass
def test_circle_feels_minus_its_added_mass_times_its_acceleration():
    """Circle of radius r (Lamb, Sec. 92): added mass pi rho r^2, no moment about the centre, so
    ``F = -pi rho r^2 a``, ``M = 0`` and ``P = pi rho r^2 a . v`` whatever the motion (by both routes)."""
    motion = FoilMotion(surge=Sinusoid(rate=0.7, amplitude=0.3, frequency=0.4),
                        heave=Sinusoid(amplitude=0.2, frequency=0.3), pitch=Sinusoid(amplitude=0.5, frequency=0.2),
                        pivot=0.4 - 0.2j)
    t, h = 0.8, 1e-4
    kin = motion.kinematics(t)
    x = [motion.kinematics(t + j * h).x0 for j in (-1, 0, 1)]  # Z = 0 is the centre
    vel, acc = (x[2] - x[0]) / (2 * h), (x[2] - 2 * x[1] + x[0]) / h**2
    ma = math.pi * CIRCLE.rho * CIRCLE.r_c**2
    st = ld.with_prescribed_impulse(CIRCLE, FoilState(0.0, 0j, 0.0, 0.0), kin)
    for loads in (ld.impulse_loads(CIRCLE, st, kin), ld.pressure_loads(CIRCLE, st, kin)):
        assert loads.force == pytest.approx(-ma * acc, rel=1e-6)
        assert abs(loads.moment) < 1e-12
        assert loads.power == pytest.approx(ma * np.real(np.conj(acc) * vel), rel=1e-6)


def test_kelly_foil_accelerated_from_rest_feels_its_closed_form_added_mass():
    """From rest (``V = 0``): ``F = -M_a V'``, ``M_0 = -(M_a V')_3`` with ``M_a`` the closed-form total
    inertia (Xiong's eq. 8.10) less the body's (area, first and polar moments)."""
    for camber in (0.0, 0.2):
        shape = KELLY.data(camber).shape
        Ma = kelly_inertia_matrix(shape) - body_inertia(shape)
        kin = ld.Kinematics(t=0.0, x0=0j, theta=0.3, camber=camber, dU=0.6 - 1.1j, dOmega=0.8)
        want = -Ma @ kin.dV
        st = ld.with_prescribed_impulse(KELLY, FoilState(0.0, 0j, 0.3, camber), kin)
        for loads in (ld.impulse_loads(KELLY, st, kin), ld.pressure_loads(KELLY, st, kin)):
            assert loads.force * np.exp(-0.3j) == pytest.approx(complex(want[0], want[1]), rel=1e-9)
            assert loads.moment == pytest.approx(want[2], rel=1e-9)
            assert loads.power == pytest.approx(0.0, abs=1e-12)  # no velocity yet


# ----------------------------------------------------------------------------- the two routes
@pytest.mark.parametrize("model", [KELLY, FIXED_A, CIRCLE], ids=["kelly", "fixed-a", "circle"])
@pytest.mark.parametrize("n", [0, 5])
def test_impulse_rate_and_pressure_integral_agree_at_any_instant(model, n):
    """Force, moment, power and its camber part by the two routes, with vortices and camber change."""
    st = ld.with_prescribed_impulse(model, wake(model, n, seed=n), GENERAL)
    a, b = ld.impulse_loads(model, st, GENERAL), ld.pressure_loads(model, st, GENERAL)
    scale = abs(a.force)
    assert abs(a.force - b.force) < 1e-10 * scale
    assert a.moment == pytest.approx(b.moment, rel=1e-10, abs=1e-10 * scale)
    assert a.power == pytest.approx(b.power, rel=1e-10, abs=1e-10 * scale)
    assert a.camber_power == pytest.approx(b.camber_power, rel=1e-10, abs=1e-10 * scale)


def test_frozen_shape_energy_rate_is_minus_force_dot_velocity():
    """For a rigid motion the energy rate (route (a)'s power) is ``-(F . V_0 + M_0 Omega)`` of the
    impulse rate: two derivations, one from the energy, one from the impulse."""
    kin = ld.Kinematics(t=0.0, x0=1.0, theta=-0.2, camber=0.15, U=1.1 + 0.4j, Omega=-0.6, dU=-0.3j, dOmega=0.2)
    st = ld.with_prescribed_impulse(KELLY, wake(KELLY, 6, seed=2, camber=0.15), kin)
    a = ld.impulse_loads(KELLY, st, kin)
    rigid = -(np.real(np.conj(a.force) * kin.velocity) + a.moment * kin.Omega)
    assert a.power == pytest.approx(rigid, rel=1e-11)
    assert abs(a.camber_power) < 1e-11 * abs(a.power)


def _advance(model, st, motion, t0, t1, steps=8):
    """The vortices carried from t0 to t1 by RK4 along the prescribed motion (either direction)."""
    h = (t1 - t0) / steps
    y = st.sigma
    for i in range(steps):
        t = t0 + i * h

        def f(tt, yy):
            return ld.vortex_rates(model, st.with_(sigma=yy), motion.kinematics(tt))[1]

        k1 = f(t, y)
        k2 = f(t + h / 2, y + h / 2 * k1)
        k3 = f(t + h / 2, y + h / 2 * k2)
        k4 = f(t + h, y + h * k3)
        y = y + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return st.with_(sigma=y)


@pytest.mark.parametrize("model", [KELLY, FIXED_A], ids=["kelly", "fixed-a"])
def test_loads_are_the_rates_of_the_fluid_impulse_and_energy_along_the_motion(model):
    """Central differences in time of the fluid impulse and energy (state functions), the vortices
    moved by RK4 along the prescribed motion: ``F = -dP/dt``, ``M_O = -dL/dt``, ``P = dE/dt``."""
    t, h = 1.1, 2e-4
    kin = MOTION.kinematics(t)
    st = wake(model, 5, seed=4, camber=kin.camber)
    ends = [_advance(model, st, MOTION, t, t + s * h, steps=2) for s in (-1, 1)]
    kins = [MOTION.kinematics(t + s * h) for s in (-1, 1)]
    P = [ld.fluid_impulse(model, e, k) for e, k in zip(ends, kins)]
    E = [ld.fluid_energy(model, e, k) for e, k in zip(ends, kins)]
    a = ld.impulse_loads(model, st, kin)
    F = -(P[1][0] - P[0][0]) / (2 * h)
    MO = -(P[1][1] - P[0][1]) / (2 * h)
    assert abs(a.force - F) < 1e-6 * abs(a.force)
    assert a.moment_about(0j) == pytest.approx(MO, rel=1e-6)
    assert a.power == pytest.approx((E[1] - E[0]) / (2 * h), rel=1e-6)


# ----------------------------------------------------------------------------- steady lift
def _kutta_circulation(model, camber, speed, alpha):
    """Steady Kutta circulation of a Joukowski foil: the circle theorem in the circle plane with the
    stream ``conj(V) r_c sigma`` and ``W'(sigma_T) = 0`` give ``Gamma = 4 pi r_c |V| sin(alpha + beta)``,
    ``beta = arg(-sigma_T)`` (Milne-Thomson, Theoretical Aerodynamics, ch. 6)."""
    shape = model.data(camber).shape
    beta = float(np.angle(-(shape.a - shape.zeta_c) / shape.r_c))
    return 4 * math.pi * shape.r_c * speed * math.sin(alpha + beta)


@pytest.mark.parametrize("camber, alpha", [(0.0, 0.1), (0.1, -0.05)])
def test_steady_translation_with_its_starting_vortex_far_away_feels_the_kutta_joukowski_lift(camber, alpha):
    """A foil advancing at speed U along +x at incidence alpha, bound circulation Gamma_K (the
    starting vortex -Gamma_K a distance D behind): lift rho U Gamma_K, no drag, to O(c/D)."""
    U = 1.3
    GK = _kutta_circulation(KELLY, camber, U, alpha)
    kin = ld.Kinematics(t=0.0, x0=0j, theta=alpha, camber=camber, U=U * np.exp(-1j * alpha))
    shape = KELLY.data(camber).shape
    errors = []
    for D in (1e2, 1e3):
        sigma = shape.inverse(np.array([np.exp(-1j * alpha) * (-D)]))
        st = ld.with_prescribed_impulse(KELLY, FoilState(0.0, 0j, alpha, camber, sigma=sigma,
                                                         gamma=np.array([-GK]), ids=np.array([0]), n_shed=1), kin)
        a, b = ld.impulse_loads(KELLY, st, kin), ld.pressure_loads(KELLY, st, kin)
        assert abs(a.force - b.force) < 1e-9 * abs(a.force)
        errors.append(abs(a.force / (1j * KELLY.rho * GK * U) - 1))
    assert errors[1] < 1e-3
    assert 5 < errors[0] / errors[1] < 20  # first order in c/D


def test_lift_from_rest_approaches_kutta_joukowski_as_the_starting_vortex_recedes():
    """Impulsive start at incidence, shedding: the lift deficit decays like 1/t (the starting vortex
    recedes at the free stream, Wagner's problem), so the 1/t-extrapolation of t = 20 and 40 gives
    the steady lift rho U Gamma_K; the induced drag goes to zero the same way."""
    camber, alpha = 0.05, 0.08
    motion = FoilMotion(surge=Sinusoid(rate=1.0), pitch=Sinusoid(offset=alpha), camber=Sinusoid(offset=camber))
    res = simulate_prescribed_motion(motion=motion, shedding=Shedding(interval=0.1),
                                     numerics=FoilNumerics(t_final=40.0, dt=0.1, output_dt=4.0))
    assert res.completed
    LK = KELLY.rho * _kutta_circulation(KELLY, camber, 1.0, alpha)
    lift = dict(zip(res.t, res["lift"]))
    drag = dict(zip(res.t, -res["thrust"]))
    assert all(np.diff(res["lift"][1:]) > 0) and lift[40.0] < LK  # rising towards it from below
    assert (2 * lift[40.0] - lift[20.0]) / LK == pytest.approx(1.0, abs=0.01)
    bound = dict(zip(res.t, res["bound_circulation"]))
    assert (2 * bound[40.0] - bound[20.0]) * KELLY.rho / LK == pytest.approx(1.0, abs=0.015)
    assert abs(2 * drag[40.0] - drag[20.0]) < 0.005 * LK < drag[20.0]


# ----------------------------------------------------------------------------- releases
@pytest.mark.parametrize("placement", ["convective", "radial", "g"])
def test_a_release_holds_the_body_velocity_and_books_its_impulse_by_both_routes(placement):
    st = ld.with_prescribed_impulse(KELLY, wake(KELLY, 4, seed=1), GENERAL)
    new, ev = ld.shed_prescribed(KELLY, st, GENERAL, make_placement(placement), 0.01)
    assert ev.residual < 1e-12
    U, Om = body_velocity_of(KELLY, new.x0, new.theta, new.camber, new.sigma, new.gamma, new.impulse,
                             new.angular_impulse, GENERAL.camber_rate)
    assert abs(U - GENERAL.U) < 1e-12 and abs(Om - GENERAL.Omega) < 1e-12  # the agent holds the motion
    assert ev.gamma == pytest.approx(kutta_strength(KELLY, st, GENERAL.camber_rate, ev.sigma,
                                                    include_jump=False).gamma, rel=1e-12)
    # route (a): the impulse -Gamma [p, l] of the new vortex with its image and sheet
    shape = KELLY.data(GENERAL.camber).shape
    p, l = vortex_unit_impulses(shape, np.array([ev.sigma]))
    rot = np.exp(1j * GENERAL.theta)
    assert ev.impulse == pytest.approx(-ev.gamma * rot * p[0], rel=1e-12)
    assert ev.angular_impulse == pytest.approx(-ev.gamma * l[0], rel=1e-12)
    # route (b) by sheet quadrature differs by the momentum of the cut from the edge to the vortex
    Zn, ZT = complex(shape.map(ev.sigma)), shape.Z_T
    cut = 1j * KELLY.rho * ev.gamma * (Zn - ZT)
    assert abs(ev.impulse - ev.pressure_impulse - rot * cut) < 1e-10 * abs(ev.impulse)
    assert ev.angular_impulse - ev.pressure_angular_impulse == pytest.approx(
        0.5 * KELLY.rho * ev.gamma * (abs(Zn) ** 2 - abs(ZT) ** 2), rel=1e-9)


def test_release_energy_is_the_change_of_the_vortex_energy():
    """The run's O(N) energy bookkeeping at a release against the O(N^2) vortex energy before and after."""
    st = ld.with_prescribed_impulse(KELLY, wake(KELLY, 6, seed=3), GENERAL)
    new, ev = ld.shed_prescribed(KELLY, st, GENERAL, make_placement("convective"), 0.01)
    want = vortex_energy(KELLY, new) - vortex_energy(KELLY, st)
    assert ev.energy == pytest.approx(want, rel=1e-12)
    assert ld.fluid_energy(KELLY, new, GENERAL) - ld.fluid_energy(KELLY, st, GENERAL) == pytest.approx(want, rel=1e-12)


# ----------------------------------------------------------------------------- runs
HEAVE_PITCH = FoilMotion(surge=Sinusoid(rate=1.0), heave=Sinusoid(amplitude=1.2, frequency=0.125),
                         pitch=Sinusoid(amplitude=0.4, frequency=0.125, phase=math.pi / 2), pivot=0.6)


def test_without_shedding_the_work_of_both_routes_is_the_fluid_energy_gained():
    motion = FoilMotion(surge=Sinusoid(rate=0.5), heave=Sinusoid(amplitude=0.4, frequency=0.5),
                        pitch=Sinusoid(amplitude=0.3, frequency=0.5, phase=1.0),
                        camber=Sinusoid(amplitude=0.15, frequency=0.5))
    res = simulate_prescribed_motion(motion=motion, shedding=Shedding(enabled=False),
                                     numerics=FoilNumerics(t_final=1.0, dt=0.02, output_dt=0.1), integrate_loads=True)
    gained = res["fluid_energy"] - res["fluid_energy"][0]
    scale = np.max(np.abs(gained))
    assert np.max(np.abs(res["power_integral"] - gained)) < 1e-7 * scale
    assert np.max(np.abs(res["pressure_power_integral"] - gained)) < 1e-7 * scale
    # and the exact mean force is the impulse's: the stage integral of the force agrees to RK4's error
    P = res["fluid_impulse_x"] + 1j * res["fluid_impulse_y"]
    I = res["force_integral_x"] + 1j * res["force_integral_y"]
    assert np.max(np.abs(I + (P - P[0]))) < 1e-7 * np.max(np.abs(P))


@pytest.mark.slow
def test_with_shedding_the_routes_agree_to_a_difference_that_falls_with_dt():
    """Heave and pitch with shedding: the samples agree to round-off; the window means (route (a)
    exact from the fluid impulse, route (b) the stage-integrated pressure force plus its release
    impulses) differ by the momentum of the release cuts, first order in the shedding interval;
    and the power of both routes closes the fluid's energy budget."""
    diffs = []
    for dt in (0.05, 0.025):
        res = simulate_prescribed_motion(motion=HEAVE_PITCH, shedding=Shedding(interval=dt),
                                         numerics=FoilNumerics(t_final=1.0, dt=dt, output_dt=dt),
                                         integrate_loads=True)
        assert res.completed and res["thrust"][-1] > 0
        F = res["force_x"] + 1j * res["force_y"]
        Fp = res["pressure_force_x"] + 1j * res["pressure_force_y"]
        assert np.max(np.abs(F - Fp)) < 1e-10 * np.max(np.abs(F))
        assert np.max(np.abs(res["power"] - res["pressure_power"])) < 1e-10 * np.max(np.abs(res["power"]))
        m = mean_loads(res)
        diffs.append(abs(complex(m["force_x"] - m["pressure_force_x"], m["force_y"] - m["pressure_force_y"])))
        assert m["pressure_power"] == pytest.approx(m["power"], rel=5e-3)
        assert m["input_power"] == pytest.approx(m["power"] + m["thrust"] * 1.0, rel=1e-12)
    assert diffs[1] < diffs[0] and 1.6 < diffs[0] / diffs[1] < 2.5


# ----------------------------------------------------------------------------- scenarios
def _scenario(**control):
    con = {"law": "prescribed_motion", "surge_rate": 1.0, "heave_amplitude": 1.2, "pitch_amplitude": 0.4,
           "pitch_phase": math.pi / 2, "frequency": 0.125, "pivot": [0.6, 0.0]} | control
    return {"vehicle": {"kind": "foil"}, "control": con, "shedding": {"interval": 0.02},
            "simulation": {"t_final": 0.1, "dt": 0.02, "output_dt": 0.02}}


def test_scenario_keys_build_the_motion_and_errors_name_the_key():
    sc = parse_scenario(_scenario())
    assert isinstance(sc.control, FoilMotion) and sc.kind == "foil"
    assert sc.control.pitch == Sinusoid(amplitude=0.4, frequency=0.125, phase=math.pi / 2)
    assert sc.control.pivot == 0.6 and sc.control.surge.rate == 1.0 and sc.control.surge.frequency == 0.125
    for bad, key in (({"heave_amplitude": "big"}, "control.heave_amplitude"),
                     ({"pitch_frequency": -1.0}, "control.pitch_frequency"),
                     ({"camber_amplitude": 1.5}, "control.camber_amplitude"),
                     ({"kp": 12.0}, "control.kp"), ({"pivot": [1.0]}, "control.pivot")):
        with pytest.raises(ScenarioError) as exc:
            parse_scenario(_scenario(**bad))
        assert exc.value.key == key
    raw = _scenario() | {"initial": {"theta": 0.1}}
    with pytest.raises(ScenarioError) as exc:
        parse_scenario(raw)
    assert exc.value.key == "initial"
    raw = _scenario()
    raw["shedding"]["interval"] = 0.03
    with pytest.raises(ScenarioError) as exc:
        parse_scenario(raw)
    assert exc.value.key == "shedding.interval"  # the free foil's own checks still apply


def test_bundled_heave_pitch_scenario_runs_from_the_command_line_and_writes_the_loads(tmp_path):
    import xarray as xr

    from headway import scenarios
    from headway.cli import main

    text = scenarios.path("foil-heave-pitch").read_text().replace("t_final = 24.0", "t_final = 0.2")
    src = tmp_path / "hp.toml"
    src.write_text(text)
    out = tmp_path / "hp.nc"
    assert main(["run", str(src), "-o", str(out)]) == 0
    with xr.open_dataset(out, engine="h5netcdf") as ds:
        assert ds.attrs["law"] == "prescribed_motion"
        for name, units in (("force_x", "M L/T^2"), ("force_y", "M L/T^2"), ("moment", "M L^2/T^2"),
                            ("power", "M L^2/T^3"), ("pressure_force_x", "M L/T^2"), ("thrust", "M L/T^2"),
                            ("pressure_power", "M L^2/T^3"), ("release_impulse_x", "M L/T")):
            assert ds[name].attrs["units"] == units and ds[name].attrs["long_name"]
            assert np.all(np.isfinite(ds[name].values))
        F = ds["force_x"].values + 1j * ds["force_y"].values
        Fp = ds["pressure_force_x"].values + 1j * ds["pressure_force_y"].values
        assert np.max(np.abs(F - Fp)) < 1e-10 * np.max(np.abs(F))

"""One control-law protocol for both vehicles, and parameter objects that refuse bad values at once."""
import math

import numpy as np
import pytest

import headway
from headway import (
    PID,
    CartInitial,
    CartNumerics,
    CartParameters,
    FoilInitial,
    FoilNumerics,
    FoilParameters,
    Proportional,
    Schedule,
    Shedding,
    simulate_cart,
    simulate_foil,
)
from headway.control.laws import LAW_FEEDBACK, Gains


def test_one_law_object_drives_both_vehicles():
    law = headway.Proportional(kp=12.0, heading=0.3)  # plain numbers become schedules
    assert law.kp == Schedule.constant(12.0) and law.heading == Schedule.constant(0.3)
    cart = simulate_cart(CartParameters(), CartInitial(), law, CartNumerics(t_final=1.0, output_dt=0.001))
    foil = simulate_foil(FoilParameters(camber_max=0.9), FoilInitial(), law, Shedding(interval=0.02),
                         FoilNumerics(t_final=0.2, dt=0.02, output_dt=0.1))
    assert cart.completed and foil.completed
    for r in (cart, foil):
        assert np.all(r["theta_desired"] == 0.3) and np.all(r["kp"] == 12.0)
    # the input each driver applied is the law's: ds/dt for the foil at every sample, c'' for the
    # cart (central differences of c' on a fine grid)
    np.testing.assert_allclose(foil["camber_rate"], 12.0 * (foil["theta"] - 0.3), rtol=1e-12)
    c_ddot = np.gradient(cart["c_dot"], cart.t)[1:-1]
    np.testing.assert_allclose(c_ddot, 12.0 * (cart["theta"][1:-1] - 0.3), rtol=1e-5)


def test_the_same_keyword_form_and_objects_give_the_same_foil_run():
    a = simulate_foil(kp=12.0, heading=0.3, t_final=0.2, dt=0.02, shedding_interval=0.02, output_dt=0.1)
    b = simulate_foil(FoilParameters(), FoilInitial(), Proportional(12.0, 0.3), Shedding(interval=0.02),
                      FoilNumerics(t_final=0.2, dt=0.02, output_dt=0.1))
    for name in ("x", "y", "theta", "camber", "speed"):
        np.testing.assert_array_equal(a[name], b[name])
    with pytest.raises(TypeError):
        simulate_foil(FoilParameters(), kp=1.0)


@pytest.mark.parametrize("make, field", [
    (lambda: CartNumerics(t_final=-5), "t_final"),
    (lambda: CartNumerics(output_dt=0), "output_dt"),
    (lambda: Proportional("x", 0.3), "kp"),
    (lambda: Proportional(1.0, "north"), "heading"),
    (lambda: Proportional(1.0, 0.3, sign=2), "sign"),
    (lambda: PID(1.0, 0.3, ki=-1.0), "ki"),
    (lambda: CartInitial(c="middle"), "c"),
    (lambda: CartParameters(M=-1.0), "M"),
    (lambda: FoilParameters(k=1.5), "k"),
    (lambda: FoilParameters(camber_max=1.2), "camber_max"),
    (lambda: FoilNumerics(dt=0.01, t_final=0.015), "t_final"),
    (lambda: Shedding(placement="nowhere"), "placement"),
])
def test_bad_values_fail_at_construction_naming_the_field(make, field):
    with pytest.raises(ValueError) as exc:
        make()
    assert str(exc.value).startswith(field), str(exc.value)


def test_pid_means_the_continuous_law():
    g = Gains(kp=2.0, theta_d=0.5, ki=0.3, kd=0.7)
    assert g.input(1.0, 0.2, 0.1) == pytest.approx(2.0 * 0.5 + 0.3 * 0.1 + 0.7 * 0.2)
    # a heading rate that depends on the input: theta' = r0 + r1 u, solved exactly
    u = g.solve_with_rate(1.0, 0.1, 0.2, -0.4)
    assert u == pytest.approx(g.input(1.0, 0.2 - 0.4 * u, 0.1))
    assert Gains(1.0, 0.0, e_max=0.2).input(3.0) == pytest.approx(0.2)  # the error is clipped
    assert PID(1.0, 0.3).n_states == 1 and Proportional(1.0, 0.3).n_states == 0


def test_laws_pack_themselves_for_the_batch():
    law = Proportional([[0.0, 1.0], [5.0, 2.0]], [[0.0, 0.1], [3.0, 0.2]], sign=-1)
    p = law.pack(10.0)
    assert p.code == LAW_FEEDBACK and p.seg_t == (0.0, 3.0, 5.0)
    assert p.seg_kp == (-1.0, -1.0, -2.0) and p.seg_theta_d == (0.1, 0.2, 0.2)
    with pytest.raises(ValueError):
        PID(1.0, 0.3, ki=1.0).pack(10.0)
    assert math.isinf(law.heading_error_max)


def test_the_gait_law_is_the_p_law_on_an_oscillating_reference():
    from headway.control.laws import Gait

    num = FoilNumerics(t_final=0.4, dt=0.02, output_dt=0.02)
    foil, sh = FoilParameters(camber_max=0.9), Shedding(interval=0.02)
    still = simulate_foil(foil, FoilInitial(), Gait(12.0, 0.3, amplitude=0.0, frequency=5.0), sh, num)
    plain = simulate_foil(foil, FoilInitial(), Proportional(12.0, 0.3), sh, num)
    for name in ("theta", "camber", "speed"):
        np.testing.assert_array_equal(still[name], plain[name])
    a, w, ph = 0.2, 5.0, 0.4
    r = simulate_foil(foil, FoilInitial(), Gait(12.0, 0.3, amplitude=a, frequency=w, phase=ph), sh, num)
    ref = 0.3 + a * np.sin(w * r.t + ph)
    np.testing.assert_allclose(r["theta_desired"], ref, rtol=1e-14)
    np.testing.assert_allclose(r["camber_rate"], 12.0 * (r["theta"] - ref), rtol=1e-12, atol=1e-14)
    cart = simulate_cart(CartParameters(), CartInitial(), Gait(1.0, 0.0, amplitude=a, frequency=w),
                         CartNumerics(t_final=1.0, output_dt=0.001))
    np.testing.assert_allclose(np.gradient(cart["c_dot"], cart.t)[1:-1],
                               (cart["theta"] - a * np.sin(w * cart.t))[1:-1], rtol=1e-4, atol=1e-6)
    with pytest.raises(ValueError, match="^amplitude"):
        Gait(1.0, 0.0, amplitude=-0.1)
    with pytest.raises(ValueError):
        Gait(1.0, 0.0, amplitude=0.1).pack(10.0)


def test_a_gait_scenario():
    sc = headway.parse_scenario({"vehicle": {"kind": "foil", "drag_coefficient": 0.2},
                                 "control": {"law": "gait", "kp": 12.0, "heading": 0.3,
                                             "amplitude": [[0.0, 0.2], [30.0, 0.1]], "frequency": 6.0}})
    assert sc.control.name == "gait" and sc.control.amplitude(31.0) == 0.1
    assert sc.control.breakpoints(0.0, 40.0) == [30.0]
    with pytest.raises(headway.ScenarioError) as exc:
        headway.parse_scenario({"vehicle": {"kind": "foil"}, "control": {"law": "gait", "kp": 1.0, "frequency": 0}})
    assert exc.value.key == "control.frequency"

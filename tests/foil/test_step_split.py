"""A step that goes unstable (a close vortex pair) is redone in halves; other steps are plain RK4."""
import numpy as np

from headway.control.laws import NoControl
from headway.models.foil.dynamics import FoilModel, rest_state
from headway.models.foil.impulse import impulse_to_lab, kelvin_impulse
from headway.simulation.foil_step import MAX_VORTEX_JUMP, FoilStepper, pack


def _pair(d):
    # two equal vortices far from the body (sigma ~ 10): they orbit their midpoint at the rate
    # Gamma / (pi d^2) (in the circle plane, where the map is nearly a scaling there)
    model = FoilModel()
    sigma = np.array([10.0 + d / 2, 10.0 - d / 2], dtype=complex)
    gamma = np.array([1.0, 1.0])
    P, L = kelvin_impulse(model.data(0.0).shape, 0.0, 0.0, 0.0, sigma, gamma, rho=model.rho)
    P, L = impulse_to_lab(P, L, 0.0, 0.0)  # the impulse of the pair with the body at rest
    return model, rest_state(model).with_(sigma=sigma, gamma=gamma, ids=np.array([0, 1]), n_shed=2, impulse=P,
                                          angular_impulse=L)


def _separation(y):
    return abs(y[3] - y[4])


def test_an_unstable_step_is_split_instead_of_blowing_up(monkeypatch):
    # d = 0.05, Gamma = 1: the pair turns at about 130 rad/T, 25 rad in a step of 0.2
    import headway.simulation.foil_step as foil_step

    model, st = _pair(0.05)
    stepper = FoilStepper(model, NoControl(), 0.3)
    y, _, _ = stepper.rk(st, np.zeros(0), None, 0.0, 0.2)
    assert stepper.splits > 0 and np.all(np.isfinite(y))
    assert _separation(y) < 0.5  # bounded (the split guards against blow-up, not for accuracy)
    monkeypatch.setattr(foil_step, "MAX_SPLITS", 0)  # the plain RK4 step of the same size
    plain, _, _ = FoilStepper(model, NoControl(), 0.3).rk(st, np.zeros(0), None, 0.0, 0.2)
    assert not np.all(np.isfinite(plain)) or _separation(plain) > 10 * _separation(y)


def test_a_resolved_step_is_the_plain_rk4_step():
    model, st = _pair(0.5)
    stepper = FoilStepper(model, NoControl(), 0.3)
    y, _, _ = stepper.rk(st, np.zeros(0), None, 0.0, 0.01)
    assert stepper.splits == 0
    assert np.abs(y[3:] - pack(st)[3:]).max() < MAX_VORTEX_JUMP

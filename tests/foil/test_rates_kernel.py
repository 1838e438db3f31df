"""The compiled RK stage (models/foil/rates_kernel.py) against its twin, dynamics._rates on numpy."""
import numpy as np
import pytest

from headway.models.foil import kernels
from headway.models.foil.dynamics import FoilModel, _rates

from .test_shedding import busy_state

MODELS = {"kelly": FoilModel(), "fixed-a": FoilModel(family="fixed-a"), "kelly-fft": FoilModel(shape_method="fft"),
          "kelly-blob": FoilModel(blob=0.05)}


def _wake(model, n, seed=0):
    rng = np.random.default_rng(seed)
    st = busy_state(model)
    sT = model.data(st.camber).sigma_T
    sigma = sT * (1.05 + rng.exponential(1.0, n)) * np.exp(1j * rng.normal(0.0, 0.6, n))
    return st.with_(sigma=sigma, gamma=rng.normal(0.0, 0.2, n), ids=np.arange(n), n_shed=n)


@pytest.mark.parametrize("name", sorted(MODELS))
@pytest.mark.parametrize("sdot", [0.0, 0.9, -3.6])
@pytest.mark.parametrize("n", [1, 7, 300])
def test_compiled_stage_is_the_numpy_twin(name, sdot, n):
    model = MODELS[name]
    st = _wake(model, n)
    args = (model, st.x0, st.theta, st.camber, st.sigma, st.gamma, st.impulse, st.angular_impulse, sdot)
    fast = _rates(*args)
    with kernels.default_backend("numpy"):
        slow = _rates(*args)
    scale = np.abs(slow.dsigma).max()
    assert abs(fast.U - slow.U) <= 1e-12 * max(1.0, abs(slow.U))
    assert abs(fast.Omega - slow.Omega) <= 1e-12 * max(1.0, abs(slow.Omega))
    assert np.abs(fast.dsigma - slow.dsigma).max() <= 1e-11 * scale
    assert np.abs(fast.q - slow.q).max() <= 1e-11 * np.abs(slow.q).max()


def test_fused_steps_switches_to_the_twins_around_the_same_sums():
    # off, the stage is the Python twin on the same compiled vortex sum: round-off apart
    model = MODELS["kelly"]
    st = _wake(model, 50, seed=1)
    args = (model, st.x0, st.theta, st.camber, st.sigma, st.gamma, st.impulse, st.angular_impulse, 0.7)
    fast = _rates(*args)
    with kernels.fused_steps(False):
        assert not kernels.fused_enabled()
        twin = _rates(*args)
    assert kernels.fused_enabled()
    assert np.abs(fast.dsigma - twin.dsigma).max() <= 1e-12 * np.abs(twin.dsigma).max()

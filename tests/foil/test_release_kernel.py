"""The compiled convective placement (models/foil/release_kernel.py) against its Python twin."""
import numpy as np
import pytest

from headway.models.foil import kernels
from headway.models.foil.dynamics import FoilModel
from headway.models.foil.shedding import ConvectivePlacement, PlacementContext, kutta_strength, shed
from headway.simulation.foil import simulate_foil

from .test_shedding import MODELS, busy_state


@pytest.mark.parametrize("model", MODELS, ids=["kelly", "fixed-a"])
@pytest.mark.parametrize("sdot, interval", [(0.8, 0.01), (-3.6, 0.005), (0.0, 0.02)])
def test_compiled_offset_is_the_python_rule(model, sdot, interval):
    st = busy_state(model)
    rule = ConvectivePlacement()
    ctx = PlacementContext(model, st, sdot, interval, None)
    fast = rule(ctx)
    with kernels.default_backend("numpy"):
        slow = rule(PlacementContext(model, st, sdot, interval, None))
    assert abs(fast - slow) <= 1e-13 * abs(slow)
    # and the kernel's strength at that point is the Kutta strength
    assert np.isclose(ctx.strength(fast), kutta_strength(model, st, sdot, fast).gamma, rtol=1e-12)


def test_compiled_release_keeps_the_kutta_condition():
    model = FoilModel()
    new, ev = shed(model, busy_state(model), 0.8, ConvectivePlacement(), 0.01)
    assert ev.residual < 1e-10 and abs(ev.gamma) > 1e-3


def test_runs_on_the_kernel_and_on_the_twin_agree_before_the_wake_amplifies_round_off():
    # the Fig. 2 start to t = 0.2 (40 releases): the two paths differ by round-off only
    kw = dict(t_final=0.2, output_dt=0.05)
    a = simulate_foil(**kw)
    with kernels.default_backend("numpy"):
        b = simulate_foil(**kw)
    for k in ("theta", "speed", "camber", "bound_circulation"):
        assert np.allclose(a[k], b[k], rtol=1e-9, atol=1e-12), k

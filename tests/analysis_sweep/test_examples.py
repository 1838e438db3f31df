"""The example sweeps run from the command line and their maps are drawn."""
from pathlib import Path

import pytest
import xarray as xr

from headway.cli import main
from headway.plotting.maps import fit_power_law

EXAMPLES = Path(__file__).parents[2] / "examples"


def test_cart_gain_speed_example_gives_the_square_root_law(tmp_path, capsys):
    out = tmp_path / "gain.nc"
    assert main(["sweep", str(EXAMPLES / "cart-gain-speed.toml"), "-o", str(out), "--workers", "2",
                 "--progress", "off"]) == 0
    with xr.open_dataset(out, engine="h5netcdf") as ds:
        alpha, _ = fit_power_law(ds["control.kp"].values, ds["final_speed"].values)
    # exact time-rescaling symmetry of the cart: speed ~ kp^(1/2)
    assert alpha == pytest.approx(0.5, abs=1e-4)
    assert main(["plot", str(out), "-o", str(tmp_path / "gain.png")]) == 0
    assert "fitted exponent 0.5000" in capsys.readouterr().out
    assert (tmp_path / "gain.png").stat().st_size > 1000


@pytest.mark.slow
def test_cart_stability_map_example(tmp_path, capsys):
    out = tmp_path / "map.nc"
    assert main(["sweep", str(EXAMPLES / "cart-stability-map.toml"), "-o", str(out), "--workers", "2",
                 "--progress", "off"]) == 0
    with xr.open_dataset(out, engine="h5netcdf") as ds:
        st = ds["status"]
        # no step: nothing moves, every offset is bounded; the paper's law works only in a region
        assert (st.sel({"control.heading_step": 0.0}) == 0).all()
        assert 0 < int((st == 0).sum()) < st.size
    assert main(["plot", str(out), "-o", str(tmp_path / "map.png")]) == 0
    assert "stability map" in capsys.readouterr().out


@pytest.mark.slow
def test_foil_gain_speed_example(tmp_path):
    out = tmp_path / "foil.nc"
    assert main(["sweep", str(EXAMPLES / "foil-gain-speed.toml"), "-o", str(out), "--workers", "2",
                 "--progress", "off"]) == 0
    with xr.open_dataset(out, engine="h5netcdf") as ds:
        assert (ds["status"] == 0).all()
        v = ds["final_speed"].values
        # a higher gain swims faster (the paper's Fig. 2)
        assert v[0] < v[1] < v[2]
    assert main(["plot", str(out), "-o", str(tmp_path / "foil.png")]) == 0

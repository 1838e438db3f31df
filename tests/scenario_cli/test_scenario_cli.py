"""Scenario validation (errors by dotted key) and the command line."""
import math

import numpy as np
import pytest
import xarray as xr

from headway import scenarios
from headway.cli import main
from headway.io.scenario import ScenarioError, load_scenario, parse_scenario

from scenario_texts import FIG4_START, FIG4_VEHICLE

GOOD = FIG4_VEHICLE + FIG4_START + """
[control]
law = "proportional"
kp = [[0.0, 1.0], [50.0, 2.0]]
heading = [[0.0, 1.4]]
[simulation]
t_final = 100.0
output_dt = 0.5
"""


def _with(text, old, new):
    assert old in text
    return text.replace(old, new)


@pytest.mark.parametrize(
    "old,new,key",
    [
        ("m = 0.5", "m = -0.5", "vehicle.m"),
        ("M = 1.0", "M = 0.0", "vehicle.M"),
        ("J = 4.0", "J = 0.0", "vehicle.J"),
        ("a = 3.0", "a = nan", "vehicle.a"),
        ("t_final = 100.0", "t_final = inf", "simulation.t_final"),
        ("b = 2.0", "b = 2.0\nwheels = 2", "vehicle.wheels"),
        ("kp = [[0.0, 1.0], [50.0, 2.0]]", "kp = [[0.0, 1.0], [0.0, 2.0]]", "control.kp[1][0]"),
        ("kp = [[0.0, 1.0], [50.0, 2.0]]", "kp = [[0.0, 1.0], [50.0, -2.0]]", "control.kp[1][1]"),
        ('heading = [[0.0, 1.4]]', 'heading = [[0.0, 1.4], [10.0, nan]]', "control.heading[1][1]"),
        ('law = "proportional"', 'law = "bang-bang"', "control.law"),
        ("c = -1.7678", 'c = "judicious"', "initial.c"),
        ("output_dt = 0.5", "output_dt = 500.0", "simulation.output_dt"),
        ('kind = "cart"', 'kind = "boat"', "vehicle.kind"),
    ],
)
def test_bad_values_name_their_key(old, new, key):
    import tomllib

    with pytest.raises(ScenarioError) as exc:
        parse_scenario(tomllib.loads(_with(GOOD, old, new)))
    assert exc.value.key == key
    assert key in str(exc.value)


def test_auto_offset_needs_the_proportional_law():
    import tomllib

    text = _with(GOOD, 'law = "proportional"\nkp = [[0.0, 1.0], [50.0, 2.0]]\nheading = [[0.0, 1.4]]',
                 'law = "prescribed"\namplitude = 1.0')
    text = _with(text, "c = -1.7678", 'c = "auto"')
    with pytest.raises(ScenarioError) as exc:
        parse_scenario(tomllib.loads(text))
    assert exc.value.key == "initial.c" and "proportional" in str(exc.value)


def test_cli_run_writes_contract_variables(tmp_path):
    src = tmp_path / "s.toml"
    src.write_text(GOOD)
    out = tmp_path / "out.nc"
    assert main(["run", str(src), "-o", str(out), "--progress", "off"]) == 0
    ds = xr.open_dataset(out, engine="h5netcdf")
    for name in ("x", "y", "theta", "theta_desired", "kp", "u", "omega", "c", "c_dot", "p1", "p2",
                 "speed", "energy", "constraint_residual"):
        assert name in ds and ds[name].dims == ("t",), name
    assert ds.attrs["status"] == "completed"
    assert ds.attrs["c0"] == pytest.approx(-1.7678)
    for k in ("a", "b", "M", "J", "m"):
        assert k in ds.attrs
    np.testing.assert_allclose(ds["t"].values, np.arange(0, 100.5, 0.5))
    # the gain schedule is recorded per sample and steps at t = 50
    assert ds["kp"].sel(t=49.5) == 1.0 and ds["kp"].sel(t=50.0) == 2.0
    ds.close()


def test_cli_bad_input_exits_2_and_writes_nothing(tmp_path, capsys):
    src = tmp_path / "s.toml"
    src.write_text(_with(GOOD, "m = 0.5", "m = -1.0"))
    out = tmp_path / "out.nc"
    assert main(["run", str(src), "-o", str(out)]) == 2
    assert "vehicle.m" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == [src]


def test_cli_diverged_run_keeps_output(tmp_path):
    text = _with(GOOD, "c = -1.7678", "c = 0.0")
    text = _with(text, "t_final = 100.0", "t_final = 20000.0\nc_limit = 20.0")
    text = _with(text, "output_dt = 0.5", "output_dt = 5.0")
    src = tmp_path / "s.toml"
    src.write_text(text)
    out = tmp_path / "out.nc"
    assert main(["run", str(src), "-o", str(out), "--progress", "off"]) == 1
    with xr.open_dataset(out, engine="h5netcdf") as ds:
        assert ds.attrs["status"] == "diverged" and "c_limit" in ds.attrs["reason"]
        assert ds.sizes["t"] > 2


def test_bundled_fig4_scenario_is_the_issue_contract():
    sc = load_scenario(scenarios.path("cart-fig4"))
    assert sc.initial.c == "auto" and sc.initial.theta == pytest.approx(math.pi / 2)
    assert sc.control.kp(0.0) == 0.25 and sc.control.heading(0.0) == 1.4


@pytest.mark.slow
def test_reproduce_cart_figures(tmp_path, capsys):
    assert main(["reproduce", "fig1", "fig4", "--out", str(tmp_path), "--progress", "off"]) == 0
    outp = capsys.readouterr().out
    for name in ("fig1.png", "fig4.png", "fig1.pdf", "fig4.pdf"):
        assert (tmp_path / name).stat().st_size > 1000
    # the speeds for kp = 0.25 and 1 are in the ratio sqrt(4) = 2 (time-rescaling symmetry)
    line = [ln for ln in outp.splitlines() if "speed ratio" in ln][0]
    assert float(line.split("speed ratio")[1].split()[0]) == pytest.approx(2.0, rel=1e-4)


def test_pid_law_from_a_scenario():
    import tomllib

    text = _with(GOOD, 'law = "proportional"', 'law = "pid"\nki = 0.001\nkd = 1.0')
    sc = parse_scenario(tomllib.loads(text))
    assert sc.control.name == "pid" and sc.control.kd == 1.0 and sc.control.ki == 0.001
    with pytest.raises(ScenarioError) as exc:
        parse_scenario(tomllib.loads(_with(text, "kd = 1.0", "kd = -1.0")))
    assert exc.value.key == "control.kd"
    with pytest.raises(ScenarioError) as exc:
        parse_scenario(tomllib.loads(_with(GOOD, 'law = "proportional"', 'law = "proportional"\nkd = 1.0')))
    assert exc.value.key == "control.kd"  # derivative gain is not used by the P law


def test_every_bundled_scenario_and_example_scenario_is_valid():
    import tomllib
    from pathlib import Path

    from headway import scenarios
    from headway.io.scenario import load_scenario

    for name in scenarios.names():
        assert load_scenario(f"headway:{name}").kind in ("cart", "foil")
    for path in (Path(__file__).parents[2] / "examples").glob("*.toml"):
        if "vehicle" in tomllib.loads(path.read_text()):
            load_scenario(path)

"""Motion-capture replay and fitting, against truths known independently of the code under test.

* the Motive reader on hand-written files whose pose follows from the documented conventions
  (Y up: plane (X, -Z), heading counter-clockwise about +Y), and in a round trip with the writer;
* the smoother against the closed-form derivatives of a smooth track, and its noise level
  against the known standard deviation of added noise;
* the fit on synthetic tracks: a known cart scenario, simulated, sampled at 120 Hz with noise of
  1 mm and 0.2 deg, written in the Motive layout (millimetres) and read back; the fit, started
  30 % off, recovers the true J and m within 2 % and within its 95 % intervals;
* the command line end to end, and its refusals (exit 2, nothing written).
"""
from __future__ import annotations

import copy
import dataclasses
import math
import re
import tomllib
from pathlib import Path

import numpy as np
import pytest

from headway.cli import main
from headway.experiment import (
    Track,
    TrackError,
    estimate_kinematics,
    fit,
    noise_level,
    read_motive,
    read_plain,
    read_track,
    synthetic_track,
    write_motive,
    write_plain,
)
from headway.experiment.scenario_text import toml_text
from headway.io.scenario import ScenarioError, load_scenario, scenario_from_text
from headway.scenarios import path as bundled_path

RATE = 120.0                     # samples per second (T = 1 s)
SIGMA_POSITION = 1e-3            # 1 mm, the scenario in metres (L = 1 m)
SIGMA_HEADING = math.radians(0.2)
TRUE = {"vehicle.J": 4.0, "vehicle.m": 0.5}


def _fig4_like(J: float = TRUE["vehicle.J"], m: float = TRUE["vehicle.m"]) -> dict:
    """The bundled Fig. 4 cart (a = 3, b = 2, M = 1) and step (pi/2 -> 1.4), moving from the start
    (u = 0.5, the mass centred, kp = 1) over a short horizon of 20 s."""
    raw = copy.deepcopy(load_scenario("headway:cart-fig4").raw)
    assert (raw["vehicle"]["J"], raw["vehicle"]["m"]) == (TRUE["vehicle.J"], TRUE["vehicle.m"])
    raw["vehicle"].update(J=J, m=m)
    raw["initial"].update(u=0.5, c=0.0)
    raw["control"]["kp"] = 1.0
    raw["simulation"].update(t_final=20.0, output_dt=0.1)
    return raw


def _scenario(raw: dict, name: str = "s.toml"):
    return scenario_from_text(toml_text(raw), name)


@pytest.fixture(scope="module")
def motive_file(tmp_path_factory):
    """The truth's synthetic track in a Motive export (millimetres), and the track written."""
    truth = _scenario(_fig4_like(), "truth.toml")
    track = synthetic_track(truth, rate=RATE, sigma_position=SIGMA_POSITION, sigma_heading=SIGMA_HEADING, seed=2024)
    path = tmp_path_factory.mktemp("mocap") / "take.csv"
    write_motive(path, track, body="cart", length_units="Millimeters")
    return path, track


# -- the Motive reader ------------------------------------------------------------------------

HAND = """Format Version,1.23,Take Name,hand,Capture Frame Rate,120.000000,Export Frame Rate,120.000000,Rotation Type,Quaternion,Length Units,Millimeters,Coordinate Space,Global
{blank}
{t}Rigid Body,Rigid Body,Rigid Body,Rigid Body,Rigid Body,Rigid Body,Rigid Body,Rigid Body,Marker
{n}robot,robot,robot,robot,robot,robot,robot,robot,robot:Marker1
{i}1,1,1,1,1,1,1,1,2
,,Rotation,Rotation,Rotation,Rotation,Position,Position,Position,Mean Marker Error,Position
Frame,Time (Seconds),X,Y,Z,W,X,Y,Z,,X
0,0.000000,0,0,0,1,1000,50,-2000,0.1,5
1,0.008333,0,0.707107,0,0.707107,1000,50,-2000,0.1,5
2,0.016667,,,,,,,,,5
3,0.025000,0,1,0,0,-500,50,300,0.1,5
"""


@pytest.mark.parametrize("labels", ["col1", "col0"])
def test_motive_reader_follows_the_y_up_convention(tmp_path, labels):
    # Type/Name/ID in the second column (",Type,...") or in the first ("Type,,...")
    t, n, i = ((",Type,", ",Name,", ",ID,") if labels == "col1" else ("Type,,", "Name,,", "ID,,"))
    path = tmp_path / "hand.csv"
    path.write_text(HAND.format(blank="", t=t, n=n, i=i))
    tr = read_motive(path)
    assert tr.attrs["body"] == "robot" and tr.attrs["n_untracked"] == 1 and list(tr.frames) == [0, 1, 3]
    np.testing.assert_allclose(tr.t, [0.0, 0.008333, 0.025])
    # Y up: the plane is (X, -Z), metres from millimetres
    np.testing.assert_allclose(tr.x, [1.0, 1.0, -0.5])
    np.testing.assert_allclose(tr.y, [2.0, 2.0, -0.3])
    # identity: local +X along lab X, heading 0; 90 deg about +Y turns +X to -Z, which is the
    # plane's +y: heading +pi/2; 180 deg about +Y: pi (unwrapped, continuing from pi/2)
    np.testing.assert_allclose(tr.theta, [0.0, math.pi / 2, math.pi], atol=1e-6)
    # read as Z up, the turns about Y tilt the forward axis out of the plane (X, Y): refused
    with pytest.raises(TrackError, match="line 9: at frame 1 the body's forward axis .* tilted 90 deg"):
        read_motive(path, up="z")
    # Z up: the plane is (X, Y); 90 deg about +Z turns +X to +Y: heading +pi/2
    zup = path.read_text().replace("0,0.707107,0,0.707107", "0,0,0.707107,0.707107").replace(
        "0,1,0,0,-500", "0,0,1,0,-500")
    (tmp_path / "zup.csv").write_text(zup)
    tz = read_motive(tmp_path / "zup.csv", up="z")
    np.testing.assert_allclose(tz.x, [1.0, 1.0, -0.5])
    np.testing.assert_allclose(tz.y, [0.05, 0.05, 0.05])
    np.testing.assert_allclose(tz.theta, [0.0, math.pi / 2, math.pi], atol=1e-6)
    # the scenario's length unit in metres, its time unit in seconds
    t10 = read_motive(path, length_unit=0.1, time_unit=0.5)
    np.testing.assert_allclose(t10.x, 10 * tr.x)
    np.testing.assert_allclose(t10.t, 2 * tr.t)


def test_motive_round_trip_quaternion_and_euler(tmp_path):
    t = np.arange(240) / RATE
    tr = Track(t, 0.3 * np.cos(t), 0.2 * np.sin(2 * t), 2.5 * t)  # turns through +-pi: unwrapped back
    for up, forward, rotation, units in (("y", "x", "Quaternion", "Millimeters"), ("z", "-y", "ZYX", "Meters"),
                                         ("y", "z", "XYZ", "Centimeters")):
        path = tmp_path / f"{up}{forward}{rotation}.csv"
        write_motive(path, tr, up=up, forward=forward, rotation=rotation, length_units=units, height=0.1)
        back = read_track(path, up=up, forward=forward)
        assert back.attrs["format"] == "motive" and back.attrs["length_units"] == units
        np.testing.assert_allclose(back.t, t, atol=1e-6)            # 6 decimals, as Motive writes
        np.testing.assert_allclose(back.x, tr.x, atol=1e-5)         # 6 decimals of the file's unit
        np.testing.assert_allclose(back.y, tr.y, atol=1e-5)
        np.testing.assert_allclose(back.theta, tr.theta, atol=1e-5)
        assert list(back.frames) == list(range(240))


def test_plain_round_trip_and_unwrapping(tmp_path):
    t = np.linspace(0.0, 2.0, 50)
    tr = Track(t, t ** 2, -t, 3.0 + 2.0 * t)
    path = write_plain(tmp_path / "p.csv", tr)
    wrapped = path.read_text().splitlines()
    rows = [wrapped[0]] + [",".join(r.split(",")[:3] + [repr(math.remainder(float(r.split(",")[3]), 2 * math.pi))])
                           for r in wrapped[1:]]
    (tmp_path / "w.csv").write_text("\n".join(rows) + "\n")
    back = read_track(tmp_path / "w.csv")
    assert back.attrs["format"] == "plain"
    np.testing.assert_allclose(back.theta, tr.theta, atol=1e-10)  # the jumps of 2 pi removed
    np.testing.assert_allclose(back.x, tr.x, atol=1e-10)


@pytest.mark.parametrize("edit, where", [
    (lambda s: s.replace("Format Version", "Version"), "line 1, column 1"),
    (lambda s: s.replace("3,0.025000,0,1,0,0,-500", "3,0.025000,0,1,zero,0,-500"), "line 11, column 5"),
    (lambda s: s.replace("Length Units,Millimeters,", ""), "Length Units"),
    (lambda s: s.replace("Length Units,Millimeters", "Length Units,Furlongs"), "Furlongs"),
    (lambda s: s.replace("Frame,Time (Seconds)", "Frame,Time (Frames)"), "Time (Seconds)"),
    (lambda s: s.replace("Rigid Body,Rigid Body,Rigid Body,Rigid Body,Rigid Body,Rigid Body,Rigid Body,Rigid Body",
                         "Marker,Marker,Marker,Marker,Marker,Marker,Marker,Marker"), "no rigid body"),
    (lambda s: s.replace("Position,Position,Position,Mean", "Position,Position,Size,Mean"), "Position column Z"),
])
def test_motive_reader_says_where_and_what(tmp_path, edit, where):
    path = tmp_path / "bad.csv"
    path.write_text(edit(HAND.format(blank="", t=",Type,", n=",Name,", i=",ID,")))
    with pytest.raises(TrackError) as exc:
        read_motive(path)
    assert where in str(exc.value) and str(path) in str(exc.value)


def test_bodies_must_be_named_when_there_are_several(tmp_path):
    text = HAND.format(blank="", t=",Type,", n=",Name,", i=",ID,").replace("robot,robot,robot,robot,", "other,other,other,other,", 1)
    path = tmp_path / "two.csv"
    path.write_text(text)
    with pytest.raises(TrackError, match="2 rigid bodies"):
        read_motive(path)
    with pytest.raises(TrackError, match="no rigid body 'nope'"):
        read_motive(path, body="nope")


def test_plain_reader_errors_name_line_and_column(tmp_path):
    path = tmp_path / "p.csv"
    path.write_text("t,x,y\n0,1,2\n")
    with pytest.raises(TrackError, match="theta missing"):
        read_plain(path)
    path.write_text("t,x,y,theta\n0,1,2,0\n0.1,1,two,0\n")
    with pytest.raises(TrackError, match="line 3, column 3: y: expected a number, found 'two'"):
        read_plain(path)
    with pytest.raises(TrackError, match="cannot be read"):
        read_track(tmp_path / "missing.csv")
    with pytest.raises(TrackError, match="options up are for a Motive export"):
        read_track(tmp_path / "p.csv", up="z")


# -- the smoother ----------------------------------------------------------------------------

def _remainder_bounds(window: int, order: int, dt: float, m4: float):
    """Bounds on the smoother's error, value and slope, for a signal whose fourth derivative is at most m4.

    The filter at any position reproduces cubics exactly, so its error is the filter applied to
    the Taylor remainder about the sample, ``|R| <= s^4 m4 / 24`` over the span ``s`` of its window
    (half the window about an interior sample, all of it at the ends), times the filter's
    absolute sum: ``(interior, ends)`` for the value and for the slope.
    """
    from scipy.signal import savgol_coeffs

    half = window // 2
    out = []
    for deriv in (0, 1):
        mid = np.abs(savgol_coeffs(window, order, deriv=deriv, delta=dt, use="dot")).sum()
        ends = max(np.abs(savgol_coeffs(window, order, deriv=deriv, delta=dt, pos=p, use="dot")).sum()
                   for p in range(window))
        out.append(((half * dt) ** 4 * m4 / 24 * mid, (2 * half * dt) ** 4 * m4 / 24 * ends))
    return out


def test_smoother_against_closed_form_derivatives():
    dt = 1 / RATE
    t = np.arange(0.0, 10.0, dt)
    w = 0.7
    x, y = 2.0 * np.cos(w * t) + 0.1 * t, 1.5 * np.sin(w * t)
    theta = 3.0 + 0.8 * t + 0.3 * np.sin(2.0 * t)   # unwrapped, passes pi
    xd, yd = -2.0 * w * np.sin(w * t) + 0.1, 1.5 * w * np.cos(w * t)
    thd = 0.8 + 0.6 * np.cos(2.0 * t)
    k = estimate_kinematics(Track(t, x, y, theta))
    assert (k.window, k.order) == (31, 3)
    inner = slice(15, -15)
    for got, true, m4, deriv in ((k.x, x, 2.0 * w ** 4, 0), (k.y, y, 1.5 * w ** 4, 0), (k.heading, theta, 4.8, 0),
                                 (k.x_rate, xd, 2.0 * w ** 4, 1), (k.y_rate, yd, 1.5 * w ** 4, 1),
                                 (k.yaw_rate, thd, 4.8, 1)):
        mid, ends = _remainder_bounds(31, 3, dt, m4)[deriv]
        err = np.abs(got - true)
        assert err[inner].max() <= mid and err.max() <= ends
    # speed and its components: the bounds of the rates (and of the heading) combined
    _, (v_mid, _) = _remainder_bounds(31, 3, dt, 2.0 * w ** 4)
    (h_mid, _), _ = _remainder_bounds(31, 3, dt, 4.8)
    vmax = np.hypot(xd, yd).max()
    assert np.abs(k.speed - np.hypot(xd, yd))[inner].max() <= 2 * v_mid
    assert np.abs(k.forward_speed - (np.cos(theta) * xd + np.sin(theta) * yd))[inner].max() <= 2 * v_mid + h_mid * vmax
    assert np.abs(k.lateral_speed - (-np.sin(theta) * xd + np.cos(theta) * yd))[inner].max() <= 2 * v_mid + h_mid * vmax
    assert k.sigma_position < 1e-5 and k.sigma_heading < 1e-5  # a smooth track: no noise to speak of
    # a gap (lost frames) cuts the track; both runs are smoothed on their own
    keep = (t < 4.0) | (t > 4.5)
    kg = estimate_kinematics(Track(t[keep], x[keep], y[keep], theta[keep]))
    _, (_, ends) = _remainder_bounds(31, 3, dt, 4.8)
    assert np.abs(kg.yaw_rate - thd[keep]).max() <= ends


def test_noise_level_recovers_the_standard_deviation():
    t = np.arange(0.0, 30.0, 1 / RATE)
    rng = np.random.default_rng(5)
    v = np.sin(0.5 * t) + SIGMA_POSITION * rng.standard_normal(t.size)
    # 3600 samples: the estimate's relative standard error is about 1/sqrt(2 N) = 1.2 %
    assert noise_level(t, v) == pytest.approx(SIGMA_POSITION, rel=0.05)


# -- the fit ---------------------------------------------------------------------------------

def test_toml_text_round_trips_the_bundled_scenarios():
    for name in ("cart-fig4", "foil-fig2", "mission-cart-s", "foil-fig2-ensemble"):
        raw = tomllib.loads(bundled_path(name).read_text())
        assert tomllib.loads(toml_text(raw, "a header\nof two lines")) == raw, name


@pytest.mark.parametrize("off", [1.3, 0.7])
def test_fit_recovers_j_and_m_from_a_motive_track(motive_file, off):
    path, _ = motive_file
    track = read_track(path)
    assert len(track) == 2401 and track.attrs["length_units"] == "Millimeters"
    start = _scenario(_fig4_like(J=off * TRUE["vehicle.J"], m=off * TRUE["vehicle.m"]))
    res = fit(track, start, ["vehicle.J", "vehicle.m"])
    assert res.converged
    for key, true in TRUE.items():
        e = res[key]
        assert e.start == pytest.approx(off * true)
        assert abs(e.value / true - 1) < 0.02, (key, e)
        assert e.contains(true), (key, e)
        assert 0 < e.std_error < 0.01 * true
    # the weights came from the track: its noise levels, estimated by the smoother
    assert res.sigma_position == pytest.approx(SIGMA_POSITION, rel=0.1)
    assert res.sigma_heading == pytest.approx(SIGMA_HEADING, rel=0.1)
    assert res.s2 == pytest.approx(1.0, abs=0.1)
    # the fitted scenario: the start's file with the fitted values
    again = tomllib.loads(res.toml)
    assert again["vehicle"]["J"] == res["vehicle.J"].value and again["vehicle"]["a"] == 3.0
    assert res.scenario.vehicle.J == res["vehicle.J"].value and res.scenario.initial.u == 0.5


def test_fit_with_the_initial_state(motive_file):
    path, _ = motive_file
    track = read_track(path)
    start = _scenario(_fig4_like(J=1.3 * TRUE["vehicle.J"], m=1.3 * TRUE["vehicle.m"]))
    res = fit(track, start, ["vehicle.J", "vehicle.m"], initial=True)
    assert res.converged
    # the figure also draws a fit whose run at the estimate was refused (fitted None): the start only
    from headway.experiment.figure import plot_fit

    fig = plot_fit(dataclasses.replace(res, fitted=None))
    assert "no run at the estimate" in fig.axes[2].get_title()
    truth = {**TRUE, "initial.x": 0.0, "initial.y": 0.0, "initial.theta": math.pi / 2, "initial.u": 0.5,
             "initial.omega": 0.0}
    assert [e.key for e in res.estimates] == list(truth)
    for key, true in truth.items():
        e = res[key]
        assert e.contains(true), (key, e)
        if key in TRUE:
            assert abs(e.value / true - 1) < 0.02, (key, e)


def test_the_masses_scaled_together_are_left_undetermined(motive_file, tmp_path, capsys):
    # the input c'' is kinematic: scaling M, J and m by one factor leaves the motion as it is, so a
    # track determines J / M and m / M only; the fit says so instead of giving intervals
    path, _ = motive_file
    res = fit(read_track(path), _scenario(_fig4_like(J=4.4, m=0.55)), ["vehicle.J", "vehicle.m", "vehicle.M"])
    assert all(math.isinf(e.std_error) for e in res.estimates)
    assert len(res.undetermined) == 1 and "vehicle.M" in res.undetermined[0]
    ratios = res["vehicle.J"].value / res["vehicle.M"].value, res["vehicle.m"].value / res["vehicle.M"].value
    assert ratios == pytest.approx((TRUE["vehicle.J"] / 1.0, TRUE["vehicle.m"] / 1.0), rel=0.02)
    scenario = tmp_path / "s.toml"
    scenario.write_text(toml_text(_fig4_like(J=4.4, m=0.55)))
    assert main(["fit", str(path), "--scenario", str(scenario), "--params", "vehicle.J,vehicle.m,vehicle.M",
                 "-o", str(tmp_path / "f.toml")]) == 1
    assert "does not determine" in capsys.readouterr().err and (tmp_path / "f.toml").exists()


def test_fit_refuses_keys_it_cannot_fit(motive_file):
    path, _ = motive_file
    track = read_track(path)
    start = _scenario(_fig4_like())
    with pytest.raises(ScenarioError) as exc:
        fit(track, start, ["vehicle.Q"])
    assert exc.value.key == "vehicle.Q" and "vehicle.J" in str(exc.value)
    with pytest.raises(ScenarioError) as exc:
        fit(track, start, ["control.heading"])
    assert exc.value.key == "control.heading" and "not a number" in str(exc.value)
    with pytest.raises(ScenarioError, match="simulation.rtol.*numerics"):
        fit(track, start, ["simulation.rtol"])
    foil = load_scenario("headway:foil-fig2")
    with pytest.raises(ScenarioError, match="no x, y"):
        fit(track, foil, ["vehicle.k"])


# -- the command line ------------------------------------------------------------------------

def test_cli_fit_end_to_end(motive_file, tmp_path, capsys):
    path, _ = motive_file
    scenario = tmp_path / "start.toml"
    scenario.write_text(toml_text(_fig4_like(J=1.3 * TRUE["vehicle.J"], m=1.3 * TRUE["vehicle.m"])))
    out, fig = tmp_path / "fitted.toml", tmp_path / "fit.png"
    assert main(["fit", str(path), "--scenario", str(scenario), "--params", "vehicle.J,vehicle.m",
                 "-o", str(out), "--figure", str(fig)]) == 0
    printed = capsys.readouterr().out
    assert "vehicle.J" in printed and "95 % interval" in printed and f"wrote {out}" in printed
    fitted = load_scenario(out)
    assert abs(fitted.vehicle.J / TRUE["vehicle.J"] - 1) < 0.02
    assert abs(fitted.vehicle.m / TRUE["vehicle.m"] - 1) < 0.02
    assert out.read_text().startswith("# Fitted by headway fit to the track take.csv")
    assert fig.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # an existing output without --force: refused before any work
    assert main(["fit", str(path), "--scenario", str(scenario), "--params", "vehicle.J", "-o", str(out)]) == 2
    assert "--force" in capsys.readouterr().err


@pytest.mark.parametrize("track_text, params, message", [
    (None, "vehicle.Jx", "vehicle.Jx"),
    ("garbage\n", "vehicle.J", "the header row must name the columns"),
    ("t,x,y,theta\n0,0,0,0\n1,0,zero,0\n", "vehicle.J", "line 3, column 3"),
])
def test_cli_fit_refuses_bad_input_and_writes_nothing(motive_file, tmp_path, capsys, track_text, params, message):
    path, _ = motive_file
    if track_text is not None:
        path = tmp_path / "bad.csv"
        path.write_text(track_text)
    scenario = tmp_path / "start.toml"
    scenario.write_text(toml_text(_fig4_like()))
    out = tmp_path / "fitted.toml"
    assert main(["fit", str(path), "--scenario", str(scenario), "--params", params, "-o", str(out),
                 "--figure", str(tmp_path / "f.png")]) == 2
    assert message in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(["start.toml"] + (["bad.csv"] if track_text else []))


def test_the_documents_example_runs(tmp_path, monkeypatch):
    text = (Path(__file__).resolve().parents[2] / "docs" / "experiment.md").read_text(encoding="utf-8")
    (block,) = re.findall(r"```python\n(.*?)```", text, re.S)
    monkeypatch.chdir(tmp_path)
    exec(compile(block, "docs/experiment.md", "exec"), {})  # its asserts must hold
    assert load_scenario(tmp_path / "fitted.toml").kind == "cart" and (tmp_path / "fit.png").stat().st_size > 0


def test_the_interfaces_page_example_runs(tmp_path, monkeypatch):
    text = (Path(__file__).resolve().parents[2] / "docs" / "interfaces.md").read_text(encoding="utf-8")
    section = text.split("## Motion capture: replay and fitting", 1)[1].split("\n## ", 1)[0]
    (block,) = re.findall(r"```python\n(.*?)```", section, re.S)
    assert "assert " in block  # the example checks its own result
    monkeypatch.chdir(tmp_path)
    namespace: dict = {}
    exec(compile(block, "docs/interfaces.md, motion capture", "exec"), namespace)  # its asserts must hold
    assert (tmp_path / "take.csv").stat().st_size > 0 and len(namespace["track"].t) == len(namespace["take"].t)

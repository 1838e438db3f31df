"""Mission summary against closed forms on synthetic paths, and the navigation figure builds.

The synthetic results are drawn by hand (constant speed along a polyline or a circle); their
``waypoint_index`` and ``cross_track_error`` come from the project's line-of-sight guidance
evaluated at every sample.
"""
import json
import math

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from headway.control.guidance import LineOfSight  # noqa: E402
from headway.plotting.navigation import mission_summary, navigation_figure  # noqa: E402
from headway.simulation.result import Result  # noqa: E402


def _mission(t, x, y, waypoints, radius, *, start=None, requested=None, kind="cart", speed=None,
             extra=None):
    """A Result of a vehicle at (x, y)(t) with guidance series from LineOfSight at each sample."""
    t, x, y = (np.asarray(a, dtype=float) for a in (t, x, y))
    g = LineOfSight(tuple(map(tuple, waypoints)), acceptance_radius=radius, lookahead=2.0,
                    start=start if start is not None else (float(x[0]), float(y[0])))
    dx, dy = np.gradient(x, t), np.gradient(y, t)
    theta = np.unwrap(np.arctan2(dy, dx))
    index, wi, e, thd = 0, [], [], []
    for xi, yi, th in zip(x, y, theta):
        out = g(index, xi, yi, th)
        index = out.waypoint_index
        wi.append(index)
        e.append(out.cross_track_error)
        thd.append(out.theta_desired)
    series = {"x": x, "y": y, "theta": theta, "theta_desired": np.array(thd),
              "speed": np.hypot(dx, dy) if speed is None else np.asarray(speed, float),
              "waypoint_index": np.array(wi), "cross_track_error": np.array(e)}
    attrs = {"vehicle": kind, "waypoints": [list(map(float, w)) for w in waypoints], "acceptance_radius": radius}
    if requested is not None:
        attrs["requested_speed"] = requested
    return Result(kind, t, series, attrs, extra=extra or {})


def _polyline(vertices, speed, dt):
    """Constant-speed motion along a polyline: t, x, y."""
    v = np.asarray(vertices, dtype=float)
    s_v = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(v, axis=0).T))])
    n = int(round(s_v[-1] / (speed * dt)))
    t = np.arange(n + 1) * dt
    s = speed * t
    return t, np.interp(s, s_v, v[:, 0]), np.interp(s, s_v, v[:, 1])


V, DT, R = 2.0, 0.005, 0.5
CORNERS = [(10.0, 0.0), (10.0, 5.0), (0.0, 5.0)]


@pytest.fixture(scope="module")
def polyline():
    # the path goes on past the last waypoint, to (-3, 5)
    t, x, y = _polyline([(0.0, 0.0), *CORNERS, (-3.0, 5.0)], V, DT)
    return _mission(t, x, y, CORNERS, R, requested=2.1, speed=np.full_like(t, V))


def test_polyline_arrivals_closest_approach_and_speed(polyline):
    s = mission_summary(polyline)
    lengths = np.array([10.0, 15.0, 25.0])
    # straight on at each corner: the acceptance circle is entered R before it
    np.testing.assert_allclose(s["arrival_times"], (lengths - R) / V, atol=DT + 1e-9)
    np.testing.assert_allclose(s["closest_approach"], 0.0, atol=1e-9)
    np.testing.assert_allclose(s["closest_approach_times"], lengths / V, atol=1e-9)
    assert s["within_acceptance"].all()
    assert s["all_reached_in_order"] and s["n_reached"] == 3 and s["n_waypoints"] == 3
    assert s["completion_time"] == pytest.approx((25.0 - R) / V, abs=DT + 1e-9)
    assert s["mean_speed"] == pytest.approx(V, rel=1e-9)
    assert s["mean_speed_from"] == pytest.approx((10.0 - R) / V, abs=DT + 1e-9)
    assert s["requested_speed"] == 2.1
    assert s["speed_relative_error"] == pytest.approx((V - 2.1) / 2.1, rel=1e-9)
    # on the path, except over the last R before a 90 degree corner, where the new leg is
    # already steered to: e = distance to the corner, R down to 0 (twice; none after the last)
    rms = math.sqrt(2 * R**3 / (3 * V) / s["completion_time"])
    assert s["rms_cross_track_error"] == pytest.approx(rms, rel=0.02)
    assert s["vehicle"] == "cart" and s["status"] == "completed"


def test_offset_path_has_the_offset_as_rms_and_closest_approach():
    d, v, dt, radius = 0.3, 1.25, 0.004, 0.8
    t = np.arange(0.0, 36.0 / v + dt / 2, dt)
    x, y = v * t, np.full_like(t, d)
    wps = [(10.0, 0.0), (20.0, 0.0), (30.0, 0.0)]
    # legs along the x axis from (0, 0): the path runs a constant d to their left
    r = _mission(t, x, y, wps, radius, start=(0.0, 0.0))
    s = mission_summary(r)
    np.testing.assert_allclose(s["closest_approach"], d, atol=1e-9)
    along = np.sqrt(radius**2 - d**2)
    np.testing.assert_allclose(s["arrival_times"], (np.array([10.0, 20.0, 30.0]) - along) / v, atol=dt + 1e-9)
    # after the last waypoint the guidance reports 0; the RMS is over the mission in progress
    assert r["cross_track_error"][-1] == 0.0
    assert s["rms_cross_track_error"] == pytest.approx(d, rel=1e-9)
    assert math.isnan(s["requested_speed"]) and math.isnan(s["speed_relative_error"])


def test_circle_arrivals_and_closest_approach():
    r0, delta, radius, v, dt = 5.0, 0.2, 0.6, 1.0, 0.002
    phis = np.array([0.5, 1.0, 1.5]) * math.pi
    t = np.arange(0.0, 1.8 * math.pi * r0 / v, dt)
    phi = v * t / r0
    wps = [((r0 + delta) * math.cos(p), (r0 + delta) * math.sin(p)) for p in phis]
    r = _mission(t, r0 * np.cos(phi), r0 * np.sin(phi), wps, radius, kind="foil")
    s = mission_summary(r)
    # the circle enters the acceptance circle this angle before the waypoint's
    before = math.acos((r0**2 + (r0 + delta) ** 2 - radius**2) / (2 * r0 * (r0 + delta)))
    np.testing.assert_allclose(s["arrival_times"], (phis - before) * r0 / v, atol=dt + 1e-9)
    np.testing.assert_allclose(s["closest_approach"], delta, atol=1e-5)
    np.testing.assert_allclose(s["closest_approach_times"], phis * r0 / v, atol=dt)
    assert s["all_reached_in_order"] and s["mean_speed"] == pytest.approx(v, rel=1e-6)
    assert s["vehicle"] == "foil"


def test_closest_approach_of_a_loop_back_to_the_start_is_taken_at_its_end():
    square = [(10.0, 0.0), (10.0, 10.0), (0.0, 10.0), (0.0, 0.0)]
    t, x, y = _polyline([(0.0, 0.0), *square], 1.0, 0.01)
    s = mission_summary(_mission(t, x, y, square, 0.5))
    assert s["closest_approach"][-1] == pytest.approx(0.0, abs=1e-9)
    assert s["closest_approach_times"][-1] == pytest.approx(40.0, abs=1e-9)
    np.testing.assert_allclose(s["arrival_times"], [9.5, 19.5, 29.5, 39.5], atol=0.01 + 1e-9)


def test_settled_speed_window():
    t, x, y = _polyline([(0.0, 0.0), (20.0, 0.0)], 1.0, 0.01)
    # speed 1 until the first waypoint is reached, 3 after: the settled mean is 3
    arrive = 10.0 - 0.5
    r = _mission(t, x, y, [(10.0, 0.0), (15.0, 0.0)], 0.5, speed=np.where(t < arrive - 1e-9, 1.0, 3.0),
                 requested=3.0)
    s = mission_summary(r)
    assert s["mean_speed"] == pytest.approx(3.0) and s["speed_relative_error"] == pytest.approx(0.0)
    # no waypoint reached: mean over the last half of the run (in time), speed = t over [0, 20]
    r = _mission(t, x, y, [(10.0, 30.0)], 0.5, speed=t)
    s = mission_summary(r)
    assert s["n_reached"] == 0 and not s["all_reached_in_order"]
    assert np.isnan(s["arrival_times"]).all() and math.isnan(s["completion_time"])
    assert s["mean_speed_from"] == pytest.approx(10.0)
    assert s["mean_speed"] == pytest.approx(15.0)
    assert s["closest_approach"][0] == pytest.approx(30.0)
    assert not s["within_acceptance"][0]


def test_partial_mission_and_out_of_order_index(polyline):
    short = Result("cart", polyline.t[:1500], {k: v[:1500] for k, v in polyline.series.items()},
                   dict(polyline.attrs))  # stops at t = 7.5, the second corner
    s = mission_summary(short)
    assert s["n_reached"] == 2 and not s["all_reached_in_order"] and math.isnan(s["arrival_times"][2])
    wi = polyline["waypoint_index"].copy()
    wi[-10:] = 1  # goes back
    bad = Result("cart", polyline.t, {**polyline.series, "waypoint_index": wi}, dict(polyline.attrs))
    assert not mission_summary(bad)["all_reached_in_order"]


def test_summary_reads_json_waypoints_and_netcdf_datasets(polyline):
    ref = mission_summary(polyline)
    as_json = Result("cart", polyline.t, polyline.series, {**polyline.attrs,
                                                           "waypoints": json.dumps(polyline.attrs["waypoints"])})
    ds = Result("cart", polyline.t, polyline.series, {**polyline.attrs, "requested_speed": None}).to_xarray()
    for s in (mission_summary(as_json), mission_summary(ds)):
        np.testing.assert_allclose(s["arrival_times"], ref["arrival_times"])
        np.testing.assert_allclose(s["closest_approach"], ref["closest_approach"])
        assert s["mean_speed"] == pytest.approx(ref["mean_speed"])
    assert math.isnan(mission_summary(ds)["speed_relative_error"])
    # without waypoint_index the acceptance rule is replayed on x, y
    series = {k: v for k, v in polyline.series.items() if k != "waypoint_index"}
    s = mission_summary(Result("cart", polyline.t, series, polyline.attrs))
    np.testing.assert_allclose(s["arrival_times"], ref["arrival_times"])
    with pytest.raises(ValueError, match="waypoints"):
        mission_summary(Result("cart", polyline.t, polyline.series, {}))


@pytest.fixture(scope="module")
def foil():
    t, x, y = _polyline([(0.0, 0.0), (8.0, 3.0), (10.0, 5.0), (0.0, 6.0)], 1.0, 0.05)
    rng = np.random.default_rng(0)
    k = rng.integers(0, len(t), 300)
    wake = {"vortex_x": (("vortex",), x[k] + rng.normal(0, 0.3, 300)),
            "vortex_y": (("vortex",), y[k] + rng.normal(0, 0.3, 300)),
            "vortex_gamma": (("vortex",), rng.normal(0, 0.05, 300))}
    return _mission(t, x, y, CORNERS, R, kind="foil", extra=wake)


def _legend_texts(ax):
    return [tx.get_text() for tx in ax.get_legend().get_texts()]


def test_figure_one_mission(polyline, tmp_path):
    fig = navigation_figure(polyline)
    try:
        axes = fig.axes
        assert len(axes) == 4 and axes[0].get_aspect() == 1.0
        assert "cart" in _legend_texts(axes[0])
        assert any("requested 2.1" in s for s in _legend_texts(axes[1]))
        fig.savefig(tmp_path / "one.png", dpi=50)
    finally:
        plt.close(fig)
    assert (tmp_path / "one.png").stat().st_size > 1000


def test_figure_two_missions_with_wake(polyline, foil, tmp_path):
    for wake in (True, False):
        fig = navigation_figure([polyline, foil], labels=["cart, kp 1", "foil, kp 4"], wake=wake)
        try:
            texts = _legend_texts(fig.axes[0])
            assert "cart, kp 1" in texts and "foil, kp 4" in texts
            assert any("wake" in s for s in texts) == wake
            fig.savefig(tmp_path / f"two-{wake}.png", dpi=50)
        finally:
            plt.close(fig)
        assert (tmp_path / f"two-{wake}.png").stat().st_size > 1000
    with pytest.raises(ValueError, match="labels"):
        navigation_figure([polyline, foil], labels=["only one"])


@pytest.mark.slow
def test_reproduce_navigation_draws_a_bundled_mission(tmp_path, monkeypatch):
    import matplotlib

    matplotlib.use("Agg")
    from headway.plotting.figures import navigation

    monkeypatch.setenv("HEADWAY_CACHE_DIR", str(tmp_path / "cache"))
    out = navigation(tmp_path, missions={"navigation-cart": ("mission-cart-s",)})
    assert [p.name for p in out.files] == ["navigation-cart.png", "navigation-cart.pdf"]
    assert all(p.stat().st_size > 1000 for p in out.files)
    assert "3/3 waypoints in order yes" in out.summary and "requested 0.05" in out.summary

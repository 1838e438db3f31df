"""Ensembles: the ``[ensemble]`` table, the branch clustering, and ensembles of the cart and the foil.

The checks are against values known independently of the ensemble code: the partition of
synthetic data drawn from known clusters (and scipy's single-linkage clustering of the same
data), the mean of a linear series, and, for the cart (not chaotic: one branch), the linear
sensitivity of its final speed to the initial heading measured by two separate runs.
"""
from __future__ import annotations

import copy
import math
import os
import signal
import time
import tomllib

import numpy as np
import pytest
import xarray as xr

from headway.analysis.ensemble import Ensemble, branches_of, compare_levels, gap_clusters, run_ensemble, window_mean
from headway.analysis.sweep import journal_path, parse_sweep
from headway.io.ensemble import EnsembleSpec
from headway.io.scenario import ScenarioError, load_scenario, parse_scenario, simulate
from headway.scenarios import path as bundled_path

from scenario_texts import FIG4_START, FIG4_VEHICLE

CART = {"vehicle": {"kind": "cart", "a": 3.0, "b": 2.0, "M": 1.0, "J": 4.0, "m": 0.5},
        "initial": {"theta": math.pi / 2, "c": -1.7678},
        "control": {"law": "proportional", "kp": 1.0, "heading": [[0.0, 1.4]]},
        "simulation": {"t_final": 300.0, "output_dt": 1.0}}

#: The promptness bounds are for a machine this run has to itself; tests in parallel (pytest-xdist)
#: share it, so they get twice the time (still seconds where an unstopped run takes minutes).
SLACK = 2.0 if "PYTEST_XDIST_WORKER" in os.environ else 1.0


def _cart(ensemble: dict | None = None, **simulation) -> dict:
    raw = copy.deepcopy(CART)
    raw["simulation"].update(simulation)
    if ensemble is not None:
        raw["ensemble"] = ensemble
    return raw


def _foil_text(size: int = 3) -> str:
    """The bundled Fig. 2 ensemble, cut to a tiny run (t_final 0.5, dt 0.01)."""
    text = bundled_path("foil-fig2-ensemble").read_text()
    for old, new in (("t_final = 20.0", "t_final = 0.5"), ("\ndt = 0.005", "\ndt = 0.01"),
                     ("interval = 0.005", "interval = 0.01"), ("size = 8 ", f"size = {size} "),
                     ("window = 2.0", "window = 0.2")):
        assert old in text
        text = text.replace(old, new)
    return text


@pytest.fixture(scope="module")
def client():
    from dask.distributed import Client, LocalCluster

    cl = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
    c = Client(cl)
    yield c
    c.close()
    cl.close()


# -- the [ensemble] table ---------------------------------------------------------------------

@pytest.mark.parametrize("table, key, words", [
    ({"perturbation": 1e-3}, "ensemble.size", "required"),
    ({"size": 1, "perturbation": 1e-3}, "ensemble.size", "integer >= 2"),
    ({"size": 2.5, "perturbation": 1e-3}, "ensemble.size", "integer >= 2"),
    ({"size": True, "perturbation": 1e-3}, "ensemble.size", "integer >= 2"),
    ({"size": 4}, "ensemble.perturbation", "required"),
    ({"size": 4, "perturbation": 0.0}, "ensemble.perturbation", "> 0"),
    ({"size": 4, "perturbation": -1e-3}, "ensemble.perturbation", "> 0"),
    ({"size": 4, "perturbation": "small"}, "ensemble.perturbation", "number"),
    ({"size": 4, "perturbation": 1e-20}, "ensemble.perturbation", "too small for initial.theta"),
    ({"size": 4, "perturbation": 1e-3, "seed": 1}, "ensemble.seed", "unknown key"),
    ({"size": 4, "perturbation": 1e-3, "variable": "camber"}, "ensemble.variable", "output variable of the cart"),
    ({"size": 4, "perturbation": 1e-3, "statistic": "median"}, "ensemble.statistic", "'mean'"),
    ({"size": 4, "perturbation": 1e-3, "statistic": "final", "window": 1.0}, "ensemble.window", "only with"),
    ({"size": 4, "perturbation": 1e-3, "window": 0.0}, "ensemble.window", "> 0"),
    ({"size": 4, "perturbation": 1e-3, "window": 301.0}, "ensemble.window", "<= 300"),
    ({"size": 4, "perturbation": 1e-3, "gap": 0.0}, "ensemble.gap", "> 0"),
])
def test_bad_ensemble_tables_name_their_key(table, key, words):
    with pytest.raises(ScenarioError) as exc:
        parse_scenario(_cart(table), "t.toml")
    assert exc.value.key == key and words in exc.value.allowed, str(exc.value)
    assert str(exc.value).startswith(f"{key} = ")  # the key, the value, what is allowed


def test_an_ensemble_table_and_its_defaults():
    sc = parse_scenario(_cart({"size": 5, "perturbation": 1e-3}), "t.toml")
    e = sc.ensemble
    assert (e.size, e.perturbation, e.variable, e.statistic, e.gap) == (5, 1e-3, "speed", "mean", 0.1)
    assert e.window == pytest.approx(30.0)  # a tenth of t_final
    np.testing.assert_allclose(e.headings(sc.initial.theta), math.pi / 2 + 1e-3 * np.arange(5), rtol=0, atol=1e-15)
    assert "ensemble" not in sc.raw  # the rest is member 0
    assert parse_scenario(_cart(), "t.toml").ensemble is None
    final = parse_scenario(_cart({"size": 2, "perturbation": 1.0, "statistic": "final"})).ensemble
    assert final.statistic == "final" and math.isnan(final.window)
    fig2 = load_scenario("headway:foil-fig2-ensemble")
    assert fig2.kind == "foil" and fig2.ensemble.size == 8 and fig2.ensemble.window == 2.0


CART_TOML = FIG4_VEHICLE + FIG4_START + """
[control]
law = "proportional"
kp = 1.0
heading = [[0.0, 1.4]]
[simulation]
t_final = {t_final}
output_dt = 1.0
c_limit = 5.0
[ensemble]
size = {size}
perturbation = {eps}
statistic = "final"
"""


def test_a_sweep_refuses_a_base_scenario_with_an_ensemble(tmp_path):
    (tmp_path / "base.toml").write_text(CART_TOML.format(t_final=300.0, size=3, eps=1e-3))
    with pytest.raises(ScenarioError) as exc:
        parse_sweep({"scenario": "base.toml", "axes": {"control.kp": [1.0, 2.0]}}, tmp_path)
    assert exc.value.key == "scenario" and "[ensemble]" in exc.value.allowed


# -- one member's value and the branches --------------------------------------------------------

def test_window_mean_of_a_linear_series_is_its_value_at_the_window_centre():
    t = np.linspace(0.0, 10.0, 41)  # samples 0.25 apart; the window starts between two
    a, b = 0.7, -0.3
    for w in (0.3, 1.0, 2.6, 10.0):
        assert window_mean(t, a + b * t, w) == pytest.approx(a + b * (10.0 - w / 2), rel=1e-13)
    assert window_mean(t, a + b * t, 50.0) == pytest.approx(a + b * 5.0, rel=1e-13)  # cut to the run
    assert window_mean(t, a + b * t, 0.0) == pytest.approx(a + b * 10.0)
    assert math.isnan(window_mean([], [], 1.0))


def test_gap_clusters_recover_known_clusters_and_their_statistics():
    rng = np.random.default_rng(7)
    n, p_fast, means, sd = 400, 0.25, (0.53, 0.72), 0.004
    truth = (rng.random(n) < p_fast).astype(int)
    values = np.where(truth == 1, means[1], means[0]) + sd * rng.standard_normal(n)
    labels = gap_clusters(values, gap=0.1)
    np.testing.assert_array_equal(labels, truth)  # 0.19 apart, 10 % of the median ~ 0.055
    branches = branches_of(values, labels)
    assert [b.count for b in branches] == [int((truth == 0).sum()), int((truth == 1).sum())]
    fast = branches[1]
    se_p = math.sqrt(p_fast * (1 - p_fast) / n)
    assert abs(fast.probability - p_fast) < 3 * se_p and fast.probability_error == pytest.approx(se_p, rel=0.1)
    for b, mu in zip(branches, means):
        assert abs(b.mean - mu) < 3 * sd / math.sqrt(b.count)  # the standard error of a mean
        assert b.standard_error == pytest.approx(sd / math.sqrt(b.count), rel=0.25)
        assert abs(b.std / sd - 1) < 4 / math.sqrt(2 * (b.count - 1))  # the sampling error of a std
        assert b.minimum == values[labels == b.index].min() and b.maximum == values[labels == b.index].max()


def test_gap_clusters_are_single_linkage_clusters_cut_at_the_gap():
    from scipy.cluster.hierarchy import fcluster, linkage

    rng = np.random.default_rng(3)
    for trial in range(20):
        values = np.concatenate([c + 0.02 * rng.standard_normal(rng.integers(1, 12))
                                 for c in rng.uniform(0.5, 1.5, rng.integers(1, 5))])
        gap = rng.uniform(0.01, 0.2)
        ours = gap_clusters(values, gap)
        theirs = fcluster(linkage(values[:, None], "single"), gap * np.median(np.abs(values)), "distance")
        # the same partition: each of our branches is one of theirs
        pairs = set(zip(ours, theirs))
        assert len(pairs) == len(set(ours)) == len(set(theirs)), (trial, values, gap)
        # numbered by increasing value
        assert np.all(np.diff([values[ours == b].mean() for b in range(ours.max() + 1)]) > 0)


def test_branch_statistics_of_a_known_sample_and_missing_members():
    values = np.array([1.0, np.nan, 3.0, 2.0, 10.0])
    labels = gap_clusters(values, gap=0.5)  # threshold 0.5 * median(1, 2, 3, 10) = 1.25
    np.testing.assert_array_equal(labels, [0, -1, 0, 0, 1])
    low, high = branches_of(values, labels)
    assert low.members == (0, 2, 3) and high.members == (4,)
    assert (low.mean, low.std, low.minimum, low.maximum) == (2.0, 1.0, 1.0, 3.0)  # the std of 1, 2, 3 is 1
    assert low.standard_error == pytest.approx(1 / math.sqrt(3))
    assert low.probability == 0.75 and low.probability_error == pytest.approx(math.sqrt(0.75 * 0.25 / 4))
    assert high.mean == 10.0 and math.isnan(high.std)  # one member: no spread


def _synthetic(values) -> Ensemble:
    """An ensemble of given member values (no runs behind it)."""
    n = len(values)
    spec = EnsembleSpec(size=n, perturbation=1e-3, statistic="final")
    return Ensemble(spec, "cart", 0.0, np.zeros(n), np.asarray(values, dtype=float), np.array([]), {}, np.ones(n))


def test_compare_levels_widens_the_difference_by_twice_its_standard_error():
    coarse, fine = _synthetic([0.99, 1.00, 1.00, 1.01]), _synthetic([1.01, 1.02, 1.02, 1.03])
    # by hand: each std is 0.01 sqrt(2/3), each standard error half that; the difference 0.02
    se = math.hypot(*(0.01 * math.sqrt(2 / 3) / 2,) * 2)
    widened = (0.02 + 2 * se) / 1.02  # 3.09 %
    cmp = compare_levels(coarse, fine)
    (row,) = cmp.rows
    assert row["difference"] == pytest.approx(0.02 / 1.02) and row["bound"] == pytest.approx(widened)
    assert row["p_ok"] and not row["mean_ok"] and not cmp.agree
    assert compare_levels(coarse, fine, rel=0.035).agree
    assert "disagree" in cmp.summary()


def test_compare_levels_holds_branch_probabilities_to_the_pooled_binomial_error():
    slow = [0.530, 0.531, 0.529, 0.532, 0.530, 0.531, 0.529, 0.530]
    mixed = slow[:4] + [0.72, 0.73, 0.72, 0.74]
    cmp = compare_levels(_synthetic(slow), _synthetic(mixed))
    bound = 2 * math.sqrt(0.75 * 0.25 * (1 / 8 + 1 / 8))  # pooled share 12/16 (slow), 4/16 (fast)
    assert [(r["p_coarse"], r["p_fine"]) for r in cmp.rows] == [(1.0, 0.5), (0.0, 0.5)]
    assert all(r["p_bound"] == pytest.approx(bound) and not r["p_ok"] for r in cmp.rows)
    assert "mean_ok" not in cmp.rows[1] and not cmp.agree  # the fast branch is at one level only
    assert compare_levels(_synthetic(slow), _synthetic(slow[::-1])).agree  # p = 1 at both: equal


# -- the cart: not chaotic, one branch, spread = the linear sensitivity ---------------------------

def test_cart_ensemble_has_one_branch_and_the_spread_of_its_linear_sensitivity(client):
    size = 5
    theta0 = math.pi / 2
    # the sensitivity of the final speed to the initial heading, from two separate runs
    h = 1e-4
    plus, minus = (simulate(parse_scenario(_cart_at(theta0 + s * h))).final("speed") for s in (1, -1))
    slope = (plus - minus) / (2 * h)
    f0 = simulate(parse_scenario(_cart_at(theta0))).final("speed")
    assert abs(slope) > 0.1  # a real sensitivity (0.37 L/(T rad))
    std_k = math.sqrt(size * (size + 1) / 12)  # std (ddof 1) of k = 0 .. size - 1
    spreads = {}
    for eps in (1e-5, 1e-6):  # small enough that the curvature term (~ 1e-4 relative at 1e-5) is below 1e-3
        sc = parse_scenario(_cart({"size": size, "perturbation": eps, "statistic": "final"}), "cart.toml")
        ens = run_ensemble(sc, client=client)
        assert ens.n_completed == size and len(ens.branches) == 1 and ens.branches[0].probability == 1.0
        assert ens.std == pytest.approx(abs(slope) * eps * std_k, rel=1e-3)
        assert ens.mean == pytest.approx(f0 + slope * eps * (size - 1) / 2, rel=1e-7)
        assert ens.standard_error == pytest.approx(ens.std / math.sqrt(size))
        np.testing.assert_allclose(ens.headings, theta0 + eps * np.arange(size), rtol=0, atol=1e-15)
        spreads[eps] = ens.std
    assert spreads[1e-6] / spreads[1e-5] == pytest.approx(0.1, rel=1e-3)  # the spread -> 0 at the rate eps


def _cart_at(theta: float) -> dict:
    raw = _cart()
    raw["initial"]["theta"] = theta
    return raw


def test_ensemble_file_reads_back_and_a_finished_file_is_not_recomputed(client, tmp_path):
    sc = parse_scenario(_cart({"size": 3, "perturbation": 1e-3}), "cart.toml")
    out = tmp_path / "e.nc"
    ens = run_ensemble(sc, out, client=client)
    back = Ensemble.from_netcdf(out)
    np.testing.assert_array_equal(back.values, ens.values)
    np.testing.assert_array_equal(back.labels, ens.labels)
    np.testing.assert_array_equal(back.series["speed"], ens.series["speed"])
    stamp = out.stat().st_mtime_ns
    again = run_ensemble(sc, out, client=client)  # the same ensemble: read back, nothing run
    assert again.report is None and out.stat().st_mtime_ns == stamp and again.mean == ens.mean
    other = parse_scenario(_cart({"size": 3, "perturbation": 2e-3}), "cart.toml")
    with pytest.raises(ScenarioError, match="not the finished file of this ensemble"):
        run_ensemble(other, out, client=client)


# -- the command line ---------------------------------------------------------------------------

def test_tiny_foil_ensemble_from_the_command_line(tmp_path, capsys):
    from headway.cli import main

    src = tmp_path / "ens.toml"
    src.write_text(_foil_text(size=3))
    out = tmp_path / "ens.nc"
    assert main(["run", str(src), "-o", str(out), "--workers", "1", "--progress", "off"]) == 0
    printed = capsys.readouterr().out
    assert "3 completed, 0 diverged, 0 failed" in printed and "time mean of speed over the last 0.2 T (L/T)" in printed
    assert "probability" in printed and "1.000 ± 0.000" in printed  # one branch, all members
    with xr.open_dataset(out, engine="h5netcdf") as ds:
        ds = ds.load()
    bare = [n for n in ds.variables if not ds[n].attrs.get("long_name") or "units" not in ds[n].attrs]
    assert not bare, f"variables without long_name or units: {bare}"
    assert ds.sizes["member"] == 3 and ds["speed"].dims == ("member", "t") and ds.attrs["Conventions"]
    assert ds["speed"].attrs["units"] == "L/T" and ds["branch_mean"].attrs["units"] == "L/T"
    assert "[ensemble]" in ds.attrs["scenario_toml"] and ds.attrs["ensemble_size"] == 3
    np.testing.assert_array_equal(ds["initial_theta"].values, 1e-12 * np.arange(3))
    # member 0 is the scenario as written, run alone
    single = simulate(parse_scenario({k: v for k, v in tomllib.loads(src.read_text()).items() if k != "ensemble"}))
    np.testing.assert_allclose(ds["speed"].values[0], single["speed"], rtol=0, atol=1e-12)
    # each value is the time mean of the member's own speed over [0.3, 0.5] (samples 0.05 apart)
    t = ds["t"].values
    inside = t >= 0.3 - 1e-12
    for k in range(3):
        mean = np.trapezoid(ds["speed"].values[k][inside], t[inside]) / 0.2
        assert ds["value"].values[k] == pytest.approx(mean, rel=1e-12)
    assert int(ds["branch_members"].sum()) == 3 and float(ds["ensemble_mean"]) == pytest.approx(
        ds["value"].values.mean())
    # the file draws itself; the existing output is refused without --force
    import matplotlib

    matplotlib.use("Agg")
    assert main(["plot", str(out), "-o", str(tmp_path / "ens.png")]) == 0
    assert (tmp_path / "ens.png").stat().st_size > 1000
    assert main(["run", str(src), "-o", str(out), "--progress", "off"]) == 2


def test_bad_ensemble_from_the_command_line_writes_nothing(tmp_path, capsys):
    from headway.cli import main

    src = tmp_path / "bad.toml"
    src.write_text(CART_TOML.format(t_final=300.0, size=1, eps=1e-3))
    assert main(["run", str(src), "-o", str(tmp_path / "bad.nc"), "--progress", "off"]) == 2
    assert "ensemble.size = 1" in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.toml"]


def test_an_ensemble_with_diverged_members_exits_1_and_writes_its_file(tmp_path, capsys):
    from headway.cli import main

    # member 0 starts at the judicious offset; 0.1 and 0.2 rad off it, the mass drifts to c_limit
    src = tmp_path / "div.toml"
    src.write_text(CART_TOML.format(t_final=300.0, size=3, eps=0.1))
    out = tmp_path / "div.nc"
    assert main(["run", str(src), "-o", str(out), "--workers", "1", "--progress", "off"]) == 1
    printed = capsys.readouterr().out
    assert "1 completed, 2 diverged, 0 failed" in printed
    ens = Ensemble.from_netcdf(out)
    np.testing.assert_array_equal(ens.status, [0, 1, 1])
    assert ens.end_time[0] == 300.0 and ens.end_time[2] < ens.end_time[1] < 300.0
    assert np.isnan(ens.values[1:]).all() and len(ens.branches) == 1 and ens.branches[0].members == (0,)
    with xr.open_dataset(out, engine="h5netcdf") as ds:
        assert ds.attrs["status"] == "diverged" and ds["status"].attrs["flag_meanings"] == "completed diverged failed"


def test_an_interrupted_ensemble_keeps_its_members_and_resumes(tmp_path, capsys):
    from headway.cli import main

    from test_interrupt import Cli

    size = 6
    (tmp_path / "long.toml").write_text(CART_TOML.format(t_final=3000.0, size=size, eps=1e-6))
    out = tmp_path / "long.nc"
    journal = journal_path(out)
    cli = Cli(["run", "long.toml", "-o", out, "--workers", "1", "--progress", "off"], tmp_path, group=True)
    deadline = time.monotonic() + 60
    while len(list(journal.glob("chunk-*.pkl"))) < 1:
        assert cli.proc.poll() is None and time.monotonic() < deadline, cli.stderr
        time.sleep(0.02)
    cli.send(signal.SIGINT)
    rc, seconds = cli.finish(15)
    assert rc == 130 and seconds < 3.0 * SLACK, cli.stderr
    assert "members done" in cli.stderr and "run the same command again to resume" in cli.stderr
    assert "Traceback" not in cli.stderr and not out.exists()
    done = len(list(journal.glob("chunk-*.pkl")))
    assert 1 <= done < size
    assert main(["run", str(tmp_path / "long.toml"), "-o", str(out), "--workers", "1", "--progress", "off"]) == 0
    printed = capsys.readouterr().out
    assert f"({size - done} computed, {done} resumed)" in printed and not journal.exists()
    assert Ensemble.from_netcdf(out).n_completed == size

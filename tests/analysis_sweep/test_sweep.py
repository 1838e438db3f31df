"""Sweeps on a real local Dask cluster: results, resume, and a worker killed mid-sweep."""
import os
import signal
import subprocess
import sys
import time
import tomllib
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from headway.analysis.metrics import settling_time, tail_mean
from headway.analysis.sweep import load_sweep, parse_sweep, run_sweep
from headway.io.scenario import ScenarioError, simulate

BASE = """
[vehicle]
kind = "cart"
a = 3.0
b = 2.0
M = 1.0
J = 4.0
m = 0.5
[initial]
theta = 1.5707963267948966
c = -1.7
[control]
law = "proportional"
kp = 1.0
heading = [[0.0, 1.4]]
[simulation]
t_final = 300.0
output_dt = 1.0
"""

SWEEP = """
scenario = "base.toml"
[axes]
"control.kp" = [0.5, 1.0, 2.0]
"initial.c" = { start = -2.0, stop = -1.5, num = 4 }
[metrics]
names = ["status", "final_speed", "final_heading_error", "max_abs_c", "settling_time", "final_c_dot"]
"""


@pytest.fixture(scope="module")
def cluster():
    from dask.distributed import Client, LocalCluster

    cl = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
    client = Client(cl)
    yield client
    client.close()
    cl.close()


def _files(tmp_path, sweep=SWEEP, base=BASE):
    (tmp_path / "base.toml").write_text(base)
    (tmp_path / "sweep.toml").write_text(sweep)
    return tmp_path / "sweep.toml"


def test_metric_definitions():
    t = np.linspace(0, 10, 101)
    err = np.where(t < 4.0, 1.0, 0.001)
    assert settling_time(t, err, tol=0.01) == pytest.approx(4.0)
    assert np.isnan(settling_time(t, np.ones_like(t), tol=0.01))
    assert tail_mean(t, t, tail=0.1) == pytest.approx(np.mean(t[t >= 9.0]))


def test_bad_sweeps_name_their_key(tmp_path):
    path = _files(tmp_path)
    raw = tomllib.loads(path.read_text())
    bad = dict(raw, axes={"control.gain": [1.0]})
    with pytest.raises(ScenarioError) as exc:
        parse_sweep(bad, tmp_path)
    assert exc.value.key == "control.gain"  # reported as an unknown scenario key, at a sweep point
    with pytest.raises(ScenarioError) as exc:
        parse_sweep(dict(raw, axes={"control.kp": [1.0, -1.0]}), tmp_path)
    assert exc.value.key == "control.kp" and "sweep point" in str(exc.value)
    with pytest.raises(ScenarioError) as exc:
        parse_sweep(dict(raw, metrics={"names": ["top_speed"]}), tmp_path)
    assert exc.value.key == "metrics.names[0]"
    with pytest.raises(ScenarioError) as exc:
        parse_sweep(dict(raw, axes={"initial.c": {"start": 0, "stop": 1}}), tmp_path)
    assert exc.value.key == "axes.initial.c.num"
    with pytest.raises(ScenarioError) as exc:  # once accepted and ignored
        parse_sweep(dict(raw, options={"tail": 0.1}), tmp_path)
    assert exc.value.key == "options" and "metrics.tail" in str(exc.value)


def test_sweep_matches_direct_runs(tmp_path, cluster):
    spec = load_sweep(_files(tmp_path))
    out = tmp_path / "out.nc"
    rep = run_sweep(spec, out, client=cluster)
    assert rep.n_points == 12 and rep.n_computed == 12
    assert not (tmp_path / "out.nc.partial").exists()
    with xr.open_dataset(out, engine="h5netcdf") as ds:
        assert ds["final_speed"].dims == ("control.kp", "initial.c")
        assert ds.sizes == {"control.kp": 3, "initial.c": 4}
        # one point recomputed directly, outside Dask
        raw = tomllib.loads((tmp_path / "base.toml").read_text())
        raw["control"]["kp"] = 2.0
        raw["initial"]["c"] = float(ds["initial.c"][1])
        from headway.io.scenario import parse_scenario

        res = simulate(parse_scenario(raw))
        assert float(ds["final_speed"].sel({"control.kp": 2.0}).isel({"initial.c": 1})) == pytest.approx(
            tail_mean(res.t, res["speed"], 0.05), rel=1e-12)
        assert int(ds["status"].sel({"control.kp": 2.0}).isel({"initial.c": 1})) == 0
        # a CF reader decodes the status flags by their meanings
        pytest.importorskip("cf_xarray")
        completed = (ds["status"].cf == "completed").values
        assert np.array_equal(completed, ds["status"].values == 0)


def test_zarr_output_and_heading_step_axis(tmp_path, cluster):
    sweep = SWEEP.replace('"control.kp" = [0.5, 1.0, 2.0]', '"control.heading_step" = [-0.2, 0.1]')
    spec = load_sweep(_files(tmp_path, sweep))
    out = tmp_path / "out.zarr"
    run_sweep(spec, out, client=cluster)
    ds = xr.open_zarr(out, consolidated=False)
    assert ds.sizes == {"control.heading_step": 2, "initial.c": 4}
    # the derived axis sets theta_d = theta0 + step: check through a direct run
    assert spec.scenario_for(0).control.heading(0.0) == pytest.approx(np.pi / 2 - 0.2)


def test_worker_killed_mid_sweep_loses_nothing(tmp_path, cluster):
    sweep = SWEEP.replace("num = 4", "num = 12")
    spec = load_sweep(_files(tmp_path, sweep))
    out = tmp_path / "out.nc"
    pids = cluster.run(os.getpid)
    seen = []
    killed = []

    def on_result(indices):
        seen.extend(indices)
        if not killed:
            victim = sorted(pids.values())[0]
            os.kill(victim, signal.SIGKILL)
            killed.append(victim)

    rep = run_sweep(spec, out, client=cluster, chunk_size=2, on_result=on_result)
    assert killed and rep.n_computed == 36
    # every point journaled exactly once, and every point present in the output
    assert sorted(seen) == list(range(36))
    with xr.open_dataset(out, engine="h5netcdf") as ds:
        assert int(ds["status"].isnull().sum()) == 0 and ds["status"].size == 36
        assert np.isfinite(ds["final_speed"].where(ds["status"] == 0)).sum() == (ds["status"] == 0).sum()
    cluster.wait_for_workers(2, timeout=60)


def test_interrupted_sweep_resumes_with_only_the_missing_points(tmp_path):
    sweep = SWEEP.replace("num = 4", "num = 10")
    path = _files(tmp_path, sweep)
    out = tmp_path / "out.nc"
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    cmd = [sys.executable, "-m", "headway.cli", "sweep", str(path), "-o", str(out), "--workers", "1",
           "--chunk-size", "1", "--progress", "off"]
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    journal = Path(str(out) + ".partial")
    deadline = time.time() + 120
    while time.time() < deadline and len(list(journal.glob("chunk-*.pkl"))) < 4:
        time.sleep(0.05)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    done_before = len(list(journal.glob("chunk-*.pkl")))
    assert 4 <= done_before < 30 and not out.exists()
    # the map so far is readable (what `headway plot out.nc` draws while the sweep runs)
    from headway.analysis.sweep import load_partial

    part = load_partial(out)
    assert part.attrs["partial"] == 1 and int(part["done"].sum()) == part.attrs["n_done"] == done_before
    assert np.all(np.isfinite(part["final_speed"].where(part["status"] == 0)) == (part["status"] == 0))
    assert np.all((part["status"] == -1) == ~part["done"])
    spec = load_sweep(path)
    rep = run_sweep(spec, out, n_workers=1)
    assert rep.n_already_done == done_before and rep.n_computed == 30 - done_before
    with xr.open_dataset(out, engine="h5netcdf") as ds:
        assert ds["status"].size == 30 and int((ds["status"] == 2).sum()) == 0


def test_batch_method_agrees_with_adaptive(tmp_path, cluster):
    path = _files(tmp_path)
    adaptive = run_sweep(load_sweep(path), tmp_path / "a.nc", client=cluster)
    (tmp_path / "sweep.toml").write_text('method = "batch"\n' + SWEEP)
    batch = run_sweep(load_sweep(path), tmp_path / "b.nc", client=cluster)
    assert adaptive.n_points == batch.n_points == 12
    with xr.open_dataset(tmp_path / "a.nc", engine="h5netcdf") as a, xr.open_dataset(tmp_path / "b.nc", engine="h5netcdf") as b:
        assert (a["status"] == b["status"]).all()
        ok = a["status"] == 0
        assert int(ok.sum()) > 0
        for name in ("final_speed", "max_abs_c", "settling_time", "final_c_dot"):
            np.testing.assert_allclose(b[name].where(ok), a[name].where(ok), rtol=1e-6, atol=1e-9, err_msg=name)

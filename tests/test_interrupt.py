"""Interruption: the flag and its handlers, the integrator's stop, and real signals sent to ``headway``.

The command-line tests start ``python -m headway`` in a subprocess and send it SIGINT or SIGTERM
while it works: it must end within a second or two with status 130 / 143, having written the
samples computed so far (status ``"interrupted"``) or, where there are none yet, nothing at all.
"""
from __future__ import annotations

import math
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from headway.simulation import interrupt
from headway.simulation.integrate import integrate_segments
from headway.simulation.interrupt import catching_interrupts, requested

from scenario_texts import FIG4_START, FIG4_VEHICLE

CART = FIG4_VEHICLE + FIG4_START + """
[control]
law = "proportional"
kp = 1.0
heading = [[0.0, 1.4]]
[simulation]
t_final = {t_final}
output_dt = 1.0
"""

#: The promptness bounds are for a machine this run has to itself; tests in parallel (pytest-xdist)
#: share it, so they get twice the time (still seconds where an unstopped run takes minutes).
SLACK = 2.0 if "PYTEST_XDIST_WORKER" in os.environ else 1.0


def _signal_later(delay: float, sig=signal.SIGINT) -> threading.Timer:
    timer = threading.Timer(delay, os.kill, (os.getpid(), sig))
    timer.start()
    return timer


def _until(predicate, timeout: float = 2.0):
    deadline = time.monotonic() + timeout
    while not predicate() and time.monotonic() < deadline:
        time.sleep(0.005)
    return predicate()


# -- the flag and its handlers ----------------------------------------------------------------

def test_first_signal_sets_the_flag_and_a_second_aborts():
    before = signal.getsignal(signal.SIGINT)
    assert requested() == 0
    with catching_interrupts():
        assert requested() == 0 and not interrupt.aborted()
        os.kill(os.getpid(), signal.SIGINT)
        assert _until(lambda: requested() == signal.SIGINT)
        with pytest.raises(interrupt.Interrupted) as exc:
            interrupt.check()
        assert exc.value.signum == signal.SIGINT
        with pytest.raises(KeyboardInterrupt):
            os.kill(os.getpid(), signal.SIGINT)
            _until(lambda: False, 1.0)  # the handler raises here
        assert interrupt.aborted()
        assert signal.getsignal(signal.SIGINT) == signal.SIG_DFL  # a third would kill outright
    assert signal.getsignal(signal.SIGINT) == before
    assert requested() == 0 and not interrupt.aborted()
    interrupt.check()  # nothing requested: no exception


def test_sigterm_is_caught_too_and_gives_143():
    with catching_interrupts():
        os.kill(os.getpid(), signal.SIGTERM)
        assert _until(lambda: requested() == signal.SIGTERM)
        assert interrupt.exit_status(requested()) == 143 and interrupt.signal_name(requested()) == "SIGTERM"
    assert interrupt.exit_status(signal.SIGINT) == 130


def test_nested_blocks_share_the_outer_handlers():
    with catching_interrupts():
        with catching_interrupts():
            os.kill(os.getpid(), signal.SIGINT)
            assert _until(lambda: requested() == signal.SIGINT)
        assert requested() == signal.SIGINT  # the inner block's end clears nothing


# -- the integrator ---------------------------------------------------------------------------

def _oscillator(t0, y0):
    def f(t, y):
        time.sleep(2e-5)  # slow enough that the signal lands inside a long segment
        return (y[1], -y[0])

    return f


def test_integration_stops_inside_a_long_segment_with_the_samples_so_far():
    t_out = np.linspace(0.0, 1e5, 1001)  # samples 100 apart, no chunks: one segment
    with catching_interrupts():
        _signal_later(0.3)
        start = time.monotonic()
        res = integrate_segments(_oscillator, np.array([1.0, 0.0]), t_out, max_step=0.05)
        elapsed = time.monotonic() - start
    assert res.stop.code == "interrupted" and res.status == "interrupted"
    assert elapsed < 1.0 * SLACK  # stopped after the step under way, not at the next sample
    assert len(res.t) >= 1 and res.stop.t == res.t[-1] < t_out[-1]
    np.testing.assert_allclose(res.y[:, 0], np.cos(res.t), atol=1e-6)


def test_integration_stops_between_chunks_and_samples_match_a_full_run():
    y0 = np.array([1.0, 0.0])
    t_out = np.arange(0.0, 2e4 + 1, 1.0)
    with catching_interrupts():
        _signal_later(0.3)
        res = integrate_segments(_oscillator, y0, t_out, chunk=50.0)
    assert res.stop.code == "interrupted" and 1 < len(res.t) < len(t_out)
    assert res.stop.t == res.t[-1]
    n = min(len(res.t), 120)
    ref = integrate_segments(_oscillator, y0, t_out[:n], chunk=50.0)  # same boundaries, same steps
    np.testing.assert_array_equal(res.y[:n], ref.y)


def test_a_stop_requested_before_the_start_returns_at_once():
    with catching_interrupts():
        os.kill(os.getpid(), signal.SIGINT)
        assert _until(lambda: requested())
        res = integrate_segments(_oscillator, np.array([1.0, 0.0]), np.linspace(0, 100, 11))
    assert res.stop.code == "interrupted" and res.stop.t == 0.0 and len(res.t) == 1 and res.n_rhs == 0


def test_cart_driver_passes_the_stop_through():
    import headway

    # a bounded run (the judicious offset) several seconds long: the signal lands inside it
    num = headway.CartNumerics(t_final=1e6, output_dt=10.0)
    with catching_interrupts():
        _signal_later(0.5)
        res = headway.simulate_cart(headway.CartParameters(), headway.CartInitial(theta=math.pi / 2, c=-1.7678),
                                    headway.Proportional(kp=1.0, heading=1.4), num)
    assert res.stop.code == "interrupted" and res.status == "interrupted"
    assert res.t[-1] == res.stop.t < num.t_final and len(res["theta"]) == len(res.t)
    assert "interrupted at t = " in res.reason


# -- real signals to the command line ---------------------------------------------------------

class Cli:
    """``python -m headway ARGS`` in a subprocess, its output read as it comes."""

    def __init__(self, args, cwd: Path, *, group: bool = False):
        env = dict(os.environ, PYTHONUNBUFFERED="1", HEADWAY_CACHE_DIR=str(cwd / "speed-maps"))
        self.proc = subprocess.Popen([sys.executable, "-m", "headway", *map(str, args)], cwd=cwd, env=env,
                                     stdout=subprocess.PIPE, stderr=subprocess.PIPE, start_new_session=group)
        self.started = time.monotonic()
        self.group = group
        self.sent = math.nan
        self.out, self.err = bytearray(), bytearray()
        self.readers = [threading.Thread(target=self._read, args=(s, b), daemon=True)
                        for s, b in ((self.proc.stdout, self.out), (self.proc.stderr, self.err))]
        for r in self.readers:
            r.start()

    @staticmethod
    def _read(stream, buf):
        while chunk := os.read(stream.fileno(), 65536):
            buf.extend(chunk)

    def wait_for(self, text: str, timeout: float = 60.0):
        """Wait until ``text`` appears on stderr (a progress bar, say)."""
        deadline = time.monotonic() + timeout
        while text.encode() not in self.err:
            assert self.proc.poll() is None, f"ended early ({self.proc.returncode}): {self.stderr}"
            assert time.monotonic() < deadline, f"no {text!r} on stderr after {timeout} s: {self.stderr}"
            time.sleep(0.01)

    def at(self, seconds: float):
        """Wait until ``seconds`` after the start."""
        time.sleep(max(0.0, self.started + seconds - time.monotonic()))

    def send(self, sig=signal.SIGINT):
        """Send ``sig``: to the process, or like a terminal's Ctrl-C to its whole group."""
        self.sent = time.monotonic()
        if self.group:
            os.killpg(self.proc.pid, sig)
        else:
            self.proc.send_signal(sig)

    def finish(self, timeout: float) -> tuple[int, float]:
        """The exit status and the seconds from the signal to the exit."""
        try:
            rc = self.proc.wait(timeout)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
            pytest.fail(f"still running {timeout} s after the signal: {self.stderr}")
        for r in self.readers:
            r.join(5)
        return rc, time.monotonic() - self.sent

    @property
    def stderr(self) -> str:
        return self.err.decode(errors="replace")

    @property
    def stdout(self) -> str:
        return self.out.decode(errors="replace")


def _no_leftovers(folder: Path):
    hidden = [p.name for p in folder.iterdir() if p.name.startswith(".")]
    assert not hidden, f"temporary files left behind: {hidden}"


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_cart_run_interrupted_writes_the_samples_so_far(tmp_path, sig):
    (tmp_path / "long.toml").write_text(CART.format(t_final=1e6))
    out = tmp_path / "x.nc"
    cli = Cli(["run", "long.toml", "-o", out, "--progress", "on"], tmp_path)
    cli.wait_for("t = ")  # the run has started
    time.sleep(0.5)
    cli.send(sig)
    rc, seconds = cli.finish(10)
    assert rc == 128 + sig and seconds < 2.5 * SLACK, cli.stderr
    assert "interrupted" in cli.stderr and "Traceback" not in cli.stderr
    with xr.open_dataset(out, engine="h5netcdf") as ds:
        assert ds.attrs["status"] == "interrupted"
        t_end = float(ds["t"][-1])
        assert 0 < t_end < 1e6 and f"interrupted at t = {t_end:g}" in ds.attrs["reason"]
        theta = ds["theta"].values[:101]
    _no_leftovers(tmp_path)
    # the samples are those of an uninterrupted run
    from headway.io.scenario import load_scenario, simulate

    (tmp_path / "short.toml").write_text(CART.format(t_final=float(len(theta) - 1)))
    np.testing.assert_allclose(simulate(load_scenario(tmp_path / "short.toml"))["theta"], theta, rtol=0, atol=1e-12)


def test_a_second_ctrl_c_aborts_at_once_and_writes_nothing(tmp_path):
    (tmp_path / "long.toml").write_text(CART.format(t_final=1e6))
    out = tmp_path / "x.nc"
    cli = Cli(["run", "long.toml", "-o", out, "--progress", "on"], tmp_path)
    cli.wait_for("t = ")
    time.sleep(0.3)
    cli.send()
    time.sleep(0.05)
    cli.send()
    rc, seconds = cli.finish(10)
    assert rc == 130 and seconds < 1.0 * SLACK, cli.stderr
    assert "aborted" in cli.stderr and not out.exists()
    _no_leftovers(tmp_path)


@pytest.mark.slow
@pytest.mark.parametrize("moment", [1.5, 4.5])
def test_mission_run_interrupted_at_any_moment(tmp_path, moment):
    # the run first searches the judicious offset and calibrates its speed (no samples of the
    # mission yet: nothing is written), then flies the mission (the samples so far are written)
    # the bundled S mission, flown slower (a lower gain) so that it is still flying at every moment
    from headway.scenarios import path as bundled

    text = bundled("mission-cart-s").read_text()
    assert "speed = 0.05" in text and "t_final = 8000.0" in text
    text = text.replace("speed = 0.05", "speed = 0.01").replace("t_final = 8000.0", "t_final = 40000.0")
    (tmp_path / "long-s.toml").write_text(text)
    out = tmp_path / "x.nc"
    cli = Cli(["run", "long-s.toml", "-o", out, "--progress", "off"], tmp_path)
    cli.at(moment)
    cli.send()
    rc, seconds = cli.finish(10)
    assert rc == 130 and seconds < 2.0 * SLACK, cli.stderr
    assert "Traceback" not in cli.stderr
    if out.exists():
        with xr.open_dataset(out, engine="h5netcdf") as ds:
            assert ds.attrs["status"] == "interrupted" and float(ds["t"][-1]) < 40000.0
    else:
        assert "nothing written" in cli.stderr
    _no_leftovers(tmp_path)


def test_reproduce_interrupted_writes_no_figure_of_a_partial_run(tmp_path):
    cli = Cli(["reproduce", "fig4", "--out", "figs", "--progress", "on"], tmp_path)
    cli.wait_for("fig4: t = ")
    time.sleep(0.3)
    cli.send()
    rc, seconds = cli.finish(10)
    assert rc == 130 and seconds < 2.0 * SLACK, cli.stderr
    assert "during fig4 (not written)" in cli.stderr
    assert list((tmp_path / "figs").iterdir()) == []  # neither fig4 nor its hidden work folder


def test_animate_interrupted_leaves_no_partial_animation(tmp_path):
    import headway

    res = headway.simulate_foil(control=headway.Proportional(kp=12.0, heading=0.3),
                                numerics=headway.FoilNumerics(t_final=0.6, dt=0.02, output_dt=0.02,
                                                              wake_output_dt=0.02))
    res.to_netcdf(tmp_path / "foil.nc")
    cli = Cli(["animate", "foil.nc", "-o", "foil.gif", "--progress", "on"], tmp_path)
    cli.wait_for("frames")
    time.sleep(0.5)
    cli.send()
    rc, seconds = cli.finish(10)
    assert rc == 130 and seconds < 2.0 * SLACK, cli.stderr
    assert "not written" in cli.stderr and not (tmp_path / "foil.gif").exists()
    _no_leftovers(tmp_path)


SWEEP_BASE = CART.format(t_final=300.0).replace("c = -1.7678", "c = -1.7")
SWEEP = """
scenario = "base.toml"
[axes]
"control.kp" = [0.5, 1.0, 2.0]
"initial.c" = { start = -2.0, stop = -1.5, num = 10 }
[metrics]
names = ["status", "final_speed"]
"""


def test_sweep_interrupted_by_ctrl_c_keeps_its_journal_and_resumes(tmp_path, capsys):
    from headway.analysis.sweep import journal_path
    from headway.cli import main

    (tmp_path / "base.toml").write_text(SWEEP_BASE)
    (tmp_path / "sweep.toml").write_text(SWEEP)
    out = tmp_path / "map.nc"
    journal = journal_path(out)
    # Ctrl-C in a terminal reaches the whole process group: the workers too
    cli = Cli(["sweep", "sweep.toml", "-o", out, "--workers", "1", "--chunk-size", "1", "--progress", "off"],
              tmp_path, group=True)
    deadline = time.monotonic() + 60
    while len(list(journal.glob("chunk-*.pkl"))) < 2:
        assert cli.proc.poll() is None and time.monotonic() < deadline, cli.stderr
        time.sleep(0.02)
    cli.send()
    rc, seconds = cli.finish(15)
    assert rc == 130 and seconds < 3.0 * SLACK, cli.stderr
    assert "run the same command again to resume" in cli.stderr and "Traceback" not in cli.stderr
    done = len(list(journal.glob("chunk-*.pkl")))
    assert 2 <= done < 30 and not out.exists()
    # resumed: only the missing points; then complete: nothing at all
    assert main(["sweep", str(tmp_path / "sweep.toml"), "-o", str(out), "--workers", "1", "--progress", "off"]) == 0
    assert f"({30 - done} computed, {done} already done)" in capsys.readouterr().out
    assert not journal.exists()
    stamp = out.stat().st_mtime_ns
    assert main(["sweep", str(tmp_path / "sweep.toml"), "-o", str(out), "--progress", "off"]) == 0
    assert "already complete" in capsys.readouterr().out and out.stat().st_mtime_ns == stamp


# -- the foil: needs the poll in the foil's step loop (headway.simulation.foil) ----------------

def test_foil_run_interrupted_writes_the_samples_so_far(tmp_path):
    out = tmp_path / "x.nc"
    cli = Cli(["run", "headway:foil-fig2", "-o", out, "--progress", "off"], tmp_path)
    cli.at(3.0)
    cli.send()
    rc, seconds = cli.finish(5)
    assert rc == 130 and seconds < 5.0 * SLACK, cli.stderr
    with xr.open_dataset(out, engine="h5netcdf") as ds:
        assert ds.attrs["status"] == "interrupted"
        assert float(ds["t"][-1]) < 20.0
    _no_leftovers(tmp_path)


@pytest.mark.parametrize("moment", [0.15, 0.4, 0.8])
def test_ctrl_c_while_the_command_starts_stops_it_without_a_traceback(tmp_path, moment):
    # the numerical stack is imported inside the command, after the handlers are in place: a
    # Ctrl-C then is a stop like any other (exit 130), never a KeyboardInterrupt traceback
    out = tmp_path / "x.nc"
    cli = Cli(["run", "headway:foil-fig2", "-o", out, "--progress", "off"], tmp_path)
    cli.at(moment)
    cli.send()
    rc, seconds = cli.finish(10)
    assert rc == 130 and seconds < 5.0 * SLACK, cli.stderr
    assert "Traceback" not in cli.stderr, cli.stderr
    if out.exists():  # the run had begun: its samples so far, with their status
        with xr.open_dataset(out, engine="h5netcdf") as ds:
            assert ds.attrs["status"] == "interrupted"
    _no_leftovers(tmp_path)

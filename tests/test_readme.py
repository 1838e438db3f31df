"""The README's Python example runs as written (examples must not rot)."""
import re
from pathlib import Path

import matplotlib

matplotlib.use("Agg")


def test_readme_python_example_runs(tmp_path, monkeypatch):
    text = (Path(__file__).parents[1] / "README.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, re.S)
    assert len(blocks) >= 2
    monkeypatch.chdir(tmp_path)
    ns = {}
    for block in blocks:
        exec(compile(block, "README.md", "exec"), ns)
    assert ns["foil"].status == "completed" and int(ns["foil"].final("n_vortices")) + int(ns["foil"].final("n_removed")) == 100
    res = ns["res"]
    assert res.status == "completed"
    assert (tmp_path / "cart.nc").stat().st_size > 0
    # the comment in the README states the judicious offset and the speed: keep them true
    assert abs(res.attrs["c0"] + 1.76781) < 1e-5
    assert abs(res.final("speed") - 0.05825) < 1e-5
    # the waypoint example: the mass ends where the cruise invariant puts it, -A d / (m (a + b))
    mission = ns["mission"]
    assert mission.reason.startswith("mission complete")
    assert abs(mission.final("c") - (-5.5 * 0.5 / 2.5)) < 0.02 * 1.1

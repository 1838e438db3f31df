"""The README's Python example runs as written (examples must not rot)."""
import re
from pathlib import Path

import matplotlib

matplotlib.use("Agg")


def test_readme_python_example_runs(tmp_path, monkeypatch):
    text = (Path(__file__).parents[1] / "README.md").read_text()
    block = re.search(r"```python\n(.*?)```", text, re.S).group(1)
    monkeypatch.chdir(tmp_path)
    ns = {}
    exec(compile(block, "README.md", "exec"), ns)
    res = ns["res"]
    assert res.status == "completed"
    assert (tmp_path / "cart.nc").stat().st_size > 0
    # the comment in the README states the judicious offset and the speed: keep them true
    assert abs(res.attrs["c0"] + 1.76781) < 1e-5
    assert abs(res.final("speed") - 0.05825) < 1e-5

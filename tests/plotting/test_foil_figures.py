"""The foil figures on short, coarse runs: files written and the qualitative facts they show."""
import re

import matplotlib

matplotlib.use("Agg")

from headway.plotting.foil import fig2, fig5  # noqa: E402

COARSE = {"dt": 0.02, "shedding_interval": 0.02, "output_dt": 0.04}


def test_fig2_short(tmp_path):
    fo = fig2(tmp_path, t_final=2.0, overrides=COARSE)
    assert all(f.stat().st_size > 1000 for f in fo.files)
    speeds = [float(m) for m in re.findall(r"last quarter ([0-9.]+)", fo.summary)]
    # the higher gain swims faster (the paper's Fig. 2)
    assert len(speeds) == 2 and speeds[0] > speeds[1] > 0


def test_fig5_short(tmp_path):
    fo = fig5(tmp_path, t_step=1.0, t_final=2.0, overrides={**COARSE, "wake_output_dt": 0.2})
    assert all(f.stat().st_size > 1000 for f in fo.files)
    assert fo.summary.count("completed") == 2

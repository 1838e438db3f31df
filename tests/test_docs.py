"""The documentation site builds without a warning, and every page and figure is in it.

The build runs in the fast mode of docs/conf.py (``HEADWAY_DOCS_FAST=1``): every tutorial and the
quick figures of the gallery are executed, the slow figures' scripts are shown without running.
It builds a copy of docs/ in a temporary folder, so the working tree is left as it is.
"""
from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
#: What a build writes into its source folder (sphinx-gallery and autosummary), not copied.
GENERATED = ("_build", "generated", "auto_tutorials", "auto_gallery", "sg_execution_times.rst")


def test_every_reproduce_figure_has_a_gallery_script():
    from headway.plotting.figures import FIGURES

    scripts = {p.stem for p in (DOCS / "gallery").glob("plot_*.py")}
    missing = [name for name in FIGURES if f"plot_{name.replace('-', '_')}" not in scripts]
    assert not missing, f"figures of `headway reproduce` without a script in docs/gallery: {missing}"
    for name in FIGURES:
        text = (DOCS / "gallery" / f"plot_{name.replace('-', '_')}.py").read_text(encoding="utf-8")
        assert f'FIGURES["{name}"]' in text, f"docs/gallery/plot_{name.replace('-', '_')}.py does not draw {name}"


def test_every_markdown_page_is_in_the_site():
    index = (DOCS / "index.md").read_text(encoding="utf-8")
    toctrees = "\n".join(re.findall(r"```\{toctree\}\n(.*?)```", index, re.S))
    entries = {line.strip() for line in toctrees.splitlines() if line.strip() and not line.startswith(":")}
    pages = {p.stem for p in DOCS.glob("*.md") if p.name != "index.md"}
    assert pages <= entries, f"docs pages missing from the toctrees of docs/index.md: {sorted(pages - entries)}"


@pytest.mark.slow
def test_the_site_builds_in_fast_mode_with_warnings_as_errors(tmp_path):
    for name in ("sphinx", "numpydoc", "sphinx_gallery", "myst_parser", "pydata_sphinx_theme"):
        pytest.importorskip(name)
    source = tmp_path / "docs"
    shutil.copytree(DOCS, source, ignore=lambda folder, names: [n for n in names if n in GENERATED or
                                                                 n == "__pycache__"])
    (tmp_path / "src").symlink_to(ROOT / "src", target_is_directory=True)  # the pages link to ../src files
    out = tmp_path / "html"
    env = dict(os.environ, HEADWAY_DOCS_FAST="1", MPLBACKEND="Agg")
    res = subprocess.run([sys.executable, "-m", "sphinx", "-W", "--keep-going", "-q", "-b", "html",
                          "-d", str(tmp_path / "doctrees"), str(source), str(out)],
                         cwd=tmp_path, env=env, capture_output=True, text=True)
    assert res.returncode == 0, res.stdout[-5000:] + res.stderr[-10000:]
    for page in ("index.html", "api.html", "cart.html", "foil.html", "auto_tutorials/index.html",
                 "auto_gallery/index.html", "generated/headway.simulate_cart.html"):
        assert (out / page).is_file(), page
    # the tutorials ran: each drew its figures; the quick figures of the gallery too
    images = {p.name for p in (out / "_images").glob("sphx_glr_plot_*.png")}
    for n in range(1, 8):
        assert any(re.match(rf"sphx_glr_plot_{n}_\w+_\d+\.png$", i) for i in images), f"tutorial {n} drew nothing"
    assert {"sphx_glr_plot_fig1_001.png", "sphx_glr_plot_fig4_001.png"} <= images

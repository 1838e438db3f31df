"""The quality gates on the project's code.

* ruff's pyflakes rules and syntax errors (rule set "F", "E9"), whatever the configuration says;
* ruff with the project's rule set (``[tool.ruff]`` in pyproject.toml) on ``src``, ``tests``,
  ``benchmarks`` and ``examples``;
* mypy on ``src/headway`` with the project's settings (``[tool.mypy]``).

Each is skipped where its tool is not installed (both come with the ``test`` extra).
"""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def test_ruff_finds_no_unused_names_undefined_names_or_syntax_errors():
    pytest.importorskip("ruff")
    res = subprocess.run([sys.executable, "-m", "ruff", "check", "--isolated", "--select", "F,E9", "--output-format", "concise",
                          "src", "tests", "benchmarks", "examples"], cwd=ROOT, capture_output=True, text=True)
    assert res.returncode == 0, res.stdout + res.stderr


def test_ruff_passes_with_the_project_rule_set():
    pytest.importorskip("ruff")
    res = subprocess.run([sys.executable, "-m", "ruff", "check", "--output-format", "concise",
                          "src", "tests", "benchmarks", "examples"], cwd=ROOT, capture_output=True, text=True)
    assert res.returncode == 0, res.stdout + res.stderr


def test_mypy_finds_no_type_errors_in_the_package():
    pytest.importorskip("mypy")
    res = subprocess.run([sys.executable, "-m", "mypy", "src/headway"], cwd=ROOT, capture_output=True, text=True)
    assert res.returncode == 0, res.stdout + res.stderr

"""docs/architecture.md stays true: its code runs, its layers and listed exceptions are the imports.

* every ``python`` block runs as written, each in a fresh namespace (the vehicle block uses the
  package tests/sleigh_rotor); vehicles and placement rules it registers are removed afterwards;
* the imports of ``src/headway`` point down the documented layers, except exactly the upward
  imports the document lists (read with the graph builder of tests/test_architecture.py);
* the table of the vehicle record names every field of :class:`headway.registry.Vehicle`.
"""
from __future__ import annotations

import dataclasses
import re
import sys
import types
from pathlib import Path

import pytest

from headway import registry
from headway.models.foil.shedding import PLACEMENTS

from test_architecture import PACKAGE, SRC, import_graph

DOC = Path(__file__).resolve().parents[1] / "docs" / "architecture.md"
TEXT = DOC.read_text(encoding="utf-8")
BLOCKS = re.findall(r"```python\n(.*?)```", TEXT, re.S)


def _section(title: str) -> str:
    m = re.search(rf"^## {re.escape(title)}\n(.*?)(?=^## |\Z)", TEXT, re.S | re.M)
    assert m, f"no section '## {title}' in {DOC.name}"
    return m.group(1)


@pytest.fixture
def clean_registries():
    """Remove the vehicles and placement rules a block adds (also when it fails)."""
    kinds, rules = set(registry.kinds()), set(PLACEMENTS)
    yield
    for k in set(registry.kinds()) - kinds:
        registry.unregister(k)
    for k in set(PLACEMENTS) - rules:
        del PLACEMENTS[k]


def test_the_document_shows_a_vehicle_a_law_and_a_placement_rule():
    titles = [t for t in ("Add a vehicle", "Add a law", "Add a placement rule")]
    for t in titles:
        assert "```python" in _section(t), t
    assert len(BLOCKS) == len(titles)


@pytest.mark.parametrize("i", range(len(BLOCKS)))
def test_python_block_runs(i, clean_registries, monkeypatch):
    module = types.ModuleType(f"architecture_doc_{i}")  # a real module: dataclasses look their module up
    monkeypatch.setitem(sys.modules, module.__name__, module)
    assert "assert " in BLOCKS[i], "each example checks what it shows"
    exec(compile(BLOCKS[i], f"{DOC.name} block {i + 1}", "exec"), module.__dict__)  # its asserts must hold


def _layers() -> list[list[str]]:
    block = re.search(r"```text\n(.*?)```", _section("Layers"), re.S)
    assert block, "no ```text block of layers"
    return [line.split() for line in block.group(1).strip().splitlines()]


def test_imports_point_down_the_documented_layers_except_those_listed():
    layers = _layers()
    level = {pkg: len(layers) - i for i, row in enumerate(layers) for pkg in row}  # bottom = 1
    graph = import_graph(SRC, PACKAGE)

    def layer(module: str) -> str | None:
        parts = module.split(".")[1:]  # without "headway"; the top-level package is the facade
        for n in range(len(parts), 0, -1):  # the most specific documented entry: a module or its package
            if ".".join(parts[:n]) in level:
                return ".".join(parts[:n])
        return parts[0] if parts else None

    undocumented = sorted({layer(m) for m in graph if layer(m) is not None and layer(m) not in level})
    assert not undocumented, f"packages of headway missing from the layers of {DOC.name}: {undocumented}"
    upward = {(a, b) for a, targets in graph.items() for b in targets
              if layer(a) and layer(b) and level[layer(b)] > level[layer(a)]}
    listed = set(re.findall(r"^- `(headway[\w.]*)` -> `(headway[\w.]*)`", _section("Layers"), re.M))
    assert upward - listed == set(), f"imports pointing up, not listed in {DOC.name}: {sorted(upward - listed)}"
    assert listed - upward == set(), f"listed in {DOC.name} but no longer imported: {sorted(listed - upward)}"


def test_the_vehicle_table_names_every_field():
    table = _section("The vehicle record")
    named = set(re.findall(r"`(\w+)`", "\n".join(line.split("|")[1] for line in table.splitlines()
                                                  if line.startswith("| `"))))
    fields = {f.name for f in dataclasses.fields(registry.Vehicle)}
    assert named == fields, f"fields missing: {sorted(fields - named)}; unknown: {sorted(named - fields)}"

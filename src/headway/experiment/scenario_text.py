"""TOML text of a parsed scenario table: what a fitted scenario is written as.

The standard library reads TOML but does not write it; scenarios need only a small part of it:
tables of numbers, strings, booleans and (nested) arrays, and sub-tables. Floats are written with
``repr`` (they read back to the same double), strings as basic strings with JSON's escapes (the
same as TOML's), keys bare where TOML allows it. ``tomllib.loads(toml_text(raw)) == raw``.
"""
from __future__ import annotations

import json
import math
import re

__all__ = ["toml_text"]

_BARE = re.compile(r"[A-Za-z0-9_-]+")


def _key(k: str) -> str:
    return k if _BARE.fullmatch(k) else json.dumps(k, ensure_ascii=False)


def _value(v, where: str) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v, ensure_ascii=False)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_value(e, f"{where}[{i}]") for i, e in enumerate(v)) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{_key(k)} = {_value(e, f'{where}.{k}')}" for k, e in v.items()) + "}"
    raise TypeError(f"{where}: a {type(v).__name__} has no TOML form here")


def _table(lines: list[str], path: list[str], table: dict):
    scalars = {k: v for k, v in table.items() if not isinstance(v, dict)}
    subs = {k: v for k, v in table.items() if isinstance(v, dict)}
    if path and (scalars or not subs):
        lines.append(f"[{'.'.join(map(_key, path))}]")
    for k, v in scalars.items():
        lines.append(f"{_key(k)} = {_value(v, '.'.join(path + [k]))}")
    if path and scalars:
        lines.append("")
    for k, v in subs.items():
        _table(lines, path + [k], v)


def toml_text(raw: dict, header: str = "") -> str:
    """``raw`` (a parsed TOML table) as TOML text, after ``header`` written as ``#`` comment lines.

    Parameters
    ----------
    raw : dict
        A parsed TOML table (numbers, strings, booleans, lists and tables).
    header : str
        Comment text, one ``#`` line per line.

    Returns
    -------
    str
    """
    lines = [f"# {line}".rstrip() for line in header.splitlines()]
    if lines:
        lines.append("")
    top = {k: v for k, v in raw.items() if not isinstance(v, dict)}
    for k, v in top.items():
        lines.append(f"{_key(k)} = {_value(v, k)}")
    if top:
        lines.append("")
    _table(lines, [], {k: v for k, v in raw.items() if isinstance(v, dict)})
    while lines and not lines[-1]:
        lines.pop()
    return "\n".join(lines) + "\n"

"""Scenario files shipped with headway (the paper's figures and examples)."""
from __future__ import annotations

from importlib import resources

__all__ = ["path", "names"]


def names() -> list[str]:
    """Names of the bundled scenarios (without ``.toml``)."""
    return sorted(p.name[:-5] for p in resources.files(__name__).iterdir() if p.name.endswith(".toml"))


def path(name: str):
    """A path-like handle to a bundled scenario file.

    Parameters
    ----------
    name : str
        The scenario's name, without ``.toml`` (see :func:`names`).

    Returns
    -------
    importlib.resources.abc.Traversable
        The file (``FileNotFoundError`` listing the available names if there is none).
    """
    p = resources.files(__name__) / f"{name}.toml"
    if not p.is_file():
        raise FileNotFoundError(f"no bundled scenario {name!r}; available: {', '.join(names())}")
    return p

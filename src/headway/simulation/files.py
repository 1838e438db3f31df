"""What a run's file carries besides its arrays, and how every file of headway is written.

* :func:`describe`: the CF attributes ``long_name`` and ``units`` of a dataset's variables, from
  the table its vehicle declares (:attr:`headway.registry.Vehicle.variables`);
* :func:`compressed`: zlib compression of the arrays a file holds;
* :func:`provenance`: the global attributes that say where a file came from (CF ``Conventions``,
  ``history``, ``source``, the versions of the software, the git revision of a checkout);
* :func:`atomic_write`: a file appears whole or not at all, with the mode the umask allows.

The models are nondimensional: a variable's ``units`` are written in the symbols L (length),
M (mass), T (time), rad (angle) and ``"1"`` (dimensionless, CF's spelling), and the file's
``units_note`` says what the symbols stand for in that vehicle.
"""
from __future__ import annotations

import os
import shlex
import subprocess
import sys
import tempfile
from datetime import datetime, timezone
from functools import lru_cache
from importlib import metadata
from pathlib import Path
from typing import Mapping

__all__ = ["CONVENTIONS", "TIME", "PROVENANCE_ATTRS", "describe", "compressed", "provenance", "git_revision",
           "atomic_write", "file_mode"]

#: The CF version the files follow (where it applies: the units are symbolic, see the module).
CONVENTIONS = "CF-1.10"

#: ``(long_name, units)`` of the time coordinate ``t`` when a vehicle does not declare its own.
TIME = ("time", "T")

#: The packages whose versions a file records, as ``<name>_version``.
_PACKAGES = ("headway", "numpy", "scipy", "numba", "xarray")

#: Global attributes :func:`provenance` writes (``history`` grows by a line per write).
PROVENANCE_ATTRS = ("source", "history", "git_revision") + tuple(f"{p}_version" for p in _PACKAGES)


def describe(ds, variables: Mapping[str, tuple[str, str]], fill_values: Mapping[str, int] | None = None):
    """Set ``long_name`` and ``units`` on each variable of ``ds`` that ``variables`` names.

    Parameters
    ----------
    ds : xarray.Dataset
        The dataset, changed in place.
    variables : mapping of str -> (str, str)
        ``name -> (long_name, units)``; ``t`` falls back to :data:`TIME`.
    fill_values : mapping of str -> int, optional
        The name of an integer array -> the value that pads it where it holds nothing: written as
        the CF ``_FillValue``, so that readers see those entries masked.

    Returns
    -------
    xarray.Dataset
        ``ds`` itself.
    """
    table = {"t": TIME, **variables}
    fills = fill_values or {}
    for name in ds.variables:
        if name in table:
            long_name, units = table[name]
            ds[name].attrs.update(long_name=long_name, units=units)
        if name in fills:
            ds[name].encoding["_FillValue"] = fills[name]
    return ds


def compressed(ds, level: int = 4):
    """``ds`` with zlib compression (and byte shuffling) set on every array variable, for writing.

    Padded arrays (the wake history is mostly fill before a vortex is born and after it is
    removed) shrink several-fold; scalars are left alone.

    Parameters
    ----------
    ds : xarray.Dataset
        The dataset, its variables' encodings changed in place.
    level : int
        zlib compression level (0-9).

    Returns
    -------
    xarray.Dataset
        ``ds`` itself.
    """
    for var in ds.variables.values():
        if var.ndim and var.size:
            var.encoding.update(zlib=True, complevel=int(level), shuffle=True)
    return ds


def provenance(previous: Mapping | None = None) -> dict:
    """Global attributes of a file written now: ``Conventions``, ``source``, versions, ``history``.

    Parameters
    ----------
    previous : mapping, optional
        The attributes of the data being written: when they already hold a ``source`` (a result
        read back from a file), their versions and git revision are kept, since they describe the
        code that computed the arrays, and the new ``history`` line is appended to theirs (the CF
        convention).

    Returns
    -------
    dict
        The attributes :data:`PROVENANCE_ATTRS` (those known) and ``Conventions``.
    """
    previous = dict(previous or {})
    stamp = datetime.now(timezone.utc).isoformat(timespec="seconds")
    line = f"{stamp}: {shlex.join(sys.argv) if sys.argv and sys.argv[0] else 'python'}"
    old = str(previous.get("history", "") or "")
    out = {"Conventions": CONVENTIONS, "history": f"{old}\n{line}" if old else line}
    if previous.get("source"):
        out.update({k: previous[k] for k in PROVENANCE_ATTRS if k in previous and k != "history"})
        return out
    out["source"] = f"headway {_version('headway') or 'unknown'}"
    for pkg in _PACKAGES:
        v = _version(pkg)
        if v:
            out[f"{pkg}_version"] = v
    rev = git_revision()
    if rev:
        out["git_revision"] = rev
    return out


def _version(package: str) -> str | None:
    try:
        return metadata.version(package)
    except metadata.PackageNotFoundError:
        return None


@lru_cache(maxsize=1)
def git_revision() -> str | None:
    """``git rev-parse HEAD`` of the checkout holding this package; ``None`` outside one."""
    folder = Path(__file__).resolve().parents[1]  # the headway package
    try:
        head = subprocess.run(["git", "-C", str(folder), "rev-parse", "HEAD"], capture_output=True, text=True,
                              timeout=10, check=True).stdout.strip()
        # an installed copy that merely lies inside some other repository's tree is not a checkout
        subprocess.run(["git", "-C", str(folder), "ls-files", "--error-unmatch", "__init__.py"],
                       capture_output=True, timeout=10, check=True)
    except (OSError, subprocess.SubprocessError):
        return None
    return head or None


def file_mode() -> int:
    """The mode a new file gets from the process's umask: ``0o666 & ~umask``."""
    return 0o666 & ~_umask()


def _umask() -> int:
    try:  # Linux reports it without changing it: safe while other threads create files
        with open("/proc/self/status", encoding="ascii") as f:
            for line in f:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except (OSError, ValueError):
        pass
    mask = os.umask(0o077)  # the portable read sets it; the strict value is the safe one meanwhile
    os.umask(mask)
    return mask


def atomic_write(path, writer) -> Path:
    """Call ``writer(tmp_path)`` and move the file to ``path`` only if it succeeds.

    Nothing is left behind on failure: the temporary file lives in the target folder and is
    removed if the writer raises. The file gets the mode the umask allows (:func:`file_mode`),
    as if it had been created by ``open``.

    Parameters
    ----------
    path : str or os.PathLike
        The file to write (its folder is created if missing).
    writer : callable
        ``writer(tmp_path)`` writes the whole file at ``tmp_path`` (a str).

    Returns
    -------
    pathlib.Path
        ``path``.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.stem}.", suffix=f".part{path.suffix}", dir=path.parent)
    os.close(fd)
    try:
        writer(tmp)
        os.chmod(tmp, file_mode())  # mkstemp makes it 0600; after the writer, which may recreate it
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.remove(tmp)
        raise
    return path

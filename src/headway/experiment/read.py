"""Read a track file of either kind: a Motive export or a plain ``t,x,y,theta`` CSV."""
from __future__ import annotations

from .motive import is_motive, read_motive
from .track import Track, TrackError, read_plain

__all__ = ["read_track"]


def read_track(path, **motive_options) -> Track:
    """Read a track file: a Motive export when its first cell is ``Format Version``, else a plain CSV.

    Parameters
    ----------
    path : str or os.PathLike
        The file.
    **motive_options
        ``body``, ``up``, ``forward``, ``length_unit``, ``time_unit`` (``None`` for the default),
        passed to :func:`headway.experiment.motive.read_motive`; given for a plain file, whose
        columns are already in the scenario's units, they are refused (:class:`TrackError`).

    Returns
    -------
    Track
    """
    if is_motive(path):
        return read_motive(path, **{k: v for k, v in motive_options.items() if v is not None})
    given = sorted(k for k, v in motive_options.items() if v is not None)
    if given:
        raise TrackError(path, f"is a plain t,x,y,theta file (in the scenario's units): the options "
                         f"{', '.join(given)} are for a Motive export")
    return read_plain(path)

"""What the figure modules share: the record of a figure written and the writer of its files.

The figure modules (:mod:`~headway.plotting.figures`, :mod:`~headway.plotting.foil`,
:mod:`~headway.plotting.navigation`) import from here and
never from one another's helpers, so that their imports run one way.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

__all__ = ["FigureOutput", "save_figure", "FORMATS"]

#: The file formats each figure is written in, in this order.
FORMATS = ("png", "pdf")


@dataclass
class FigureOutput:
    """Files written by one figure and a text summary.

    Parameters
    ----------
    name : str
        The figure's name.
    files : list of Path
        The files written.
    summary : str
        What the figure shows, as text.
    """

    name: str
    files: list[Path] = field(default_factory=list)
    summary: str = ""


def save_figure(fig, out_dir, name: str) -> list[Path]:
    """Write ``fig`` as ``out_dir/name.png`` and ``.pdf`` (150 dpi, each atomically).

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    out_dir : str or Path
        The folder (created if missing).
    name : str
        File name without suffix.

    Returns
    -------
    list of Path
        The files, in the order of :data:`FORMATS`.
    """
    from ..simulation.result import atomic_write

    out_dir = Path(out_dir)
    files = []
    for ext in FORMATS:
        path = out_dir / f"{name}.{ext}"
        atomic_write(path, lambda tmp, ext=ext: fig.savefig(tmp, dpi=150, format=ext))
        files.append(path)
    return files

"""One run from a run and its continuation: the samples, the wake and the logs joined.

A run stopped at a sample (interrupted, or ended at an earlier ``t_final``) and continued from its
checkpoint (the foil: :mod:`headway.simulation.foil_checkpoint`; the cart: its last sample,
:func:`~headway.simulation.cart.cart_checkpoint`) gives two results; :func:`join` makes the one
result of the whole run that ``headway run --resume`` writes.
"""
from __future__ import annotations

import math

import numpy as np

from .result import Result

__all__ = ["join"]


def join(before: Result, after: Result) -> Result:
    """One result from a run and its continuation (``after`` starts at a sample of ``before``).

    Time series: ``before`` before the continuation's start (its ``t_start``, the checkpoint's time),
    then ``after``. The wake history is
    joined vortex by vortex (by birth index), the release and removal logs are concatenated, and the
    final wake, the checkpoint and the stop are the continuation's. Attributes: ``before``'s (its
    initial conditions), updated with the continuation's numerics, status and wall time (summed);
    ``resumed_at`` lists the times the run was continued at.

    Parameters
    ----------
    before : Result
        The earlier run.
    after : Result
        Its continuation (same vehicle, ``ValueError`` otherwise).

    Returns
    -------
    Result
        The whole run.
    """
    if before.kind != after.kind:
        raise ValueError(f"cannot join a {before.kind} run and a {after.kind} run")
    # the continuation starts at the checkpoint, which for an interrupted run may lie between output
    # samples: the earlier run's samples from there on (its last, off the grid) are the continuation's
    t0 = float(after.attrs.get("t_start", after.t[0] if len(after.t) else math.inf))
    keep = np.asarray(before.t) < t0 - 1e-12
    series = {}
    for k in set(before.series) | set(after.series):
        a = before.series.get(k, np.full(len(before.t), np.nan))[keep]
        b = after.series.get(k, np.full(len(after.t), np.nan))
        series[k] = np.concatenate([a, b]).astype(np.result_type(a, b))
    extra = dict(after.extra)
    for k in ("shed_t", "shed_gamma", "shed_residual", "shed_id", "removed_t", "removed_gamma", "removed_id"):
        if k in before.extra and k in after.extra:
            dims, b = after.extra[k]
            extra[k] = (dims, np.concatenate([before.extra[k][1], b]).astype(b.dtype))
    if "t_wake" in before.extra and "t_wake" in after.extra:
        extra.update(_join_wake(before.extra, after.extra, t0))
    attrs = dict(before.attrs)
    for k in ("t_final", "max_speed", "max_vortices", "wake_output_dt", "n_shed", "status", "waypoints_reached"):
        if k in after.attrs:
            attrs[k] = after.attrs[k]
    attrs["wall_time_s"] = float(before.attrs.get("wall_time_s", 0.0)) + float(after.attrs.get("wall_time_s", 0.0))
    attrs["resumed_at"] = list(before.attrs.get("resumed_at", [])) + [t0]
    return Result(kind=after.kind, t=np.concatenate([np.asarray(before.t)[keep], after.t]), series=series,
                  attrs=attrs, extra=extra, final_state=after.final_state, stop=after.stop,
                  status=after.status, reason=after.reason, checkpoint=after.checkpoint)


_WAKE_2D = ("wake_x", "wake_y", "wake_gamma", "wake_id")


def _join_wake(a: dict, b: dict, t0: float) -> dict:
    """The wake histories of two results joined on the union of their vortices (by birth index)."""
    ta, tb = a["t_wake"][1], b["t_wake"][1]
    keep = ta < t0 - 1e-12
    ids_a, ids_b = a["wake_vortex_id"][1], b["wake_vortex_id"][1]
    ids = np.union1d(ids_a, ids_b).astype(np.int64)
    out: dict[str, tuple[tuple[str, ...], np.ndarray]] = {"t_wake": (("t_wake",), np.concatenate([ta[keep], tb]))}
    ia, ib = np.searchsorted(ids, ids_a), np.searchsorted(ids, ids_b)
    for k in _WAKE_2D:
        va, vb = a[k][1][keep], b[k][1]
        fill = -1 if k == "wake_id" else np.nan
        m = np.full((va.shape[0] + vb.shape[0], ids.size), fill, dtype=vb.dtype if k != "wake_id" else np.int64)
        m[: va.shape[0], ia] = va
        m[va.shape[0]:, ib] = vb
        out[k] = (("t_wake", "vortex_slot"), m)
    birth = np.full(ids.size, np.nan)
    birth[ia] = a["wake_birth_t"][1]
    if "shed_id" in a and "shed_id" in b:  # the joined release log knows every birth in either run
        shed_id = np.concatenate([a["shed_id"][1], b["shed_id"][1]])
        shed_t = np.concatenate([a["shed_t"][1], b["shed_t"][1]])
        order = np.argsort(shed_id)
        at = np.clip(np.searchsorted(shed_id[order], ids), 0, max(shed_id.size - 1, 0))
        if shed_id.size:
            found = shed_id[order][at] == ids
            birth[found] = shed_t[order][at][found]
    out["wake_vortex_id"] = (("vortex_slot",), ids)
    out["wake_birth_t"] = (("vortex_slot",), birth)
    return out

"""Sweep points of the cart run together in the compiled batch integrator (``method = "batch"``).

The points of one task are grouped by their numerical settings (the batch kernel shares them),
``c = "auto"`` is resolved per point with :func:`headway.simulation.cart.judicious_offset`
(cached on the parameters, initial heading and control law, so a map over initial offsets or
gains pays for it once), and the metrics are computed from the batch samples on the same output
grid as the per-run integrator, so both methods define every metric identically.
"""
from __future__ import annotations

from dataclasses import replace
from typing import Any, cast

import numpy as np

from ..simulation.batch import simulate_cart_batch
from ..simulation.cart import judicious_offset
from ..simulation.integrate import output_times
from ..simulation.result import Result
from .metrics import compute_metrics

__all__ = ["run_batch_points"]

_SERIES = ("x", "y", "theta", "theta_desired", "u", "omega", "c", "c_dot", "speed", "energy")
_auto_cache: dict = {}


def _resolve_auto(sc):
    key = (sc.vehicle, sc.initial, sc.control)
    if key not in _auto_cache:
        _auto_cache[key] = judicious_offset(sc.vehicle, sc.initial, sc.control, sc.simulation).value
    return _auto_cache[key]


def run_batch_points(spec, indices: list[int]) -> list[dict]:
    """Metrics (and series when kept) of the given sweep points, in the order given.

    Parameters
    ----------
    spec : SweepSpec
        A sweep of cart scenarios (:class:`~headway.analysis.sweep.SweepSpec`).
    indices : list of int
        Flat indices of its points.

    Returns
    -------
    list of dict
        One per point: the metrics of :func:`~headway.analysis.metrics.compute_metrics`, ``_diverged``
        and, with ``spec.keep_series``, ``_t`` and ``_series``.
    """
    scs = [spec.scenario_for(i) for i in indices]
    groups: dict = {}
    for pos, sc in enumerate(scs):
        groups.setdefault(sc.simulation, []).append(pos)
    out: list[dict | None] = [None] * len(indices)
    for num, members in groups.items():
        inits = []
        for pos in members:
            sc = scs[pos]
            init = sc.initial
            if init.c == "auto":
                init = replace(init, c=_resolve_auto(sc))
            inits.append(init)
        t_out = output_times(num.t_final, num.output_dt)
        batch = simulate_cart_batch([scs[p].vehicle for p in members], inits,
                                    [scs[p].control for p in members], num, t_out=t_out, parallel=False)
        sampled = {n: batch.sampled(n) for n in _SERIES}
        samples = batch.samples
        assert samples is not None  # sampled at t_out
        for j, pos in enumerate(members):
            valid = np.isfinite(samples[j, :, 0])
            if not batch.completed[j]:
                # as in the per-run integrator: keep the samples up to and including the divergence
                valid = t_out <= batch.t_end[j] + 1e-12
            series = {n: sampled[n][j, valid] for n in _SERIES}
            kp = np.array([scs[pos].control.kp(t) for t in t_out[valid]]) if hasattr(scs[pos].control, "kp") else None
            if kp is not None:
                series["kp"] = kp
            res = Result("cart", t_out[valid], series, status="completed" if batch.completed[j] else "diverged",
                         reason="" if batch.completed[j] else batch.reason_text(j))
            r: dict[str, Any] = compute_metrics(res, spec.metrics, **spec.options)
            if spec.keep_series:
                r["_t"] = res.t
                r["_series"] = series
            r["_diverged"] = not res.completed
            out[pos] = r
    return cast("list[dict]", out)  # every position is filled by its group

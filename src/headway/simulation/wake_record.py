"""The wake as a run's file holds it: the final wake, the wake history (one slot per vortex), the logs.

Both foil drivers (the free foil, :mod:`headway.simulation.foil`, and the foil in prescribed motion,
:mod:`headway.simulation.prescribed_motion`) sample the wake the same way and hand their samples to
:func:`wake_arrays`:

* the final wake ``vortex_x, vortex_y, vortex_gamma, vortex_id`` on ``vortex`` (lab frame);
* the wake history ``wake_x, wake_y, wake_gamma, wake_id`` on ``(t_wake, vortex_slot)``, one slot
  per vortex for the whole run in order of birth (slot ``j`` holds the vortex of birth index
  ``wake_vortex_id[j]``, released at ``wake_birth_t[j]``), NaN (``wake_id``: -1, the file's
  ``_FillValue``) where it is not in the wake: CF's incomplete multidimensional array of
  trajectories, so that one vortex's track is one selection;
* the release log ``shed_t, shed_gamma, shed_residual, shed_id`` on ``event`` and the removal log
  ``removed_t, removed_gamma, removed_id`` on ``removed``.
"""
from __future__ import annotations

import numpy as np

from ..models.foil.dynamics import lab_vortex_positions

__all__ = ["wake_arrays"]


def wake_arrays(model, state, wake_t, wake, shed_log, removed_log, first_id: int = 0) -> dict:
    """The wake variables ``{name: (dims, array)}`` of a run (module docstring).

    Parameters
    ----------
    model : FoilModel
    state : FoilState
        The final state.
    wake_t : sequence of float
        Times of the wake samples (T).
    wake : sequence of (z, gamma, ids)
        At each wake sample: lab positions (complex, L), circulations (L^2/T) and birth indices.
    shed_log : sequence of (t, gamma, residual)
        The releases of this run, in order.
    removed_log : sequence of Removal
        The vortices removed or merged (``t``, ``gamma``, ``id``).
    first_id : int
        Birth index of the first vortex this run released (``n_shed`` of its initial state).

    Returns
    -------
    dict of str -> (tuple of str, numpy.ndarray)
        The final wake, the wake history (with ``wake_vortex_id``, ``wake_birth_t``), the release
        and removal logs (module docstring).
    """
    z_final = lab_vortex_positions(model, state)
    slot_ids = np.unique(np.concatenate([np.asarray(w[2], dtype=np.int64) for w in wake]
                                        + [np.zeros(0, np.int64)])).astype(np.int64)
    shape = (len(wake), slot_ids.size)
    wx, wy, wg = np.full(shape, np.nan), np.full(shape, np.nan), np.full(shape, np.nan)
    wid = np.full(shape, -1, dtype=np.int64)
    for i, (z, g, ids) in enumerate(wake):
        j = np.searchsorted(slot_ids, ids)
        wx[i, j], wy[i, j], wg[i, j], wid[i, j] = np.real(z), np.imag(z), g, ids
    shed = np.array(shed_log, dtype=float).reshape(-1, 3)
    shed_id = first_id + np.arange(shed.shape[0], dtype=np.int64)
    birth = np.full(slot_ids.size, np.nan)  # releases before this run (a continuation): unknown here
    mine = (slot_ids >= first_id) & (slot_ids < first_id + shed.shape[0])
    birth[mine] = shed[slot_ids[mine] - first_id, 0]
    rem = np.array([(r.t, r.gamma, r.id) for r in removed_log], dtype=float).reshape(-1, 3)
    return {
        "vortex_x": (("vortex",), z_final.real.copy()),
        "vortex_y": (("vortex",), z_final.imag.copy()),
        "vortex_gamma": (("vortex",), np.asarray(state.gamma, dtype=float).copy()),
        "vortex_id": (("vortex",), np.asarray(state.ids).copy()),
        "t_wake": (("t_wake",), np.asarray(wake_t, dtype=float)),
        "wake_x": (("t_wake", "vortex_slot"), wx),
        "wake_y": (("t_wake", "vortex_slot"), wy),
        "wake_gamma": (("t_wake", "vortex_slot"), wg),
        "wake_id": (("t_wake", "vortex_slot"), wid),
        "wake_vortex_id": (("vortex_slot",), slot_ids),
        "wake_birth_t": (("vortex_slot",), birth),
        "shed_t": (("event",), shed[:, 0].copy()),
        "shed_gamma": (("event",), shed[:, 1].copy()),
        "shed_residual": (("event",), shed[:, 2].copy()),
        "shed_id": (("event",), shed_id),
        "removed_t": (("removed",), rem[:, 0].copy()),
        "removed_gamma": (("removed",), rem[:, 1].copy()),
        "removed_id": (("removed",), rem[:, 2].astype(int)),
    }

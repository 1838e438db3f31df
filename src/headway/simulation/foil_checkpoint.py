"""A foil run's checkpoint: what it needs to go on from a sample as if it had never stopped.

A foil run is a hybrid system: besides the state of body and wake
(:class:`~headway.models.foil.dynamics.FoilState`) its future depends on the control law's memory
(the PID integral, the waypoint steered to and the start of the first leg), on the latest Kutta
residual it reports, and, with the energy budget, on the running sums of the budget. A
:class:`FoilCheckpoint` holds all of it at one output sample; ``simulate_foil(initial=checkpoint)``
goes on from there on the same grid of steps, releases and samples, so that a run stopped at
``t0`` (an interrupted one, or one that ended at ``t_final``) and continued to ``T`` reproduces the
run from 0 to ``T`` to round-off (tested bit for bit).

Every foil file holds the checkpoint of its last sample as the variables of
:data:`CHECKPOINT_VARIABLES` (prefix ``state_``; the vortices on the dimension ``state_vortex``), so
``headway run --resume OUT.nc`` continues a run from its file (:func:`checkpoint_from_dataset`,
:func:`~headway.simulation.continuation.join`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..models.foil.dynamics import FoilState

__all__ = ["FoilCheckpoint", "CHECKPOINT_VARIABLES", "checkpoint_variables", "checkpoint_from_dataset",
           "has_checkpoint"]


@dataclass(frozen=True)
class FoilCheckpoint:
    """A foil run at one of its output samples, with the run's memory (see the module docstring).

    Parameters
    ----------
    state : FoilState
        Body and wake at the sample (time ``state.t``, a multiple of the run's ``dt``).
    heading_error_integral : tuple of float
        The control law's own states (the PID or waypoint law's integral of the heading error,
        rad T; empty for the other laws).
    waypoint_index : int
        Waypoint steered to (waypoint law).
    waypoint_theta_d : float
        Line-of-sight heading computed at the last controller tick (rad; NaN before the first).
    waypoint_done : bool
        The mission was complete at the last tick.
    waypoint_t_done : float
        When the mission was complete (T; NaN if not).
    waypoint_start : tuple of float or None
        Start ``(x, y)`` of the first leg (L, lab frame): the centroid where the run began.
    kutta_residual : float
        Kutta residual just after the latest release (L/T; NaN before the first).
    n_amalgamated : int
        Vortices amalgamated so far.
    shape_work, release_energy, impulsive_work, viscous_work, energy0 : float
        The energy budget's running sums and its initial energy (M L^2/T^2; NaN ``energy0``: no
        budget yet).
    last_rate : float
        Camber rate in force at the sample (L/T), against which the budget books a jump.
    gait_frequency, gait_phase, speed_measured : float
        The gait's speed loop (``Gait(speed=...)``): the wave's frequency (rad/T) and phase (rad)
        now and the speed measured at the last tick (L/T); NaN without the loop.
    speed_history : tuple of (t, x, y)
        The speed loop's tick positions over its last window (T, L, L).

    Attributes
    ----------
    t : float
        Time of the sample, ``state.t`` (T).
    """

    state: FoilState
    heading_error_integral: tuple = ()
    waypoint_index: int = 0
    waypoint_theta_d: float = math.nan
    waypoint_done: bool = False
    waypoint_t_done: float = math.nan
    waypoint_start: tuple | None = None
    kutta_residual: float = math.nan
    n_amalgamated: int = 0
    shape_work: float = 0.0
    release_energy: float = 0.0
    impulsive_work: float = 0.0
    viscous_work: float = 0.0
    energy0: float = math.nan
    last_rate: float = math.nan
    gait_frequency: float = math.nan
    gait_phase: float = math.nan
    speed_measured: float = math.nan
    speed_history: tuple = ()

    @property
    def t(self) -> float:
        return float(self.state.t)


#: ``(long_name, units)`` of a foil file's checkpoint variables (the last sample's full state).
CHECKPOINT_VARIABLES = {
    "state_t": ("time of the checkpoint (the last sample): a run goes on from here", "T"),
    "state_origin_x": ("lab x position of the body origin Z = 0 at the checkpoint", "L"),
    "state_origin_y": ("lab y position of the body origin Z = 0 at the checkpoint", "L"),
    "state_theta": ("heading at the checkpoint", "rad"),
    "state_camber": ("camber s at the checkpoint", "L"),
    "state_sigma_real": ("circle-plane position of each vortex at the checkpoint, real part", "L"),
    "state_sigma_imag": ("circle-plane position of each vortex at the checkpoint, imaginary part", "L"),
    "state_gamma": ("circulation of each vortex at the checkpoint, counter-clockwise positive", "L^2/T"),
    "state_id": ("birth index of each vortex at the checkpoint", "1"),
    "state_impulse_x": ("lab x total linear impulse at the checkpoint", "M L/T"),
    "state_impulse_y": ("lab y total linear impulse at the checkpoint", "M L/T"),
    "state_angular_impulse": ("total angular impulse about the lab origin at the checkpoint", "M L^2/T"),
    "state_n_shed": ("vortices shed up to the checkpoint", "1"),
    "state_n_removed": ("vortices removed up to the checkpoint", "1"),
    "state_drag_work": ("drag work up to the checkpoint", "M L^2/T^2"),
    "state_heading_error_integral": ("control law's integral of the heading error at the checkpoint "
                                     "(NaN: the law has none)", "rad T"),
    "state_waypoint_index": ("waypoint steered to at the checkpoint", "1"),
    "state_waypoint_theta_d": ("line-of-sight heading of the last controller tick before the checkpoint", "rad"),
    "state_waypoint_done": ("mission complete at the checkpoint (1) or not (0)", "1"),
    "state_waypoint_t_done": ("time the mission was complete (NaN: not yet)", "T"),
    "state_waypoint_start_x": ("lab x start of the first leg (NaN: no waypoint law)", "L"),
    "state_waypoint_start_y": ("lab y start of the first leg (NaN: no waypoint law)", "L"),
    "state_kutta_residual": ("Kutta residual after the latest release before the checkpoint", "L/T"),
    "state_n_amalgamated": ("vortices amalgamated up to the checkpoint", "1"),
    "state_shape_work": ("energy budget: actuator work up to the checkpoint", "M L^2/T^2"),
    "state_release_energy": ("energy budget: release energy up to the checkpoint", "M L^2/T^2"),
    "state_impulsive_work": ("energy budget: impulsive work up to the checkpoint", "M L^2/T^2"),
    "state_viscous_work": ("energy budget: work of the viscous cores up to the checkpoint", "M L^2/T^2"),
    "state_birth_t": ("release time of each vortex at the checkpoint (its viscous core's age)", "T"),
    "state_energy0": ("energy budget: energy at the first sample of the run (NaN: no budget)", "M L^2/T^2"),
    "state_last_rate": ("camber rate in force at the checkpoint", "L/T"),
    "state_gait_frequency": ("the gait's wave frequency at the checkpoint (NaN: no speed loop)", "rad/T"),
    "state_gait_phase": ("the gait's wave phase at the checkpoint (NaN: no speed loop)", "rad"),
    "state_speed_measured": ("the speed loop's last measured speed (NaN: none yet)", "L/T"),
    "state_speed_history_t": ("the speed loop's tick times over its last window", "T"),
    "state_speed_history_x": ("the speed loop's lab x positions over its last window", "L"),
    "state_speed_history_y": ("the speed loop's lab y positions over its last window", "L"),
}

_SCALARS = ("waypoint_index", "waypoint_theta_d", "waypoint_done", "waypoint_t_done", "kutta_residual",
            "n_amalgamated", "shape_work", "release_energy", "impulsive_work", "viscous_work", "energy0",
            "last_rate", "gait_frequency", "gait_phase", "speed_measured")
_INTS = ("waypoint_index", "waypoint_done", "n_amalgamated")


def checkpoint_variables(cp: FoilCheckpoint) -> dict:
    """The checkpoint as file variables ``{name: (dims, array)}`` (:data:`CHECKPOINT_VARIABLES`).

    Parameters
    ----------
    cp : FoilCheckpoint

    Returns
    -------
    dict of str -> (tuple of str, numpy.ndarray)
        Scalars (dims ``()``) and the wake's arrays on ``state_vortex``.
    """
    st = cp.state
    out = {
        "state_t": (st.t, float), "state_origin_x": (complex(st.x0).real, float),
        "state_origin_y": (complex(st.x0).imag, float), "state_theta": (st.theta, float),
        "state_camber": (st.camber, float), "state_impulse_x": (complex(st.impulse).real, float),
        "state_impulse_y": (complex(st.impulse).imag, float), "state_angular_impulse": (st.angular_impulse, float),
        "state_n_shed": (st.n_shed, np.int64), "state_n_removed": (st.n_removed, np.int64),
        "state_drag_work": (st.drag_work, float),
        "state_heading_error_integral": (cp.heading_error_integral[0] if cp.heading_error_integral else math.nan,
                                         float),
        "state_waypoint_start_x": (cp.waypoint_start[0] if cp.waypoint_start else math.nan, float),
        "state_waypoint_start_y": (cp.waypoint_start[1] if cp.waypoint_start else math.nan, float),
    }
    for k in _SCALARS:
        out["state_" + k] = (getattr(cp, k), np.int64 if k in _INTS else float)
    variables: dict[str, tuple[tuple[str, ...], np.ndarray]] = {k: ((), np.asarray(v, dtype=dt))
                                                                for k, (v, dt) in out.items()}
    sigma = np.asarray(st.sigma, dtype=complex)
    variables.update(
        state_sigma_real=(("state_vortex",), sigma.real.copy()),
        state_sigma_imag=(("state_vortex",), sigma.imag.copy()),
        state_gamma=(("state_vortex",), np.asarray(st.gamma, dtype=float).copy()),
        state_id=(("state_vortex",), np.asarray(st.ids, dtype=np.int64).copy()),
        state_birth_t=(("state_vortex",), (np.asarray(st.births, dtype=float).copy()
                                           if st.births.size == st.sigma.size else np.full(st.sigma.size, np.nan))),
    )
    hist = np.asarray(cp.speed_history, dtype=float).reshape(-1, 3)
    for j, axis in enumerate("txy"):
        variables[f"state_speed_history_{axis}"] = (("state_history",), hist[:, j].copy())
    return variables


def has_checkpoint(ds) -> bool:
    """Whether a dataset holds a foil checkpoint (every variable of :data:`CHECKPOINT_VARIABLES`).

    Parameters
    ----------
    ds : xarray.Dataset

    Returns
    -------
    bool
    """
    return all(k in ds.variables for k in CHECKPOINT_VARIABLES)


def checkpoint_from_dataset(ds) -> FoilCheckpoint:
    """The checkpoint a foil file holds.

    Raises ``ValueError`` naming the first variable missing.

    Parameters
    ----------
    ds : xarray.Dataset
        A foil run's dataset (read from its file); what is read of it is ``ds.variables`` and
        ``ds[name].values``.

    Returns
    -------
    FoilCheckpoint
    """
    for k in CHECKPOINT_VARIABLES:
        if k not in ds.variables:
            raise ValueError(f"no checkpoint to resume from: the variable {k!r} is missing (a file of a cart run, "
                             "a sweep, or of an older headway)")

    def scalar(k):
        return np.asarray(ds[k].values).item()

    sigma = np.asarray(ds["state_sigma_real"].values, float) + 1j * np.asarray(ds["state_sigma_imag"].values, float)
    state = FoilState(t=float(scalar("state_t")), x0=complex(scalar("state_origin_x"), scalar("state_origin_y")),
                      theta=float(scalar("state_theta")), camber=float(scalar("state_camber")), sigma=sigma,
                      gamma=np.asarray(ds["state_gamma"].values, float).copy(),
                      ids=np.asarray(ds["state_id"].values).astype(int),
                      impulse=complex(scalar("state_impulse_x"), scalar("state_impulse_y")),
                      angular_impulse=float(scalar("state_angular_impulse")), n_shed=int(scalar("state_n_shed")),
                      n_removed=int(scalar("state_n_removed")), drag_work=float(scalar("state_drag_work")),
                      births=np.asarray(ds["state_birth_t"].values, float).copy())
    xi = float(scalar("state_heading_error_integral"))
    sx, sy = float(scalar("state_waypoint_start_x")), float(scalar("state_waypoint_start_y"))
    memory = {k: scalar("state_" + k) for k in _SCALARS}
    memory = {k: (int(v) if k in _INTS else float(v)) for k, v in memory.items()}
    memory["waypoint_done"] = bool(memory["waypoint_done"])
    hist = np.stack([np.asarray(ds[f"state_speed_history_{a}"].values, float) for a in "txy"], axis=1)
    return FoilCheckpoint(state=state, heading_error_integral=() if math.isnan(xi) else (xi,),
                          waypoint_start=None if math.isnan(sx) else (sx, sy),
                          speed_history=tuple(tuple(r) for r in hist), **memory)

"""Simulation of the shedding hydrofoil: fixed-step integration between shedding events.

Each step of length ``dt`` runs from ``t_n = n dt``.  When ``n`` is a multiple
of ``shedding_interval / dt`` a vortex is released first (Kutta condition with
the impulse-preserving jump, :mod:`headway.models.foil.shedding`); then the
smooth system is advanced with RK4 (or RK2), the body velocity from relation
(star) at every stage; then the vortices that reached the body are removed
(``removal="delete"``) or merged into the newest vortex (``removal="merge"``,
:func:`~headway.models.foil.shedding.merge_absorbed`).  Events and schedule
breakpoints are boundaries of integration, never hidden inside the right-hand
side.  A run can be continued from the ``final_state`` of its Result
(``initial_state=``) on the same grid of steps, releases and samples.

Controller (camber rate ``ds/dt``, length/time):

* ``"proportional"``: ``sign * kp(t) * (theta - theta_d(t))``, set to 0 at the
  saturation ``|s| = camber_max`` when it points outward; the instants the camber
  reaches the bound (the rate jumps to 0) and leaves it (the rate has a kink) are
  located inside their step (regula falsi on the RK step) and made boundaries of
  integration;
* ``"prescribed"``: ``s(t) = offset + amplitude sin(frequency t + phase)``;
* ``"none"``: frozen shape;
* ``"pid"``: ``sign (kp e + ki int e dt + kd theta')``, integral and heading rate sampled at
  controller ticks;
* ``"waypoints"``: the PID law on the line-of-sight heading of ``waypoints`` (a
  :class:`~headway.control.guidance.LineOfSight`), recomputed from the centroid at every tick;
  the run ends at the first tick after the last waypoint is reached (``stop_when_done``).

Every feedback law acts on the heading error clipped to ``+-heading_error_max``: a large
turn is then flown at a bounded camber rate ``kp heading_error_max`` (a single step of pi at
kp = 12 without it does not converge under refinement).

Output variables (sampled every ``output_dt``, names are a public contract),
each at the sampling time just before any release at that time:

``x, y``  centroid, lab frame; ``theta``, ``theta_desired`` (rad); ``kp``;
``camber``, ``camber_rate``; ``u, v`` velocity of the body origin ``Z = 0``
in body axes and ``omega``; ``speed`` centroid speed; ``origin_x, origin_y``
lab position of ``Z = 0``; ``n_vortices``, ``n_removed``, ``n_amalgamated`` (vortices
fewer through far-wake amalgamation, 0 without it); ``circulation_total``
(circulation around a circle enclosing body and wake, from the complex
potential: 0 by Kelvin); ``bound_circulation`` (``-sum Gamma`` of the images);
``impulse_x, impulse_y, angular_impulse`` (total, lab frame, angular about the
lab origin, recomputed from the far-field dipole and from Saffman/Kirchhoff
integrals, independently of the velocity solve); ``kutta_residual``
(:func:`~headway.models.foil.shedding.kutta_residual` just after the latest
release, NaN before the first); ``energy`` (kinetic energy of body and fluid
when no vortex exists, NaN otherwise); with ``law = "waypoints"`` also
``waypoint_index`` (the waypoint steered to; the number of waypoints once all are
reached) and ``cross_track_error`` (signed distance of the centroid from the current
leg, positive to the left).

Extra arrays: the final wake ``vortex_x, vortex_y, vortex_gamma, vortex_id`` on
``vortex``; the wake history ``wake_x, wake_y, wake_gamma, wake_id`` on
``(t_wake, vortex_slot)`` with ``t_wake`` every ``wake_output_dt``, slots in
order of birth, NaN (id -1) padding; the release log ``shed_t, shed_gamma,
shed_residual`` on ``event``; the removal log ``removed_t, removed_gamma,
removed_id`` on ``removed`` (merged vortices count as removed).
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass
from typing import Callable

import numpy as np

from ..control.schedules import Schedule
from ..models.foil import kernels
from ..models.foil.dynamics import (
    FoilModel,
    FoilState,
    body_velocity_of,
    centroid_velocity,
    independent_impulse,
    kinetic_energy,
    lab_vortex_positions,
    rest_state,
    state_derivative,
)
from ..models.foil.geometry import KELLY_K, circle_nodes
from ..models.foil.potential import potential_derivative
from ..models.foil.shedding import make_placement, merge_absorbed, remove_absorbed, shed
from .result import Result

__all__ = ["FoilNumerics", "DEFAULTS", "simulate_foil", "OUTPUT_VARIABLES", "rescale_time", "TIME_SCALING"]

OUTPUT_VARIABLES = (
    "x", "y", "theta", "theta_desired", "kp", "camber", "camber_rate", "u", "v", "omega", "speed",
    "origin_x", "origin_y", "n_vortices", "n_removed", "circulation_total", "bound_circulation",
    "impulse_x", "impulse_y", "angular_impulse", "kutta_residual", "energy", "n_amalgamated",
)


@dataclass(frozen=True)
class FoilNumerics:
    """Every default of :func:`simulate_foil`, in one place.

    Lengths are in units of the circle radius ``r_c`` of the default foil;
    times in the model's time unit; angles in rad, counter-clockwise.

    Attributes
    ----------
    family, r_c, k, a, eps0, rho : foil (see :class:`~headway.models.foil.dynamics.FoilModel`)
    theta, camber, u, v, omega : initial heading, camber and body-axes velocity of ``Z = 0``
        (with the shape at rest just before ``t = 0``; zero velocity: start from rest)
    law : ``"proportional"``, ``"pid"``, ``"waypoints"``, ``"prescribed"`` or ``"none"``
    kp : gain (length/(time rad)); heading : desired heading theta_d (rad)
    sign : +1 or -1, ``ds/dt = sign kp (theta - theta_d)``; +1 steers the default foil
    camber_max : saturation ``|s| <= camber_max``
    heading_error_max : the heading error the feedback acts on is clipped to ``+-heading_error_max``
        (rad; inf: none), which limits the camber rate to ``kp heading_error_max`` while keeping the
        law's single time scale 1/kp (so the gain-to-speed symmetry holds)
    ki, kd : integral (length/(time^2 rad)) and derivative (length/rad) gains of ``"pid"`` and
        ``"waypoints"``: ``ds/dt = sign (kp e + ki int e dt + kd theta')``, ``e = theta - theta_d``;
        the integral and the heading rate (backward difference over the last tick) are sampled at
        controller ticks and held in between, the proportional term is continuous
    tick : controller tick (time, a multiple of dt; None: dt)
    stop_when_done : ``"waypoints"``: end the run at the first tick after the last waypoint is reached
    offset, amplitude, frequency, phase : prescribed camber ``offset + amplitude sin(frequency t + phase)``
        (frequency in rad/time)
    shedding : release vortices or not
    shedding_interval : time between releases (None: ``dt``); a multiple of ``dt``
    placement : rule name (``"mason"``, ``"radial"``, ``"convective"``, ``"g"``, ``"mg"``)
    t_final, dt, output_dt : end time, step, output sampling (a multiple of ``dt``)
    integrator : ``"rk4"`` or ``"rk2"`` (explicit midpoint)
    removal_tol : vortices with ``|sigma| - 1 < removal_tol`` reached the body
    removal : what happens to them: ``"delete"`` (removed, with their image) or ``"merge"``
        (merged into the newest vortex, see :func:`~headway.models.foil.shedding.merge_absorbed`)
    max_speed : the run stops as diverged when the centroid speed exceeds this at an output sample
        (the body origin itself moves fast while the camber changes, so it is not used)
    max_vortices : ... or when the wake holds more vortices than this
    wake_output_dt : sampling of the wake history (None: ``10 output_dt``)
    body_momentum, h_int, nodes, shape_method, blob : model options (see ``FoilModel``)
    """

    family: str = "kelly"
    r_c: float = 1.0
    k: float = KELLY_K
    a: float = 1.0
    eps0: float = 0.1
    rho: float = 1.0
    theta: float = 0.0
    camber: float = 0.0
    u: float = 0.0
    v: float = 0.0
    omega: float = 0.0
    law: str = "proportional"
    kp: float = 12.0
    heading: float = 0.3
    sign: int = 1
    camber_max: float = 0.3
    heading_error_max: float = math.inf
    ki: float = 0.0
    kd: float = 0.0
    tick: float | None = None
    stop_when_done: bool = True
    offset: float = 0.0
    amplitude: float = 0.0
    frequency: float = 0.0
    phase: float = 0.0
    shedding: bool = True
    shedding_interval: float | None = None
    placement: str = "convective"
    t_final: float = 6.0
    dt: float = 0.005
    output_dt: float = 0.05
    integrator: str = "rk4"
    removal_tol: float = 1e-5
    removal: str = "delete"
    max_speed: float = 100.0
    max_vortices: int = 20000
    wake_output_dt: float | None = None
    body_momentum: str = "exact"
    h_int: float = 0.0
    nodes: int = 256
    shape_method: str = "auto"
    blob: float = 0.0


#: The defaults.
DEFAULTS = FoilNumerics()
_D = DEFAULTS


def _schedule(value, name) -> Schedule:
    if isinstance(value, Schedule):
        return value
    if isinstance(value, (int, float)):
        return Schedule.constant(float(value))
    try:
        return Schedule.from_pairs(value)
    except Exception as exc:  # noqa: BLE001 - re-raised with the argument name
        raise ValueError(f"{name} must be a number, a Schedule or [[t, value], ...], got {value!r}") from exc


def _steps(value, dt, name) -> int:
    n = value / dt
    m = int(round(n))
    if m < 1 or abs(n - m) > 1e-9 * max(1.0, n):
        raise ValueError(f"{name} = {value!r} must be a positive multiple of dt = {dt!r}")
    return m


def simulate_foil(*, family: str = _D.family, r_c: float = _D.r_c, k: float = _D.k, a: float = _D.a,
                  eps0: float = _D.eps0, rho: float = _D.rho,
                  theta: float = _D.theta, camber: float = _D.camber, u: float = _D.u, v: float = _D.v,
                  omega: float = _D.omega,
                  law: str = _D.law, kp=_D.kp, heading=_D.heading, sign: int = _D.sign,
                  camber_max: float = _D.camber_max, heading_error_max: float = _D.heading_error_max,
                  ki: float = _D.ki, kd: float = _D.kd, waypoints=None, tick: float | None = _D.tick,
                  stop_when_done: bool = _D.stop_when_done,
                  offset: float = _D.offset, amplitude: float = _D.amplitude, frequency: float = _D.frequency,
                  phase: float = _D.phase,
                  shedding: bool = _D.shedding, shedding_interval: float | None = _D.shedding_interval,
                  placement: str = _D.placement, placement_params: dict | None = None,
                  t_final: float = _D.t_final, dt: float = _D.dt, output_dt: float = _D.output_dt,
                  integrator: str = _D.integrator, removal_tol: float = _D.removal_tol,
                  max_speed: float = _D.max_speed, max_vortices: int = _D.max_vortices,
                  wake_output_dt: float | None = _D.wake_output_dt,
                  body_momentum: str = _D.body_momentum, h_int: float = _D.h_int, nodes: int = _D.nodes,
                  shape_method: str = _D.shape_method, blob: float = _D.blob, removal: str = _D.removal,
                  initial_state: FoilState | None = None, amalgamation=None,
                  progress: Callable[[float, float], None] | None = None) -> Result:
    """Simulate the free hydrofoil, shedding from its trailing edge, under a camber law.

    All arguments are keywords; their meaning, units and defaults are those of
    :class:`FoilNumerics`.  ``kp`` and ``heading`` are numbers or piecewise-
    constant schedules (:class:`~headway.control.schedules.Schedule` or
    ``[[t0, v0], [t1, v1], ...]``); a breakpoint inside a step splits the step.
    ``placement_params`` are keyword parameters of the placement rule (e.g.
    ``{"delta": 0.05}`` for ``"radial"``, ``{"seed": 1.2}`` for ``"mason"``).
    ``progress(t_done, t_final)`` is called after every output sample.

    ``amalgamation`` bounds the cost of long runs: an object with an ``interval``
    (time between applications, a multiple of ``dt``) that is called as
    ``amalgamation(model, state) -> (state, n_gone)`` after the removal of absorbed
    vortices, e.g. :class:`~headway.models.foil.amalgamation.Amalgamation`; it
    merges far-wake vortices and returns how many vortices fewer the wake holds.
    ``n_amalgamated`` counts them over the run.

    ``initial_state`` continues a run: a :class:`~headway.models.foil.dynamics.FoilState`
    such as ``Result.final_state`` of a previous run (at a time ``t0`` that is a
    multiple of ``dt``) replaces the start from ``theta, camber, u, v, omega``, and
    the run goes on from ``t0`` to ``t_final`` (absolute times) on the same grid
    of steps, releases and samples as one run from 0 would, so that a run split
    at ``t0`` reproduces the unsplit one to round-off whatever the controls do
    after ``t0`` (e.g. a gain step).  The foil, ``dt``, ``shedding_interval`` and
    the placement rule must be those of the previous run (not checked); the
    control law and its settings may differ.  The first sample (at ``t0``)
    repeats the previous run's last one, except ``kutta_residual``, which is NaN
    until the first release of the continued run.  ``Result.final_state`` is the
    state at the last sample.

    Returns
    -------
    Result
        ``kind="foil"``, the variables listed in the module docstring, the
        parameters and numerics in ``attrs`` and ``status`` ``"completed"`` or
        ``"diverged"`` (with ``reason``; the samples up to the failure are kept).
    """
    wall0 = time.perf_counter()
    if law not in ("proportional", "pid", "waypoints", "prescribed", "none"):
        raise ValueError(f"law must be 'proportional', 'pid', 'waypoints', 'prescribed' or 'none', got {law!r}")
    if law == "waypoints" and waypoints is None:
        raise ValueError("law = 'waypoints' needs waypoints= (a LineOfSight guidance)")
    if not heading_error_max > 0:
        raise ValueError(f"heading_error_max must be > 0 (rad), got {heading_error_max!r}")
    if integrator not in ("rk4", "rk2"):
        raise ValueError(f"integrator must be 'rk4' or 'rk2', got {integrator!r}")
    if sign not in (1, -1):
        raise ValueError(f"sign must be +1 or -1, got {sign!r}")
    if not dt > 0 or not t_final > 0:
        raise ValueError(f"dt and t_final must be > 0, got dt = {dt!r}, t_final = {t_final!r}")
    if not camber_max > 0:
        raise ValueError(f"camber_max must be > 0, got {camber_max!r}")
    if removal not in ("delete", "merge"):
        raise ValueError(f"removal must be 'delete' or 'merge', got {removal!r}")
    kp_s = _schedule(kp, "kp")
    hd_s = _schedule(heading, "heading")
    n_steps = _steps(t_final, dt, "t_final")
    interval = dt if shedding_interval is None else float(shedding_interval)
    m_shed = _steps(interval, dt, "shedding_interval")
    q_out = _steps(output_dt, dt, "output_dt")
    wake_dt = 10 * output_dt if wake_output_dt is None else wake_output_dt
    q_wake = _steps(wake_dt, dt, "wake_output_dt")
    q_tick = _steps(dt if tick is None else tick, dt, "tick")
    feedback = law in ("proportional", "pid", "waypoints")
    rule = make_placement(placement, **(placement_params or {}))
    q_amal = _steps(amalgamation.interval, dt, "amalgamation.interval") if amalgamation is not None else 0
    model = FoilModel(family=family, r_c=r_c, k=k, a=a, eps0=eps0, rho=rho, body_momentum=body_momentum,
                      h_int=h_int, nodes=nodes, shape_method=shape_method, blob=blob)

    if law == "prescribed":
        camber = offset + amplitude * math.sin(phase)

    # sampled-data part of the controller: set at ticks, held in between
    ctl = {"theta_d": hd_s(0.0), "held": 0.0, "integral": 0.0, "index": 0, "done": False,
           "theta_prev": None, "t_done": math.nan}

    def setpoint(t_seg):
        return ctl["theta_d"] if law == "waypoints" else hd_s(t_seg)

    def free_rate(th, t_seg):
        e = min(max(th - setpoint(t_seg), -heading_error_max), heading_error_max)
        return sign * (kp_s(t_seg) * e + ctl["held"])

    def tick_update(st: FoilState, n: int):
        """Controller tick at step ``n``: guidance, integral and heading rate are sampled."""
        t = n * dt
        if law == "waypoints":
            zc = st.x0 + np.exp(1j * st.theta) * model.data(st.camber).centroid
            out = waypoints(ctl["index"], zc.real, zc.imag, st.theta)
            if out.done and not ctl["done"]:
                ctl["t_done"] = t
            ctl.update(theta_d=out.theta_desired, index=out.waypoint_index, done=out.done)
        if law in ("pid", "waypoints"):
            e = st.theta - setpoint(t)
            if ctl["theta_prev"] is not None:
                ctl["integral"] += e * q_tick * dt
                rate = (st.theta - ctl["theta_prev"][0]) / (t - ctl["theta_prev"][1])
            else:
                rate = 0.0
            ctl["theta_prev"] = (st.theta, t)
            ctl["held"] = ki * ctl["integral"] + kd * rate

    def control(t, th, s, t_seg, mode="sat"):
        """ds/dt; schedules are read at the start ``t_seg`` of the current piece.

        ``mode``: ``"sat"`` the law with saturation, ``"free"`` without it, ``"hold"`` zero
        (a camber held at its bound); the last two serve the location of saturation events.
        """
        if law == "none" or mode == "hold":
            return 0.0
        if law == "prescribed":
            return amplitude * frequency * math.cos(frequency * t + phase)
        rate = free_rate(th, t_seg)
        if mode == "sat" and ((s >= camber_max and rate > 0) or (s <= -camber_max and rate < 0)):
            return 0.0
        return rate

    if initial_state is None:
        state = rest_state(model, theta=theta, camber=camber, u=u, v=v, omega=omega)
        n_start = 0
    else:
        if not isinstance(initial_state, FoilState):
            raise ValueError(f"initial_state must be a FoilState (Result.final_state), got {type(initial_state)!r}")
        state = initial_state
        n_start = _steps(state.t, dt, "initial_state.t") if state.t != 0 else 0
        if n_start >= n_steps:
            raise ValueError(f"t_final = {t_final!r} must be later than initial_state.t = {state.t!r}")
        state = state.with_(t=n_start * dt)
    if waypoints is not None:
        zc0 = state.x0 + np.exp(1j * state.theta) * model.data(state.camber).centroid
        waypoints = waypoints.starting_at(zc0.real, zc0.imag)
    breaks = sorted(set(kp_s.breakpoints(0.0, t_final) + hd_s.breakpoints(0.0, t_final)))

    names = OUTPUT_VARIABLES + (("waypoint_index", "cross_track_error") if law == "waypoints" else ())
    rec = {name: [] for name in names}
    t_rec: list[float] = []
    wake_t: list[float] = []
    wake: list[tuple] = []
    shed_log: list = []
    removed_log: list = []
    last_residual = math.nan
    n_amalgamated = 0
    status, reason = "completed", ""

    def record(st: FoilState, n: int):
        t = n * dt
        sdot = control(t, st.theta, st.camber, t)
        U, Om = body_velocity_of(model, st.x0, st.theta, st.camber, st.sigma, st.gamma, st.impulse,
                                 st.angular_impulse, sdot)
        d = model.data(st.camber)
        rot = np.exp(1j * st.theta)
        zc = st.x0 + rot * d.centroid
        P, L = independent_impulse(model, st, U, Om, sdot)
        if st.sigma.size:
            R = 1.5 * float(np.max(np.abs(st.sigma)))
            ring = R * circle_nodes(512)
            dW = potential_derivative(d.shape, ring, U, Om, 0.0)
            dW = dW + kernels.induced_dw(ring, st.sigma, st.gamma)
            circ = float(np.real(2 * np.pi * np.mean(dW * 1j * ring)))  # Re oint W' dsigma
            energy = math.nan
        else:
            circ = 0.0
            energy = kinetic_energy(model, st.camber, U, Om, sdot)
        vals = dict(
            x=zc.real, y=zc.imag, theta=st.theta, theta_desired=setpoint(t) if feedback else math.nan,
            kp=kp_s(t) if feedback else math.nan, camber=st.camber, camber_rate=sdot,
            u=U.real, v=U.imag, omega=Om, speed=abs(centroid_velocity(model, st.camber, U, Om, sdot)),
            origin_x=st.x0.real, origin_y=st.x0.imag, n_vortices=st.n_vortices, n_removed=st.n_removed,
            circulation_total=circ, bound_circulation=-float(np.sum(st.gamma)), impulse_x=P.real,
            impulse_y=P.imag, angular_impulse=L, kutta_residual=last_residual, energy=energy,
            n_amalgamated=n_amalgamated,
        )
        if law == "waypoints":
            vals.update(waypoint_index=ctl["index"], cross_track_error=waypoints.cross_track(ctl["index"], zc.real, zc.imag))
        for key, val in vals.items():
            rec[key].append(float(val))
        t_rec.append(t)
        return vals["speed"]

    def record_wake(st: FoilState, n: int):
        wake_t.append(n * dt)
        wake.append((lab_vortex_positions(model, st), st.gamma.copy(), st.ids.copy()))

    def rk_step(st: FoilState, ta: float, tb: float, mode: str = "sat") -> np.ndarray:
        h = tb - ta
        y = np.concatenate([[st.x0, st.theta, st.camber], st.sigma]).astype(complex)
        args = (st.gamma, st.impulse, st.angular_impulse, lambda t, th, s: control(t, th, s, ta, mode))
        f = lambda t, yy: state_derivative(model, t, yy, *args)[0]  # noqa: E731
        if integrator == "rk4":
            k1 = f(ta, y)
            k2 = f(ta + h / 2, y + h / 2 * k1)
            k3 = f(ta + h / 2, y + h / 2 * k2)
            k4 = f(tb, y + h * k3)
            y = y + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        else:
            k1 = f(ta, y)
            y = y + h * f(ta + h / 2, y + h / 2 * k1)
        if not np.all(np.isfinite(y)):
            raise FloatingPointError(f"non-finite state after the step to t = {tb:.6g}")
        return y

    def to_state(st: FoilState, y: np.ndarray, tb: float, s_new: float) -> FoilState:
        return st.with_(t=tb, x0=complex(y[0]), theta=float(y[1].real), camber=s_new, sigma=y[3:].copy())

    def locate(g, lo: float, hi: float, g_lo: float, g_hi: float) -> float:
        """Root of ``g`` in ``(lo, hi)`` bracketed by a sign change (Illinois regula falsi)."""
        side, mid = 0, 0.5 * (lo + hi)
        for _ in range(60):
            mid = hi - g_hi * (hi - lo) / (g_hi - g_lo)
            gm = g(mid)
            if gm == 0 or hi - lo <= 1e-13 * max(1.0, abs(hi)):
                return mid
            if (gm > 0) == (g_hi > 0):
                hi, g_hi = mid, gm
                if side == 1:
                    g_lo /= 2
                side = 1
            else:
                lo, g_lo = mid, gm
                if side == -1:
                    g_hi /= 2
                side = -1
            if abs(gm) <= 1e-15 * max(1.0, camber_max):
                return mid
        return mid

    def clip(x: float) -> float:
        return min(max(x, -camber_max), camber_max)

    def advance(st: FoilState, ta: float, tb: float) -> FoilState:
        # The camber rate of the saturated law jumps when the camber reaches its bound and has a
        # kink when it leaves it: both instants are located inside the step and made boundaries
        # of integration, so that the step keeps the order of the integrator.
        if law == "prescribed":
            y = rk_step(st, ta, tb)
            return to_state(st, y, tb, offset + amplitude * math.sin(frequency * tb + phase))  # exact
        if law == "none":
            return to_state(st, rk_step(st, ta, tb), tb, st.camber)
        if abs(st.camber) >= camber_max:
            bound = math.copysign(camber_max, st.camber)
            st = st.with_(camber=bound)
            if free_rate(st.theta, ta) * bound > 0:  # held at the bound
                y = rk_step(st, ta, tb, "hold")
                g_hi = free_rate(float(y[1].real), ta) * bound
                if g_hi > 0:
                    return to_state(st, y, tb, bound)
                g = lambda t: free_rate(float(rk_step(st, ta, t, "hold")[1].real), ta) * bound  # noqa: E731
                t_ex = locate(g, ta, tb, free_rate(st.theta, ta) * bound, g_hi)
                if not ta < t_ex < tb:
                    return to_state(st, y, tb, bound)
                st = to_state(st, rk_step(st, ta, t_ex, "hold"), t_ex, bound)
                ta = t_ex
        y = rk_step(st, ta, tb, "free")
        s_new = float(y[2].real)
        if abs(s_new) <= camber_max:
            return to_state(st, y, tb, s_new)
        bound = math.copysign(camber_max, s_new)
        g = lambda t: float(rk_step(st, ta, t, "free")[2].real) - bound  # noqa: E731
        t_sat = locate(g, ta, tb, st.camber - bound, s_new - bound)
        if not ta < t_sat < tb:
            return to_state(st, rk_step(st, ta, tb), tb, clip(s_new))
        st1 = to_state(st, rk_step(st, ta, t_sat, "free"), t_sat, bound)
        y = rk_step(st1, t_sat, tb, "hold")
        return to_state(st1, y, tb, bound)

    n = n_start
    try:
        for n in range(n_start, n_steps):
            t_n = n * dt
            if n % q_tick == 0 and law in ("pid", "waypoints"):
                if law == "waypoints" and ctl["done"] and stop_when_done:
                    break
                tick_update(state, n)
            if n % q_out == 0:
                speed = record(state, n)
                if progress is not None:
                    progress(t_n, t_final)
                if not speed <= max_speed:
                    raise OverflowError(f"centroid speed {speed:.4g} exceeds max_speed = {max_speed}")
            if n % q_wake == 0:
                record_wake(state, n)
            if shedding and n % m_shed == 0:
                sdot = control(t_n, state.theta, state.camber, t_n)
                state, ev = shed(model, state, sdot, rule, interval)
                last_residual = ev.residual
                shed_log.append((ev.t, ev.gamma, ev.residual))
            t_next = (n + 1) * dt
            cuts = [b for b in breaks if t_n + 1e-12 < b < t_next - 1e-12]
            edges = [t_n] + cuts + [t_next]
            for ta, tb in zip(edges, edges[1:]):
                state = advance(state, ta, tb)
            state = state.with_(t=t_next)
            if removal == "merge":
                state, gone = merge_absorbed(model, state, removal_tol)
            else:
                state, gone = remove_absorbed(state, removal_tol)
            removed_log.extend(gone)
            if q_amal and (n + 1) % q_amal == 0:
                state, n_gone = amalgamation(model, state)
                n_amalgamated += int(n_gone)
            if state.n_vortices > max_vortices:
                raise OverflowError(f"{state.n_vortices} vortices exceed max_vortices = {max_vortices}")
        else:
            n = n_steps
        if n % q_tick == 0 and law in ("pid", "waypoints"):
            tick_update(state, n)  # the last sample is a tick too
        if law == "waypoints" and ctl["done"]:
            reason = f"mission complete: all {len(waypoints.waypoints)} waypoints reached by t = {ctl['t_done']:.6g}"
        elif law == "waypoints":
            reason = (f"time limit: {ctl['index']} of {len(waypoints.waypoints)} waypoints reached by "
                      f"t_final = {t_final:g}")
        speed = record(state, n)
        if n % q_wake == 0:
            record_wake(state, n)
        if progress is not None:
            progress(n * dt, t_final)
        if not speed <= max_speed:
            raise OverflowError(f"centroid speed {speed:.4g} exceeds max_speed = {max_speed}")
    except (FloatingPointError, OverflowError, ValueError, ZeroDivisionError, np.linalg.LinAlgError) as exc:
        status, reason = "diverged", f"t = {n * dt:.6g}: {exc}"

    # keep only complete records (a failure inside record() may leave a partial row)
    n_ok = min(len(t_rec), *(len(vv) for vv in rec.values()))
    series = {key: np.asarray(vv[:n_ok], dtype=float) for key, vv in rec.items()}
    for key in ("n_vortices", "n_removed", "n_amalgamated") + (("waypoint_index",) if law == "waypoints" else ()):
        series[key] = series[key].astype(int)

    z_final = lab_vortex_positions(model, state)
    width = max([w[0].size for w in wake] + [0])
    wx = np.full((len(wake), width), np.nan)
    wy = np.full((len(wake), width), np.nan)
    wg = np.full((len(wake), width), np.nan)
    wid = np.full((len(wake), width), -1, dtype=int)
    for i, (z, g, ids) in enumerate(wake):
        wx[i, : z.size], wy[i, : z.size], wg[i, : z.size], wid[i, : z.size] = z.real, z.imag, g, ids
    shed_arr = np.array(shed_log, dtype=float).reshape(-1, 3)
    rem = np.array([(r.t, r.gamma, r.id) for r in removed_log], dtype=float).reshape(-1, 3)
    extra = {
        "vortex_x": (("vortex",), z_final.real.copy()),
        "vortex_y": (("vortex",), z_final.imag.copy()),
        "vortex_gamma": (("vortex",), state.gamma.copy()),
        "vortex_id": (("vortex",), state.ids.copy()),
        "t_wake": (("t_wake",), np.asarray(wake_t, dtype=float)),
        "wake_x": (("t_wake", "vortex_slot"), wx),
        "wake_y": (("t_wake", "vortex_slot"), wy),
        "wake_gamma": (("t_wake", "vortex_slot"), wg),
        "wake_id": (("t_wake", "vortex_slot"), wid),
        "shed_t": (("event",), shed_arr[:, 0].copy()),
        "shed_gamma": (("event",), shed_arr[:, 1].copy()),
        "shed_residual": (("event",), shed_arr[:, 2].copy()),
        "removed_t": (("removed",), rem[:, 0].copy()),
        "removed_gamma": (("removed",), rem[:, 1].copy()),
        "removed_id": (("removed",), rem[:, 2].astype(int)),
    }
    params = asdict(DEFAULTS)
    params.update(
        family=family, r_c=r_c, k=k, a=a, eps0=eps0, rho=rho, theta=theta, camber=camber, u=u, v=v,
        omega=omega, law=law, kp=kp_s.to_pairs(), heading=hd_s.to_pairs(), sign=sign, camber_max=camber_max,
        heading_error_max=heading_error_max, ki=ki, kd=kd, tick=q_tick * dt, stop_when_done=bool(stop_when_done),
        offset=offset, amplitude=amplitude, frequency=frequency, phase=phase, shedding=bool(shedding),
        shedding_interval=interval, placement=placement, placement_params=dict(placement_params or {}),
        placement_rule=repr(rule), t_final=t_final, dt=dt, output_dt=output_dt, integrator=integrator,
        removal_tol=removal_tol, removal=removal, t_start=n_start * dt, max_speed=max_speed,
        max_vortices=max_vortices, wake_output_dt=wake_dt,
        body_momentum=body_momentum, h_int=h_int, nodes=nodes, shape_method=model.potential_method, blob=blob,
        amalgamation=repr(amalgamation) if amalgamation is not None else "",
        amalgamation_interval=amalgamation.interval if amalgamation is not None else math.nan,
        waypoints=[list(w) for w in waypoints.waypoints] if waypoints is not None else "",
        acceptance_radius=waypoints.acceptance_radius if waypoints is not None else math.nan,
        lookahead=waypoints.lookahead if waypoints is not None else math.nan,
        waypoints_reached=int(ctl["index"]) if law == "waypoints" else 0,
        n_shed=state.n_shed, wall_time_s=time.perf_counter() - wall0, status=status,
    )
    return Result(kind="foil", t=np.asarray(t_rec[:n_ok], dtype=float), series=series, attrs=params,
                  status=status, reason=reason, extra=extra, final_state=state)


# -- the time-rescaling symmetry ------------------------------------------------------------------

#: How each output variable scales when time is stretched by ``f`` (``t -> f t``): the power of
#: ``f`` it is multiplied by. Lengths, angles, the camber and counts do not change; velocities,
#: rates, circulations and impulses go as 1/f, the energy as 1/f^2.
TIME_SCALING = {
    "kp": -1, "camber_rate": -1, "u": -1, "v": -1, "omega": -1, "speed": -1, "circulation_total": -1,
    "bound_circulation": -1, "impulse_x": -1, "impulse_y": -1, "angular_impulse": -1, "kutta_residual": -1,
    "energy": -2,
    "vortex_gamma": -1, "t_wake": 1, "wake_gamma": -1, "shed_t": 1, "shed_gamma": -1, "shed_residual": -1,
    "removed_t": 1, "removed_gamma": -1,
}
_TIME_ATTRS = ("t_final", "dt", "output_dt", "shedding_interval", "wake_output_dt", "tick", "t_start",
               "amalgamation_interval")


def rescale_time(result: Result, factor: float) -> Result:
    """The foil run that the time-rescaling symmetry maps ``result`` to: ``t -> factor t``.

    In an ideal fluid the foil's equations are homogeneous of degree one in the rates: with the
    shape changed ``factor`` times more slowly, every velocity, circulation and impulse is
    ``1/factor`` times as large along the same path. The camber law ``ds/dt = kp e`` has the single
    time scale ``1/kp``, so the run at gain ``kp / factor`` with every time interval of the
    numerics (time step, shedding interval, controller tick, output and wake sampling, end time,
    amalgamation interval) multiplied by ``factor`` is, step for step, this run in stretched time.
    This function returns that run without integrating it: times are multiplied by ``factor``
    and each variable by ``factor`` to the power in :data:`TIME_SCALING`. It agrees with a direct
    integration to round-off (exactly, for a power of two; tested); for other factors the direct
    integration differs by round-off, which the chaotic wake can amplify to order one over a
    mission with turns (docs/navigation.md), while this mapping is exact by construction.

    Only for runs of the feedback laws without integral or derivative action (``ki = kd = 0``:
    those terms carry time scales of their own) and with gain and heading schedules whose times
    are stretched too.
    """
    if result.kind != "foil":
        raise ValueError("rescale_time is the foil's symmetry; the cart's is sqrt(kp) (simulate_cart)")
    if float(result.attrs.get("ki", 0.0)) or float(result.attrs.get("kd", 0.0)):
        raise ValueError("rescale_time needs ki = kd = 0 (they have time scales of their own)")
    if not factor > 0:
        raise ValueError(f"factor must be > 0, got {factor!r}")
    f = float(factor)
    series = {k: (v * f ** TIME_SCALING[k] if k in TIME_SCALING else v.copy()) for k, v in result.series.items()}
    extra = {k: (dims, arr * f ** TIME_SCALING[k] if k in TIME_SCALING else arr.copy())
             for k, (dims, arr) in result.extra.items()}
    attrs = dict(result.attrs)
    for k in _TIME_ATTRS:
        if isinstance(attrs.get(k), (int, float)) and not isinstance(attrs.get(k), bool):
            attrs[k] = attrs[k] * f
    for k in ("kp", "heading"):
        if isinstance(attrs.get(k), list):
            attrs[k] = [[t * f, v / f if k == "kp" else v] for t, v in attrs[k]]
    for k in ("u", "v", "omega"):
        attrs[k] = attrs[k] / f
    attrs["max_speed"] = attrs["max_speed"] / f
    attrs["time_rescaled_by"] = f * float(attrs.get("time_rescaled_by", 1.0))
    st = result.final_state
    if st is not None:
        st = st.with_(t=st.t * f, gamma=st.gamma / f, impulse=st.impulse / f,
                      angular_impulse=st.angular_impulse / f)
    return Result(kind="foil", t=result.t * f, series=series, attrs=attrs, status=result.status,
                  reason=_rescale_reason(result.reason, f), extra=extra, final_state=st)


def _rescale_reason(reason: str, f: float) -> str:
    """The times quoted in a reason (``t = ...``), stretched."""
    import re

    return re.sub(r"t(_final)? = ([0-9.eE+-]+)", lambda m: f"t{m.group(1) or ''} = {float(m.group(2)) * f:.6g}", reason)

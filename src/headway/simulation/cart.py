"""Simulation of the cart: initial conditions, numerics, the run and the judicious offset.

A run integrates the reduced state ``(x, y, theta, p1, p2, c, c')`` of
:mod:`headway.models.cart` with the mass driven by a control law of :mod:`headway.control.laws`:

* ``Proportional``: c'' = kp(t) (theta - theta_desired(t)) (the paper's law (3));
* ``PID``: c'' = kp e + ki int e dt + kd theta' (the integral is an extra state component);
* ``Prescribed``: c(t) = offset + amplitude sin(frequency t + phase), evaluated exactly;
* ``NoControl``: c frozen at its initial value.
* ``Waypoints``: the PID law on the line-of-sight heading of :mod:`headway.control.guidance`,
  recomputed from the position of the cart's centre of mass at every controller tick and held in
  between (ticks are integration boundaries); the run ends at the first tick after the last
  waypoint is reached (``stop_when_done``), or at ``t_final``.

Gain and setpoint steps are integration boundaries. ``c = "auto"`` (closed loop only) replaces
the initial offset by the judicious value of :func:`judicious_offset`.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass, replace
from typing import Any, Callable

import numpy as np
from scipy.optimize import brentq

from ..control.laws import NoControl, Prescribed, Proportional, Waypoints
from ..control.schedules import as_schedule
from ..models import cart as model
from ..validation import ParameterError, check_bool, check_number
from .integrate import METHODS, integrate_segments, output_times
from .result import Result, Stop

__all__ = ["CartInitial", "CartNumerics", "CartCheckpoint", "cart_checkpoint", "continue_cart", "simulate_cart",
           "simulate_cart_unreduced", "judicious_offset", "JudiciousOffset", "default_tick", "initial_heading_setpoint"]


@dataclass(frozen=True)
class CartInitial:
    """Initial conditions (lab frame; angles in rad, counter-clockwise from the lab x axis).

    Parameters
    ----------
    x, y : float
        Position of the cart's centre of mass (L).
    theta : float
        Heading (rad).
    u : float
        Forward speed of the cart's centre of mass (L/T).
    omega : float
        Heading rate (rad/T).
    c : float or "auto"
        The mass's lateral offset (L, positive to the left), or ``"auto"`` for the judicious
        offset under proportional or waypoint control (:func:`judicious_offset`).
    c_dot : float
        Its rate (L/T).
    """

    x: float = 0.0
    y: float = 0.0
    theta: float = 0.0
    u: float = 0.0
    omega: float = 0.0
    c: float | str = 0.0
    c_dot: float = 0.0

    def __post_init__(self):
        for name in ("x", "y", "theta", "u", "omega", "c_dot"):
            check_number(name, getattr(self, name))
        if isinstance(self.c, str):
            if self.c != "auto":
                raise ParameterError("c", self.c, "must be a number or 'auto'")
        else:
            check_number("c", self.c)


@dataclass(frozen=True)
class CartNumerics:
    """Numerical settings of a cart run.

    Parameters
    ----------
    t_final : float
        End time (T).
    output_dt : float
        Sampling interval of the output (T); the output holds every multiple of it up to
        ``t_final`` and ``t_final`` itself.
    rtol, atol : float
        DOP853 tolerances. The defaults reproduce closed forms to about 1e-10.
    c_limit : float
        A run whose |c| exceeds this offset (L) is stopped with status ``"diverged"``.
    rail : bool
        ``c_limit`` is the end of the mass's travel (``vehicle.c_max``), not only a divergence
        guard: the reason then says so.
    chunk : float
        Restart boundary every ``chunk`` time units for progress and divergence checks (T).
    max_step : float
        Largest integration step (T); it only binds once a run has settled, where DOP853 would
        otherwise grow the step until its stiffness test aborts the run.
    """

    t_final: float = 3000.0
    output_dt: float = 1.0
    rtol: float = 1e-10
    atol: float = 1e-12
    c_limit: float = 100.0
    rail: bool = False
    chunk: float = 50.0
    max_step: float = 5.0

    def __post_init__(self):
        t_final = check_number("t_final", self.t_final, minimum=0.0, strict=True)
        output_dt = check_number("output_dt", self.output_dt, minimum=0.0, strict=True)
        if output_dt > t_final:
            raise ParameterError("output_dt", output_dt, f"must be <= t_final = {t_final:g}")
        check_number("rtol", self.rtol, minimum=0.0, strict=True, maximum=0.1)
        check_number("atol", self.atol, minimum=0.0, strict=True)
        check_number("c_limit", self.c_limit, minimum=0.0, strict=True)
        check_bool("rail", self.rail)
        check_number("chunk", self.chunk, minimum=0.0)
        check_number("max_step", self.max_step, minimum=0.0)


def _segment_rhs(p: model.CartParameters, control, t_start: float, y_start, ctl: Any):
    """The right-hand side valid on a segment starting at ``t_start`` in state ``y_start``.

    ``ctl``: the law's memory, a :class:`~headway.control.laws.Controller` or a law's own
    (``observes_state``); None for the laws without feedback.
    """
    deriv = model.state_derivative
    if control.feedback and getattr(control, "observes_state", False):
        # a law that reads the whole state at its ticks and acts on c and c' (headway.control.steering)
        ctl.observe(t_start, y_start)
        g = ctl.gains(t_start)

        def f(t, y):
            return deriv(p, y, g.shape_input(t, y[5], y[6]))

    elif control.feedback:
        if isinstance(control, Waypoints) and (not ctl.log or control.is_tick(t_start)):
            ctl.tick(t_start, y_start[0], y_start[1], y_start[2])
        g = ctl.gains(t_start)
        if not control.n_states:
            def f(t, y):
                return deriv(p, y, g.input(y[2], 0.0, 0.0, t))
        else:
            def f(t, y):
                th_dot = model.velocities(p, y[3], y[4], y[5], y[6])[0] if g.kd else 0.0
                return (*deriv(p, y[:7], g.input(y[2], th_dot, y[7], t)), g.state_rate(y[2], t))

    elif isinstance(control, Prescribed):

        def f(t, y):
            yy = (y[0], y[1], y[2], y[3], y[4], control.value(t), control.rate(t))
            return deriv(p, yy, control.acceleration(t))

    else:  # NoControl: the mass is held

        def f(t, y):
            return deriv(p, (y[0], y[1], y[2], y[3], y[4], y[5], 0.0), 0.0)

    return f


def _initial_state(p, init: CartInitial, control, c0: float):
    c_dot = init.c_dot
    if isinstance(control, Prescribed):
        c0, c_dot = control.value(0.0), control.rate(0.0)
    elif isinstance(control, NoControl):
        c_dot = 0.0
    y0 = model.state_from_velocities(p, init.x, init.y, init.theta, init.u, init.omega, c0, c_dot)
    return np.append(y0, np.zeros(control.n_states))


def _integrate(p, init, control, num: CartNumerics, c0: float, t_out, progress=None, integrator: str = "dense",
               y0=None, ctl=None):
    y0 = _initial_state(p, init, control, c0) if y0 is None else np.asarray(y0, dtype=float)
    t0, t1 = float(t_out[0]), float(t_out[-1])
    events = sorted(set(control.breakpoints(t0, t1)) | set(control.ticks(t0, t1)))
    limit = num.c_limit
    if ctl is None:
        ctl = control.controller() if control.feedback else None

    def check(t, y):
        if abs(y[5]) > limit:
            return Stop("rail", t, abs(y[5]), limit) if num.rail else Stop("c_limit", t, abs(y[5]), limit)
        return None

    stop = None
    if getattr(control, "guidance", None) is not None and control.stop_when_done:
        def stop(t, y):
            return Stop("mission_complete", ctl.t_done, total=len(control.guidance.waypoints)) if ctl.done else None

    res = integrate_segments(
        lambda t0, ys: _segment_rhs(p, control, t0, ys, ctl),
        y0,
        t_out,
        events,
        rtol=num.rtol,
        atol=num.atol,
        check=check,
        progress=progress,
        chunk=num.chunk,
        max_step=num.max_step,
        stop=stop,
        method=integrator,
    )
    res.controller = ctl  # type: ignore[attr-defined]  # the law's memory, carried to the run's output
    return res


def default_tick(p: model.CartParameters, kp: float) -> float:
    """Default controller tick (T): 1/40 of the period of the linearised heading oscillation.

    While the cart is slow, B theta' + m (a+b) c' ~ 0, so c'' = kp (theta - theta_d) makes theta
    oscillate at omega_n = sqrt(|m (a+b)| kp / B). The tick scales as 1/sqrt(kp), like every time
    of the kp-rescaling symmetry, so a waypoint mission flown at another gain traverses the same
    path (the gain-to-speed law of :mod:`headway.navigation.speed` holds exactly).

    Parameters
    ----------
    p : CartParameters
    kp : float
        The law's gain (L/(T^2 rad)).

    Returns
    -------
    float
        The tick (T); 1 when the mass does not turn the cart (``m (a+b) kp = 0``).
    """
    k = abs(p.m * (p.a + p.b)) * abs(kp) / p.B
    return 2.0 * math.pi / math.sqrt(k) / 40.0 if k > 0 else 1.0


def initial_heading_setpoint(init: CartInitial, control: Waypoints) -> float:
    """The line-of-sight heading at the start (rad): the setpoint of the start from rest.

    Parameters
    ----------
    init : CartInitial
        The start (position and heading).
    control : Waypoints
        The law, its guidance's first leg starting where it should.

    Returns
    -------
    float
        Desired heading (rad, on the branch nearest ``init.theta``).
    """
    return control.guidance(0, init.x, init.y, init.theta).theta_desired


@dataclass(frozen=True)
class JudiciousOffset:
    """Outcome of the judicious-offset search.

    Parameters
    ----------
    value : float
        The judicious c(0) (L).
    horizons : tuple of float
        The successive horizons T (T).
    values : tuple of float
        The root found at each (L).
    converged : bool
        Whether the last two roots agree within ``tol``.
    tol : float
        The tolerance asked for (L).
    """

    value: float
    horizons: tuple[float, ...]
    values: tuple[float, ...]
    converged: bool
    tol: float


def _c_dot_at(p, init, control, num, c0, T, integrator):
    res = _integrate(p, init, control, num, c0, np.array([0.0, T]), integrator=integrator)
    if res.status != "completed":
        return math.nan
    return float(res.y[-1, 6])


def judicious_offset(
    p: model.CartParameters,
    init: CartInitial,
    control: Proportional,
    numerics: CartNumerics | None = None,
    *,
    tol: float = 1e-4,
    horizon: float | None = None,
    max_horizon: float = 1.0e5,
    integrator: str = "dense",
) -> JudiciousOffset:
    """The initial offset c(0) for which c and c' decay to zero under proportional control.

    For most c(0) the heading converges but c' tends to a nonzero constant (the mass drifts off
    for ever); one value makes c' -> 0. It is found as the root of c'(T; c(0)) for a long horizon
    T, bracketed by a scan around the linearised estimate
    :func:`headway.models.cart.judicious_offset_estimate`, refined with Brent's method, and
    repeated with T doubled until two successive roots agree within ``tol`` (independent of the
    run's own ``t_final``). The control schedules are used as given (their last values hold
    beyond their last breakpoint).

    Parameters
    ----------
    p : CartParameters
    init : CartInitial
        Initial state (its ``c`` is ignored; ``c_dot`` should be 0 for the symmetry to hold).
    control : Proportional
    numerics : CartNumerics, optional
        Tolerances (at most 1e-10 relative is used).
    tol : float
        Convergence tolerance on c(0) between successive horizons (L).
    horizon : float, optional
        First horizon T (default: 40 periods of the linearised heading oscillation).
    max_horizon : float
        Give up (``converged = False``) past this horizon.
    integrator : {"dense", "stepping"}
        The method of :func:`~headway.simulation.integrate.integrate_segments` for the runs.

    Returns
    -------
    JudiciousOffset
        ``RuntimeError`` when no root is bracketed at any horizon.
    """
    if not isinstance(control, Proportional):
        raise ValueError("the judicious offset is defined for the proportional law only")
    num = numerics or CartNumerics()
    num = replace(num, rtol=min(num.rtol, 1e-10), c_limit=max(num.c_limit, 1e3), chunk=0.0)
    th_d = control.heading(0.0)
    guess = model.judicious_offset_estimate(p, init.theta, th_d)
    kp = abs(control.kp(0.0)) or 1.0
    # the heading oscillation's period sets the first horizon: settling takes many periods
    omega_n = math.sqrt(abs(p.m * (p.a + p.b)) * kp / p.B) if p.m and (p.a + p.b) else 1.0
    T = horizon or 40.0 * 2.0 * math.pi / max(omega_n, 1e-6)
    scale = max(abs(guess), 0.1)

    def f(c, T):
        return _c_dot_at(p, init, control, num, c, T, integrator)

    def bracket(centre, T):
        """Expand symmetrically about ``centre`` until c'(T) changes sign between bounded runs."""
        f0 = f(centre, T)
        w = 0.01 * scale
        while w <= 2.0 * scale:
            for other in (centre - w, centre + w):
                f1 = f(other, T)
                if np.isfinite(f0) and np.isfinite(f1) and f0 * f1 <= 0:
                    return (min(centre, other), max(centre, other))
            w *= 2.0
        return None

    horizons: list[float] = []
    values: list[float] = []
    while T <= max_horizon:
        br = bracket(values[-1] if values else guess, T)
        if br is None:
            # not settled yet at this horizon (c'(T) still dominated by the oscillation)
            T *= 2
            continue
        root = brentq(lambda c: f(c, T), *br, xtol=tol / 100, rtol=1e-12)  # noqa: B023 - solved before T changes
        horizons.append(T)
        values.append(root)
        if len(values) >= 2 and abs(values[-1] - values[-2]) < tol:
            return JudiciousOffset(root, tuple(horizons), tuple(values), True, tol)
        T *= 2
    if not values:
        raise RuntimeError(
            f"no judicious offset found near the estimate {guess:.4g}: c'(T) does not change "
            f"sign among bounded runs for any horizon up to {max_horizon:g}"
        )
    return JudiciousOffset(values[-1], tuple(horizons), tuple(values), False, tol)


def simulate_cart(
    params: model.CartParameters,
    initial: CartInitial,
    control,
    numerics: CartNumerics | None = None,
    *,
    progress: Callable[[float, float], None] | None = None,
    integrator: str = "dense",
) -> Result:
    """Simulate the cart and return a :class:`~headway.simulation.result.Result`.

    Parameters
    ----------
    params : CartParameters
        Physical parameters (a, b, M, J, m).
    initial : CartInitial
        Initial position, heading, velocities and mass offset (``c = "auto"``: judicious offset).
    control : Proportional, PID, Gait, Waypoints, Steering, Prescribed or NoControl
        The law driving the mass (see :mod:`headway.control.laws`, :mod:`headway.control.steering`).
    numerics : CartNumerics, optional
        Run length, output sampling, tolerances, divergence limit.
    progress : callable, optional
        ``progress(t, t_final)``, called with the model time reached after each output sample
        (``"dense"``: after each step that holds samples, with the last one's time).
    integrator : {"dense", "stepping"}
        The method of :func:`~headway.simulation.integrate.integrate_segments` (for the run and
        the judicious-offset search): ``"dense"`` (DOP853 with dense output, samples between
        steps; a ``c_limit`` or ``rail`` stop at the crossing itself, located on the dense output,
        with a last sample there) or ``"stepping"`` (scipy's DOP853 integrated to every output
        time, the reference; such a stop at the first output time beyond the limit). Both solve
        to the same tolerances.

    Returns
    -------
    Result
        Output variables (on ``t``): ``x``, ``y``, ``theta``, ``theta_desired``, ``kp``, ``u``
        (forward speed of the cart's centre of mass), ``omega`` (theta'), ``c``, ``c_dot``, ``p1``,
        ``p2``, ``speed`` (speed of the cart's centre of mass, sqrt(u^2 + a^2 omega^2)),
        ``energy``, ``constraint_residual``, ``lateral_momentum``, and the law's own (the waypoint
        law's ``waypoint_index``, ``cross_track_error``, ...). Attributes: ``status``, ``c0`` (the
        initial offset used), every parameter and the numerics, ``integrator`` and ``n_rhs``
        (right-hand-side calls of the run, the judicious-offset search not counted).

    Examples
    --------
    The paper's cart, heading pi/2 at 0.1 L/T, steered to 1.4 rad for five time units:

    >>> from headway import CartInitial, CartNumerics, CartParameters, Proportional, simulate_cart
    >>> cart = CartParameters(a=3.0, b=2.0, M=1.0, J=4.0, m=0.5)
    >>> result = simulate_cart(cart, CartInitial(theta=1.5707963267948966, u=0.1),
    ...                        Proportional(kp=0.25, heading=1.4), CartNumerics(t_final=5.0, output_dt=1.0))
    >>> result.status, result["t"].tolist()
    ('completed', [0.0, 1.0, 2.0, 3.0, 4.0, 5.0])
    >>> round(result.final("theta"), 2), round(result.final("c"), 2)   # turning right, mass moved left
    (1.52, 0.51)
    """
    if integrator not in METHODS:
        raise ValueError(f"integrator must be one of {METHODS}, not {integrator!r}")
    num = numerics or CartNumerics()
    if isinstance(control, Waypoints):
        control = replace(control, guidance=control.guidance.starting_at(initial.x, initial.y),
                          tick=control.tick or default_tick(params, control.kp(0.0)))
    if hasattr(control, "bind"):  # a law that needs the cart it steers and its rail (headway.control.steering)
        control = control.bind(params, num.c_limit if num.rail else None, (initial.x, initial.y))
    attrs = {"vehicle": "cart", **params.as_dict(), "law": control.name}
    if initial.c == "auto":
        if isinstance(control, Waypoints):
            # judicious for the first leg: the start from rest is a step onto its heading
            start = Proportional(control.kp, as_schedule(initial_heading_setpoint(initial, control), "heading"), control.sign)
        elif isinstance(control, Proportional):
            start = control
        else:
            raise ValueError('initial.c = "auto" needs control.law = "proportional" or "waypoints"')
        try:
            found = judicious_offset(params, initial, start, num, integrator=integrator)
        except RuntimeError as exc:
            step = start.heading(0.0) - initial.theta
            what = "onto the first leg" if isinstance(control, Waypoints) else "of the setpoint"
            raise RuntimeError(f"the start from rest is a heading step of {step:+.4g} rad ({what}), which the "
                               f"proportional law cannot fly to a centred mass: {exc}; split the turn (a first "
                               "waypoint closer to the initial heading) or start closer to it") from None
        c0 = found.value
        attrs.update(
            c0_auto=1,
            c0_converged=int(found.converged),
            c0_horizons=list(found.horizons),
            c0_values=list(found.values),
            c0_tol=found.tol,
        )
    else:
        c0 = float(initial.c)
        attrs["c0_auto"] = 0
    t_out = output_times(num.t_final, num.output_dt)
    res = _integrate(params, initial, control, num, c0, t_out, progress, integrator)
    series = _series(params, control, res.t, res.y, res.controller)
    if isinstance(control, Prescribed):
        c0 = control.value(0.0)
    attrs.update(c0=c0, **{f"initial_{k}": v for k, v in asdict(initial).items() if k != "c"})
    attrs.update({k: v for k, v in asdict(num).items()})
    attrs.update(integrator=integrator, n_rhs=res.n_rhs)
    if isinstance(control, Proportional):
        attrs.update(kp_schedule=control.kp.to_pairs(), heading_schedule=control.heading.to_pairs(), kp_sign=control.sign)
    if control.n_states:
        attrs.update(ki=control.ki, kd=control.kd)
    if control.feedback and control.heading_error_max != math.inf:
        attrs["heading_error_max"] = control.heading_error_max
    if isinstance(control, Waypoints):
        g = control.guidance
        assert g.start is not None  # simulate_cart started the first leg at the initial position
        attrs.update(kp_schedule=control.kp.to_pairs(), kp_sign=control.sign, waypoints=[list(w) for w in g.waypoints],
                     acceptance_radius=g.acceptance_radius, lookahead=g.lookahead, tick=control.tick,
                     waypoint_start=list(g.start),
                     stop_when_done=int(control.stop_when_done),
                     waypoints_reached=int(series["waypoint_index"][-1]) if len(res.t) else 0)
    elif isinstance(control, Prescribed):
        attrs.update(offset=control.offset, amplitude=control.amplitude, frequency=control.frequency, phase=control.phase)
    elif hasattr(control, "run_attributes"):
        attrs.update(control.run_attributes(res.controller, series))
    stop = res.stop
    if getattr(control, "guidance", None) is not None and stop.code == "end":
        n_wp = len(control.guidance.waypoints)
        ctl = res.controller
        stop = (Stop("mission_complete", ctl.t_done, total=n_wp) if ctl.done
                else Stop("time_limit", num.t_final, reached=attrs["waypoints_reached"], total=n_wp))
    return Result("cart", res.t, series, attrs, stop=stop)


@dataclass(frozen=True)
class CartCheckpoint:
    """The cart at one sample of a run, with the law's memory: what :func:`continue_cart` goes on from.

    Parameters
    ----------
    t : float
        Time of the sample (T).
    state : tuple of float
        ``(x, y, theta, p1, p2, c, c_dot)`` (lab frame; the momenta of :mod:`headway.models.cart`),
        followed by the law's own state (the PID or waypoint law's heading-error integral, rad T).
    waypoint_index : int
        Waypoint steered to (waypoint law).
    theta_d : float
        Line-of-sight heading held since the last tick (rad; waypoint law).
    waypoint_start : tuple of float or None
        Start ``(x, y)`` of the first leg (L).
    """

    t: float
    state: tuple
    waypoint_index: int = 0
    theta_d: float = math.nan
    waypoint_start: tuple | None = None


def cart_checkpoint(result: Result) -> CartCheckpoint:
    """The checkpoint a cart run's last sample is (its samples hold the whole state).

    Raises ``ValueError`` for a run without samples.

    Parameters
    ----------
    result : Result
        A cart run (or one read back from its file).

    Returns
    -------
    CartCheckpoint
    """
    s = result.series
    if not len(result.t):
        raise ValueError("the run has no sample to go on from")
    state = [float(s[k][-1]) for k in ("x", "y", "theta", "p1", "p2", "c", "c_dot")]
    if "heading_error_integral" in s:
        state.append(float(s["heading_error_integral"][-1]))
    start = result.attrs.get("waypoint_start")
    return CartCheckpoint(float(result.t[-1]), tuple(state),
                          int(s["waypoint_index"][-1]) if "waypoint_index" in s else 0,
                          float(s["theta_desired"][-1]) if "theta_desired" in s else math.nan,
                          tuple(float(v) for v in start) if isinstance(start, (list, tuple)) and start else None)


def continue_cart(params: model.CartParameters, checkpoint: CartCheckpoint, control, numerics: CartNumerics,
                  *, progress: Callable[[float, float], None] | None = None, integrator: str = "dense") -> Result:
    """Go on with a cart run from a checkpoint to ``numerics.t_final``, on the run's output grid.

    The samples are the multiples of ``output_dt`` after ``checkpoint.t`` (the first sample is the
    checkpoint itself, which for an interrupted run may lie between them); gain and setpoint steps
    and controller ticks after it are boundaries as in the run from 0, and the waypoint law goes on
    with the waypoint and heading it held. The continued run agrees with the unsplit one to the
    integrator's tolerance (its steps restart at the checkpoint). The steering law's runs cannot
    be continued (``ValueError``).

    Parameters
    ----------
    params : CartParameters
    checkpoint : CartCheckpoint
        Where to go on from (:func:`cart_checkpoint`).
    control : Proportional, PID, Gait, Waypoints, Prescribed or NoControl
        The run's law.
    numerics : CartNumerics
        The run's numerics, with the new ``t_final`` (after ``checkpoint.t``).
    progress : callable, optional
        ``progress(t, t_final)``, as for :func:`simulate_cart`.
    integrator : {"dense", "stepping"}
        As for :func:`simulate_cart`.

    Returns
    -------
    Result
        The continuation alone, with ``attrs["t_start"]``;
        :func:`~headway.simulation.continuation.join` makes the whole run.
    """
    num = numerics
    t0 = float(checkpoint.t)
    if getattr(control, "observes_state", False):
        raise ValueError(f"a run of the {control.name!r} law cannot be continued: its plan is not in the file; "
                         "rerun it to the later end time")
    if not num.t_final > t0:
        raise ValueError(f"t_final = {num.t_final:g} is not after the checkpoint's t = {t0:g}")
    ctl = None
    if isinstance(control, Waypoints):
        start = checkpoint.waypoint_start or (checkpoint.state[0], checkpoint.state[1])
        control = replace(control, guidance=control.guidance.starting_at(*start),
                          tick=control.tick or default_tick(params, control.kp(0.0)))
        ctl = control.controller()
        ctl.index, ctl.theta_d = int(checkpoint.waypoint_index), float(checkpoint.theta_d)
        ctl.log.append((t0, ctl.index, ctl.theta_d))  # held until the next tick
    grid = output_times(num.t_final, num.output_dt)
    t_out = np.concatenate([[t0], grid[grid > t0 + 1e-9 * max(1.0, abs(t0))]])
    y0 = np.asarray(checkpoint.state, dtype=float)
    if y0.size != 7 + control.n_states:
        raise ValueError(f"the checkpoint holds {y0.size} state components; the law {control.name!r} needs "
                         f"{7 + control.n_states}")
    res = _integrate(params, None, control, num, float(y0[5]), t_out, progress, integrator, y0=y0, ctl=ctl)
    series = _series(params, control, res.t, res.y, res.controller)
    attrs = {"vehicle": "cart", **params.as_dict(), "law": control.name, "t_start": t0, **asdict(num),
             "integrator": integrator, "n_rhs": res.n_rhs}
    stop = res.stop
    if isinstance(control, Waypoints):
        n_wp = len(control.guidance.waypoints)
        attrs["waypoints_reached"] = int(series["waypoint_index"][-1]) if len(res.t) else 0
        if stop.code == "end":
            stop = (Stop("mission_complete", res.controller.t_done, total=n_wp) if res.controller.done
                    else Stop("time_limit", num.t_final, reached=attrs["waypoints_reached"], total=n_wp))
    return Result("cart", res.t, series, attrs, stop=stop)


def _series(p: model.CartParameters, control, t, y, ctl: Any = None) -> dict[str, np.ndarray]:
    x, yy, th, p1, p2, c, cd = (y[:, i].copy() for i in range(7))
    extra = {"heading_error_integral": y[:, 7].copy()} if control.n_states else {}
    if isinstance(control, Prescribed):
        c = np.array([control.value(s) for s in t])
        cd = np.array([control.rate(s) for s in t])
    elif isinstance(control, NoControl):
        cd = np.zeros_like(cd)
    omega, u = model.velocities(p, p1, p2, c, cd)
    xd, yd = model.centre_of_mass_velocity(p, th, u, omega)
    if isinstance(control, Waypoints):
        idx, th_d = ctl.held(t) if len(t) else (np.zeros(0, int), np.zeros(0))
        kp = np.array([control.kp(s) for s in t])
        extra["waypoint_index"] = idx.astype(int)
        extra["cross_track_error"] = np.array([control.guidance.cross_track(int(i), a, b) for i, a, b in zip(idx, x, yy)])
    elif isinstance(control, Proportional):
        th_d = np.array([control.reference(s) for s in t])
        kp = np.array([control.kp(s) for s in t])
    elif hasattr(control, "output_series"):  # the law's own outputs (headway.control.steering)
        th_d, kp, more = control.output_series(ctl, t, y)
        extra.update(more)
    else:
        th_d = np.full_like(t, np.nan)
        kp = np.full_like(t, np.nan)
    return {
        "x": x,
        "y": yy,
        "theta": th,
        "theta_desired": th_d,
        "kp": kp,
        "u": u,
        "omega": omega,
        "c": c,
        "c_dot": cd,
        "p1": p1,
        "p2": p2,
        "speed": np.hypot(u, p.a * omega),
        "energy": model.energy(p, u, omega, c, cd),
        "constraint_residual": model.constraint_residual(p, th, xd, yd, omega),
        "lateral_momentum": model.lateral_momentum(p, omega, cd),
        **extra,
    }


def simulate_cart_unreduced(
    params: model.CartParameters,
    initial: CartInitial,
    control,
    t_out,
    *,
    rtol: float = 1e-11,
    atol: float = 1e-12,
) -> dict[str, np.ndarray]:
    """Integrate the unreduced Lagrange-d'Alembert equations (a second, independent route).

    State ``(x, y, theta, x', y', theta', c, c')`` with the accelerations and the multiplier from
    :func:`headway.models.cart_symbolic.unreduced_accelerations` (the constraint enters only
    through its time derivative, so its residual measures drift). Meant for verification: it is
    slower than :func:`simulate_cart` and has no divergence handling. Needs sympy.

    Parameters
    ----------
    params : CartParameters
    initial : CartInitial
        The start (``c`` a number, not ``"auto"``).
    control : Proportional, Prescribed or NoControl
        The law (no law with a state of its own).
    t_out : array_like
        Output times (T), increasing, from the start.
    rtol, atol : float
        DOP853 tolerances.

    Returns
    -------
    dict of str -> numpy.ndarray
        ``t``, ``x``, ``y``, ``theta``, ``u``, ``omega``, ``c``, ``c_dot`` and
        ``constraint_residual``, as in :func:`simulate_cart`.
    """
    try:
        from ..models.cart_symbolic import numeric
    except ImportError as exc:  # sympy is the optional extra of the derivation
        raise ImportError(f"simulate_cart_unreduced needs sympy (pip install 'headway[symbolic]'): {exc}") from None

    acc = numeric("unreduced")
    p = params
    par = (p.a, p.b, p.M, p.J, p.m)
    if initial.c == "auto":
        raise ValueError('initial.c = "auto" is not supported here; give the number')
    if control.n_states:
        raise ValueError("the unreduced verification integrator supports the P, prescribed and frozen laws only")
    c0, cd0 = float(initial.c), initial.c_dot
    if isinstance(control, Prescribed):
        c0, cd0 = control.value(0.0), control.rate(0.0)
    th0 = initial.theta
    xd0, yd0 = model.centre_of_mass_velocity(p, th0, initial.u, initial.omega)
    y0 = np.array([initial.x, initial.y, th0, xd0, yd0, initial.omega, c0, cd0], dtype=float)

    ctl = control.controller() if control.feedback else None

    def rhs_for(t0, y_start):
        g = ctl.gains(t0) if ctl is not None else None

        def f(t, s):
            x, y, th, xd, yd, thd, c, cd = s
            if isinstance(control, Prescribed):
                c, cd, cdd = control.value(t), control.rate(t), control.acceleration(t)
            elif g is not None:
                cdd = g.input(th, 0.0, 0.0, t)
            else:
                cd, cdd = 0.0, 0.0
            xdd, ydd, thdd, _ = acc(th, xd, yd, thd, c, cd, cdd, *par)
            return (xd, yd, thd, xdd, ydd, thdd, cd, cdd)

        return f

    t_out = np.asarray(t_out, dtype=float)
    res = integrate_segments(rhs_for, y0, t_out, control.breakpoints(0.0, float(t_out[-1])), rtol=rtol, atol=atol)
    x, y, th, xd, yd, thd, c, cd = res.y.T
    if isinstance(control, Prescribed):
        c = np.array([control.value(s) for s in res.t])
        cd = np.array([control.rate(s) for s in res.t])
    return {
        "t": res.t,
        "x": x,
        "y": y,
        "theta": th,
        "u": np.cos(th) * xd + np.sin(th) * yd,
        "omega": thd,
        "c": c,
        "c_dot": cd,
        "constraint_residual": model.constraint_residual(p, th, xd, yd, thd),
    }

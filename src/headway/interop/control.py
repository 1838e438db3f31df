"""python-control systems of the cart and the foil (the optional extra ``headway[control]``).

* :func:`cart_system`: the cart of :mod:`headway.models.cart` as a continuous-time
  ``control.NonlinearIOSystem``: states ``x, y, theta, p1, p2, c, c_dot`` (the integrators' state,
  lab frame, the nonholonomic momenta), input ``c_ddot`` (the mass's lateral acceleration, L/T^2,
  positive to the cart's left), outputs chosen from :data:`CART_OUTPUTS` (default heading, speed
  of the cart's centre of mass, offset).
* :func:`cruise_linearization`: its exact linearisation about straight cruising at forward speed
  ``u0`` with the mass centred and at rest (``c = c' = 0``), a ``control.StateSpace``; the
  derivation and the characteristic polynomials are in docs/interfaces.md.
* :func:`heading_controller`: a feedback law of :mod:`headway.control.laws` (``Proportional`` or
  ``PID``, constant gains) as a controller system for ``control.interconnect``: inputs ``theta``
  (and ``omega`` with derivative action), output the vehicle's input.
* :class:`FoilSampler`: the shedding foil as a discrete-time system whose sample is one shedding
  interval (one release, the smooth steps of :class:`~headway.simulation.foil_step.FoilStepper`,
  the removal of absorbed vortices), input the camber rate held over the sample. python-control's
  state vector has a fixed length, so the wake is kept in it up to a capacity fixed when the system
  is built (padded; docs/interfaces.md says what that does and does not allow).

Signs and units are the project's: angles in rad, counter-clockwise from the lab x axis; the laws'
``input = sign (kp (theta - theta_d) + ki int (theta - theta_d) dt + kd theta')``. python-control is
imported on the first call, so this module imports without it.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..control.laws import PID, Prescribed, Proportional
from ..models import cart as cart_model
from ..models.foil.diagnostics import centroid
from ..models.foil.dynamics import FoilState, body_velocity_of, centroid_velocity, rest_state
from ..models.foil.parameters import FoilParameters
from ..models.foil.shedding import merge_absorbed, remove_absorbed, shed
from ..simulation.foil import FoilInitial, FoilNumerics, Shedding, steps
from ..simulation.foil_step import FoilStepper

__all__ = ["CART_OUTPUTS", "FOIL_OUTPUTS", "cart_system", "cruise_state", "cruise_linearization",
           "heading_controller", "FoilSampler"]

#: Outputs :func:`cart_system` can give: the state's components, ``u`` (forward speed of the
#: cart's centre of mass, L/T), ``omega`` (heading rate theta', 1/T) and ``speed`` (speed of the
#: centre of mass, ``sqrt(u^2 + a^2 omega^2)``, L/T).
CART_OUTPUTS = cart_model.STATE_NAMES + ("u", "omega", "speed")

#: Outputs :class:`FoilSampler` can give, each at the sample's instant before its release (as
#: ``simulate_foil`` records them): ``theta`` (rad), ``camber`` (L), ``speed`` (centroid speed, L/T),
#: ``x, y`` (centroid, lab frame, L), ``omega`` (1/T), ``u, v`` (velocity of the body origin
#: ``Z = 0`` in body axes, L/T), ``n_vortices``.
FOIL_OUTPUTS = ("theta", "camber", "speed", "x", "y", "omega", "u", "v", "n_vortices")


def _control():
    """The python-control package, or an ImportError that names the extra."""
    try:
        import control
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise ImportError("headway.interop.control needs python-control: pip install 'headway[control]'") from exc
    return control


def _names(outputs, allowed, what: str) -> tuple[str, ...]:
    names = (outputs,) if isinstance(outputs, str) else tuple(outputs)
    bad = [n for n in names if n not in allowed]
    if bad or not names:
        raise ValueError(f"{what} outputs must be some of {allowed}, not {bad or names}")
    return names


# --------------------------------------------------------------------------------------------
# the cart
# --------------------------------------------------------------------------------------------


def _cart_outputs(p: cart_model.CartParameters, x, names):
    theta_dot, u = cart_model.velocities(p, x[3], x[4], x[5], x[6])
    values = dict(zip(cart_model.STATE_NAMES, x))
    values.update(u=u, omega=theta_dot, speed=math.hypot(u, p.a * theta_dot))
    return np.array([values[n] for n in names], dtype=float)


def cart_system(cart: cart_model.CartParameters | None = None, *, outputs=("theta", "speed", "c"),
                name: str = "cart"):
    """The cart with a moving mass as a continuous-time ``control.NonlinearIOSystem``.

    Parameters
    ----------
    cart : CartParameters, optional
        The cart (default: the paper's, ``a = 3, b = 2, M = 1, J = 4, m = 0.5``).
    outputs : sequence of str
        Output signals, some of :data:`CART_OUTPUTS` (default: heading ``theta`` (rad), ``speed``
        of the cart's centre of mass (L/T) and the mass's offset ``c`` (L)).
    name : str
        The system's name in an interconnection.

    Returns
    -------
    control.NonlinearIOSystem
        States ``x, y, theta, p1, p2, c, c_dot`` (:data:`headway.models.cart.STATE_NAMES`: lab
        position of the cart's centre of mass (L), heading (rad), angular momentum about the wheel
        contact (M L^2/T), forward linear momentum (M L/T), the mass's lateral offset (L, to the
        left) and its rate (L/T)); input ``c_ddot`` (L/T^2). The right-hand side is
        :func:`headway.models.cart.state_derivative`, the one every cart integrator runs; build
        initial states with :func:`headway.models.cart.state_from_velocities` or
        :func:`cruise_state`.

    Notes
    -----
    ``simulate_cart`` features that python-control's solver has no place for are not here: gain and
    setpoint steps as integration boundaries, the ``c_limit`` stop, the judicious offset
    ``c = "auto"`` (compute it with :func:`headway.judicious_offset` and start from its value).
    """
    ct = _control()
    p = cart_model.CartParameters() if cart is None else cart
    names = _names(outputs, CART_OUTPUTS, "cart")

    def update(t, x, u, params):
        return np.array(cart_model.state_derivative(p, x, float(u[0])), dtype=float)

    def output(t, x, u, params):
        return _cart_outputs(p, x, names)

    return ct.nlsys(update, output, states=list(cart_model.STATE_NAMES), inputs=["c_ddot"], outputs=list(names),
                    name=name)


def cruise_state(cart: cart_model.CartParameters | None, u0: float, heading: float = 0.0, x: float = 0.0,
                 y: float = 0.0) -> np.ndarray:
    """State ``(x, y, theta, p1, p2, c, c_dot)`` of straight cruising at forward speed ``u0`` (L/T).

    Heading ``heading`` (rad), no heading rate, the mass centred and at rest: ``p1 = 0``,
    ``p2 = (m + M) u0``. Not an equilibrium of ``x, y`` (they advance at ``u0``), but of every
    other component, which is all the linearisation needs (``x, y`` enter no right-hand side).

    Parameters
    ----------
    cart : CartParameters or None
        The cart (None: the paper's).
    u0 : float
        Forward speed of the cart's centre of mass (L/T).
    heading : float
        Heading (rad, counter-clockwise from the lab x axis).
    x, y : float
        Lab position of the cart's centre of mass (L).

    Returns
    -------
    numpy.ndarray, shape (7,)
    """
    p = cart_model.CartParameters() if cart is None else cart
    return cart_model.state_from_velocities(p, x, y, heading, u0, 0.0, 0.0, 0.0)


def cruise_linearization(cart: cart_model.CartParameters | None, u0: float, heading: float = 0.0, *,
                         outputs=("theta", "speed", "c"), name: str = "cart_linear"):
    """The cart linearised about straight cruising at speed ``u0`` with ``c = c' = 0`` (exact matrices).

    With ``A = (a+b) m + a M`` and ``B = J + m (a+b)^2 + a^2 M`` (:class:`CartParameters`), for the
    deviations of the state ``(x, y, theta, p1, p2, c, c')`` from :func:`cruise_state`::

        theta' = (p1 - m (a+b) c' + m u0 c) / B,      u = p2 / (m + M)
        p1'    = -u0 (A theta' + m c'),                p2' = 0,       c'' = input
        x'     = cos(th0) u - u0 sin(th0) theta - a sin(th0) theta'
        y'     = sin(th0) u + u0 cos(th0) theta + a cos(th0) theta'

    so that ``theta(s) / c''(s) = -m (a+b) / (s (B s + A u0))`` and the characteristic polynomial is
    ``s^6 (s + A u0 / B)`` (docs/interfaces.md derives it; the tests check it against a sympy
    Jacobian of :mod:`headway.models.cart_symbolic` and against ``control.linearize``).

    Parameters
    ----------
    cart : CartParameters or None
        The cart (None: the paper's).
    u0 : float
        Forward cruising speed of the cart's centre of mass (L/T), > 0 (the speed output is
        ``|u|``, not differentiable at rest).
    heading : float
        Heading ``th0`` of the cruise (rad); only the ``x, y`` rows depend on it.
    outputs : sequence of str
        Outputs, some of :data:`CART_OUTPUTS`, linearised (``speed`` and ``u`` both give ``p2 / (m+M)``).
    name : str
        The system's name.

    Returns
    -------
    control.StateSpace
        States, input ``c_ddot`` and outputs named as in :func:`cart_system`.
    """
    ct = _control()
    p = cart_model.CartParameters() if cart is None else cart
    if not (math.isfinite(u0) and u0 > 0):
        raise ValueError(f"u0 must be a positive forward speed, not {u0!r}")
    names = _names(outputs, CART_OUTPUTS, "cart")
    A_, B_, m, M, a = p.A, p.B, p.m, p.M, p.a
    mab = m * (p.a + p.b)
    c0, s0 = math.cos(heading), math.sin(heading)
    ix = {k: i for i, k in enumerate(cart_model.STATE_NAMES)}
    # theta' as a row over the state: (p1 - m (a+b) c' + m u0 c) / B
    w = np.zeros(7)
    w[ix["p1"]], w[ix["c"]], w[ix["c_dot"]] = 1.0 / B_, m * u0 / B_, -mab / B_
    du = np.zeros(7)
    du[ix["p2"]] = 1.0 / (m + M)
    e = np.eye(7)
    F = np.zeros((7, 7))
    F[ix["x"]] = c0 * du - u0 * s0 * e[ix["theta"]] - a * s0 * w
    F[ix["y"]] = s0 * du + u0 * c0 * e[ix["theta"]] + a * c0 * w
    F[ix["theta"]] = w
    F[ix["p1"]] = -u0 * (A_ * w + m * e[ix["c_dot"]])
    F[ix["c"]] = e[ix["c_dot"]]
    G = np.zeros((7, 1))
    G[ix["c_dot"], 0] = 1.0
    rows = {**{k: e[i] for k, i in ix.items()}, "u": du, "speed": du, "omega": w}
    H = np.array([rows[n] for n in names])
    return ct.ss(F, G, H, np.zeros((len(names), 1)), states=list(cart_model.STATE_NAMES), inputs=["c_ddot"],
                 outputs=list(names), name=name)


# --------------------------------------------------------------------------------------------
# the feedback laws
# --------------------------------------------------------------------------------------------


def heading_controller(law, *, output: str = "c_ddot", reference: str = "law", dt=0, name: str = "law"):
    """A heading feedback law of :mod:`headway.control.laws` as a python-control system.

    The law's own :class:`~headway.control.laws.Gains` compute the input, so the system is the law
    a headway driver runs: ``input = sign (kp clip(theta - theta_d, +-heading_error_max) + ki xi +
    kd omega)`` with ``xi' = theta - theta_d`` (the PID's integral, a state of the controller).

    Parameters
    ----------
    law : Proportional or PID
        Constant gain (a ``kp`` schedule with steps is refused: python-control's solvers have no
        integration boundaries at which to take them). ``Waypoints`` and ``Gait`` are not supported.
    output : str
        Name of the output: the vehicle's input, ``"c_ddot"`` (the cart, L/T^2) or
        ``"camber_rate"`` (the foil, L/T).
    reference : {"law", "input"}
        Where the desired heading ``theta_d`` comes from: the law's constant ``heading`` (the
        controller's inputs are then the measurements only), or an input ``theta_ref`` (rad; the
        law's ``heading`` is then not used), e.g. for ``control.step_response``-style experiments.
    dt : float or True
        0: continuous time. A sample time (or True): a discrete-time static law, for the foil's
        :class:`FoilSampler` (the proportional law only: without ``ki`` and ``kd``).
    name : str
        The system's name.

    Returns
    -------
    control.NonlinearIOSystem
        Inputs ``theta`` (rad), then ``omega`` (heading rate, 1/T) if ``kd``, then ``theta_ref``
        (rad) with ``reference="input"``; output ``output``; state ``heading_error_integral``
        (rad T) for a PID.
    """
    ct = _control()
    if type(law) not in (Proportional, PID):
        raise ValueError(f"heading_controller takes a Proportional or PID law, not {type(law).__name__}")
    if law.kp.breakpoints(0.0, math.inf):
        raise ValueError("the gain must be constant: python-control's solvers take no gain steps as boundaries")
    if reference not in ("law", "input"):
        raise ValueError(f"reference must be 'law' or 'input', not {reference!r}")
    if reference == "law" and law.heading.breakpoints(0.0, math.inf):
        raise ValueError("the law's heading must be constant (or use reference='input' and feed the steps)")
    if not (dt is True or (isinstance(dt, (int, float)) and not isinstance(dt, bool) and dt >= 0)):
        raise ValueError(f"dt must be 0 (continuous time), a sample time > 0 or True, not {dt!r}")
    g = law.controller().gains(0.0)
    n_states = law.n_states
    discrete = dt is True or dt > 0
    if discrete and (n_states or g.kd):
        raise ValueError("a discrete-time controller here is the proportional law only (ki = kd = 0)")
    uses_rate = bool(g.kd)
    inputs = ["theta"] + (["omega"] if uses_rate else []) + (["theta_ref"] if reference == "input" else [])
    i_ref = len(inputs) - 1

    def frozen(u) -> tuple:
        if reference == "input":  # the same law with the setpoint from the input
            return g._replace(theta_d=float(u[i_ref]))
        return g

    def law_output(t, x, u, params):
        gg = frozen(u)
        rate = float(u[1]) if uses_rate else 0.0
        xi = float(x[0]) if n_states else 0.0
        return np.array([gg.input(float(u[0]), rate, xi, t)])

    if n_states:
        def update(t, x, u, params):
            return np.array([frozen(u).state_rate(float(u[0]), t)])

        return ct.nlsys(update, law_output, states=["heading_error_integral"], inputs=inputs, outputs=[output],
                        name=name, dt=dt)
    return ct.nlsys(None, law_output, inputs=inputs, outputs=[output], name=name, dt=dt)


# --------------------------------------------------------------------------------------------
# the foil, sampled at its shedding interval
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class _CamberRamp(Prescribed):
    """The camber over one sample: ``s(t) = offset + camber_rate (t - start)`` (the held rate)."""

    start: float = 0.0
    camber_rate: float = 0.0

    def value(self, t: float) -> float:
        return self.offset + self.camber_rate * (t - self.start)

    def rate(self, t: float) -> float:
        return self.camber_rate

    def acceleration(self, t: float) -> float:
        return 0.0


_FOIL_SCALARS = ("origin_x", "origin_y", "theta", "camber", "impulse_x", "impulse_y", "angular_impulse",
                 "drag_work", "n_shed", "n_removed", "n_vortices")
_VORTEX_FIELDS = ("sigma_re", "sigma_im", "gamma", "vortex_id", "birth_t")


class FoilSampler:
    """The shedding foil sampled at its shedding interval: the update of a discrete-time system.

    One sample from ``t_k`` (a multiple of the interval) to ``t_k + interval`` is what
    ``simulate_foil`` does over the same time: a release at ``t_k`` (Kutta condition with the
    impulse-preserving jump, :func:`~headway.models.foil.shedding.shed`), then for each time step
    ``dt`` of the interval the smooth motion (:class:`~headway.simulation.foil_step.FoilStepper`,
    RK4 or RK2, ``substeps``), the removal (or merging) of the vortices that reached the body and,
    where due, the amalgamation. The input, the camber rate ``ds/dt`` (L/T), is held over the
    sample (a zero-order hold): the camber is ``s_k + u_k (t - t_k)``, exactly as for a prescribed
    camber law in ``simulate_foil``. The actuator limit ``camber_max`` is not applied to the input
    (as for ``simulate_foil``'s prescribed laws): a controller should watch the ``camber`` output.

    The whole state, the wake included, is the system's state vector, so the system is re-entrant
    (a pure function of ``(t, x, u)``). python-control's state has a fixed length: the wake is
    stored up to ``capacity`` vortices, padded with zeros beyond ``n_vortices``; a release beyond
    the capacity raises ``ValueError``. Layout (:attr:`state_names`): ``origin_x, origin_y`` (lab
    position of the body origin ``Z = 0``), ``theta``, ``camber``, ``impulse_x, impulse_y,
    angular_impulse`` (the total impulse, lab axes), ``drag_work``, ``n_shed, n_removed,
    n_vortices``, then for each slot ``sigma_re, sigma_im`` (circle-plane position), ``gamma``
    (circulation, counter-clockwise positive), ``vortex_id`` (birth index), ``birth_t`` (release
    time).

    Parameters
    ----------
    foil : FoilParameters, optional
        The foil (default: the paper's).
    shedding : Shedding, optional
        Releases, placement, removal, cores (default: a release every step). The sample is its
        ``interval`` (``None``: the time step).
    numerics : FoilNumerics, optional
        ``dt``, ``integrator``, ``substeps``, ``nodes``, ``shape_method``; ``t_final`` sets the
        default capacity. The energy budget is not supported.
    capacity : int, optional
        Vortex slots in the state (default: the releases of a run of ``numerics.t_final``, one per
        interval, plus one: no run that long can hold more).
    outputs : sequence of str
        Outputs, some of :data:`FOIL_OUTPUTS` (default ``theta, speed, camber``).

    Attributes
    ----------
    interval : float
        The sample time, the shedding interval (T).
    dt : float
        The time step (T); ``interval / dt`` steps per sample.
    model : FoilModel
        The model the steps run (:meth:`FoilParameters.model` with the numerics' and shedding's options).
    capacity : int
        Vortex slots of the state vector.
    state_names : list of str
        The state vector's component names.
    outputs : tuple of str
        The outputs.
    """

    def __init__(self, foil: FoilParameters | None = None, shedding: Shedding | None = None,
                 numerics: FoilNumerics | None = None, *, capacity: int | None = None,
                 outputs=("theta", "speed", "camber")):
        self.foil = FoilParameters() if foil is None else foil
        self.shedding = Shedding() if shedding is None else shedding
        self.numerics = FoilNumerics() if numerics is None else numerics
        num, sh = self.numerics, self.shedding
        if num.energy_budget:
            raise ValueError("the energy budget is not supported by the sampled system")
        self.dt = float(num.dt)
        self.interval = self.dt if sh.interval is None else float(sh.interval)
        self.steps_per_sample = steps("shedding.interval", self.interval, self.dt)
        amal = sh.amalgamation
        self.q_amal = steps("shedding.amalgamation.interval", amal.interval, self.dt) if amal is not None else 0
        self.rule = sh.rule()
        nu = float(sh.viscosity)
        self.core_radius = (float(sh.core_radius) if sh.core_radius is not None
                            else math.sqrt(4.0 * nu * self.interval))
        if nu > 0 and self.core_radius == 0:
            raise ValueError("a viscosity needs core_radius > 0")
        self.model = self.foil.model(nodes=num.nodes, shape_method=num.shape_method, blob=sh.blob, viscosity=nu,
                                     core_radius=self.core_radius)
        self.capacity = int(capacity) if capacity is not None else int(round(num.t_final / self.interval)) + 1
        if self.capacity < 1:
            raise ValueError(f"capacity must be >= 1, not {capacity!r}")
        self.outputs = _names(outputs, FOIL_OUTPUTS, "foil")
        self.state_names = list(_FOIL_SCALARS) + [f"{f}[{i}]" for i in range(self.capacity) for f in _VORTEX_FIELDS]

    # -- the state vector ---------------------------------------------------------------------------

    @property
    def n_states(self) -> int:
        """Length of the state vector."""
        return len(_FOIL_SCALARS) + len(_VORTEX_FIELDS) * self.capacity

    def vector(self, st: FoilState) -> np.ndarray:
        """The state vector of a :class:`FoilState` (ValueError beyond the capacity).

        Parameters
        ----------
        st : FoilState

        Returns
        -------
        numpy.ndarray, shape (n_states,)
            In the layout of :attr:`state_names`.
        """
        n = st.n_vortices
        if n > self.capacity:
            raise ValueError(f"the wake holds {n} vortices, more than the capacity {self.capacity} of the "
                             "state vector: build the FoilSampler with a larger capacity")
        births = st.births if st.births.size == n else np.full(n, np.nan)
        head = [st.x0.real, st.x0.imag, st.theta, st.camber, st.impulse.real, st.impulse.imag, st.angular_impulse,
                st.drag_work, st.n_shed, st.n_removed, n]
        slots = np.zeros((self.capacity, len(_VORTEX_FIELDS)))
        slots[:n] = np.column_stack([st.sigma.real, st.sigma.imag, st.gamma, st.ids, births])
        return np.concatenate([np.array(head, dtype=float), slots.ravel()])

    def state(self, x, t: float = 0.0) -> FoilState:
        """The :class:`FoilState` a state vector holds, at time ``t`` (T).

        Parameters
        ----------
        x : array_like, shape (n_states,)
            A state vector of this system.
        t : float
            Its time (T).

        Returns
        -------
        FoilState
        """
        x = np.asarray(x, dtype=float)
        if x.shape != (self.n_states,):
            raise ValueError(f"a state vector of this system has {self.n_states} components, not {x.shape}")
        h = dict(zip(_FOIL_SCALARS, x[:len(_FOIL_SCALARS)]))
        n = int(round(h["n_vortices"]))
        v = x[len(_FOIL_SCALARS):].reshape(self.capacity, len(_VORTEX_FIELDS))[:n]
        births = v[:, 4].copy()
        return FoilState(t=float(t), x0=complex(h["origin_x"], h["origin_y"]), theta=float(h["theta"]),
                         camber=float(h["camber"]), sigma=v[:, 0] + 1j * v[:, 1], gamma=v[:, 2].copy(),
                         ids=np.rint(v[:, 3]).astype(int), impulse=complex(h["impulse_x"], h["impulse_y"]),
                         angular_impulse=float(h["angular_impulse"]), n_shed=int(round(h["n_shed"])),
                         n_removed=int(round(h["n_removed"])), drag_work=float(h["drag_work"]),
                         births=births if not np.isnan(births).any() else np.zeros(0))

    def initial_state(self, initial: FoilInitial | None = None) -> np.ndarray:
        """The state vector of ``simulate_foil``'s start: the shape at rest just before ``t = 0``, no vortices.

        Parameters
        ----------
        initial : FoilInitial, optional
            Heading, camber and body velocity (default: at rest, heading 0, camber 0).

        Returns
        -------
        numpy.ndarray, shape (n_states,)
        """
        ini = FoilInitial() if initial is None else initial
        return self.vector(rest_state(self.model, theta=ini.theta, camber=ini.camber, u=ini.u, v=ini.v,
                                      omega=ini.omega))

    # -- the system's functions -------------------------------------------------------------------

    def _first_step(self, t: float) -> int:
        n0 = int(round(t / self.dt))
        if abs(n0 * self.dt - t) > 1e-9 * max(1.0, abs(t)) or n0 % self.steps_per_sample:
            raise ValueError(f"t = {t!r} is not a multiple of the shedding interval {self.interval!r}")
        return n0

    def advance(self, st: FoilState, camber_rate: float, n0: int) -> FoilState:
        """The state one sample on from ``st`` at step ``n0`` (``t = n0 dt``), the rate held.

        Parameters
        ----------
        st : FoilState
            The state at the sample's start.
        camber_rate : float
            The held ``ds/dt`` (L/T).
        n0 : int
            The sample's first time step.

        Returns
        -------
        FoilState
        """
        dt, sh, model = self.dt, self.shedding, self.model
        law = _CamberRamp(offset=st.camber, start=n0 * dt, camber_rate=float(camber_rate))
        stepper = FoilStepper(model, law, self.foil.camber_max, self.numerics.integrator)
        xi = np.zeros(0)
        m = self.numerics.substeps
        for n in range(n0, n0 + self.steps_per_sample):
            t_n, t_next = n * dt, (n + 1) * dt
            st = st.with_(t=t_n)
            if sh.enabled and n % self.steps_per_sample == 0:
                st, _ = shed(model, st, law.rate(t_n), self.rule, self.interval)
            edges = [t_n] + [t_n + k * dt / m for k in range(1, m)] + [t_next]
            for ta, tb in zip(edges, edges[1:]):
                st, xi = stepper.advance(st, xi, None, ta, tb)
            st = st.with_(t=t_next)
            if sh.removal == "merge":
                st, _ = merge_absorbed(model, st, sh.removal_tol)
            else:
                st, _ = remove_absorbed(st, sh.removal_tol)
            if self.q_amal and (n + 1) % self.q_amal == 0:
                assert sh.amalgamation is not None  # q_amal > 0 only with one
                st, _ = sh.amalgamation(model, st)
        return st

    def update(self, t, x, u, params=None) -> np.ndarray:
        """``x[k+1]``: the state vector one shedding interval after ``(t, x)`` under the camber rate ``u[0]``.

        Parameters
        ----------
        t : float
            Time of the sample (T), a multiple of the interval.
        x : array_like
            State vector.
        u : array_like
            ``[camber_rate]`` (L/T).
        params : dict, optional
            python-control's parameters (unused).

        Returns
        -------
        numpy.ndarray
        """
        n0 = self._first_step(float(t))
        return self.vector(self.advance(self.state(x, n0 * self.dt), float(np.ravel(u)[0]), n0))

    def output(self, t, x, u, params=None) -> np.ndarray:
        """The outputs at ``(t, x)`` with camber rate ``u[0]`` (before the release at ``t``).

        Parameters
        ----------
        t, x, u, params
            As for :meth:`update`.

        Returns
        -------
        numpy.ndarray
            The values of :attr:`outputs` (centroid ``x, y`` lab frame, L; ``u, v`` body axes, L/T;
            ``theta``, rad; ``omega``, 1/T; ``speed``, L/T; ``camber``, L).
        """
        st = self.state(x, float(t))
        rate = float(np.ravel(u)[0])
        U, Om = body_velocity_of(self.model, st.x0, st.theta, st.camber, st.sigma, st.gamma, st.impulse,
                                 st.angular_impulse, rate)
        zc = centroid(self.model, st)
        values = dict(theta=st.theta, camber=st.camber, x=zc.real, y=zc.imag, omega=Om, u=U.real, v=U.imag,
                      n_vortices=st.n_vortices,
                      speed=abs(centroid_velocity(self.model, st.camber, U, Om, rate)))
        return np.array([values[k] for k in self.outputs], dtype=float)

    def system(self, name: str = "foil"):
        """The discrete-time ``control.NonlinearIOSystem`` (sample time: the shedding interval).

        Input ``camber_rate`` (L/T), outputs :attr:`outputs`, states named after the layout
        (:class:`FoilSampler`). Simulate it with ``control.input_output_response`` on times
        ``k * interval`` from 0 (or from a multiple of the interval).

        Parameters
        ----------
        name : str
            The system's name.

        Returns
        -------
        control.NonlinearIOSystem
        """
        ct = _control()
        return ct.nlsys(self.update, self.output, states=self.state_names, inputs=["camber_rate"],
                        outputs=list(self.outputs), dt=self.interval, name=name)

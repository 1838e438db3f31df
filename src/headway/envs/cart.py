"""``headway/CartHeading-v0``: the cart with a moving mass, steered by the mass's acceleration.

The vehicle is the cart of :mod:`headway.models.cart` (the paper's Section 2): its only input is
the acceleration ``c''`` (L/T^2) of the mass along the cart's lateral axis (``c`` to the left).
Each environment step is one **control interval** ``control_interval`` (T): the action is held
over it (zero-order hold) and the reduced equations are integrated across it
(:func:`~headway.envs.cart_kernel.advance_held`, 8th-order Runge-Kutta steps, to round-off).

Spaces (float32):

* action ``[c'']``, a ``Box(-accel_max, accel_max)`` (L/T^2); actions outside it are clipped;
* observation ``[e, u, omega, c, c']``: the heading error ``e = theta - theta_d`` wrapped to
  ``[-pi, pi)`` (rad, counter-clockwise positive: ``e > 0`` means the cart points to the left of
  the requested direction ``theta_d``), the body velocities (forward speed ``u`` of the cart's
  centre of mass, L/T, and heading rate ``omega = theta'``, 1/T; the lateral velocity of the
  centre of mass is ``a omega``, so these two are all of them), and the internal shape variable,
  the mass offset ``c`` (L), with its rate ``c'`` (L/T).

Reward of a step (dimensionless with the weights' units)::

    r = progress_weight * (r_{k+1} - r_k) . d  -  heading_weight * (1 - cos e_{k+1}) * dt
        - effort_weight * c''^2 * dt

with ``r`` the lab position of the cart's centre of mass (L), ``d = (cos theta_d, sin theta_d)``
the requested direction of travel, ``dt`` the control interval (T) and ``c''`` the action (clipped
to its bound): progress along the requested direction (weight in 1/L), heading tracking (weight
in 1/T) and effort (weight in T^3/L^2).

An episode starts at rest (``u = omega = c = c' = 0`` at the origin) with a requested direction
``theta_d`` drawn uniformly from ``[-pi, pi)`` and the heading ``theta_d + delta``, ``delta``
uniform in ``[-heading_perturbation, heading_perturbation]``: those two draws, in that order, are
all of the randomness, taken from the seed of ``reset(seed=...)`` only. ``reset(options=...)``
replaces ``heading`` (``theta_d``; the initial heading is then ``heading + delta``) and any of ``x``,
``y``, ``theta``, ``u``, ``omega``, ``c``, ``c_dot`` (the initial state, as in
:class:`~headway.simulation.cart.CartInitial`, ``c`` a number) after the draws.
It **terminates** when ``|c|`` passes ``c_max`` (the end of the mass's rail) or the state is not
finite, and is **truncated** after ``t_final / control_interval`` steps.

Sampling the paper's law ``c'' = kp (theta - theta_d)`` once per interval lags it by half an
interval, and on this lightly damped cart (its damping grows with the speed, which is small) the
lag feeds energy in: the final speed of Fig. 4 comes out 2.4 times too large at ``dt = 0.5`` and
``kp = 0.25``, and diverges at ``dt = 1``. Holding the law at the heading predicted for mid-interval,
``kp (e + omega dt / 2)``, makes the held input the interval mean of the continuous law to
``O(dt^2)`` (examples/cart_p_law_env.py, 2e-5 of the Fig. 4 speed at ``dt = 1``).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ..models import cart as model
from ..validation import ParameterError, check_int, check_number
from .cart_kernel import advance_held

__all__ = ["CartTask", "CartFleet", "CartHeadingEnv", "cart_spaces", "RESET_OPTIONS", "wrap_angle"]

#: The keys ``reset(options=...)`` accepts (the initial state and the requested direction ``heading``).
RESET_OPTIONS = ("x", "y", "theta", "u", "omega", "c", "c_dot", "heading")


def wrap_angle(a):
    """``a`` wrapped to ``[-pi, pi)`` (rad); scalars or arrays.

    Parameters
    ----------
    a : float or array_like
        Angles (rad).

    Returns
    -------
    numpy.ndarray
        Same shape (0-d for a scalar).
    """
    return (np.asarray(a) + math.pi) % (2.0 * math.pi) - math.pi


@dataclass(frozen=True)
class CartTask:
    """The task of ``headway/CartHeading-v0``: interval, limits, episode and reward weights.

    Parameters
    ----------
    control_interval : float
        Time the action is held, one environment step (T), > 0.
    t_final : float
        Episode length (T); the episode is truncated after ``round(t_final / control_interval)`` steps.
    accel_max : float
        Bound of the action ``|c''| <= accel_max`` (L/T^2), > 0.
    c_max : float
        End of the mass's rail: the episode terminates when ``|c| > c_max`` (L), > 0.
    heading_perturbation : float
        Half-width of the uniform draw of the initial heading about the requested direction (rad), >= 0.
    progress_weight : float
        Weight of the progress along the requested direction (1/L).
    heading_weight : float
        Weight of ``(1 - cos e) dt``, the heading-tracking penalty (1/T).
    effort_weight : float
        Weight of ``c''^2 dt``, the effort penalty (T^3/L^2).
    substeps : int or None
        Runge-Kutta steps per interval (default: steps of at most
        :data:`~headway.envs.cart_kernel.MAX_SUBSTEP`).
    """

    control_interval: float = 1.0
    t_final: float = 3000.0
    accel_max: float = 1.0
    c_max: float = 10.0
    heading_perturbation: float = 0.3
    progress_weight: float = 1.0
    heading_weight: float = 1.0
    effort_weight: float = 0.1
    substeps: int | None = None

    def __post_init__(self):
        dt = check_number("control_interval", self.control_interval, minimum=0.0, strict=True)
        t_final = check_number("t_final", self.t_final, minimum=0.0, strict=True)
        if round(t_final / dt) < 1:
            raise ParameterError("t_final", t_final, f"must hold at least one control interval ({dt:g})")
        check_number("accel_max", self.accel_max, minimum=0.0, strict=True)
        check_number("c_max", self.c_max, minimum=0.0, strict=True)
        check_number("heading_perturbation", self.heading_perturbation, minimum=0.0)
        for name in ("progress_weight", "heading_weight", "effort_weight"):
            check_number(name, getattr(self, name))
        if self.substeps is not None:
            check_int("substeps", self.substeps, minimum=1)

    @property
    def n_steps(self) -> int:
        """Steps of a full episode."""
        return int(round(self.t_final / self.control_interval))

    @classmethod
    def build(cls, task: "CartTask | None" = None, **overrides) -> "CartTask":
        """``task`` (default :class:`CartTask`) with fields replaced by keyword; an unknown one is a ``TypeError``.

        Parameters
        ----------
        task : CartTask, optional
            The task to start from.
        **overrides
            Fields of :class:`CartTask` by name.

        Returns
        -------
        CartTask
        """
        names = {f.name for f in fields(cls)}
        unknown = sorted(set(overrides) - names)
        if unknown:
            raise TypeError(f"unknown task keyword(s) {unknown}; the fields are {sorted(names)}")
        return replace(task or cls(), **overrides)


def cart_spaces(task: CartTask) -> tuple[spaces.Box, spaces.Box]:
    """``(action_space, observation_space)`` of one cart (float32 Boxes; module docstring).

    Parameters
    ----------
    task : CartTask
        Its ``accel_max`` bounds the action.

    Returns
    -------
    action_space : gymnasium.spaces.Box
        ``[c'']`` (L/T^2), shape (1,).
    observation_space : gymnasium.spaces.Box
        ``[e, u, omega, c, c']``, shape (5,).
    """
    action = spaces.Box(-task.accel_max, task.accel_max, shape=(1,), dtype=np.float32)
    inf = np.inf
    low = np.array([-math.pi, -inf, -inf, -inf, -inf], dtype=np.float32)
    observation = spaces.Box(low, -low, dtype=np.float32)
    return action, observation


class CartFleet:
    """``n`` carts of one kind on one task: their states, resets, control intervals and rewards.

    The physics and bookkeeping that :class:`CartHeadingEnv` (``n = 1``) and
    :class:`~headway.envs.cart_vector.CartHeadingVectorEnv` share.

    Parameters
    ----------
    params : CartParameters
        The cart (shared by all).
    task : CartTask
    n : int
        Number of carts.
    parallel : bool
        Advance the carts on numba's threads.

    Attributes
    ----------
    states : ndarray, shape (n, 7)
        ``(x, y, theta, p1, p2, c, c')`` per cart (:mod:`headway.models.cart`).
    theta_d : ndarray, shape (n,)
        Requested direction of travel (rad, counter-clockwise from the lab x axis).
    steps : ndarray of int, shape (n,)
        Steps taken in the current episode.
    """

    def __init__(self, params: model.CartParameters, task: CartTask, n: int, *, parallel: bool = False):
        self.params, self.task, self.n, self.parallel = params, task, int(n), bool(parallel)
        self.par = np.tile([params.a, params.b, params.M, params.J, params.m], (self.n, 1)).astype(np.float64)
        self.states = np.zeros((self.n, 7))
        self.theta_d = np.zeros(self.n)
        self.steps = np.zeros(self.n, dtype=np.int64)
        self.last_accel = np.zeros(self.n)
        # (omega, u) of the states now, computed once per change
        self._velocities: tuple[np.ndarray, np.ndarray] | None = None

    def reset_one(self, i: int, rng: np.random.Generator, options: dict | None = None) -> None:
        """Start cart ``i`` afresh: the two draws of the module docstring from ``rng``, then ``options``.

        Parameters
        ----------
        i : int
            The cart.
        rng : numpy.random.Generator
            Source of the two draws (requested direction, heading perturbation).
        options : dict, optional
            :data:`RESET_OPTIONS` replacing the drawn or default values (``ValueError`` for others).
        """
        task = self.task
        theta_d = float(rng.uniform(-math.pi, math.pi))
        delta = float(rng.uniform(-task.heading_perturbation, task.heading_perturbation))
        opts = dict(options or {})
        unknown = sorted(set(opts) - set(RESET_OPTIONS))
        if unknown:
            raise ValueError(f"unknown reset option(s) {unknown}; allowed: {list(RESET_OPTIONS)}")
        theta_d = check_number("heading", opts.pop("heading", theta_d))
        init = dict(x=0.0, y=0.0, theta=theta_d + delta, u=0.0, omega=0.0, c=0.0, c_dot=0.0)
        for k, v in opts.items():
            init[k] = check_number(k, v)
        self.states[i] = model.state_from_velocities(self.params, init["x"], init["y"], init["theta"], init["u"],
                                                     init["omega"], init["c"], init["c_dot"])
        self.theta_d[i] = theta_d
        self.steps[i] = 0
        self.last_accel[i] = 0.0
        self._velocities = None

    def velocities(self) -> tuple[np.ndarray, np.ndarray]:
        """``(omega, u)`` per cart: heading rate (1/T) and forward speed of the centre of mass (L/T)."""
        if self._velocities is None:
            s = self.states
            self._velocities = model.velocities(self.params, s[:, 3], s[:, 4], s[:, 5], s[:, 6])
        return self._velocities

    def observations(self) -> np.ndarray:
        """``(n, 5)`` float32: ``[e, u, omega, c, c']`` per cart (module docstring)."""
        s = self.states
        omega, u = self.velocities()
        out = np.empty((self.n, 5), dtype=np.float32)
        out[:, 0] = wrap_angle(s[:, 2] - self.theta_d)
        out[:, 1], out[:, 2], out[:, 3], out[:, 4] = u, omega, s[:, 5], s[:, 6]
        return out

    def speeds(self) -> np.ndarray:
        """Speed of each cart's centre of mass, ``sqrt(u^2 + a^2 omega^2)`` (L/T)."""
        omega, u = self.velocities()
        return np.hypot(u, self.params.a * omega)

    def advance(self, accel: np.ndarray, active: np.ndarray | None = None):
        """One control interval with ``c'' = accel`` (clipped to the action bound) for the ``active`` carts.

        Parameters
        ----------
        accel : array_like, shape (n,)
            ``c''`` per cart (L/T^2).
        active : array_like of bool, shape (n,), optional
            The carts advanced (default: all).

        Returns
        -------
        reward : numpy.ndarray, shape (n,)
            The step's reward (module docstring); 0 for a cart not active or not finite.
        terminated, truncated : numpy.ndarray of bool, shape (n,)
            False for the carts not active.
        """
        task, s = self.task, self.states
        act = np.ones(self.n, dtype=bool) if active is None else np.asarray(active, dtype=bool)
        a = np.clip(np.asarray(accel, dtype=np.float64).reshape(self.n), -task.accel_max, task.accel_max)
        a = np.where(act, a, 0.0)
        before = s[:, :2].copy()
        advance_held(self.par, s, a, task.control_interval, substeps=task.substeps, active=act,
                     parallel=self.parallel)
        self._velocities = None
        dt = task.control_interval
        d = np.column_stack([np.cos(self.theta_d), np.sin(self.theta_d)])
        progress = np.sum((s[:, :2] - before) * d, axis=1)
        e = wrap_angle(s[:, 2] - self.theta_d)
        reward = (task.progress_weight * progress - task.heading_weight * (1.0 - np.cos(e)) * dt
                  - task.effort_weight * a * a * dt)
        self.steps[act] += 1
        self.last_accel[act] = a[act]
        finite = np.all(np.isfinite(s), axis=1)
        terminated = act & (~finite | (np.abs(s[:, 5]) > task.c_max))
        truncated = act & ~terminated & (self.steps >= task.n_steps)
        reward = np.where(act & finite, reward, 0.0)
        return reward, terminated, truncated

    def info(self, i: int) -> dict:
        """What one cart's ``info`` holds.

        Parameters
        ----------
        i : int
            The cart.

        Returns
        -------
        dict
            Time ``t`` (T), position ``x``, ``y`` of its centre of mass (L), ``theta`` and
            ``theta_desired`` (rad), ``speed`` (L/T) and the ``c_ddot`` last applied (L/T^2).
        """
        s = self.states[i]
        return {"t": float(self.steps[i] * self.task.control_interval), "x": float(s[0]), "y": float(s[1]),
                "theta": float(s[2]), "theta_desired": float(self.theta_d[i]), "speed": float(self.speeds()[i]),
                "c_ddot": float(self.last_accel[i])}


class CartHeadingEnv(gym.Env):
    """The cart steered by its mass's acceleration (module docstring: spaces, reward, episodes).

    Parameters
    ----------
    render_mode : {None, "rgb_array"}
        ``"rgb_array"``: :meth:`render` returns an ``(H, W, 3)`` uint8 image of the cart seen from
        above, its path and the requested direction.
    params : CartParameters, optional
        The cart (default: the paper's, ``a = 3, b = 2, M = 1, J = 4, m = 1/2``).
    task : CartTask, optional
        Interval, limits, episode length and reward weights (default :class:`CartTask`).
    **task_fields
        Any field of :class:`CartTask` by name (``control_interval = 0.5``, ...), replacing ``task``'s.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 30}

    def __init__(self, render_mode: str | None = None, params: model.CartParameters | None = None,
                 task: CartTask | None = None, **task_fields):
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be None or one of {self.metadata['render_modes']}, not {render_mode!r}")
        self.render_mode = render_mode
        self.params = params or model.CartParameters()
        self.task = CartTask.build(task, **task_fields)
        self.action_space, self.observation_space = cart_spaces(self.task)
        self.fleet = CartFleet(self.params, self.task, 1, parallel=False)
        self.trail: list[tuple[float, float]] = []

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """Start an episode (module docstring).

        Parameters
        ----------
        seed : int, optional
            Seeds the episode's draws.
        options : dict, optional
            :data:`RESET_OPTIONS` replacing the drawn or default values.

        Returns
        -------
        observation : numpy.ndarray of float32, shape (5,)
        info : dict
            As :meth:`CartFleet.info`.
        """
        super().reset(seed=seed)
        self.fleet.reset_one(0, self.np_random, options)
        self.trail = [tuple(self.fleet.states[0, :2])]
        return self.fleet.observations()[0], self.fleet.info(0)

    def step(self, action):
        """Hold ``c'' = action`` over one control interval.

        Parameters
        ----------
        action : array_like, shape (1,)
            ``c''`` (L/T^2; clipped to ``accel_max``).

        Returns
        -------
        observation : numpy.ndarray of float32, shape (5,)
        reward : float
        terminated, truncated : bool
        info : dict
        """
        a = np.asarray(action, dtype=np.float64).reshape(1)
        reward, terminated, truncated = self.fleet.advance(a)
        if self.render_mode is not None:
            self.trail.append(tuple(self.fleet.states[0, :2]))
        return (self.fleet.observations()[0], float(reward[0]), bool(terminated[0]), bool(truncated[0]),
                self.fleet.info(0))

    def render(self):
        """The frame of ``render_mode`` (``None`` without one)."""
        if self.render_mode != "rgb_array":
            return None
        from .render import draw_cart_frame

        s = self.fleet.states[0]
        return draw_cart_frame(self.params, s[0], s[1], s[2], s[5], self.fleet.theta_d[0], self.trail,
                               t=float(self.fleet.steps[0] * self.task.control_interval),
                               speed=float(self.fleet.speeds()[0]))

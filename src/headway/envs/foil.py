"""``headway/FoilSwim-v0``: the vortex-shedding Joukowski foil, steered by its camber rate.

The vehicle is the free foil of docs/foil.md (the paper's Section 3), shedding a point vortex at
its trailing edge once per **release interval** ``interval`` (T). One environment step is one
release interval: the action, the camber rate ``s'`` (L/T), is held over it; at its start a vortex
is released (Kutta condition with the impulse-preserving jump,
:func:`~headway.models.foil.shedding.shed`, with the rate just applied), then the smooth motion is
integrated in ``substeps`` RK4 steps of :class:`~headway.simulation.foil_step.FoilStepper`, each
followed by the removal of the vortices that reached the body (and the far-wake amalgamation, if
the shedding asks for it): the loop of :func:`~headway.simulation.foil.simulate_foil` with
``dt = interval / substeps``. The camber limit ``|s| <= camber_max`` of the foil is respected as
there: at the bound a rate pointing outward is replaced by 0, and the instants of reaching and
leaving the bound inside a step are located.

Spaces (float32):

* action ``[s']``, a ``Box(-rate_max, rate_max)`` (L/T); actions outside it are clipped;
* observation ``[e, u, v, omega, s, s']``: the heading error ``e = theta - theta_d`` wrapped to
  ``[-pi, pi)`` (rad, counter-clockwise positive; ``theta`` is the angle of the body axis from
  the trailing edge to the leading edge), the body velocities (``u + i v``, the velocity of the
  body origin ``Z = 0`` in body axes, L/T, and the heading rate ``omega``, 1/T), and the internal
  shape variable, the camber ``s`` (L), with the camber rate ``s'`` in force at the end of the
  step (L/T: the action, or 0 where the limit holds it). The body velocity is that of relation
  (star) under that rate; it jumps when the next action changes the rate.

Reward of a step (dimensionless with the weights' units)::

    r = progress_weight * (z_{k+1} - z_k) . d  -  heading_weight * (1 - cos e_{k+1}) * dt
        - effort_weight * s'^2 * dt

with ``z`` the lab position of the foil's centroid (L), ``d = (cos theta_d, sin theta_d)`` the
requested direction of travel, ``dt`` the release interval (T) and ``s'`` the action (clipped to
its bound; what the actuator is asked for, also where the camber limit holds the shape).

An episode starts at rest (no vortices, zero impulse) at the origin with camber 0, a requested
direction ``theta_d`` uniform in ``[-pi, pi)`` and the heading ``theta_d + delta``, ``delta``
uniform in ``[-heading_perturbation, heading_perturbation]``: those two draws, in that order, are
all of the randomness, from the seed of ``reset(seed=...)`` only. ``reset(options=...)`` replaces
``heading`` (``theta_d``; the heading is then ``heading + delta``) and any of ``theta``,
``camber``, ``u``, ``v``, ``omega`` (the body velocity just before ``t = 0`` with the shape at
rest, as in :class:`~headway.simulation.foil.FoilInitial`). It **terminates** when the state stops
being finite or the centroid speed exceeds ``max_speed``, and is **truncated** after
``t_final / interval`` steps or once the wake holds more than ``max_vortices`` vortices. Each
step costs ``O(N^2)`` in the ``N`` vortices of the wake (a release per step):
``Shedding(amalgamation=...)`` keeps ``N`` bounded on long episodes.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace
from typing import NamedTuple, cast

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ..control.laws import Gains, NoControl
from ..models.foil.diagnostics import centroid
from ..models.foil.dynamics import FoilState, body_velocity_of, centroid_velocity, lab_vortex_positions, rest_state
from ..models.foil.parameters import FoilParameters
from ..models.foil.shedding import merge_absorbed, remove_absorbed, shed
from ..simulation.foil import Shedding, steps
from ..simulation.foil_step import FoilStepper
from ..validation import ParameterError, check_int, check_number
from .cart import wrap_angle

__all__ = ["HeldRate", "FoilSwimmer", "FoilTask", "FoilSwimEnv", "RESET_OPTIONS"]

#: The keys ``reset(options=...)`` accepts.
RESET_OPTIONS = ("theta", "camber", "u", "v", "omega", "heading")


class HeldRate(NamedTuple):
    """A camber rate held over one release interval, in the shape of the frozen feedback gains
    (:class:`~headway.control.laws.Gains`) that :class:`~headway.simulation.foil_step.FoilStepper`
    reads: ``input`` returns ``rate`` (L/T) whatever the heading; no derivative action.

    Parameters
    ----------
    rate : float
        The held camber rate ``s'`` (L/T).
    kd : float
        Derivative gain (0: the stepper does not solve for the rate).
    """

    rate: float
    kd: float = 0.0

    def input(self, theta: float, theta_rate: float = 0.0, xi: float = 0.0, t: float = 0.0) -> float:
        """The held camber rate (L/T).

        Parameters
        ----------
        theta, theta_rate, xi, t : float
            Ignored (the signature of :meth:`~headway.control.laws.Gains.input`).

        Returns
        -------
        float
            ``rate``.
        """
        return self.rate


class FoilSwimmer:
    """The free foil advanced one release interval at a time under a held camber rate.

    Parameters
    ----------
    foil : FoilParameters
        The foil and its camber limit ``camber_max`` (L).
    shedding : Shedding
        Placement rule, removal, amalgamation and core model of the wake; its ``interval`` must be
        None or equal to ``interval``.
    interval : float
        Release interval (T), > 0.
    substeps : int
        RK4 steps per interval, >= 1.
    nodes : int
        Boundary nodes of the spectral quadratures.

    Attributes
    ----------
    state : FoilState
        The foil and its wake now (:class:`~headway.models.foil.dynamics.FoilState`).
    n : int
        RK steps taken since :meth:`start`.
    """

    def __init__(self, foil: FoilParameters, shedding: Shedding, interval: float, substeps: int = 1, *,
                 nodes: int = 256):
        self.foil, self.shedding = foil, shedding
        self.interval = check_number("interval", interval, minimum=0.0, strict=True)
        self.substeps = check_int("substeps", substeps, minimum=1)
        if shedding.interval is not None and abs(shedding.interval - self.interval) > 1e-12 * self.interval:
            raise ParameterError("shedding.interval", shedding.interval,
                                 f"must be None or the environment's release interval {self.interval:g}")
        self.dt = self.interval / self.substeps
        amal = shedding.amalgamation
        self.q_amal = steps("shedding.amalgamation.interval", amal.interval, self.dt) if amal is not None else 0
        nu = float(shedding.viscosity)
        core = float(shedding.core_radius) if shedding.core_radius is not None else math.sqrt(4.0 * nu * self.interval)
        if nu > 0 and core == 0:
            raise ParameterError("shedding.core_radius", 0.0, "must be > 0 with a viscosity")
        self.model = foil.model(nodes=nodes, blob=shedding.blob, viscosity=nu, core_radius=core)
        self.rule = shedding.rule()
        self.stepper = FoilStepper(self.model, NoControl(), foil.camber_max)  # the held rate comes as the gains
        self._xi = np.zeros(0)
        self.state: FoilState | None = None
        self.n = 0

    def start(self, theta: float = 0.0, camber: float = 0.0, u: float = 0.0, v: float = 0.0,
              omega: float = 0.0) -> None:
        """Start at ``t = 0`` at the origin, without vortices, with the body velocity ``(u, v, omega)``
        (body axes, L/T and 1/T) just before, the shape at rest (:func:`~headway.models.foil.dynamics.rest_state`).

        Parameters
        ----------
        theta : float
            Heading (rad, counter-clockwise).
        camber : float
            ``s`` (L), within ``camber_max``.
        u, v : float
            Velocity of ``Z = 0`` in body axes (L/T).
        omega : float
            Heading rate (1/T).
        """
        if abs(camber) > self.foil.camber_max:
            raise ParameterError("camber", camber, f"must satisfy |camber| <= camber_max = {self.foil.camber_max:g}")
        self.state = rest_state(self.model, theta=theta, camber=camber, u=u, v=v, omega=omega)
        self.n = 0

    def _now(self) -> FoilState:
        """The state now (:meth:`start` sets the first)."""
        assert self.state is not None, "start() first"
        return self.state

    @staticmethod
    def _held(rate: float) -> Gains:
        # the stepper reads of the gains only input() and kd (0: no solve for the rate), no budget
        return cast(Gains, HeldRate(float(rate)))

    def rate_in_force(self, rate: float) -> float:
        """The camber rate the foil takes for the held ``rate`` now (L/T): 0 at the bound if it points outward.

        Parameters
        ----------
        rate : float
            The held rate (L/T).

        Returns
        -------
        float
        """
        st = self._now()
        return self.stepper.state_rate(st, self._held(rate), st.t, self._xi)

    def advance(self, rate: float) -> None:
        """One release interval with ``s' = rate`` held: release, ``substeps`` RK4 steps, removals.

        Parameters
        ----------
        rate : float
            The held camber rate (L/T); limited at ``camber_max``.
        """
        g = self._held(rate)
        sh, dt = self.shedding, self.dt
        st = self._now()
        if sh.enabled:
            st, _ = shed(self.model, st, self.stepper.state_rate(st, g, st.t, self._xi), self.rule, self.interval)
        for _ in range(self.substeps):
            t0 = self.n * dt
            st, _ = self.stepper.advance(st, self._xi, g, t0, t0 + dt)
            st = st.with_(t=(self.n + 1) * dt)
            if sh.removal == "merge":
                st, _ = merge_absorbed(self.model, st, sh.removal_tol)
            else:
                st, _ = remove_absorbed(st, sh.removal_tol)
            if self.q_amal and (self.n + 1) % self.q_amal == 0:
                assert sh.amalgamation is not None  # q_amal > 0 only with one
                st, _ = sh.amalgamation(self.model, st)
            self.n += 1
        self.state = st

    def velocities(self, rate: float) -> tuple[complex, float]:
        """``(u + i v, omega)``: body-axes velocity of ``Z = 0`` (L/T) and heading rate (1/T) under ``rate``.

        Parameters
        ----------
        rate : float
            Camber rate (L/T).

        Returns
        -------
        U : complex
        omega : float
        """
        st = self._now()
        return body_velocity_of(self.model, st.x0, st.theta, st.camber, st.sigma, st.gamma, st.impulse,
                                st.angular_impulse, rate)

    def centroid(self) -> complex:
        """Lab position of the centroid (complex, L)."""
        return complex(centroid(self.model, self._now()))

    def centroid_speed(self, U: complex, omega: float, rate: float) -> float:
        """Lab speed of the centroid for body velocity ``U``, ``omega`` and camber rate ``rate`` (L/T).

        Parameters
        ----------
        U : complex
            Velocity of ``Z = 0``, body axes (L/T).
        omega : float
            Heading rate (1/T).
        rate : float
            Camber rate (L/T).

        Returns
        -------
        float
        """
        return abs(centroid_velocity(self.model, self._now().camber, U, omega, rate))


@dataclass(frozen=True)
class FoilTask:
    """The task of ``headway/FoilSwim-v0``: interval, limits, episode and reward weights.

    Parameters
    ----------
    interval : float
        Release interval, one environment step (T), > 0.
    substeps : int
        RK4 steps per interval, >= 1.
    t_final : float
        Episode length (T): truncated after ``round(t_final / interval)`` steps.
    rate_max : float
        Bound of the action ``|s'| <= rate_max`` (L/T), > 0.
    heading_perturbation : float
        Half-width of the uniform draw of the initial heading about the requested direction (rad).
    progress_weight, heading_weight, effort_weight : float
        Weights of the centroid's progress along the requested direction (1/L), of
        ``(1 - cos e) dt`` (1/T) and of ``s'^2 dt`` (T/L^2).
    max_speed : float
        Terminate when the centroid speed exceeds this (L/T).
    max_vortices : int
        Truncate when the wake holds more vortices than this.
    """

    interval: float = 0.01
    substeps: int = 1
    t_final: float = 4.0
    rate_max: float = 4.0
    heading_perturbation: float = 0.3
    progress_weight: float = 1.0
    heading_weight: float = 1.0
    effort_weight: float = 0.01
    max_speed: float = 100.0
    max_vortices: int = 5000

    def __post_init__(self):
        dt = check_number("interval", self.interval, minimum=0.0, strict=True)
        check_int("substeps", self.substeps, minimum=1)
        t_final = check_number("t_final", self.t_final, minimum=0.0, strict=True)
        if round(t_final / dt) < 1:
            raise ParameterError("t_final", t_final, f"must hold at least one release interval ({dt:g})")
        check_number("rate_max", self.rate_max, minimum=0.0, strict=True)
        check_number("heading_perturbation", self.heading_perturbation, minimum=0.0)
        for name in ("progress_weight", "heading_weight", "effort_weight"):
            check_number(name, getattr(self, name))
        check_number("max_speed", self.max_speed, minimum=0.0, strict=True)
        check_int("max_vortices", self.max_vortices, minimum=1)

    @property
    def n_steps(self) -> int:
        """Steps of a full episode."""
        return int(round(self.t_final / self.interval))

    @classmethod
    def build(cls, task: "FoilTask | None" = None, **overrides) -> "FoilTask":
        """``task`` (default :class:`FoilTask`) with fields replaced by keyword; an unknown one is a ``TypeError``.

        Parameters
        ----------
        task : FoilTask, optional
            The task to start from.
        **overrides
            Fields of :class:`FoilTask` by name.

        Returns
        -------
        FoilTask
        """
        names = {f.name for f in fields(cls)}
        unknown = sorted(set(overrides) - names)
        if unknown:
            raise TypeError(f"unknown task keyword(s) {unknown}; the fields are {sorted(names)}")
        return replace(task or cls(), **overrides)


class FoilSwimEnv(gym.Env):
    """The shedding foil steered by its camber rate (module docstring: spaces, reward, episodes).

    Parameters
    ----------
    render_mode : {None, "rgb_array"}
        ``"rgb_array"``: :meth:`render` returns an ``(H, W, 3)`` uint8 image of the foil, its
        wake and path, and the requested direction.
    foil : FoilParameters, optional
        Default: the paper's Kelly-lab foil, ``camber_max = 0.3``.
    shedding : Shedding, optional
        Default: a release every interval, convective placement, absorbed vortices deleted.
    task : FoilTask, optional
        Default :class:`FoilTask`.
    nodes : int
        Boundary nodes of the spectral quadratures.
    **task_fields
        Any field of :class:`FoilTask` by name.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 30}

    def __init__(self, render_mode: str | None = None, foil: FoilParameters | None = None,
                 shedding: Shedding | None = None, task: FoilTask | None = None, *, nodes: int = 256, **task_fields):
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be None or one of {self.metadata['render_modes']}, not {render_mode!r}")
        self.render_mode = render_mode
        self.foil = foil or FoilParameters()
        self.task = FoilTask.build(task, **task_fields)
        self.swimmer = FoilSwimmer(self.foil, shedding or Shedding(), self.task.interval, self.task.substeps,
                                   nodes=nodes)
        cmax, rmax, inf = self.foil.camber_max, self.task.rate_max, np.inf
        self.action_space = spaces.Box(-rmax, rmax, shape=(1,), dtype=np.float32)
        low = np.array([-math.pi, -inf, -inf, -inf, -cmax, -rmax], dtype=np.float32)
        high = np.array([math.pi, inf, inf, inf, cmax, rmax], dtype=np.float32)
        self.observation_space = spaces.Box(low, high, dtype=np.float32)
        self.theta_d = 0.0
        self.k = 0
        self.rate = 0.0
        self.trail: list[tuple[float, float]] = []

    def _observe(self):
        sw = self.swimmer
        st = sw.state
        U, omega = sw.velocities(self.rate)
        s = min(max(st.camber, -self.foil.camber_max), self.foil.camber_max)
        obs = np.array([wrap_angle(st.theta - self.theta_d), U.real, U.imag, omega, s, self.rate], dtype=np.float32)
        zc = sw.centroid()
        info = {"t": self.k * self.task.interval, "x": zc.real, "y": zc.imag, "theta": float(st.theta),
                "theta_desired": float(self.theta_d), "speed": sw.centroid_speed(U, omega, self.rate),
                "n_vortices": st.n_vortices, "n_removed": st.n_removed}
        return obs, info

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
        observation : numpy.ndarray of float32, shape (6,)
        info : dict
        """
        super().reset(seed=seed)
        theta_d = float(self.np_random.uniform(-math.pi, math.pi))
        delta = float(self.np_random.uniform(-self.task.heading_perturbation, self.task.heading_perturbation))
        opts = dict(options or {})
        unknown = sorted(set(opts) - set(RESET_OPTIONS))
        if unknown:
            raise ValueError(f"unknown reset option(s) {unknown}; allowed: {list(RESET_OPTIONS)}")
        self.theta_d = check_number("heading", opts.pop("heading", theta_d))
        init = dict(theta=self.theta_d + delta, camber=0.0, u=0.0, v=0.0, omega=0.0)
        init.update({k: check_number(k, v) for k, v in opts.items()})
        self.swimmer.start(**init)
        self.k, self.rate = 0, 0.0
        obs, info = self._observe()
        self.trail = [(info["x"], info["y"])]
        return obs, info

    def step(self, action):
        """Hold ``s' = action`` over one release interval.

        Parameters
        ----------
        action : array_like, shape (1,)
            ``s'`` (L/T; clipped to ``rate_max``).

        Returns
        -------
        observation : numpy.ndarray of float32, shape (6,)
        reward : float
        terminated, truncated : bool
        info : dict
            With ``error`` when the step failed (the state before it kept, reward 0, terminated).
        """
        task, sw = self.task, self.swimmer
        a = float(np.clip(np.asarray(action, dtype=np.float64).reshape(-1)[0], -task.rate_max, task.rate_max))
        z0 = sw.centroid()
        try:
            sw.advance(a)
            self.rate = sw.rate_in_force(a)
            obs, info = self._observe()
            failed = not np.all(np.isfinite(obs))
        except (FloatingPointError, OverflowError, ValueError, ZeroDivisionError, np.linalg.LinAlgError) as exc:
            obs, info = self._observe()  # the state before the failed step
            info["error"] = str(exc)
            failed = True
        self.k += 1
        info["t"] = self.k * task.interval
        dt = task.interval
        d = complex(math.cos(self.theta_d), math.sin(self.theta_d))
        progress = ((complex(info["x"], info["y"]) - z0) * d.conjugate()).real
        e = float(obs[0])
        reward = 0.0 if failed else (task.progress_weight * progress - task.heading_weight * (1.0 - math.cos(e)) * dt
                                     - task.effort_weight * a * a * dt)
        terminated = bool(failed or not info["speed"] <= task.max_speed)
        truncated = bool(not terminated and (self.k >= task.n_steps or sw.state.n_vortices > task.max_vortices))
        if self.render_mode is not None:
            self.trail.append((info["x"], info["y"]))
        return obs, float(reward), terminated, truncated, info

    def render(self):
        """The frame of ``render_mode`` (``None`` without one)."""
        if self.render_mode != "rgb_array":
            return None
        from .render import draw_foil_frame

        sw = self.swimmer
        st = sw.state
        U, omega = sw.velocities(self.rate)
        return draw_foil_frame(self.foil, st.camber, st.x0, st.theta, sw.centroid(), self.theta_d,
                               lab_vortex_positions(sw.model, st), st.gamma, self.trail,
                               t=self.k * self.task.interval, speed=sw.centroid_speed(U, omega, self.rate))

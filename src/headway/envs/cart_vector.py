"""Many carts of ``headway/CartHeading-v0`` stepped at once (``gymnasium.make_vec``).

:class:`CartHeadingVectorEnv` runs ``num_envs`` carts of :class:`~headway.envs.cart.CartHeadingEnv`
as one :class:`gymnasium.vector.VectorEnv`: one call of the compiled interval kernel
(:func:`~headway.envs.cart_kernel.advance_held`, optionally on numba's threads) advances
every cart per step, instead of one Python environment per cart. Each sub-environment is the
single environment exactly: the same spaces, reward, termination and truncation, and the same
randomness (``reset(seed=s)`` seeds sub-environment ``i`` with ``s + i``, as
:class:`gymnasium.vector.SyncVectorEnv` does; each then draws from its own generator). A finished
sub-environment is reset on the following step (``AutoresetMode.NEXT_STEP``, Gymnasium's default):
that step ignores its action and returns its first observation with reward 0.

The compiled cart batch of :mod:`headway.simulation.batch` is not used: it integrates whole runs
under its packed laws, not an interval with an arbitrary held input
(:mod:`headway.envs.cart_kernel` says more).
"""
from __future__ import annotations

import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from ..models import cart as model
from .cart import CartFleet, CartTask, cart_spaces

__all__ = ["CartHeadingVectorEnv"]


class CartHeadingVectorEnv(VectorEnv):
    """``num_envs`` carts of ``headway/CartHeading-v0`` advanced together by one compiled kernel.

    Parameters
    ----------
    num_envs : int
        Number of carts, >= 1.
    render_mode : {None, "rgb_array"}
        ``"rgb_array"``: :meth:`render` returns one frame per cart.
    params : CartParameters, optional
        The cart, shared by all (default: the paper's).
    task : CartTask, optional
        Default :class:`~headway.envs.cart.CartTask`.
    parallel : bool
        Spread the carts over numba's threads (``numba.set_num_threads`` sets how many). Off by
        default: a parallel call waits for every thread, and on the 2-core benchmark machine, shared
        with other processes, two threads were slower than one at every size up to 4096 carts
        (docs/performance.md); try it with thousands of carts on idle cores.
    max_episode_steps : int, optional
        Passed by ``gymnasium.make_vec`` when the registration names one: the task's episode
        length then is ``max_episode_steps`` intervals.
    **task_fields
        Any field of :class:`~headway.envs.cart.CartTask` by name.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 30, "autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(self, num_envs: int = 1, render_mode: str | None = None, params: model.CartParameters | None = None,
                 task: CartTask | None = None, *, parallel: bool = False, max_episode_steps: int | None = None,
                 **task_fields):
        if int(num_envs) < 1:
            raise ValueError(f"num_envs must be >= 1, got {num_envs!r}")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be None or one of {self.metadata['render_modes']}, not {render_mode!r}")
        task = CartTask.build(task, **task_fields)
        if max_episode_steps is not None:
            task = CartTask.build(task, t_final=int(max_episode_steps) * task.control_interval)
        self.num_envs = int(num_envs)
        self.render_mode = render_mode
        self.params = params or model.CartParameters()
        self.task = task
        self.single_action_space, self.single_observation_space = cart_spaces(task)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.fleet = CartFleet(self.params, task, self.num_envs, parallel=parallel)
        self._rngs: list[np.random.Generator | None] = [None] * self.num_envs
        self._autoreset = np.zeros(self.num_envs, dtype=bool)
        self._trails: list[list[tuple[float, float]]] = [[] for _ in range(self.num_envs)]

    def _seeds(self, seed) -> list:
        if seed is None:
            return [None] * self.num_envs
        if isinstance(seed, (int, np.integer)):
            return [int(seed) + i for i in range(self.num_envs)]
        seeds = list(seed)
        if len(seeds) != self.num_envs:
            raise ValueError(f"{len(seeds)} seeds for {self.num_envs} environments")
        return seeds

    def _infos(self) -> dict:
        """The single environment's info keys as arrays over carts, each with its ``_key`` mask (all set)."""
        f, n = self.fleet, self.num_envs
        s = f.states
        infos = {"t": f.steps * self.task.control_interval, "x": s[:, 0].copy(), "y": s[:, 1].copy(),
                 "theta": s[:, 2].copy(), "theta_desired": f.theta_d.copy(), "speed": f.speeds().copy(),
                 "c_ddot": f.last_accel.copy()}
        infos.update({f"_{k}": np.ones(n, dtype=bool) for k in list(infos)})
        return infos

    def reset(self, *, seed=None, options: dict | None = None):
        """Reset every cart.

        Parameters
        ----------
        seed : int, list of int, or None
            An int seeds sub-environment ``i`` with ``seed + i``; a list, one seed per cart.
        options : dict, optional
            :data:`~headway.envs.cart.RESET_OPTIONS`, the same for every cart.

        Returns
        -------
        observations : numpy.ndarray of float32, shape (num_envs, 5)
        infos : dict of str -> numpy.ndarray
            The single environment's info keys over carts, each with its ``_key`` mask.
        """
        seeds = self._seeds(seed)
        if seed is not None:
            self._np_random, self._np_random_seed = seeding.np_random(seeds[0])
        for i, s in enumerate(seeds):
            rng = self._rngs[i]
            if s is not None or rng is None:
                rng, _ = seeding.np_random(s)
                self._rngs[i] = rng
            self.fleet.reset_one(i, rng, options)
            self._trails[i] = [tuple(self.fleet.states[i, :2])]
        self._autoreset[:] = False
        return self.fleet.observations(), self._infos()

    def step(self, actions):
        """One control interval for every cart (the finished ones are reset instead).

        Parameters
        ----------
        actions : array_like, shape (num_envs,) or (num_envs, 1)
            ``c''`` per cart (L/T^2; clipped to ``accel_max``).

        Returns
        -------
        observations : numpy.ndarray of float32, shape (num_envs, 5)
        rewards : numpy.ndarray, shape (num_envs,)
            0 for a cart reset on this step.
        terminated, truncated : numpy.ndarray of bool, shape (num_envs,)
        infos : dict of str -> numpy.ndarray
        """
        f = self.fleet
        a = np.asarray(actions, dtype=np.float64).reshape(self.num_envs)
        again = self._autoreset.copy()
        reward, terminated, truncated = f.advance(a, active=~again)
        for i in np.flatnonzero(again):
            f.reset_one(int(i), self._rngs[i])
            self._trails[i] = []
        if self.render_mode is not None:
            for i in range(self.num_envs):
                self._trails[i].append(tuple(f.states[i, :2]))
        self._autoreset = terminated | truncated
        return f.observations(), reward, terminated, truncated, self._infos()

    def render(self):
        """One ``(H, W, 3)`` uint8 frame per cart (a tuple), or None without ``render_mode``."""
        if self.render_mode != "rgb_array":
            return None
        from .render import draw_cart_frame

        f = self.fleet
        speeds = f.speeds()
        return tuple(draw_cart_frame(self.params, s[0], s[1], s[2], s[5], f.theta_d[i], self._trails[i],
                                     t=float(f.steps[i] * self.task.control_interval), speed=float(speeds[i]))
                     for i, s in enumerate(f.states))

"""One smooth step of the foil: explicit Runge-Kutta between events, with the camber law and its limit.

The state between events is the packed vector ``y = [x0, theta, camber, sigma_1 .. sigma_N]``
(complex; :func:`~headway.models.foil.dynamics.state_derivative`) and the control law's own states
``xi`` (the PID integral). The camber rate comes from

* a feedback law frozen on the piece (:class:`~headway.control.laws.Gains`): ``ds/dt =
  kp clip(e) + ki xi + kd theta'``; with ``kd`` the heading rate depends on the camber rate itself
  (the body velocity of relation (star) is affine in it), and the law is solved exactly for it;
  at the actuator limit ``|s| = camber_max`` the rate is 0 while it points outward;
* a prescribed camber ``s(t)`` (its rate at every stage; the camber itself is set exactly at the
  end of the step), or a frozen shape.

With body drag (:mod:`~headway.models.foil.drag`) the total impulse is integrated with the state
(``dP/dt = F``, ``dL/dt = M + z_c x F``) and so is the drag's work; without it the impulse is a
constant of the step, as in the ideal model.

With ``budget=True`` (the opt-in energy budget, ideal model only) the actuator's work
``int P dt`` (:func:`~headway.models.foil.energy.shape_power`) is integrated with the same RK
stages as an extra stage variable, and the impulsive work of the camber limit's entry (the rate
jumps from the free rate to 0 at ``t_sat``) is booked as an event
(:func:`~headway.models.foil.energy.rate_jump_energy_change`); both are summed, over the committed
pieces only (not the trial steps of the event location), in :attr:`FoilStepper.shape_work` and
:attr:`FoilStepper.impulsive_work`.

The saturated law's rate jumps when the camber reaches its bound and has a kink when it leaves it:
:meth:`FoilStepper.advance` locates both instants inside the step (Illinois regula falsi on the RK
step) and makes them boundaries, so each piece keeps the integrator's order. Releases, removals,
controller ticks and schedule steps are the loop's business (:mod:`headway.simulation.foil`).
"""
from __future__ import annotations

import math

import numpy as np

from ..control.laws import Gains, Prescribed
from ..models.foil.drag import drag_load, has_drag
from ..models.foil.dynamics import FoilModel, FoilState, body_velocity_of, state_derivative
from ..models.foil.energy import feedback_camber_acceleration, rate_jump_energy_change, shape_power, viscous_power

__all__ = ["FoilStepper"]


class FoilStepper:
    """Advances a foil state over ``[ta, tb]`` under one control law.

    Parameters
    ----------
    model : FoilModel
    law : control law
        A feedback law (its :class:`Gains` are passed per piece), :class:`Prescribed` or
        ``NoControl``.
    camber_max : float
        Actuator limit of the feedback laws (L).
    integrator : {"rk4", "rk2"}
        Classical RK4 or the explicit midpoint rule.
    budget : bool
        Integrate the actuator's work and book the limit's impulsive work (the ideal model only:
        no body drag, point vortices); off by default.

    Attributes
    ----------
    shape_work, impulsive_work : float
        With ``budget``: the actuator's work ``int P dt`` and the impulsive work at the camber
        limit's entries summed over the committed steps so far (M L^2/T^2); the caller may reset them.
    viscous_work : float
        With ``budget`` and viscous cores: the dissipated work summed likewise (M L^2/T^2).
    splits : int
        Steps redone as two half steps because they went unstable (:meth:`rk`).
    """

    def __init__(self, model: FoilModel, law, camber_max: float, integrator: str = "rk4", budget: bool = False):
        self.model, self.law, self.camber_max, self.integrator = model, law, camber_max, integrator
        self.drag = has_drag(model)
        self.budget = bool(budget)
        if self.budget and self.drag:
            raise ValueError("the energy budget is that of the ideal model (no body drag)")
        self.shape_work = 0.0
        self.impulsive_work = 0.0
        self.viscous_work = 0.0
        self.viscous = bool(getattr(model, "viscosity", 0.0))
        self.splits = 0

    # -- the camber rate ------------------------------------------------------------------------

    def free_rate(self, g: Gains, t: float, y, xi, gamma, impulse, angular_impulse) -> float:
        """The feedback law's camber rate without the limit, at packed state ``y`` (L/T).

        Parameters
        ----------
        g : Gains
            The law frozen on the piece.
        t : float
            Time (T).
        y : numpy.ndarray of complex
            Packed state ``[x0, theta, camber, sigma_1 .. sigma_N]`` (module docstring).
        xi : numpy.ndarray
            The law's own states (the heading-error integral, rad T; empty without).
        gamma : numpy.ndarray
            Circulations of the vortices (L^2/T, counter-clockwise positive).
        impulse : complex
            Total linear impulse (lab frame, M L/T).
        angular_impulse : float
            Total angular impulse about the lab origin (M L^2/T).

        Returns
        -------
        float
            ``ds/dt`` (L/T); with ``kd`` solved exactly for the heading rate it causes.
        """
        th = float(y[1].real)
        x = float(xi[0]) if len(xi) else 0.0
        if not g.kd:
            return g.input(th, 0.0, x, t)
        camber = float(y[2].real)
        U0, om0 = body_velocity_of(self.model, y[0], th, camber, y[3:], gamma, impulse, angular_impulse, 0.0)
        d = self.model.data(camber)
        om_per_rate = -float((d.inertia_inv @ d.shape_impulse)[2])  # dOmega / d(ds/dt), relation (star)
        return g.solve_with_rate(th, x, om0, om_per_rate, t)

    def rate(self, g: Gains | None, t: float, y, xi, gamma, impulse, angular_impulse, mode: str = "sat") -> float:
        """ds/dt at packed state ``y``: ``mode`` ``"sat"`` with the limit, ``"free"`` without it,
        ``"hold"`` zero (a camber held at its bound); the last two serve the event location.

        Parameters
        ----------
        g : Gains or None
            The law frozen on the piece (None: no feedback).
        t, y, xi, gamma, impulse, angular_impulse
            As for :meth:`free_rate`.
        mode : {"sat", "free", "hold"}
            The limit's treatment.

        Returns
        -------
        float
            ``ds/dt`` (L/T): a prescribed law's rate, 0 without feedback or held.
        """
        law = self.law
        if isinstance(law, Prescribed):
            return law.rate(t)
        if g is None or mode == "hold":
            return 0.0
        r = self.free_rate(g, t, y, xi, gamma, impulse, angular_impulse)
        s = float(y[2].real)
        if mode == "sat" and ((s >= self.camber_max and r > 0) or (s <= -self.camber_max and r < 0)):
            return 0.0
        return r

    def state_rate(self, st: FoilState, g: Gains | None, t: float, xi) -> float:
        """ds/dt at a state (with the limit).

        Parameters
        ----------
        st : FoilState
        g : Gains or None
            The law frozen on the piece.
        t : float
            Time (T).
        xi : numpy.ndarray
            The law's own states.

        Returns
        -------
        float
            ``ds/dt`` (L/T).
        """
        return self.rate(g, t, pack(st), xi, st.gamma, st.impulse, st.angular_impulse)

    def power(self, g: Gains | None, t: float, y, xi, gamma, impulse, angular_impulse, sdot: float,
              st: FoilState) -> float:
        """The actuator's power at packed state ``y`` with camber rate ``sdot`` (0 when the rate is 0).

        Parameters
        ----------
        g : Gains or None
            The law frozen on the piece (needed for a feedback law).
        t, y, xi, gamma, impulse, angular_impulse
            As for :meth:`free_rate`.
        sdot : float
            Camber rate (L/T).
        st : FoilState
            The state the packed vector belongs to (its wake and memory).

        Returns
        -------
        float
            Power the actuator delivers (M L^2/T^3; :func:`~headway.models.foil.energy.shape_power`).
        """
        if sdot == 0.0:
            return 0.0
        x = unpack(st, y, t, float(y[2].real)).with_(impulse=impulse, angular_impulse=angular_impulse)
        law = self.law
        if isinstance(law, Prescribed):
            acc = law.acceleration(t)
        else:
            assert g is not None, "a feedback law's piece has gains (without, the rate is 0)"
            th = float(y[1].real)
            e = th - g.reference(t)
            ref_rate = (g.wave_amplitude * g.wave_frequency * math.cos(g.wave_frequency * t + g.wave_phase)
                        if g.wave_amplitude else 0.0)
            acc = feedback_camber_acceleration(self.model, x, sdot, g.kp, ki=g.ki, kd=g.kd, heading_error=e,
                                               reference_rate=ref_rate, clipped=abs(e) > g.e_max)
        return shape_power(self.model, x, sdot, acc)

    # -- the Runge-Kutta step ---------------------------------------------------------------------

    def rk(self, st: FoilState, xi, g: Gains | None, ta: float, tb: float, mode: str = "sat", work: bool = False,
           _depth: int = 0):
        """One RK step from ``ta`` to ``tb``.

        With ``work`` (and ``budget``) the actuator's work over the step is added to
        :attr:`shape_work` (integrated with the same stages). A step in which a vortex jumps by
        more than :data:`MAX_VORTEX_JUMP` (circle-plane units) or the state stops being finite is
        redone as two half steps, recursively up to :data:`MAX_SPLITS` times (counted in
        :attr:`splits`): two point vortices that come close inside a step make RK4 unstable
        (velocities ``Gamma / (2 pi d)``). A step without such a jump is the plain RK step.

        Parameters
        ----------
        st : FoilState
            State at ``ta``.
        xi : numpy.ndarray
            The law's own states at ``ta``.
        g : Gains or None
            The law frozen on the piece.
        ta, tb : float
            The step (T).
        mode : {"sat", "free", "hold"}
            As for :meth:`rate`.
        work : bool
            Book the actuator's (and viscous) work of this step.

        Returns
        -------
        y : numpy.ndarray of complex
            Packed state at ``tb``.
        xi : numpy.ndarray
            The law's states at ``tb``.
        aux : numpy.ndarray or None
            With drag, the impulse, angular impulse and drag work ``[P, L, W]`` at ``tb``; else None.
        """
        h = tb - ta
        model, gamma = self.model, st.gamma
        y = y0 = pack(st)
        xi0 = xi
        n_xi = len(xi)
        drag = self.drag
        energy = bool(work and self.budget and not drag)

        def f(t, yy, xx, aa):
            P, L = (aa[0], aa[1].real) if drag else (st.impulse, st.angular_impulse)
            sdot = self.rate(g, t, yy, xx, gamma, P, L, mode)
            dy, r = state_derivative(model, t, yy, gamma, P, L, lambda *_: sdot, births=st.births)
            dxi = np.array([g.state_rate(float(yy[1].real), t)]) if n_xi else xx
            if drag:  # the impulse balances the drag: dP/dt = F, dL/dt = M + z_c x F
                load = drag_load(model, yy[0], float(yy[1].real), float(yy[2].real), r.U, r.Omega, sdot)
                return dy, dxi, np.array([load.force, load.torque, load.power], dtype=complex)
            if energy:
                x = unpack(st, yy, t, float(yy[2].real))
                return dy, dxi, np.array([self.power(g, t, yy, xx, gamma, P, L, sdot, st),
                                          viscous_power(model, x) if self.viscous else 0.0], dtype=complex)
            return dy, dxi, aa

        a = (np.array([st.impulse, st.angular_impulse, st.drag_work], dtype=complex) if drag else
             np.zeros(2, dtype=complex) if energy else None)
        if self.integrator == "rk4":
            k1, l1, m1 = f(ta, y, xi, a)
            k2, l2, m2 = f(ta + h / 2, y + h / 2 * k1, xi + h / 2 * l1, _axpy(a, h / 2, m1))
            k3, l3, m3 = f(ta + h / 2, y + h / 2 * k2, xi + h / 2 * l2, _axpy(a, h / 2, m2))
            k4, l4, m4 = f(tb, y + h * k3, xi + h * l3, _axpy(a, h, m3))
            y = y + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
            xi = xi + h / 6 * (l1 + 2 * l2 + 2 * l3 + l4) if n_xi else xi
            a = a + h / 6 * (m1 + 2 * m2 + 2 * m3 + m4) if drag or energy else None
        else:
            k1, l1, m1 = f(ta, y, xi, a)
            k2, l2, m2 = f(ta + h / 2, y + h / 2 * k1, xi + h / 2 * l1, _axpy(a, h / 2, m1))
            y = y + h * k2
            xi = xi + h * l2 if n_xi else xi
            a = a + h * m2 if drag or energy else None
        if _depth < MAX_SPLITS and _implausible(y0, y):
            self.splits += 1
            tm = 0.5 * (ta + tb)
            y1, x1, a1 = self.rk(st, xi0, g, ta, tm, mode, work, _depth + 1)
            return self.rk(unpack(st, y1, tm, float(y1[2].real), a1), x1, g, tm, tb, mode, work, _depth + 1)
        if not np.all(np.isfinite(y)):
            raise FloatingPointError(f"non-finite state after the step to t = {tb:.6g}")
        if energy:
            assert a is not None  # the stage variables of the budget
            self.shape_work += float(a[0].real)
            self.viscous_work += float(a[1].real)
            a = None
        return y, xi, a

    # -- a step with the saturation events --------------------------------------------------------

    def advance(self, st: FoilState, xi, g: Gains | None, ta: float, tb: float):
        """``(state, xi)`` advanced from ``ta`` to ``tb``, the limit's events located inside.

        Parameters
        ----------
        st : FoilState
            State at ``ta``.
        xi : numpy.ndarray
            The law's own states at ``ta``.
        g : Gains or None
            The law frozen on the piece (None: prescribed or frozen shape).
        ta, tb : float
            The step (T).

        Returns
        -------
        state : FoilState
            At ``tb``.
        xi : numpy.ndarray
            The law's states at ``tb``.
        """
        law, cmax = self.law, self.camber_max
        if isinstance(law, Prescribed):
            y, xi, a = self.rk(st, xi, g, ta, tb, work=True)
            return unpack(st, y, tb, law.value(tb), a), xi  # the camber itself is exact
        if g is None:
            y, xi, a = self.rk(st, xi, g, ta, tb, work=True)
            return unpack(st, y, tb, st.camber, a), xi

        def free_at(s: FoilState, x) -> float:
            return self.free_rate(g, ta, pack(s), x, s.gamma, s.impulse, s.angular_impulse)

        if abs(st.camber) >= cmax:
            bound = math.copysign(cmax, st.camber)
            st = st.with_(camber=bound)
            if free_at(st, xi) * bound > 0:  # held at the bound
                w0, v0 = self.shape_work, self.viscous_work
                y, x1, a = self.rk(st, xi, g, ta, tb, "hold", work=True)
                held = unpack(st, y, tb, bound, a)
                g_hi = free_at(held, x1) * bound
                if g_hi > 0:
                    return held, x1
                self.shape_work, self.viscous_work = w0, v0  # a trial: the camber leaves the bound inside

                def leave(t):
                    yy, xx, aa = self.rk(st, xi, g, ta, t, "hold")
                    return free_at(unpack(st, yy, t, bound, aa), xx) * bound

                t_ex = _locate(leave, ta, tb, free_at(st, xi) * bound, g_hi, cmax)
                if not ta < t_ex < tb:
                    y, x1, a = self.rk(st, xi, g, ta, tb, "hold", work=True)
                    return unpack(st, y, tb, bound, a), x1
                y, xi, a = self.rk(st, xi, g, ta, t_ex, "hold", work=True)
                st = unpack(st, y, t_ex, bound, a)
                ta = t_ex
        w0, v0 = self.shape_work, self.viscous_work
        y, x1, a = self.rk(st, xi, g, ta, tb, "free", work=True)
        s_new = float(y[2].real)
        if abs(s_new) <= cmax:
            return unpack(st, y, tb, s_new, a), x1
        self.shape_work, self.viscous_work = w0, v0  # a trial step: the step is split at the limit below
        bound = math.copysign(cmax, s_new)
        t_sat = _locate(lambda t: float(self.rk(st, xi, g, ta, t, "free")[0][2].real) - bound, ta, tb,
                        st.camber - bound, s_new - bound, cmax)
        if not ta < t_sat < tb:
            y, x1, a = self.rk(st, xi, g, ta, tb, work=True)
            end = unpack(st, y, tb, min(max(s_new, -cmax), cmax), a)
            if self.budget:  # the limit reached at tb itself: the jump to the held rate
                r_free = self.free_rate(g, tb, pack(end), x1, end.gamma, end.impulse, end.angular_impulse)
                r_sat = self.rate(g, tb, pack(end), x1, end.gamma, end.impulse, end.angular_impulse)
                if r_sat != r_free:
                    self.impulsive_work += rate_jump_energy_change(self.model, end, r_free, r_sat)
            return end, x1
        y, xi, a = self.rk(st, xi, g, ta, t_sat, "free", work=True)
        st1 = unpack(st, y, t_sat, bound, a)
        if self.budget:  # the rate jumps from the free rate to 0: the actuator's impulsive work
            r_free = self.free_rate(g, t_sat, pack(st1), xi, st1.gamma, st1.impulse, st1.angular_impulse)
            self.impulsive_work += rate_jump_energy_change(self.model, st1, r_free, 0.0)
        y, xi, a = self.rk(st1, xi, g, t_sat, tb, "hold", work=True)
        return unpack(st1, y, tb, bound, a), xi


#: Largest circle-plane displacement of a vortex in one RK step (the body is the unit circle)
#: before the step is split in two: ten to a hundred times what a vortex moves in a step of a
#: run that resolves its wake (speed times dt), far below the jumps of an unstable step.
MAX_VORTEX_JUMP = 0.5
#: Halvings of one step at most (2**8 pieces).
MAX_SPLITS = 8


def _implausible(y0: np.ndarray, y: np.ndarray) -> bool:
    """Whether an RK step from ``y0`` to ``y`` went unstable: a non-finite state, or a vortex that
    jumped by more than :data:`MAX_VORTEX_JUMP`."""
    if not np.all(np.isfinite(y)):
        return True
    return y.size > 3 and float(np.max(np.abs(y[3:] - y0[3:]))) > MAX_VORTEX_JUMP


def _axpy(a, h, m):
    """``a + h m`` for the auxiliary states (``None`` without drag)."""
    return None if a is None else a + h * m


def pack(st: FoilState) -> np.ndarray:
    """The packed vector ``[x0, theta, camber, sigma...]`` of a state (complex)."""
    return np.concatenate([[st.x0, st.theta, st.camber], st.sigma]).astype(complex)


def unpack(st: FoilState, y: np.ndarray, t: float, camber: float, aux=None) -> FoilState:
    """``st`` with the packed vector ``y`` at time ``t``, the given camber and, with drag, the
    impulse and drag work ``aux = [P, L, W]``."""
    if aux is None:
        return st.with_(t=t, x0=complex(y[0]), theta=float(y[1].real), camber=camber, sigma=y[3:].copy())
    return st.with_(t=t, x0=complex(y[0]), theta=float(y[1].real), camber=camber, sigma=y[3:].copy(),
                    impulse=complex(aux[0]), angular_impulse=float(aux[1].real), drag_work=float(aux[2].real))


def _locate(g, lo: float, hi: float, g_lo: float, g_hi: float, scale: float) -> float:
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
        if abs(gm) <= 1e-15 * max(1.0, scale):
            return mid
    return mid

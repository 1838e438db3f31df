"""Symbolic derivation of the cart with a laterally moving mass (the source of truth).

Everything here is derived with sympy from the Lagrangian and the constraint of the paper's
Section 2.1; nothing is transcribed from the printed equations (2). The run-time equations in
:mod:`headway.models.cart` are tested against these expressions.

Configuration ``q = (x, y, theta, c)``. ``(x, y)`` is the cart's centre of mass in the lab frame,
``theta`` the counter-clockwise angle from the lab x axis to the cart's longitudinal axis, ``c`` the
lateral (leftward) offset of the mass ``m``, which sits at body coordinates ``(b, c)``. The wheel
contact is a distance ``a`` behind the centre of mass, so the constraint one-form is

    omega = -sin(theta) dx + cos(theta) dy - a dtheta.

Kinetic energy (the Lagrangian; there is no potential energy in the plane)::

    L = M/2 (x'^2 + y'^2) + J/2 theta'^2 + m/2 (x_m'^2 + y_m'^2),
    x_m = x + b cos(theta) - c sin(theta),   y_m = y + c cos(theta) + b sin(theta).

``c(t)`` is a prescribed (or feedback-driven) input: the Lagrange-d'Alembert equations are
written for ``(x, y, theta)`` only, with a multiplier ``lam`` for the constraint force.

Functions return sympy expressions (cached) or lambdified numeric functions.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import sympy as sp

__all__ = [
    "CartSymbols",
    "symbols",
    "lagrangian",
    "constraint_form",
    "unreduced_accelerations",
    "nonholonomic_momentum",
    "momentum_equations",
    "velocities_from_momentum",
    "reduced_accelerations",
    "printed_equation_2",
    "numeric",
]


@dataclass(frozen=True)
class CartSymbols:
    """Sympy symbols used throughout the derivation.

    Parameters
    ----------
    t : sympy.Symbol
        Time.
    a, b, M, J, m : sympy.Symbol
        The parameters of :class:`~headway.models.cart.CartParameters`.
    x, y, th, c : sympy.Symbol
        The configuration: lab position of the cart's centre of mass, heading, the mass's offset.
    xd, yd, thd, cd, cdd : sympy.Symbol
        The velocities ``x', y', theta', c'`` and the input ``c''``.
    u, p1, p2 : sympy.Symbol
        The reduced variables: forward speed and the nonholonomic momenta.
    """

    t: sp.Symbol
    a: sp.Symbol
    b: sp.Symbol
    M: sp.Symbol
    J: sp.Symbol
    m: sp.Symbol
    # configuration and velocities as plain symbols (for evaluated expressions)
    x: sp.Symbol
    y: sp.Symbol
    th: sp.Symbol
    c: sp.Symbol
    xd: sp.Symbol
    yd: sp.Symbol
    thd: sp.Symbol
    cd: sp.Symbol
    cdd: sp.Symbol
    # reduced variables
    u: sp.Symbol
    p1: sp.Symbol
    p2: sp.Symbol


@lru_cache(maxsize=None)
def symbols() -> CartSymbols:
    """The symbols of the derivation (parameters real; M, J, m nonnegative)."""
    t = sp.Symbol("t", real=True)
    a, b = sp.symbols("a b", real=True)
    M, J, m = sp.symbols("M J m", positive=True)
    x, y, th, c = sp.symbols("x y theta c", real=True)
    xd, yd, thd, cd, cdd = sp.symbols("xdot ydot thetadot cdot cddot", real=True)
    u, p1, p2 = sp.symbols("u p1 p2", real=True)
    return CartSymbols(t, a, b, M, J, m, x, y, th, c, xd, yd, thd, cd, cdd, u, p1, p2)


def _position_velocity_subs(s: CartSymbols):
    """Functions of time for q and the substitution back to plain symbols."""
    X, Y, TH, C = (sp.Function(n)(s.t) for n in ("X", "Y", "TH", "C"))
    to_plain = {
        X.diff(s.t, 2): sp.Symbol("xddot"),
        Y.diff(s.t, 2): sp.Symbol("yddot"),
        TH.diff(s.t, 2): sp.Symbol("thetaddot"),
        C.diff(s.t, 2): s.cdd,
        X.diff(s.t): s.xd,
        Y.diff(s.t): s.yd,
        TH.diff(s.t): s.thd,
        C.diff(s.t): s.cd,
    }
    to_plain_pos = {X: s.x, Y: s.y, TH: s.th, C: s.c}
    return (X, Y, TH, C), to_plain, to_plain_pos


def _plain(expr, to_plain, to_plain_pos):
    return expr.subs(to_plain).subs(to_plain_pos)


@lru_cache(maxsize=None)
def lagrangian() -> sp.Expr:
    """The kinetic energy L(q, q') in plain symbols (x, y, theta, c, xdot, ...)."""
    s = symbols()
    (X, Y, TH, C), to_plain, to_pos = _position_velocity_subs(s)
    xm = X + s.b * sp.cos(TH) - C * sp.sin(TH)
    ym = Y + C * sp.cos(TH) + s.b * sp.sin(TH)
    L = (
        s.M / 2 * (X.diff(s.t) ** 2 + Y.diff(s.t) ** 2)
        + s.J / 2 * TH.diff(s.t) ** 2
        + s.m / 2 * (xm.diff(s.t) ** 2 + ym.diff(s.t) ** 2)
    )
    return sp.expand(_plain(L, to_plain, to_pos))


@lru_cache(maxsize=None)
def constraint_form() -> tuple[sp.Expr, sp.Expr, sp.Expr]:
    """Coefficients (omega_x, omega_y, omega_theta) of the constraint one-form (1)."""
    s = symbols()
    return (-sp.sin(s.th), sp.cos(s.th), -s.a)


def _lagrange_dalembert_residuals():
    """The three Lagrange-d'Alembert equations E_i = d/dt dL/dq'^i - dL/dq^i - lam omega_i.

    Returned in plain symbols with the second derivatives as symbols ``xddot``, ``yddot``,
    ``thetaddot`` and ``cddot``; ``lam`` is the multiplier (the lateral wheel force).
    """
    s = symbols()
    (X, Y, TH, C), to_plain, to_pos = _position_velocity_subs(s)
    to_fn = {s.x: X, s.y: Y, s.th: TH, s.c: C}
    to_fn_vel = {s.xd: X.diff(s.t), s.yd: Y.diff(s.t), s.thd: TH.diff(s.t), s.cd: C.diff(s.t)}
    L_fn = lagrangian().subs(to_fn_vel).subs(to_fn)
    lam = sp.Symbol("lam", real=True)
    om = [w.subs(to_fn) for w in constraint_form()]
    eqs = []
    for q, w in zip((X, Y, TH), om):
        lhs = sp.diff(sp.diff(L_fn, q.diff(s.t)), s.t) - sp.diff(L_fn, q)
        eqs.append(_plain(sp.expand(lhs - lam * w), to_plain, to_pos))
    cons = sum(w * q.diff(s.t) for w, q in zip(om, (X, Y, TH)))
    cons_rate = _plain(sp.expand(sp.diff(cons, s.t)), to_plain, to_pos)
    return eqs, cons_rate, lam


@lru_cache(maxsize=None)
def unreduced_accelerations() -> dict[str, sp.Expr]:
    """Lagrange-d'Alembert equations solved for (x'', y'', theta'', lam).

    Equations: d/dt dL/dq'^i - dL/dq^i = lam * omega_i for q^i in (x, y, theta), together with the
    differentiated constraint d/dt(omega(q')) = 0 (so the constraint holds if it holds
    initially). ``c``, ``c'``, ``c''`` are inputs. Returns a dict with keys ``xddot``, ``yddot``,
    ``thetaddot``, ``lam`` (the constraint force, lateral, positive to the cart's left). The
    expressions are left unsimplified: they are meant for numerical evaluation.
    """
    eqs, cons_rate, lam = _lagrange_dalembert_residuals()
    unknowns = [sp.Symbol("xddot"), sp.Symbol("yddot"), sp.Symbol("thetaddot"), lam]
    system = eqs + [cons_rate]
    A = sp.Matrix([[sp.diff(e, v) for v in unknowns] for e in system])
    rhs = -sp.Matrix([e.subs({v: 0 for v in unknowns}) for e in system])
    sol = A.LUsolve(rhs)
    return dict(zip(("xddot", "yddot", "thetaddot", "lam"), list(sol)))


@lru_cache(maxsize=None)
def reduced_accelerations() -> dict[str, sp.Expr]:
    """(u', theta'', lam) from the Lagrange-d'Alembert equations with the constraint solved.

    The constrained motion is parameterised by the forward speed u and theta':
    x' = u cos(theta) - a theta' sin(theta), y' = u sin(theta) + a theta' cos(theta), and
    x'', y'' are their time derivatives. The three equations are projected on the body axes
    (forward, lateral) and the rotation axis, which removes theta, and solved.
    """
    s = symbols()
    eqs, _, lam = _lagrange_dalembert_residuals()
    ud, thdd = sp.symbols("udot thetaddot_r", real=True)
    cth, sth = sp.cos(s.th), sp.sin(s.th)
    sub = {
        sp.Symbol("xddot"): ud * cth - s.u * s.thd * sth - s.a * thdd * sth - s.a * s.thd**2 * cth,
        sp.Symbol("yddot"): ud * sth + s.u * s.thd * cth + s.a * thdd * cth - s.a * s.thd**2 * sth,
        sp.Symbol("thetaddot"): thdd,
        **_constrained_velocity_subs(),
    }
    ex, ey, eth = (e.subs(sub) for e in eqs)
    forward = sp.trigsimp(sp.expand(cth * ex + sth * ey))
    lateral = sp.trigsimp(sp.expand(-sth * ex + cth * ey))
    rotation = sp.trigsimp(sp.expand(eth))
    sol = sp.solve([forward, lateral, rotation], [ud, thdd, lam], dict=True)[0]
    return {"udot": sp.factor(sol[ud]), "thetaddot": sp.factor(sol[thdd]), "lam": sp.factor(sol[lam])}


def _vector_fields():
    """The two fields spanning D_q (paper, Section 2.1), components (x, y, theta)."""
    s = symbols()
    xi1 = (-s.a * sp.sin(s.th), s.a * sp.cos(s.th), sp.Integer(1))
    xi2 = (sp.cos(s.th), sp.sin(s.th), sp.Integer(0))
    return xi1, xi2


def _constrained_velocity_subs():
    """x', y' in terms of the forward speed u and theta' (the constraint solved)."""
    s = symbols()
    return {
        s.xd: s.u * sp.cos(s.th) - s.a * s.thd * sp.sin(s.th),
        s.yd: s.u * sp.sin(s.th) + s.a * s.thd * sp.cos(s.th),
    }


@lru_cache(maxsize=None)
def nonholonomic_momentum(constrained: bool = True) -> tuple[sp.Expr, sp.Expr]:
    """(p1, p2): the Legendre transform paired with the two fields of D_q.

    p1 is the angular momentum about the wheel contact, p2 the forward linear momentum.

    Parameters
    ----------
    constrained : bool
        The velocities satisfy the constraint and the result is in (u, theta', c, c'); otherwise
        in (x', y', theta', c, c') as printed in the paper.

    Returns
    -------
    p1, p2 : sympy.Expr
    """
    s = symbols()
    L = lagrangian()
    grad = [sp.diff(L, v) for v in (s.xd, s.yd, s.thd)]
    out = []
    for xi in _vector_fields():
        p = sum(g * x for g, x in zip(grad, xi))
        if constrained:
            p = p.subs(_constrained_velocity_subs())
        out.append(sp.simplify(sp.expand(p)))
    return tuple(out)


@lru_cache(maxsize=None)
def velocities_from_momentum() -> tuple[sp.Expr, sp.Expr]:
    """(theta', u) solved from (p1, p2) and (c, c'): the reconstruction's velocity map."""
    s = symbols()
    P1, P2 = nonholonomic_momentum(True)
    sol = sp.solve([P1 - s.p1, P2 - s.p2], [s.thd, s.u], dict=True)[0]
    return sp.simplify(sol[s.thd]), sp.simplify(sol[s.u])


@lru_cache(maxsize=None)
def momentum_equations() -> tuple[sp.Expr, sp.Expr]:
    """(p1', p2') as functions of (p1, p2, c, c'), derived from the Lagrange-d'Alembert equations.

    p_i(u, theta', c, c') of :func:`nonholonomic_momentum` is differentiated along constrained
    solutions (chain rule with u' and theta'' of :func:`reduced_accelerations`), the result is
    checked to be free of c'' (the input acceleration does not enter), and the velocities are
    replaced by :func:`velocities_from_momentum`.
    """
    s = symbols()
    acc = reduced_accelerations()
    out = []
    for p in nonholonomic_momentum(True):
        dp = (
            sp.diff(p, s.u) * acc["udot"]
            + sp.diff(p, s.thd) * acc["thetaddot"]
            + sp.diff(p, s.c) * s.cd
            + sp.diff(p, s.cd) * s.cdd
        )
        dp = sp.factor(sp.cancel(dp))
        if dp.has(s.cdd):
            raise AssertionError("c'' must not enter the momentum equation")
        out.append(dp)
    thd_p, u_p = velocities_from_momentum()
    return tuple(sp.factor(sp.cancel(dp.subs({s.thd: thd_p, s.u: u_p}))) for dp in out)


def printed_equation_2(corrected: bool = False) -> tuple[sp.Expr, sp.Expr]:
    """The paper's printed equations (2) for (p1', p2'), transcribed for comparison only.

    ``c'`` is the plain symbol ``cdot``.

    Parameters
    ----------
    corrected : bool
        Apply the three errata: B = J + m (a+b)^2 + a^2 M (the factor m is missing in print), the
        denominator G is Delta^2 rather than G^2 = Delta^4, and the sign of p2' is reversed.

    Returns
    -------
    p1_dot, p2_dot : sympy.Expr
        In the symbols of :func:`symbols` (p1, p2, c, cdot and the parameters).
    """
    s = symbols()
    a, b, M, J, m, c, cd, p1, p2 = s.a, s.b, s.M, s.J, s.m, s.c, s.cd, s.p1, s.p2
    A = b * m + a * m + a * M
    B = J + m * (a + b) ** 2 + a**2 * M if corrected else J + (a + b) ** 2 + a**2 * M
    C = A * (B * p2 + m * c * (p1 + p2 * c - (a + b) * m * cd))
    D = -m * p2 * c + (m + M) * (-p1 + (a + b) * m * cd)
    E = m * (B * (m + M) + m * M * c**2)
    F = cd * (-B * p2 + m * c * (-p1 - p2 * c + (a + b) * m * cd))
    G = (B * (m + M) + m * M * c**2) ** 2
    H = (m + M) * A * p1 + m * A * p2 * c + m * ((m + M) * (J - a * b * M) + m * M * c**2) * cd
    I = -m * p2 * c + (m + M) * (-p1 + (a + b) * m * cd)
    if corrected:
        denominator = B * (m + M) + m * M * c**2
        return (C * D + E * F) / denominator**2, -H * I / denominator**2
    return (C * D + E * F) / G**2, H * I / G**2


@lru_cache(maxsize=None)
def numeric(name: str):
    """A lambdified numeric function of a derived expression.

    Parameters
    ----------
    name : {"momentum", "velocities", "unreduced"}
        Which expression.

    Returns
    -------
    callable
        ``"momentum"``: f(p1, p2, c, cd, a, b, M, J, m) -> (p1', p2');
        ``"velocities"``: f(p1, p2, c, cd, a, b, M, J, m) -> (theta', u);
        ``"unreduced"``: f(theta, xd, yd, thd, c, cd, cdd, a, b, M, J, m) -> (x'', y'', theta'', lam).
    """
    s = symbols()
    par = (s.a, s.b, s.M, s.J, s.m)
    if name == "momentum":
        return sp.lambdify((s.p1, s.p2, s.c, s.cd) + par, momentum_equations(), "math")
    if name == "velocities":
        return sp.lambdify((s.p1, s.p2, s.c, s.cd) + par, velocities_from_momentum(), "math")
    if name == "unreduced":
        acc = unreduced_accelerations()
        exprs = (acc["xddot"], acc["yddot"], acc["thetaddot"], acc["lam"])
        args = (s.th, s.xd, s.yd, s.thd, s.c, s.cd, s.cdd) + par
        return sp.lambdify(args, exprs, "math")
    raise ValueError(f"unknown expression {name!r}; allowed: 'momentum', 'velocities', 'unreduced'")

"""
3. The closed loop and the judicious offset
===========================================

The paper steers the cart with one proportional law on the mass's lateral acceleration,

.. math:: c'' = k_p\\,(\\theta - \\theta_d),

(:class:`headway.Proportional`; ``c`` in L, ``theta`` in rad, ``k_p`` in L/(T^2 rad)). The
heading error moves the mass, the moving mass propels and turns the cart (tutorial 2), and the
turning changes the error. Here, as in the paper's Fig. 4, the cart starts **at rest** heading
``pi/2`` and is asked for ``theta_d = 1.4`` rad.

At rest the law has no damping (:doc:`/cart` linearises it: the damping grows with the speed), and
the start decides everything: for most initial offsets ``c(0)`` the heading converges but ``c'``
tends to a nonzero constant, so the mass drifts off for ever, and from ``c(0) = 0`` the cart
reverses and ``c`` grows without bound. One **judicious** offset makes both ``c`` and ``c'`` decay;
``CartInitial(c="auto")`` finds it (:func:`headway.judicious_offset`).
"""

# %%
# From the centre, ``c(0) = 0``: the run stops, status ``"diverged"``, once ``|c|`` passes the
# guard ``CartNumerics.c_limit`` (100 L), and keeps what it computed until then:

import math

import matplotlib.pyplot as plt

import headway
from headway.models.cart_steering import kinematic_rotation

cart = headway.CartParameters()
law = headway.Proportional(kp=1.0, heading=1.4)
numerics = headway.CartNumerics(t_final=4000.0)

centred = headway.simulate_cart(cart, headway.CartInitial(theta=math.pi / 2, c=0.0), law, numerics)
print(centred.status, "-", centred.reason)
print(f"forward speed u when it stopped: {centred.final('u'):.4f} L/T (negative: backwards)")

# %%
# The judicious offset. The search runs the closed loop over longer and longer horizons and
# stores what it did in the result's attributes:

good = headway.simulate_cart(cart, headway.CartInitial(theta=math.pi / 2, c="auto"), law, numerics)
c0 = good.attrs["c0"]
print(f"c0 = {c0:.6f} L (converged: {bool(good.attrs['c0_converged'])})")
for horizon, value in zip(good.attrs["c0_horizons"], good.attrs["c0_values"]):
    print(f"  horizon {horizon:8.1f} T: root {value:.7f}")
print(f"final heading {good.final('theta'):.6f} rad, c = {good.final('c'):.2e} L, "
      f"c' = {good.final('c_dot'):.2e} L/T, speed {good.final('speed'):.6f} L/T")

# %%
# What the offset does: with no momentum, moving the mass from ``c`` to the centre turns a resting
# cart by ``Phi(c)`` (:func:`headway.models.cart_steering.kinematic_rotation`, derived in
# :doc:`/cart-control`). The judicious offset is nearly the offset whose return to the centre
# turns the cart by the requested step (the cart is not quite at rest while the mass returns):

step = 1.4 - math.pi / 2
phi = kinematic_rotation(cart, c0)
print(f"Phi(c0) = {phi:.4f} rad, step theta_d - theta(0) = {step:.4f} rad "
      f"(relative difference {abs(phi / step - 1):.1e})")

# %%
# Slightly off the judicious value the heading still converges, but the mass ends drifting at a
# constant rate:

off = headway.simulate_cart(cart, headway.CartInitial(theta=math.pi / 2, c=c0 + 0.05), law, numerics)
print(f"c(0) = c0 + 0.05: final heading {off.final('theta'):.6f} rad, c = {off.final('c'):.4f} L, "
      f"c' = {off.final('c_dot'):.2e} L/T")

fig, axes = plt.subplots(3, 1, figsize=(7, 6.5), sharex=True, constrained_layout=True)
for r, label in ((good, "c(0) = c0 (judicious)"), (off, "c(0) = c0 + 0.05"), (centred, "c(0) = 0")):
    axes[0].plot(r.t, r["theta"], lw=0.8, label=label)
    axes[1].plot(r.t, r["speed"], lw=0.8)
    axes[2].plot(r.t, r["c"], lw=0.8)
axes[0].axhline(1.4, color="k", ls="--", lw=0.6)
axes[0].set_ylabel("heading (rad)")
axes[1].set_ylabel("speed (L/T)")
axes[2].set_ylabel("offset c (L)")
axes[2].set_ylim(-5, 5)
axes[2].set_xlabel("time (T)")
axes[0].legend(fontsize=8)

# %%
# The gain sets the speed
# -----------------------
# With ``c'(0) = 0``, replacing ``k_p`` by ``s k_p`` traverses the same path ``sqrt(s)`` times faster
# (:doc:`/cart`, "time-rescaling symmetry"): the judicious offset is the same for every gain, and
# the final speed goes as ``sqrt(k_p)``. A quarter of the gain from the same offset:

slow = headway.simulate_cart(cart, headway.CartInitial(theta=math.pi / 2, c=c0),
                             headway.Proportional(kp=0.25, heading=1.4), numerics)
print(f"final speed at kp = 1: {good.final('speed'):.6f}, at kp = 0.25: {slow.final('speed'):.6f}, "
      f"ratio {good.final('speed') / slow.final('speed'):.6f}")

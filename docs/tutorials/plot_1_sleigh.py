"""
1. The Chaplygin sleigh
=======================

The cart of the paper with its mass held still is a Chaplygin sleigh: a rigid body on a plane
whose wheel (or blade) at the rear cannot slip sideways. Its state is the lab position ``(x, y)``
of the cart's centre of mass (L), its heading ``theta`` (rad, counter-clockwise from the lab x
axis to the cart's forward axis), the forward speed ``u`` of the centre of mass (L/T, body
frame) and the heading rate ``omega`` (rad/T). The wheel contact lies a distance ``a`` behind the
centre of mass, the moving mass ``m`` at body coordinates ``(b, c)``: ``b`` forward, ``c`` to the
left. The model, its derivation and the errata of the paper's equations are in
:doc:`/cart`.

:class:`headway.NoControl` holds the mass where it starts, so the cart below is a sleigh of
total mass ``M + m``. No force does work (the constraint force is perpendicular to the wheel's
motion), so the kinetic energy is conserved.
"""

# %%
# The paper's cart, ``a = 3, b = 2, M = 1, J = 4, m = 1/2`` (the defaults of
# :class:`headway.CartParameters`), started moving **backwards** at ``u = -0.1`` with a small
# heading rate:

import matplotlib.pyplot as plt
import numpy as np

import headway

cart = headway.CartParameters()
start = headway.CartInitial(u=-0.1, omega=0.001)
sleigh = headway.simulate_cart(cart, start, headway.NoControl(), headway.CartNumerics(t_final=500.0))
print(sleigh)

# %%
# Backward motion is unstable: the small spin grows, the sleigh turns round and approaches
# straight motion forwards. There the heading rate is 0 and, with the mass centred, all the
# energy is the forward motion's, ``(M + m) u^2 / 2``. The heading change, the final forward
# speed against that value, and the energy drift of the integrator (DOP853, relative tolerance
# 1e-10):

energy = sleigh["energy"]
print(f"heading: {sleigh['theta'][0]:.4f} rad -> {sleigh.final('theta'):.4f} rad "
      f"(turned by {sleigh.final('theta') - sleigh['theta'][0]:.4f}; pi = {np.pi:.4f})")
print(f"forward speed u: {sleigh['u'][0]:+.6f} -> {sleigh.final('u'):+.6f} L/T, "
      f"heading rate at the end {sleigh.final('omega'):.3g} rad/T")
print(f"energy: {energy[0]:.6g}, largest relative change {np.max(np.abs(energy / energy[0] - 1)):.2g}")
print(f"sqrt(2 E / (M + m)) = {np.sqrt(2 * energy[0] / (cart.M + cart.m)):.6f} L/T")
print(f"largest lateral velocity of the wheel contact: {np.max(np.abs(sleigh['constraint_residual'])):.2g} L/T")

# %%
# The path of the centre of mass in the lab frame, with arrows along the cart's forward axis every
# 50 T: the cart first backs away from its start (to the left), turns round, and goes on
# forwards.

fig, ax = plt.subplots(figsize=(7, 3.5), constrained_layout=True)
ax.plot(sleigh["x"], sleigh["y"], lw=1)
every = slice(0, None, 50)
ax.quiver(sleigh["x"][every], sleigh["y"][every], np.cos(sleigh["theta"][every]), np.sin(sleigh["theta"][every]),
          angles="xy", scale=25, width=0.004, color="k", label="forward axis")
ax.plot(sleigh["x"][0], sleigh["y"][0], "ro", ms=4, label="start")
ax.set_aspect("equal")
ax.set_xlabel("x (L)")
ax.set_ylabel("y (L)")
ax.set_title("the sleigh turns round and goes forwards")
ax.legend(loc="lower right", fontsize=8)

# %%
# A spin becomes forward speed
# ----------------------------
# Started forwards with a larger heading rate, the sleigh converts its rotation into forward
# motion and again ends on a straight line. ``Result.plot`` draws the heading, the speed of the
# centre of mass and the mass offset ``c`` (held at 0) against time:

spin = headway.simulate_cart(cart, headway.CartInitial(u=0.1, omega=0.1), headway.NoControl(),
                             headway.CartNumerics(t_final=200.0))
print(f"u: {spin['u'][0]:.4f} -> {spin.final('u'):.6f} L/T, omega: {spin['omega'][0]:.4f} -> "
      f"{spin.final('omega'):.3g} rad/T, energy {spin['energy'][0]:.6g} -> {spin['energy'][-1]:.6g}")
spin.plot()

# %%
# The same with the mass held off the axis, ``c = 0.5`` to the left: the heading it settles on
# changes, but the motion still ends straight.

off_axis = headway.simulate_cart(cart, headway.CartInitial(u=0.1, omega=0.1, c=0.5), headway.NoControl(),
                                 headway.CartNumerics(t_final=200.0))
print(f"c = 0.5: final heading {off_axis.final('theta'):.4f} rad (c = 0: {spin.final('theta'):.4f}), "
      f"final heading rate {off_axis.final('omega'):.3g} rad/T, final u {off_axis.final('u'):.6f} L/T")

"""
2. The moving mass
==================

Now the mass moves: :class:`headway.Prescribed` gives its lateral offset (body frame, L, positive
to the left of the cart's forward axis) as a function of time,

.. math:: c(t) = c_b + \\alpha \\sin(\\Omega t + \\varphi),

with the frequency :math:`\\Omega` in rad/T, evaluated exactly. The wheel cannot slip sideways,
so the sideways rocking that the mass imposes on the cart is rectified into forward motion: the
oscillating mass propels the cart. :doc:`/cart-control` derives the mean thrust, to second order
in the amplitude, and the offset beyond which the same oscillation brakes the cart instead.
"""

# %%
# The paper's cart from rest, the mass oscillating about the centre with amplitude 0.5 L at
# 1 rad/T. The mass starts at ``c = 0`` moving at ``c' = alpha Omega``:

import matplotlib.pyplot as plt
import numpy as np

import headway
from headway.models.cart_steering import critical_offset, gait_thrust

cart = headway.CartParameters()
gait = headway.Prescribed(offset=0.0, amplitude=0.5, frequency=1.0)
run = headway.simulate_cart(cart, headway.CartInitial(), gait, headway.CartNumerics(t_final=600.0))
print(run)
for t0, t1 in ((0.0, 100.0), (200.0, 300.0), (500.0, 600.0)):
    window = (run.t >= t0) & (run.t <= t1)
    print(f"{t0:3g} <= t <= {t1:3g} T: mean speed of the centre of mass {run['speed'][window].mean():.4f} L/T")

# %%
# The actuator that moves the mass does work on the cart and the mass: their kinetic energy,
# which includes the mass's own oscillation and so rises and falls with it, ends well above its
# start. The heading rocks with the mass about a mean direction that the cart reached during
# the start (printed below); ``Result.plot`` shows heading, speed and offset against time, and the
# path shows the rocking as a wiggle:

print(f"energy at t = 0: {run['energy'][0]:.4f}, at t = {run.t[-1]:g}: {run['energy'][-1]:.4f}")

run.plot()

fig, ax = plt.subplots(figsize=(6, 4), constrained_layout=True)
ax.plot(run["x"], run["y"], lw=0.8)
ax.plot(0.0, 0.0, "ko", ms=4, label="start")
ax.set_aspect("equal")
ax.set_xlabel("x (L)")
ax.set_ylabel("y (L)")
ax.set_title("path of the centre of mass, c = 0.5 sin(t)")
ax.legend()

late = run.t >= 300.0
print(f"mean heading over t >= 300: {run['theta'][late].mean():.4f} rad, "
      f"rocking (peak to peak) {np.ptp(run['theta'][late]):.4f} rad")

# %%
# Pushing and braking
# -------------------
# The mean rate of the forward momentum ``p2`` under a small oscillation about an offset
# ``c_b``, in straight motion at speed ``U``, is :func:`headway.models.cart_steering.gait_thrust`.
# For a cart with ``J < a b M``, as this one, it is positive (a push) only while ``|c_b|`` is below
# the critical offset; beyond it the same oscillation brakes. Below, the cart cruising at ``u = 0.1`` with the mass oscillating by 0.1 L
# about ``c_b = 0`` and about ``c_b = 4``, either side of that offset; the measured mean rate of
# ``p2`` (a straight line fitted over ``200 <= t <= 600``, after the start-up transient) against
# the formula at the momentum reached:

print(f"critical offset of the paper's cart: {critical_offset(cart):.4f} L")
for c_b in (0.0, 4.0):
    law = headway.Prescribed(offset=c_b, amplitude=0.1, frequency=1.0)
    r = headway.simulate_cart(cart, headway.CartInitial(u=0.1, c=c_b), law, headway.CartNumerics(t_final=600.0))
    window = r.t >= 200.0
    measured = np.polyfit(r.t[window], r["p2"][window], 1)[0]
    speed = np.mean(r["p2"][window]) / (cart.m + cart.M)
    print(f"c_b = {c_b:g}: measured mean dp2/dt = {measured:+.3e}, "
          f"gait_thrust = {gait_thrust(cart, c_b, 0.1, 1.0, speed):+.3e} (M L/T^2)")

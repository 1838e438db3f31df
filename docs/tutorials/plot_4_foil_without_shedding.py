"""
4. The foil without shedding
============================

The second vehicle is a variable-camber Joukowski hydrofoil, free in an unbounded ideal fluid of
its own density (:doc:`/foil`). Its only input is the rate of its camber ``s`` (L), which bends
the foil at constant area; positive camber bows it towards its body +Y side. Lengths are in
units of the circle radius ``r_c`` of the conformal map (1 here), times in the model's unit T.
The heading ``theta`` (rad, counter-clockwise from the lab x axis) is the angle of the body +X
axis, which points from the trailing edge to the leading edge; ``x, y`` is the lab position of
the foil's centroid, ``u + i v`` the velocity of the body origin in body axes.

With ``Shedding(enabled=False)`` no vortex is ever released: the foil is a deforming body in
potential flow. With no external force the total impulse of body and fluid is conserved (zero
from rest), so the body velocity is an algebraic function of the camber and its rate, linear in
the rate. With a single shape variable, position and heading are then functions of the camber
alone: whatever the camber does, the foil is back where it started whenever the camber is.
"""

# %%
# A prescribed camber ``s(t) = 0.2 sin(2 pi t)``, period 1 T, from rest (RK4, ``dt = 0.01``):

import math

import matplotlib.pyplot as plt
import numpy as np

import headway
from headway.plotting.foil import draw_foil

foil = headway.FoilParameters()
wave = headway.Prescribed(offset=0.0, amplitude=0.2, frequency=2 * math.pi)
numerics = headway.FoilNumerics(t_final=3.0, dt=0.01, output_dt=0.05)
run = headway.simulate_foil(foil, headway.FoilInitial(), wave, headway.Shedding(enabled=False), numerics)
print(run)

distance = np.hypot(run["x"] - run["x"][0], run["y"] - run["y"][0])
for t in (0.25, 0.5, 1.0, 2.0, 3.0):
    i = int(np.argmin(np.abs(run.t - t)))
    print(f"t = {run.t[i]:4.2f}: camber {run['camber'][i]:+.3f}, centroid {distance[i]:.1e} L from its start, "
          f"heading {run['theta'][i]:+.1e} rad")
print(f"largest distance from the start: {distance.max():.1e} L")

# %%
# The centroid rocks and returns, period after period (to the integrator's error): no net motion.
# The ``energy`` output (kinetic energy of body and fluid, defined while there is no vortex)
# vanishes wherever the camber rate does, at the extremes of the camber, and the impulse stays
# zero:

i = int(np.argmin(np.abs(run.t - 0.25)))
print(f"energy at t = 0: {run['energy'][0]:.6f}, at t = 0.25 (camber rate {run['camber_rate'][i]:.1e}): "
      f"{run['energy'][i]:.2e}")
print(f"largest |impulse|: {np.max(np.hypot(run['impulse_x'], run['impulse_y'])):.1e}")

fig, ax = plt.subplots(figsize=(7, 3.4), constrained_layout=True)
for t, colour in ((0.0, "0.3"), (0.25, "tab:red"), (0.75, "tab:blue")):
    i = int(np.argmin(np.abs(run.t - t)))
    origin = run["origin_x"][i] + 1j * run["origin_y"][i]
    draw_foil(ax, run.attrs, run["camber"][i], origin, run["theta"][i], color=colour, alpha=0.5)
    ax.plot([], [], color=colour, lw=6, alpha=0.5, label=f"t = {t:g}, camber {run['camber'][i]:+.2f}")
ax.set_aspect("equal")
ax.set_xlabel("x (L)")
ax.set_ylabel("y (L)")
ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.3), ncol=3)
ax.set_title("the foil at three instants (leading edge to the right)")

# %%
# The paper's law closed around the foil
# --------------------------------------
# The paper steers the foil with a camber rate proportional to the heading error,
# ``s' = k_p (theta - theta_d)`` (L/T), here its Fig. 2 law, ``k_p = 12``, ``theta_d = 0.3`` rad,
# with the camber limited to ``|s| <= 0.3``. Without a wake the camber runs to its limit and
# stops there, and so does the foil, its heading hardly changed:

law = headway.Proportional(kp=12.0, heading=0.3)
still = headway.simulate_foil(foil, headway.FoilInitial(), law, headway.Shedding(enabled=False),
                              headway.FoilNumerics(t_final=1.0, dt=0.01, output_dt=0.01))
print(f"final camber {still.final('camber'):+.3f} (limit {foil.camber_max:g}), camber rate "
      f"{still.final('camber_rate'):.1e}, heading {still.final('theta'):.4f} rad, speed {still.final('speed'):.1e}")
still.plot()
